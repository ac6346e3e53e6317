"""The vector env: Gymnasium's make_vec, both autoreset modes against the
single env, thread-count independence, info and bad actions."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import complexity_curriculum as cc

SHORT = {"env": {"episode_steps": 5}}


def test_make_vec_uses_the_rust_vector_env():
    envs = gymnasium.make_vec("complexity_curriculum/BlockPush-v0", num_envs=4, segments=2)
    assert isinstance(envs.unwrapped, cc.SoftArmVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, infos = envs.reset(seed=0)
    assert obs.shape == (4, 96) and obs.dtype == np.float32
    assert envs.single_action_space == gymnasium.spaces.Box(-1, 1, (4,), np.float32)
    obs, rew, term, trunc, infos = envs.step(envs.action_space.sample())
    assert obs in envs.observation_space
    assert rew.shape == (4,) and rew.dtype == np.float64
    assert term.dtype == bool and trunc.dtype == bool
    for key in ("success", "is_success", "distance_cm", "diverged"):
        assert infos[key].shape == (4,) and infos["_" + key].all()
    envs.close()


def test_make_vec_of_the_obstacle_task():
    envs = gymnasium.make_vec(
        "complexity_curriculum/PlanarReachingObstacle-v0", num_envs=3, segments=2
    )
    assert isinstance(envs.unwrapped, cc.PlanarReachObstacleVectorEnv)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (3, 89)
    # Each env draws its own action noise: zero actions, other torques.
    obs, *_ = envs.step(np.zeros((3, 4), np.float32))
    torque = obs[:, cc.layout("planar_reach_obstacle")["applied_torque_frac"][0]]
    assert len({tuple(t) for t in torque}) == 3
    envs.close()


def test_make_vec_of_the_hand():
    envs = gymnasium.make_vec("complexity_curriculum/InHandManipulation-v0", num_envs=2, segments=2)
    assert isinstance(envs.unwrapped, cc.InHandManipulationVectorEnv)
    assert envs.single_action_space == gymnasium.spaces.Box(-1, 1, (8,), np.float32)
    assert envs.action_space.shape == (2, 8)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 258) and obs.dtype == np.float32
    # Every env's first observation is the settled rest state (the hand has
    # no random start), and the same action gives the same step.
    np.testing.assert_array_equal(obs[0], obs[1])
    torque = cc.layout("in_hand_manipulation")["applied_torque_frac"][0]
    a = np.zeros((2, 8), np.float32)
    a[0, 0], a[1, 7] = 1.0, -1.0
    obs, rew, term, trunc, infos = envs.step(a)
    assert obs[0, torque][0] > 0 and np.all(obs[0, torque][1:] == 0)
    assert obs[1, torque][7] < 0 and np.all(obs[1, torque][:7] == 0)
    assert rew.shape == (2,) and not term.any() and not trunc.any()
    assert infos["distance_cm"].shape == (2,)
    envs.close()


def single_trace(seed, actions, episodes_at):
    """The Gymnasium sequence of one single env: steps, and a reset after
    each episode end (the NEXT_STEP vector env's reset step)."""
    env = cc.PlanarReachEnv(segments=2, config=SHORT)
    obs, _ = env.reset(seed=seed)
    out = []
    for a in actions:
        if episodes_at and out and out[-1][2]:
            obs, _ = env.reset()
            out.append((obs, 0.0, False))
            continue
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term or trunc))
    return out


def test_next_step_autoreset_matches_the_single_env_with_resets():
    n, steps = 3, 13
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, n, 4)).astype(np.float32)
    envs = cc.PlanarReachVectorEnv(num_envs=n, segments=2, config=SHORT)
    envs.reset(seed=5)
    got = [envs.step(a) for a in actions]
    # Env 0 is stream 0 of the seed: the single env's episodes, with the
    # action of each reset step ignored.
    want = single_trace(5, actions[:, 0], episodes_at=True)
    for t, ((obs, rew, term, trunc, _), (w_obs, w_rew, w_done)) in enumerate(zip(got, want)):
        np.testing.assert_array_equal(obs[0], w_obs, err_msg=f"step {t}")
        assert rew[0] == w_rew and (term[0] or trunc[0]) == w_done, t
    ends = [t for t, (_, _, term, trunc, _) in enumerate(got) if trunc[0]]
    assert ends == [4, 10]  # 5 steps, a reset step, 5 steps
    # The reset step: reward 0, no flag, an episode's first observation.
    _, rew, term, trunc, _ = got[5]
    assert (rew == 0).all() and not term.any() and not trunc.any()


def test_same_step_autoreset_returns_the_next_episode_and_final_obs():
    n = 2
    envs = cc.PlanarReachVectorEnv(
        num_envs=n, segments=2, config=SHORT, autoreset_mode=AutoresetMode.SAME_STEP
    )
    assert envs.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    envs.reset(seed=9)
    single = cc.PlanarReachEnv(segments=2, config=SHORT)
    single.reset(seed=9)
    a = np.full((n, 4), 0.5, np.float32)
    for t in range(5):
        obs, _, _, trunc, infos = envs.step(a)
        s_obs, *_ = single.step(a[0])
    assert trunc.all()
    np.testing.assert_array_equal(infos["final_obs"][0], s_obs)
    assert infos["_final_obs"].all() and infos["final_info"]["_success"].all()
    first, _ = single.reset()
    np.testing.assert_array_equal(obs[0], first)
    obs, _, _, trunc, infos = envs.step(a)
    assert not trunc.any() and "final_obs" not in infos


@pytest.mark.parametrize("cls", [cc.BlockPushVectorEnv, cc.InHandManipulationVectorEnv])
def test_results_do_not_depend_on_the_thread_count(cls):
    rng = np.random.default_rng(1)
    act_dim = 8 if cls is cc.InHandManipulationVectorEnv else 4
    actions = rng.uniform(-1, 1, (8, 6, act_dim)).astype(np.float32)
    runs = []
    for threads in (1, 2):
        envs = cls(num_envs=6, segments=2, threads=threads)
        obs, _ = envs.reset(seed=2)
        trace = [obs] + [envs.step(a)[0] for a in actions]
        runs.append(np.stack(trace))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_envs_draw_different_episodes():
    envs = cc.PlanarReachVectorEnv(num_envs=4, segments=2)
    obs, _ = envs.reset(seed=0)
    targets = obs[:, :2]
    assert len({tuple(t) for t in targets}) == 4


@pytest.mark.parametrize(
    "actions,match",
    [
        (np.zeros((3, 4), np.float32), r"actions has shape \(3, 4\), expected \(4, 4\)"),
        (np.zeros((4, 4), np.int64), "actions has dtype int64"),
        (np.full((4, 4), np.nan, np.float32), r"actions\[0, 0\] = NaN is not finite"),
    ],
)
def test_bad_actions_are_value_errors(actions, match):
    envs = cc.PlanarReachVectorEnv(num_envs=4, segments=2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        envs.step(actions)
    # The env is still usable afterwards.
    envs.step(np.zeros((4, 4), np.float32))


def test_vector_set_segments():
    envs = cc.PlanarReachVectorEnv(num_envs=2, segments=2)
    envs.reset(seed=0)
    envs.set_segments(5)
    with pytest.raises(RuntimeError, match="reset"):
        envs.step(np.zeros((2, 4), np.float32))
    obs, _ = envs.reset()
    assert envs.segments == 5 and obs.shape == (2, 88)
    joints = ET.fromstring(envs.mjcf()).iter("joint")
    assert sum(1 for j in joints if re.fullmatch(r"a\d+s\d+", j.get("name", ""))) == 20
