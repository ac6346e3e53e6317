"""Gymnasium environments of soft robotic arms over complexity-curriculum's
Rust/MuJoCo core: SoMoGym's planar reaching, block pushing, planar reaching
around an obstacle and in-hand manipulation (four soft fingers turning a
cube) at N segments per actuator.

Importing the package registers::

    complexity_curriculum/PlanarReach-v0
    complexity_curriculum/BlockPush-v0
    complexity_curriculum/PlanarReachingObstacle-v0
    complexity_curriculum/InHandManipulation-v0

for ``gymnasium.make(id, segments=N, config=...)`` (one env) and
``gymnasium.make_vec(id, num_envs=K, segments=N, ...)`` (the Rust vector
env, stepped without the GIL).
"""

from __future__ import annotations

import gymnasium

from . import _core
from .env import (
    BlockPushEnv,
    InHandManipulationEnv,
    PlanarReachEnv,
    PlanarReachObstacleEnv,
    SoftArmEnv,
    read_recording,
)
from .vector import (
    BlockPushVectorEnv,
    InHandManipulationVectorEnv,
    PlanarReachObstacleVectorEnv,
    PlanarReachVectorEnv,
    SoftArmVectorEnv,
)

__all__ = [
    "SoftArmEnv",
    "PlanarReachEnv",
    "BlockPushEnv",
    "PlanarReachObstacleEnv",
    "InHandManipulationEnv",
    "SoftArmVectorEnv",
    "PlanarReachVectorEnv",
    "BlockPushVectorEnv",
    "PlanarReachObstacleVectorEnv",
    "InHandManipulationVectorEnv",
    "read_recording",
    "layout",
    "ENV_IDS",
]

#: Gymnasium ids of the tasks. The obstacle task keeps SoMoGym's name of it.
ENV_IDS = {
    "planar_reach": "complexity_curriculum/PlanarReach-v0",
    "block_push": "complexity_curriculum/BlockPush-v0",
    "planar_reach_obstacle": "complexity_curriculum/PlanarReachingObstacle-v0",
    "in_hand_manipulation": "complexity_curriculum/InHandManipulation-v0",
}

#: The class name stem of each task (``{stem}Env``, ``{stem}VectorEnv``).
_CLASS_STEMS = {
    "planar_reach": "PlanarReach",
    "block_push": "BlockPush",
    "planar_reach_obstacle": "PlanarReachObstacle",
    "in_hand_manipulation": "InHandManipulation",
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
        name = _CLASS_STEMS[task]
        gymnasium.register(
            id=env_id,
            entry_point=f"complexity_curriculum.env:{name}Env",
            vector_entry_point=f"complexity_curriculum.vector:{name}VectorEnv",
        )


_register()
