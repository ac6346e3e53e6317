"""MCAP export of the episodes a Python policy plays: it reads back with the
project's reader (and the ``mcap`` package where installed), and the CLI's
``render`` draws it."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import complexity_curriculum as cc


def play(env, episodes, rng):
    played = []
    env.reset(seed=4)
    for k in range(episodes):
        if k:
            env.reset()
        obs_list, actions = [], []
        while True:
            a = rng.uniform(-1.5, 1.5, 4).astype(np.float32)  # clipped by the env
            obs, _, terminated, truncated, _ = env.step(a)
            obs_list.append(obs)
            actions.append(np.clip(a, -1, 1))
            if terminated or truncated:
                break
        played.append((np.array(obs_list), np.array(actions)))
    return played


def test_recording_reads_back_and_renders(tmp_path, cli_bin):
    path = tmp_path / "policy.mcap"
    env = cc.BlockPushEnv(segments=3, config={"env": {"episode_steps": 12}})
    env.start_recording(path)
    played = play(env, 2, np.random.default_rng(0))
    summary = env.stop_recording()
    assert summary["episodes"] == 2 and summary["messages"] == 2 * 24
    assert summary["path"] == path and path.stat().st_size == summary["bytes"]
    assert env.stop_recording() is None

    rec = cc.read_recording(path)
    assert rec["task"] == "block_push" and rec["segments"] == 3
    assert [e["episode"] for e in rec["episodes"]] == [0, 1]
    for ep, (obs, actions) in zip(rec["episodes"], played):
        np.testing.assert_array_equal(ep["observations"], obs.astype(np.float64))
        np.testing.assert_array_equal(ep["actions"], actions.astype(np.float64))
        assert list(ep["steps"]) == list(range(12))

    out = tmp_path / "frames"
    subprocess.run(
        [str(cli_bin), "render", "--in", str(path), "--out", str(out), "--episode", "1"],
        check=True,
        capture_output=True,
    )
    assert (out / "ep001_filmstrip.png").stat().st_size > 1000


def test_recording_reads_with_the_mcap_package(tmp_path):
    reader_mod = pytest.importorskip("mcap.reader")
    path = tmp_path / "reach.mcap"
    env = cc.PlanarReachEnv(segments=2, config={"env": {"episode_steps": 5}})
    env.start_recording(path)
    play(env, 1, np.random.default_rng(1))
    env.stop_recording()
    with open(path, "rb") as f:
        reader = reader_mod.make_reader(f)
        topics = [channel.topic for _, channel, _ in reader.iter_messages()]
    assert topics.count("/scene") == 5 and topics.count("/state") == 5


def test_an_unwritable_recording_path_is_an_os_error(tmp_path):
    env = cc.PlanarReachEnv(segments=2)
    with pytest.raises(OSError):
        env.start_recording(tmp_path / "no" / "such" / "dir" / "x.mcap")
    with pytest.raises(RuntimeError, match="stop_recording"):
        env.start_recording(tmp_path / "x.mcap")
        env.set_segments(3)
