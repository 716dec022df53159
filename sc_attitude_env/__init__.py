"""sc-attitude-env: Gymnasium environments for spacecraft attitude control.

Importing the package registers the environment ids (Gymnasium 1.x has no entry-point plugins):

* ``ScAttitude/Reorient-v0``: inertial frame, reorientation to a target attitude;
* ``ScAttitude/Orbital-v0``: orbital (LVLH) frame of a circular orbit with gravity gradient;
* ``ScAttitude/ReorientWheels-v0``: Reorient-v0 actuated by three reaction wheels of limited capacity;
* ``ScAttitude/Robust-v0``: ReorientWheels-v0 on a 4-wheel pyramid with sensors, motor lag,
  disturbances, model uncertainty and wheel failures.

Other code can use ``gym.make("sc_attitude_env:ScAttitude/Reorient-v0")`` without importing first.
"""

from gymnasium.envs.registration import register, registry

from sc_attitude_env import _jit_cache

_jit_cache.install()  # before any compiled module is imported: cache keyed by the sources' digest

__version__ = "0.1.0"

DEFAULT_MAX_EPISODE_STEPS = 500
"""Control steps per episode of every registered id (100 s at the default ``control_dt`` of 0.2 s)."""

ENV_IDS = ("ScAttitude/Reorient-v0", "ScAttitude/Orbital-v0", "ScAttitude/ReorientWheels-v0", "ScAttitude/Robust-v0")
"""The registered environment ids."""

_ENTRY = {
    "ScAttitude/Reorient-v0": ("ReorientEnv", "ReorientVectorEnv"),
    "ScAttitude/Orbital-v0": ("OrbitalEnv", "OrbitalVectorEnv"),
    "ScAttitude/ReorientWheels-v0": ("ReorientWheelsEnv", "ReorientWheelsVectorEnv"),
    "ScAttitude/Robust-v0": ("RobustEnv", "RobustVectorEnv"),
}

for _id, (_single, _vector) in _ENTRY.items():
    if _id not in registry:
        register(
            id=_id,
            entry_point=f"sc_attitude_env.envs.attitude:{_single}",
            vector_entry_point=f"sc_attitude_env.envs.vector:{_vector}",
            # 500 control steps (100 s at the default control_dt): TimeLimit for gym.make, the
            # ``max_episode_steps`` argument of the native vector env for gym.make_vec.
            max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
        )

__all__ = ["DEFAULT_MAX_EPISODE_STEPS", "ENV_IDS", "__version__"]
