"""Bad input is a Python exception naming the field, never a crash; a
simulation that diverges truncates the episode as in Rust."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import complexity_curriculum as cc

REACH = "complexity_curriculum/PlanarReach-v0"
OBSTACLE = "complexity_curriculum/PlanarReachingObstacle-v0"
HAND = "complexity_curriculum/InHandManipulation-v0"
IDS = sorted(cc.ENV_IDS.values())


@pytest.mark.parametrize("segments", [0, -1, 24, 2.5, "3", True])
def test_bad_segments(segments):
    with pytest.raises(ValueError, match="segments"):
        gymnasium.make(REACH, segments=segments)


def test_bad_segments_in_set_segments_keeps_the_env():
    env = cc.PlanarReachEnv(segments=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="segments = 0"):
        env.set_segments(0)
    env.step(np.zeros(4, np.float32))


@pytest.mark.parametrize(
    "config,field",
    [
        ({"bogus": 1}, "bogus"),
        ({"env": {"episode_stepz": 5}}, "episode_stepz"),
        ({"arm": {"mass_kg": -1}}, "arm.mass_kg"),
        ({"env": {"action_time_s": float("nan")}}, "env.action_time_s"),
        ({"task": "block_push"}, "block_push"),
        # A wrong type is refused, named by its value: serde_yaml drops the
        # path when it reads the merged config (the CLI says the same).
        ({"env": {"episode_steps": "many"}}, 'invalid type: string "many"'),
    ],
)
def test_bad_config_mappings_name_the_field(config, field):
    with pytest.raises(ValueError, match=field):
        gymnasium.make(REACH, segments=2, config=config)


def test_config_files_follow_the_cli_rules(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("env:\n  episode_steps: 3\n")
    env = gymnasium.make(REACH, segments=2, config=good)
    assert env.unwrapped.episode_steps == 3
    assert "episode_steps: 3" in env.unwrapped.config_yaml
    bad = tmp_path / "bad.yaml"
    bad.write_text("env:\n  bogus_key: 3\n")
    with pytest.raises(ValueError, match="bogus_key"):
        gymnasium.make(REACH, segments=2, config=str(bad))
    with pytest.raises(OSError, match="missing.yaml"):
        gymnasium.make(REACH, segments=2, config=tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match="config must be"):
        gymnasium.make(REACH, segments=2, config=42)


@pytest.mark.parametrize(
    "action,match",
    [
        (np.zeros(3, np.float32), r"action has shape \(3,\), expected \(4,\)"),
        (np.zeros((1, 4), np.float32), r"action has shape \(1, 4\)"),
        (np.zeros(4, np.int32), "action has dtype int32"),
        (np.array(["a"] * 4), "action has dtype <U1"),
        (np.array([0.0, np.nan, 0.0, 0.0], np.float32), r"action\[1\] = NaN is not finite"),
        (np.array([0.0, 0.0, np.inf, 0.0]), r"action\[2\] = inf is not finite"),
    ],
)
def test_bad_actions(action, match):
    env = cc.PlanarReachEnv(segments=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)
    # A float64 action of the right shape is fine (converted to float32).
    env.step(np.zeros(4))


@pytest.mark.parametrize("env_id", IDS)
def test_bad_actions_on_every_task_name_the_entry(env_id):
    env = gymnasium.make(env_id, segments=2).unwrapped
    n = env.action_space.shape[0]
    env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"action has shape \({n - 1},\), expected \({n},\)"):
        env.step(np.zeros(n - 1, np.float32))
    with pytest.raises(ValueError, match=rf"action has shape \({n + 1},\)"):
        env.step(np.zeros(n + 1, np.float32))
    last = np.zeros(n, np.float32)
    last[-1] = np.nan
    with pytest.raises(ValueError, match=rf"action\[{n - 1}\] = NaN is not finite"):
        env.step(last)
    envs = gymnasium.make_vec(env_id, num_envs=2, segments=2)
    envs.reset(seed=0)
    batch = np.zeros((2, n), np.float32)
    batch[1, n - 1] = np.inf
    with pytest.raises(ValueError, match=rf"actions\[1, {n - 1}\] = inf is not finite"):
        envs.step(batch)
    # The other tasks' action count is refused (4 on the hand, 8 on an arm).
    other = 12 - n
    with pytest.raises(ValueError, match=rf"actions has shape \(2, {other}\), expected \(2, {n}\)"):
        envs.step(np.zeros((2, other), np.float32))
    # Both are still usable.
    obs, *_ = env.step(np.zeros(n))
    assert np.all(np.isfinite(obs))
    envs.step(np.zeros((2, n), np.float32))


def test_step_before_reset_is_an_error():
    with pytest.raises(RuntimeError, match="reset"):
        cc.PlanarReachEnv(segments=2).step(np.zeros(4, np.float32))


def test_hand_vector_env_refuses_render_mode():
    # (The single hand env's NotImplementedError: test_env.py.)
    with pytest.raises(ValueError, match="the vector env does not render"):
        cc.InHandManipulationVectorEnv(num_envs=2, segments=2, render_mode="rgb_array")


def test_unknown_task_and_render_mode():
    with pytest.raises(ValueError, match="task"):
        cc.SoftArmEnv("planar_reaching", segments=2)
    # (gymnasium.make handles "human" itself, with its HumanRendering.)
    with pytest.raises(ValueError, match="render_mode"):
        cc.PlanarReachEnv(segments=2, render_mode="human")


def test_a_diverging_simulation_truncates_with_a_finite_observation():
    # Explicit RK4 cannot integrate the arm's stiff damping (README): the
    # first steps diverge. The episode is truncated, the observation is the
    # rest state's, and the interpreter lives on.
    env = cc.PlanarReachEnv(segments=5, config={"physics": {"integrator": "rk4"}})
    env.reset(seed=0)
    for t in range(100):
        obs, reward, terminated, truncated, info = env.step(np.ones(4, np.float32))
        if info["diverged"]:
            break
    else:
        pytest.fail("RK4 did not diverge in 100 steps")
    assert truncated and not terminated and reward == 0.0
    assert np.all(np.isfinite(obs)) and not info["success"]
    assert env.unwrapped._core.divergences == 1
    envs = cc.PlanarReachVectorEnv(num_envs=2, segments=5, config={"physics": {"integrator": "rk4"}})
    envs.reset(seed=0)
    for t in range(100):
        obs, reward, terminated, truncated, infos = envs.step(np.ones((2, 4), np.float32))
        if infos["diverged"].any():
            break
    assert infos["diverged"].any() and truncated[infos["diverged"]].all()
    assert np.all(np.isfinite(obs))


@pytest.mark.parametrize(
    "config,field",
    [
        ({"env": {"action_noise_std": 2.0}}, "env.action_noise_std"),
        ({"env": {"action_noise_std": -0.1}}, "env.action_noise_std"),
        ({"task": "planar_reach"}, "planar_reach"),
    ],
)
def test_bad_obstacle_configs_name_the_field(config, field):
    with pytest.raises(ValueError, match=field):
        gymnasium.make(OBSTACLE, segments=2, config=config)


def test_obstacle_env_refuses_bad_actions_before_adding_noise():
    env = cc.PlanarReachObstacleEnv(segments=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action\[3\] = NaN is not finite"):
        env.step(np.array([0.0, 0.0, 0.0, np.nan], np.float32))
    with pytest.raises(ValueError, match=r"action has shape \(5,\)"):
        env.step(np.zeros(5, np.float32))
    envs = cc.PlanarReachObstacleVectorEnv(num_envs=2, segments=2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions\[1, 0\] = inf is not finite"):
        envs.step(np.array([[0.0] * 4, [np.inf, 0, 0, 0]], np.float32))
    obs, *_ = env.step(np.zeros(4, np.float32))
    assert np.all(np.isfinite(obs))
