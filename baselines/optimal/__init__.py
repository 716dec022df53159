"""Minimum-time reorientation by trajectory optimisation: the physical limit as a reference.

With an independent bound on each body-axis torque, the eigenaxis slew of Petrov, Bodner &
Alekseev (1970) is not the fastest rest-to-rest reorientation: the true minimum-time manoeuvre
turns about a moving axis (it nutates) and saturates several axes at once (SPEC section 7;
Bilimoria & Wie 1993). This package finds it numerically (direct multiple shooting, CasADi/IPOPT,
the env's own RK4), so that agents and baselines can be measured against it.

=================================  ====================================================================
module                             what it holds
=================================  ====================================================================
:mod:`baselines.optimal.problem`   the problem, input validation, the result :class:`OptimalSlew`, CasADi
:mod:`baselines.optimal.nlp`       the transcription, the IPOPT solve, warm start and mesh transfer
:mod:`baselines.optimal.solver`    :func:`optimal_min_time`, :func:`optimal_grid_slew`, :func:`optimal_reference`
:mod:`baselines.optimal.cache`     the disk cache of solutions (:func:`cache_dir`)
:mod:`baselines.optimal.policy`    :class:`OptimalSlewController`, the manoeuvre played in the env
:mod:`baselines.optimal.cli`       ``python -m baselines.optimal``: minimum vs eigenaxis time
=================================  ====================================================================

CasADi is optional (``pip install 'sc-attitude-env[optimal]'``): everything here imports without
it, :func:`is_available` tells whether it is installed, and solving without it raises
``ImportError`` with :data:`INSTALL_HINT`. Measured results (minimum vs eigenaxis times, solve
times) are in the README's baselines section, with the command that reproduces them.
"""

from baselines.optimal.cache import cache_dir
from baselines.optimal.policy import OptimalSlewController, OptimalTrack
from baselines.optimal.problem import (
    INSTALL_HINT,
    OptimalSlew,
    OptimalSolveError,
    SlewCheck,
    SlewKind,
    is_available,
)
from baselines.optimal.solver import optimal_grid_slew, optimal_min_time, optimal_reference

__all__ = [
    "INSTALL_HINT",
    "OptimalSlew",
    "OptimalSlewController",
    "OptimalSolveError",
    "OptimalTrack",
    "SlewCheck",
    "SlewKind",
    "cache_dir",
    "is_available",
    "optimal_grid_slew",
    "optimal_min_time",
    "optimal_reference",
]
