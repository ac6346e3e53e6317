"""Many soft-arm environments as one ``gymnasium.vector.VectorEnv``, stepped
in Rust (all envs in one call, the GIL released) over the Rust VecEnv.

Autoreset follows Gymnasium 1.x (``metadata["autoreset_mode"]``):

* ``NEXT_STEP`` (the default, as Gymnasium's own vector envs): the step that
  ends an episode returns its last observation with ``terminated`` or
  ``truncated`` set; that env's next step ignores its action and returns the
  first observation of a new episode, reward 0, both flags False.
* ``SAME_STEP``: the ending step already returns the new episode's first
  observation; the last one is in ``infos["final_obs"]`` (an object array,
  None for envs that did not end) and its info in ``infos["final_info"]``.

``DISABLED`` is not offered: the Rust envs always reset themselves.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._checks import actions, integer
from ._config import ConfigArg, split_config
from .env import _layout


class SoftArmVectorEnv(VectorEnv):
    """``num_envs`` envs of ``task`` at ``segments`` per actuator (spaces,
    layout and info as :class:`SoftArmEnv`, batched), stepped by
    ``threads`` Rust threads. Env ``i`` draws from stream ``i`` of the reset
    seed, so results do not depend on ``threads``."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
    task_name: str = ""

    def __init__(
        self,
        task: Optional[str] = None,
        num_envs: int = 1,
        segments: int = 5,
        config: ConfigArg = None,
        threads: int = 1,
        autoreset_mode: "AutoresetMode | str" = AutoresetMode.NEXT_STEP,
        render_mode: Optional[str] = None,
    ) -> None:
        task = task if task is not None else self.task_name
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(
                f"autoreset_mode = {autoreset_mode!r}: allowed NEXT_STEP, SAME_STEP"
            ) from None
        if mode == AutoresetMode.DISABLED:
            raise ValueError(
                "autoreset_mode = DISABLED is not offered: the Rust envs reset themselves"
            )
        if render_mode is not None:
            raise ValueError(
                f"render_mode = {render_mode!r}: the vector env does not render "
                "(render one SoftArmEnv with render_mode='rgb_array')"
            )
        yaml, path = split_config(config)
        self._core = _core.VecCore(
            task,
            integer(segments, "segments"),
            integer(num_envs, "num_envs"),
            integer(threads, "threads"),
            yaml,
            path,
            mode == AutoresetMode.SAME_STEP,
        )
        self.task_name = task
        self.num_envs = int(num_envs)
        self.render_mode = None
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.layout = _layout(task)
        self.single_observation_space = spaces.Box(
            -np.inf, np.inf, (self._core.obs_dim,), np.float32
        )
        self.single_action_space = spaces.Box(-1.0, 1.0, (self._core.act_dim,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._actions_shape = (self.num_envs, self._core.act_dim)
        self._all = np.ones(self.num_envs, dtype=bool)
        self._seeded = False

    def reset(
        self, *, seed: "int | None" = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Fresh episodes in every env. ``seed`` is one int (env ``i`` uses
        stream ``i`` of it); ``options={"segments": n}`` switches N first."""
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise ValueError(
                f"seed = {seed!r}: give one int (env i draws from stream i of it) or None"
            )
        super().reset(seed=seed)
        options = dict(options or {})
        if "segments" in options:
            self.set_segments(options.pop("segments"))
        if options:
            raise ValueError(f"reset options {sorted(options)} are unknown: allowed 'segments'")
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        obs, success, distance_cm = self._core.reset(None if seed is None else int(seed))
        return obs, self._infos(success, distance_cm, None)

    def step(
        self, actions_in: Any
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """One action step of every env; ``actions_in`` is (num_envs,
        actuators): 4 on the planar arm, 8 on the hand."""
        a = actions(actions_in, self._actions_shape, "actions")
        obs, final_obs, (rew, term, trunc, success, dist, diverged, ended) = self._core.step(a)
        infos = self._infos(success, dist, diverged)
        if final_obs is not None and ended.any():
            rows = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(ended):
                rows[i] = final_obs[i]
            infos["final_obs"] = rows
            infos["_final_obs"] = ended
            infos["final_info"] = {
                "success": success,
                "_success": ended,
                "is_success": success,
                "_is_success": ended,
                "distance_cm": dist,
                "_distance_cm": ended,
                "diverged": diverged,
                "_diverged": ended,
            }
            infos["_final_info"] = ended
        return obs, rew, term, trunc, infos

    def _infos(
        self, success: np.ndarray, dist: np.ndarray, diverged: Optional[np.ndarray]
    ) -> Dict[str, Any]:
        if diverged is None:
            diverged = np.zeros(self.num_envs, dtype=bool)
        return {
            "success": success,
            "_success": self._all,
            "is_success": success,
            "_is_success": self._all,
            "distance_cm": dist,
            "_distance_cm": self._all,
            "diverged": diverged,
            "_diverged": self._all,
        }

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release beyond what Python frees."""

    def set_segments(self, segments: int) -> None:
        """Regenerates every env's scene at ``segments`` (same config),
        between episodes: the next call must be ``reset``."""
        self._core.set_segments(integer(segments, "segments"))

    @property
    def segments(self) -> int:
        """Segments per actuator of the current scene."""
        return self._core.segments

    @property
    def divergences(self) -> int:
        """Diverged episodes since the last seeded reset or scene switch."""
        return self._core.divergences

    def mjcf(self) -> str:
        """The current scene's MJCF."""
        return self._core.mjcf()


class PlanarReachVectorEnv(SoftArmVectorEnv):
    """Planar reaching, vectorized in Rust."""

    task_name = "planar_reach"

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__("planar_reach", num_envs, **kwargs)


class BlockPushVectorEnv(SoftArmVectorEnv):
    """Block pushing, vectorized in Rust."""

    task_name = "block_push"

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__("block_push", num_envs, **kwargs)


class PlanarReachObstacleVectorEnv(SoftArmVectorEnv):
    """Planar reaching around an obstacle, vectorized in Rust (env ``i``'s
    action noise from its own stream ``i``)."""

    task_name = "planar_reach_obstacle"

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__("planar_reach_obstacle", num_envs, **kwargs)


class InHandManipulationVectorEnv(SoftArmVectorEnv):
    """In-hand manipulation, vectorized in Rust (actions (num_envs, 8))."""

    task_name = "in_hand_manipulation"

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__("in_hand_manipulation", num_envs, **kwargs)
