"""Environments, their configuration and the vector env (depends on :mod:`sc_attitude_env.core`)."""

from sc_attitude_env.envs.attitude import AttitudeEnv, OrbitalEnv, ReorientEnv, ReorientWheelsEnv
from sc_attitude_env.envs.config import AttitudeConfig, Frame, ObsMode, make_config

__all__ = [
    "AttitudeEnv",
    "ReorientEnv",
    "ReorientWheelsEnv",
    "OrbitalEnv",
    "AttitudeConfig",
    "Frame",
    "ObsMode",
    "make_config",
]
