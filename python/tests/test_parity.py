"""Same seed, same actions -> same observations in Python and in Rust: the
CLI's ``export --random`` records a seeded episode stream (observations,
actions, rewards) with the Rust env alone; the Python envs replay its
actions from the same seed and must reproduce every number bit for bit."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import complexity_curriculum as cc


def cli_export(cli_bin, tmp_path, task, segments, episodes, seed):
    out = tmp_path / f"{task}-{segments}.mcap"
    subprocess.run(
        [
            str(cli_bin), "export", "--random", "--task", task,
            "--segments", str(segments), "--episodes", str(episodes),
            "--seed", str(seed), "--out", str(out),
        ],
        check=True,
        capture_output=True,
    )
    rec = cc.read_recording(out)
    assert rec["task"] == task and rec["segments"] == segments
    assert len(rec["episodes"]) == episodes
    return rec


def replay(env, rec, seed):
    """Steps ``env`` through the recording's actions from ``seed``; yields
    (obs, reward, done, info, recorded episode, step)."""
    env.reset(seed=seed)
    for k, ep in enumerate(rec["episodes"]):
        if k > 0:
            env.reset()  # the stream goes on, as the CLI's env does
        assert len(ep["actions"]) > 0
        for t, action in enumerate(ep["actions"]):
            obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
            yield obs, reward, terminated or truncated, info, ep, t


CLASSES = {
    "planar_reach": cc.PlanarReachEnv,
    "block_push": cc.BlockPushEnv,
    "planar_reach_obstacle": cc.PlanarReachObstacleEnv,
    "in_hand_manipulation": cc.InHandManipulationEnv,
}
TASKS = [
    ("planar_reach", 2),
    ("block_push", 5),
    ("planar_reach_obstacle", 3),
    ("in_hand_manipulation", 2),
]


def test_every_task_is_compared():
    assert set(CLASSES) == {t for t, _ in TASKS} == set(cc.ENV_IDS)


def make(task, segments):
    return CLASSES[task](segments)


@pytest.mark.parametrize("task,segments", TASKS)
def test_single_env_replays_the_cli_recording_exactly(cli_bin, tmp_path, task, segments):
    # Recording runs mj_forward after every step (for the scene's bodies),
    # as the CLI's export does: with it on, the Python env is the CLI's.
    seed = 7
    rec = cli_export(cli_bin, tmp_path, task, segments, episodes=2, seed=seed)
    assert rec["fields"] == list(cc.layout(task))
    env = make(task, segments)
    env.start_recording(tmp_path / "python.mcap")
    for obs, reward, done, info, ep, t in replay(env, rec, seed):
        np.testing.assert_array_equal(obs.astype(np.float64), ep["observations"][t])
        assert reward == ep["rewards"][t]
        assert info["success"] == ep["success"][t]
        # The CLI stops an episode exactly where Python sees it end.
        assert done == (t == len(ep["actions"]) - 1)
    assert env.stop_recording()["episodes"] == 2
    # The commands held (the obstacle's action noise drawn from the seeded
    # stream) are the CLI's too; without noise they are the actions.
    mine = cc.read_recording(tmp_path / "python.mcap")
    assert len(mine["episodes"]) == len(rec["episodes"])
    for got, want in zip(mine["episodes"], rec["episodes"]):
        np.testing.assert_array_equal(got["applied_actions"], want["applied_actions"])
        applied, actions = want["applied_actions"], want["actions"]
        assert applied.shape == actions.shape and np.all(np.abs(applied) <= 1)
        assert actions.shape[1] == env.action_space.shape[0]
        if task == "planar_reach_obstacle":
            assert np.all(applied != actions)
        else:
            np.testing.assert_array_equal(applied, actions)


@pytest.mark.parametrize("task,segments", TASKS)
def test_plain_env_matches_the_cli_to_rounding(cli_bin, tmp_path, task, segments):
    # Without recording there is no mj_forward between steps. The one that
    # recording runs leaves the solver's warm start alone (else a resting
    # PGS solve from another start differs by 1e-4); what it refreshes
    # still feeds pushing's contact solve in the last bits (measured: 1.5e-11
    # over 2 episodes; the obstacle's contacts likewise; the hand's measured
    # 0 in its float32 observations). Reaching has no contacts and is
    # unchanged bit for bit.
    seed = 7
    rec = cli_export(cli_bin, tmp_path, task, segments, episodes=2, seed=seed)
    worst = 0.0
    for obs, reward, done, _, ep, t in replay(make(task, segments), rec, seed):
        worst = max(worst, float(np.abs(obs - ep["observations"][t]).max()))
        assert reward == pytest.approx(ep["rewards"][t], rel=1e-12, abs=1e-12)
        assert done == (t == len(ep["actions"]) - 1)
    if task == "planar_reach":
        assert worst == 0.0
    else:
        assert worst < 1e-9


VECTORS = {
    "planar_reach": cc.PlanarReachVectorEnv,
    "planar_reach_obstacle": cc.PlanarReachObstacleVectorEnv,
    "in_hand_manipulation": cc.InHandManipulationVectorEnv,
}


@pytest.mark.parametrize("task", sorted(VECTORS))
def test_vector_env_replays_the_cli_recording_exactly(cli_bin, tmp_path, task):
    # Env 0 of a vector env draws from stream 0 of the seed (targets and
    # action noise), as the CLI's single env; NEXT_STEP inserts one reset
    # step between episodes. No recording: the obstacle's contacts are
    # reproduced to rounding, as the plain single env's.
    seed = 3
    rec = cli_export(cli_bin, tmp_path, task, 3, episodes=2, seed=seed)
    envs = VECTORS[task](num_envs=2, segments=3, threads=2)
    act_dim = envs.single_action_space.shape[0]
    envs.reset(seed=seed)
    for k, ep in enumerate(rec["episodes"]):
        if k > 0:
            _, reward, terminated, truncated, _ = envs.step(np.zeros((2, act_dim), np.float32))
            assert reward[0] == 0 and not terminated[0] and not truncated[0]
        for t, action in enumerate(ep["actions"]):
            actions = np.stack([action, -action]).astype(np.float32)
            obs, reward, *_ = envs.step(actions)
            if task == "planar_reach":
                np.testing.assert_array_equal(obs[0].astype(np.float64), ep["observations"][t])
                assert reward[0] == ep["rewards"][t]
            else:
                np.testing.assert_allclose(obs[0], ep["observations"][t], rtol=0, atol=1e-9)
                assert reward[0] == pytest.approx(ep["rewards"][t], rel=1e-12, abs=1e-12)
