"""Pure physics: quaternion algebra, frames, the dynamics kernel and its integrator.

Nothing here imports gymnasium or torch, or knows that an environment exists.
"""

from sc_attitude_env.core import dynamics, quaternion

__all__ = ["dynamics", "quaternion"]
