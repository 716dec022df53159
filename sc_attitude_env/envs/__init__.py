"""Environments, their configuration and the vector env (depends on :mod:`sc_attitude_env.core`)."""

from sc_attitude_env.envs.attitude import AttitudeEnv, OrbitalEnv, ReorientEnv, ReorientWheelsEnv, RobustEnv
from sc_attitude_env.envs.config import AttitudeConfig, Frame, ObsMode, make_config

__all__ = [
    "AttitudeEnv",
    "ReorientEnv",
    "ReorientWheelsEnv",
    "OrbitalEnv",
    "RobustEnv",
    "AttitudeConfig",
    "Frame",
    "ObsMode",
    "make_config",
]
