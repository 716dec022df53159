"""Scripted baselines: the controllers of the two source papers as SB3-style policies.

Every controller answers stable-baselines3's
``predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)``
on the env's own observation and is built from the env's public configuration with
``Cls.from_env(env, **gains)`` (see :mod:`baselines.policy`), so an evaluation harness scores it
exactly like a trained agent:

================================  ======================================================  ==========================
controller                        law                                                     env
================================  ======================================================  ==========================
:class:`LyapunovController`       law (12) of [VS17], nearer of ``+-L_S``; opt. hysteresis Reorient
:class:`UnwindingController`      law (14) of [VS17] for any target (unwinding)           Reorient, signed obs
:class:`OrbitalController`        laws (18), (22), (26) of [VS17]                         Orbital, Reorient
:class:`EigenaxisSlewController`  eigenaxis slew of [PBA70], min time or fixed time       Reorient (rest to rest)
:class:`QuaternionPIDController`  law (12) + integral action, anti-windup (not a paper's)  Reorient
================================  ======================================================  ==========================

[VS17] Volosov & Shevchenko (2017); [PBA70] Petrov, Bodner & Alekseev (1970); full references
in ``docs/SPEC.md``. The unwinding law needs ``obs_mode="signed"``.

:func:`eigenaxis_min_time` (from :mod:`baselines.eigenaxis`) gives the minimum slew time along
the eigenaxis, the reference time of the scoring. ``python -m baselines.reproduce`` reproduces the
papers' experiments.
"""

from baselines.eigenaxis import eigenaxis_min_time
from baselines.lyapunov import LyapunovController, UnwindingController
from baselines.orbital import OrbitalController
from baselines.pid import QuaternionPIDController
from baselines.policy import AttitudePolicy, PlantModel, Saturation, env_config
from baselines.slew import EigenaxisSlewController, SlewMode, SlewPlan

__all__ = [
    "AttitudePolicy",
    "EigenaxisSlewController",
    "LyapunovController",
    "OrbitalController",
    "PlantModel",
    "QuaternionPIDController",
    "Saturation",
    "SlewMode",
    "SlewPlan",
    "UnwindingController",
    "eigenaxis_min_time",
    "env_config",
]
