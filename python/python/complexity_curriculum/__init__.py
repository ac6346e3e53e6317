"""Gymnasium environments of soft robotic arms over complexity-curriculum's
Rust/MuJoCo core: SoMoGym's planar reaching and block pushing at N segments
per actuator.

Importing the package registers::

    complexity_curriculum/PlanarReach-v0
    complexity_curriculum/BlockPush-v0

for ``gymnasium.make(id, segments=N, config=...)`` (one env) and
``gymnasium.make_vec(id, num_envs=K, segments=N, ...)`` (the Rust vector
env, stepped without the GIL).
"""

from __future__ import annotations

import gymnasium

from . import _core
from .env import BlockPushEnv, PlanarReachEnv, SoftArmEnv, read_recording
from .vector import BlockPushVectorEnv, PlanarReachVectorEnv, SoftArmVectorEnv

__all__ = [
    "SoftArmEnv",
    "PlanarReachEnv",
    "BlockPushEnv",
    "SoftArmVectorEnv",
    "PlanarReachVectorEnv",
    "BlockPushVectorEnv",
    "read_recording",
    "layout",
    "ENV_IDS",
]

#: Gymnasium ids of the two tasks.
ENV_IDS = {
    "planar_reach": "complexity_curriculum/PlanarReach-v0",
    "block_push": "complexity_curriculum/BlockPush-v0",
}


def layout(task: str) -> dict:
    """The observation layout of ``task``: field name -> (slice, meaning)."""
    return {name: (slice(a, b), doc) for name, a, b, doc in _core.layout(task)}


def _register() -> None:
    # No max_episode_steps: the env truncates at its own (configurable)
    # time limit, so a TimeLimit wrapper would only duplicate it.
    for task, env_id in ENV_IDS.items():
        if env_id in gymnasium.registry:
            continue
        name = "PlanarReach" if task == "planar_reach" else "BlockPush"
        gymnasium.register(
            id=env_id,
            entry_point=f"complexity_curriculum.env:{name}Env",
            vector_entry_point=f"complexity_curriculum.vector:{name}VectorEnv",
        )


_register()
