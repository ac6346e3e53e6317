"""One soft-arm environment as a ``gymnasium.Env`` over the Rust env."""

from __future__ import annotations

import os
from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _core
from ._checks import actions, integer
from ._config import ConfigArg, split_config

#: Action steps per second (each action is held 10 ms by default).
_ACTION_RATE_HZ = 100


def _layout(task: str) -> Dict[str, Tuple[slice, str]]:
    return {name: (slice(a, b), doc) for name, a, b, doc in _core.layout(task)}


def read_recording(path: "str | os.PathLike[str]") -> Dict[str, Any]:
    """Reads an MCAP recording (``start_recording`` or the CLI's ``export``)
    with the Rust reader that ``complexity-curriculum render --in`` uses."""
    return _core.read_recording(os.fspath(path))


#: Tasks whose frames the Rust renderer (``src/record``) cannot draw yet:
#: it draws one planar arm, and would join the hand's four fingers into one
#: polyline without the cube. Recording (``start_recording``) works.
_NOT_RENDERED: Dict[str, str] = {}


def _check_renders(task: str, render_mode: Optional[str]) -> None:
    """Refuses ``rgb_array`` for a task the renderer cannot draw."""
    if render_mode == "rgb_array" and task in _NOT_RENDERED:
        raise NotImplementedError(
            f"render_mode='rgb_array' is not available for {task}: {_NOT_RENDERED[task]}; "
            "record with start_recording() instead"
        )


class SoftArmEnv(gymnasium.Env):
    """A soft arm (or hand) at ``segments`` per actuator on ``task``.

    Observations are the task's 88 (reaching), 96 (pushing), 89 (reaching
    around the obstacle) or 258 (in-hand manipulation) float32 fields, the
    same at every N (``self.layout``: field name -> (slice, meaning));
    actions are one torque per motor in [-1, 1] (fractions of full torque,
    clipped, ramped as in SoMoGym): 4 on the planar arm, 8 on the hand (per
    finger 0..3 its bend, then its side motor). The obstacle task adds
    SoMoGym's Gaussian action noise from the env's own random stream, so a
    seed still fixes the episode. ``terminated`` is the task's own end
    (block pushing: the block left the table's 16 cm radius; in-hand: the
    cube left 25 cm of its start); ``truncated`` is the time limit
    (``env.episode_steps`` of the config) or a diverged simulation
    (``info["diverged"]``; the observation is then the rest state's).
    ``info``: ``success`` (also as ``is_success`` for SB3), ``distance_cm``
    (tip or block to target; in-hand: the cube from its nominal start),
    ``tip_to_block_cm`` (pushing) and ``diverged``.

    Rendering and recording run MuJoCo's forward pass after each step (for
    the bodies' positions), as the CLI's ``export`` does; on pushing that
    changes the trajectory in the last bits (below 1e-14 m over two
    episodes; the obstacle's contacts likewise), on reaching not at all.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": _ACTION_RATE_HZ}
    #: The task of the subclasses (planar_reach, block_push,
    #: planar_reach_obstacle, in_hand_manipulation).
    task_name: str = ""

    def __init__(
        self,
        task: Optional[str] = None,
        segments: int = 5,
        config: ConfigArg = None,
        render_mode: Optional[str] = None,
    ) -> None:
        task = task if task is not None else self.task_name
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r}: allowed None, 'rgb_array'")
        _check_renders(task, render_mode)
        yaml, path = split_config(config)
        self._core = _core.EnvCore(
            task, integer(segments, "segments"), yaml, path, render_mode == "rgb_array"
        )
        self.render_mode = render_mode
        self.task_name = task
        self.layout = _layout(task)
        self.observation_space = spaces.Box(
            -np.inf, np.inf, (self._core.obs_dim,), np.float32
        )
        self.action_space = spaces.Box(-1.0, 1.0, (self._core.act_dim,), np.float32)
        self._seeded = False

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode. ``seed`` restarts the env's random stream
        (targets, block noise, action noise); without one the stream goes on (the first
        reset draws a seed from Gymnasium's ``np_random``).
        ``options={"segments": n}`` switches N first (see ``set_segments``)."""
        super().reset(seed=seed)
        options = dict(options or {})
        if "segments" in options:
            self.set_segments(options.pop("segments"))
        if options:
            raise ValueError(f"reset options {sorted(options)} are unknown: allowed 'segments'")
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        if seed is not None:
            seed = integer(seed, "seed")
        self._seeded = True
        return self._core.reset(seed)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Holds ``action`` for one action step (10 ms)."""
        a = actions(action, self.action_space.shape, "action")
        return self._core.step(a)

    def render(self) -> Optional[np.ndarray]:
        """The latest frame, (640, 640, 3) uint8, seen along the normal of
        the plane of motion (the CLI's ``render`` drawing); not available on
        in-hand manipulation yet (``render_mode='rgb_array'`` raises
        ``NotImplementedError`` there)."""
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() without a render_mode: make the env with render_mode='rgb_array'"
            )
            return None
        return self._core.render()

    def close(self) -> None:
        """Nothing to release beyond what Python frees (safe to repeat)."""

    # The project's own methods (through ``env.unwrapped``).

    def set_segments(self, segments: int) -> None:
        """Regenerates the scene at ``segments`` per actuator under the same
        config, between episodes: the next call must be ``reset``. The
        layout and spaces stay (they do not depend on N); without a new
        seed the random stream continues from a seed derived from the last
        one."""
        self._core.set_segments(integer(segments, "segments"))

    @property
    def segments(self) -> int:
        """Segments per actuator of the current scene."""
        return self._core.segments

    @property
    def episode_steps(self) -> int:
        """The time limit, action steps."""
        return self._core.episode_steps

    @property
    def config_yaml(self) -> str:
        """The resolved configuration (every field), as YAML."""
        return self._core.config_yaml

    def mjcf(self) -> str:
        """The current scene's MJCF (what MuJoCo compiled)."""
        return self._core.mjcf()

    def start_recording(self, path: "str | os.PathLike[str]") -> None:
        """Records every following step into the MCAP file ``path`` (the
        CLI's ``export`` format: Foxglove opens it, ``complexity-curriculum
        render --in`` draws it); each ``reset`` starts a new episode."""
        self._core.start_recording(os.fspath(path))

    def stop_recording(self) -> Optional[Dict[str, Any]]:
        """Finishes the recording and returns its summary (path, episodes,
        messages, bytes, duration_s), or None when none was running."""
        return self._core.stop_recording()


class PlanarReachEnv(SoftArmEnv):
    """SoMoGym's planar reaching (88 observations)."""

    task_name = "planar_reach"

    def __init__(self, segments: int = 5, config: ConfigArg = None, render_mode: Optional[str] = None):
        super().__init__("planar_reach", segments, config, render_mode)


class BlockPushEnv(SoftArmEnv):
    """SoMoGym's block pushing (96 observations)."""

    task_name = "block_push"

    def __init__(self, segments: int = 5, config: ConfigArg = None, render_mode: Optional[str] = None):
        super().__init__("block_push", segments, config, render_mode)


class PlanarReachObstacleEnv(SoftArmEnv):
    """SoMoGym's planar reaching around an obstacle (89 observations: the
    reaching 88 and the tip orientation error; action noise 0.1)."""

    task_name = "planar_reach_obstacle"

    def __init__(self, segments: int = 5, config: ConfigArg = None, render_mode: Optional[str] = None):
        super().__init__("planar_reach_obstacle", segments, config, render_mode)


class InHandManipulationEnv(SoftArmEnv):
    """SoMoGym's in-hand manipulation (258 observations, 8 actions: four
    fingers of one actuator bending about two axes turn a cube on a palm;
    100 steps an episode, terminated when the cube leaves 25 cm of its
    start). ``render_mode='rgb_array'`` draws the hand from above and from
    the side, with the eight action bars."""

    task_name = "in_hand_manipulation"
    metadata = {"render_modes": ["rgb_array"], "render_fps": _ACTION_RATE_HZ}

    def __init__(self, segments: int = 5, config: ConfigArg = None, render_mode: Optional[str] = None):
        super().__init__("in_hand_manipulation", segments, config, render_mode)
