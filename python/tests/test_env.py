"""The single env: Gymnasium's checker, layout, episode ends, info, render,
scene switches and the scene's XML."""

from __future__ import annotations

import re
import warnings
import xml.etree.ElementTree as ET

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import complexity_curriculum as cc

IDS = list(cc.ENV_IDS.items())
DIMS = {"planar_reach": 88, "block_push": 96, "planar_reach_obstacle": 89, "in_hand_manipulation": 258}
#: Actions: one per motor (the hand: per finger its bend and side motor).
ACTS = {"planar_reach": 4, "block_push": 4, "planar_reach_obstacle": 4, "in_hand_manipulation": 8}
OBSTACLE = "complexity_curriculum/PlanarReachingObstacle-v0"
HAND = "complexity_curriculum/InHandManipulation-v0"


def test_every_task_has_an_id_dims_and_classes():
    assert set(cc.ENV_IDS) == set(DIMS) == set(ACTS)
    for task, env_id in IDS:
        spec = gymnasium.spec(env_id)
        env_cls = gymnasium.envs.registration.load_env_creator(spec.entry_point)
        vec_cls = gymnasium.envs.registration.load_env_creator(spec.vector_entry_point)
        assert issubclass(env_cls, cc.SoftArmEnv) and env_cls.task_name == task
        assert issubclass(vec_cls, cc.SoftArmVectorEnv) and vec_cls.task_name == task


@pytest.mark.parametrize("task,env_id", IDS)
@pytest.mark.parametrize("segments", [2, 10])
def test_gymnasium_check_env_passes(task, env_id, segments):
    env = gymnasium.make(env_id, segments=segments)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # The observation Box is unbounded (velocities have no bound): the
    # checker's advice about infinite bounds is the only thing it says.
    messages = [str(w.message) for w in caught]
    assert all("infinity" in m for m in messages), messages
    assert env.observation_space.shape == (DIMS[task],)
    assert env.action_space == gymnasium.spaces.Box(-1.0, 1.0, (ACTS[task],), np.float32)
    assert sum(s.stop - s.start for s, _ in env.unwrapped.layout.values()) == DIMS[task]
    env.close()


@pytest.mark.parametrize("task,env_id", IDS)
@pytest.mark.parametrize("segments", [2, 10])
def test_stable_baselines3_check_env(task, env_id, segments):
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gymnasium.make(env_id, segments=segments)
    sb3_checker.check_env(env.unwrapped, warn=True)


def test_layout_names_the_fields_and_their_meaning():
    env = gymnasium.make("complexity_curriculum/PlanarReach-v0", segments=3)
    layout = env.unwrapped.layout
    assert list(layout) == [
        "target_pos_m",
        "backbone_pos_m",
        "backbone_vel_m_s",
        "tip_to_target_m",
        "applied_torque_frac",
    ]
    assert layout["tip_to_target_m"][0] == slice(82, 84)
    assert "m/s" in layout["backbone_vel_m_s"][1]
    obs, _ = env.reset(seed=3)
    for _ in range(20):
        obs, *_ = env.step(np.full(4, 0.8, np.float32))
    target = obs[layout["target_pos_m"][0]]
    tip = obs[layout["backbone_pos_m"][0]].reshape(20, 2)[-1]
    np.testing.assert_allclose(obs[layout["tip_to_target_m"][0]], target - tip, atol=1e-6)
    torque = obs[layout["applied_torque_frac"][0]]
    assert np.all(torque > 0) and np.all(torque <= 0.8)
    assert cc.layout("block_push")["tip_to_block_m"][0] == slice(90, 92)


def test_time_limit_truncates_and_info_has_success_and_distances():
    env = gymnasium.make(
        "complexity_curriculum/BlockPush-v0", segments=2, config={"env": {"episode_steps": 7}}
    )
    assert env.unwrapped.episode_steps == 7
    env.reset(seed=0)
    for t in range(1, 8):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert not terminated
        assert truncated == (t == 7)
        assert set(info) >= {"success", "is_success", "distance_cm", "tip_to_block_cm", "diverged"}
        assert info["success"] == (info["distance_cm"] <= 1.0)
        tip_to_block = obs[env.unwrapped.layout["tip_to_block_m"][0]]
        assert info["tip_to_block_cm"] == pytest.approx(100 * np.hypot(*tip_to_block), rel=1e-5)
        # SoMoGym's pushing reward, from the info's distances.
        d, m = info["distance_cm"], info["tip_to_block_cm"]
        bonus = 50 * (d < 2) + 100 * (d < 1) + 150 * (d < 0.5)
        assert reward == pytest.approx(-10 * m - 10 * d + bonus, rel=1e-4)


def test_render_rgb_array_draws_the_arm_moving():
    env = gymnasium.make("complexity_curriculum/PlanarReach-v0", segments=2, render_mode="rgb_array")
    env.reset(seed=1)
    first = env.render()
    assert first.shape == (640, 640, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10
    for _ in range(40):
        env.step(np.ones(4, np.float32))
    later = env.render()
    assert later.shape == first.shape
    assert np.count_nonzero(np.any(later != first, axis=-1)) > 500


def test_set_segments_switches_the_scene_and_keeps_the_layout():
    env = gymnasium.make("complexity_curriculum/PlanarReach-v0", segments=2)
    u = env.unwrapped
    layout, space = dict(u.layout), env.observation_space
    env.reset(seed=0)
    env.step(env.action_space.sample())
    u.set_segments(7)
    assert u.segments == 7
    assert hinges(u.mjcf()) == 28
    with pytest.raises(RuntimeError, match="reset"):
        u.step(np.zeros(4, np.float32))
    obs, _ = env.reset()
    assert obs.shape == space.shape and u.layout == layout and env.observation_space == space
    obs, *_ = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs))
    # The same through reset's options.
    env.reset(options={"segments": 4})
    assert u.segments == 4 and hinges(u.mjcf()) == 16


def hinges(xml: str) -> int:
    root = ET.fromstring(xml)
    names = [j.get("name", "") for j in root.iter("joint")]
    return sum(1 for n in names if re.fullmatch(r"a\d+s\d+", n))


def finger_hinges(xml: str) -> int:
    """The hand's hinges: f<finger>_a0s<segment>, bend and _side."""
    root = ET.fromstring(xml)
    names = [j.get("name", "") for j in root.iter("joint")]
    return sum(1 for n in names if re.fullmatch(r"f[0-3]_a0s\d+(_side)?", n))


@pytest.mark.parametrize("task,env_id", IDS)
@pytest.mark.parametrize("segments", [2, 10])
def test_mjcf_parses_with_n_segments_per_actuator(task, env_id, segments):
    env = gymnasium.make(env_id, segments=segments)
    xml = env.unwrapped.mjcf()
    root = ET.fromstring(xml)
    assert root.tag == "mujoco"
    motors = {a.get("name") for a in root.iter("motor")}
    if task == "in_hand_manipulation":
        # Four fingers of one actuator, bend and side hinges at each segment.
        assert hinges(xml) == 0 and finger_hinges(xml) == 4 * 2 * segments
        assert motors == {f"f{i}_act0{s}" for i in range(4) for s in ("", "_side")}
        assert root.find(".//geom[@name='palm']") is not None
        assert root.find(".//body[@name='cube']") is not None
        return
    assert hinges(xml) == 4 * segments
    assert motors == {"act0", "act1", "act2", "act3"}
    assert (root.find(".//body[@name='block']") is not None) == (task == "block_push")
    has_obstacle = root.find(".//geom[@name='obstacle']") is not None
    assert has_obstacle == (task == "planar_reach_obstacle")


def test_seeds_select_episodes():
    env = cc.PlanarReachEnv(segments=2)
    a, _ = env.reset(seed=11)
    b, _ = env.reset(seed=11)
    c, _ = env.reset(seed=12)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[:2], c[:2])
    # Without a seed the stream goes on: a new target.
    d, _ = env.reset()
    assert not np.array_equal(d[:2], c[:2])


def test_obstacle_env_is_reaching_with_the_tip_angle_and_seeded_action_noise():
    env = gymnasium.make(OBSTACLE, segments=2)
    u = env.unwrapped
    assert isinstance(u, cc.PlanarReachObstacleEnv) and u.task_name == "planar_reach_obstacle"
    layout = u.layout
    assert list(layout)[:5] == list(cc.layout("planar_reach"))
    assert layout["tip_orientation_error_rad"][0] == slice(88, 89)
    # Zero commands: only the noise moves the arm (the torque ramp would
    # hide it behind a large command for the first steps).
    action = np.zeros(4, np.float32)

    def trace(env, seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(10):
            obs, reward, terminated, truncated, info = env.step(action)
            assert not terminated and not truncated
            assert set(info) >= {"success", "is_success", "distance_cm", "diverged"}
            assert "tip_to_block_cm" not in info
            out.append(obs)
        return np.stack(out)

    # The noise comes from the env's seeded stream: same seed, same run.
    a, b = trace(env, 5), trace(env, 5)
    np.testing.assert_array_equal(a, b)
    assert np.all(np.abs(a[:, layout["tip_orientation_error_rad"][0]]) <= np.pi)
    # It acts: without it the same target and action apply no torque.
    quiet = cc.PlanarReachObstacleEnv(segments=2, config={"env": {"action_noise_std": 0.0}})
    c = trace(quiet, 5)
    np.testing.assert_array_equal(a[0], c[0])
    torque = layout["applied_torque_frac"][0]
    assert np.all(c[:, torque] == 0) and np.all(a[1:, torque] != 0)


def test_hand_layout_reward_and_episode_end():
    env = gymnasium.make(HAND, segments=2)
    u = env.unwrapped
    assert isinstance(u, cc.InHandManipulationEnv) and u.episode_steps == 100
    layout = u.layout
    assert list(layout) == [
        "cube_pos_m",
        "cube_euler_rad",
        "cube_vel_m_s",
        "finger_pos_m",
        "finger_vel_m_s",
        "applied_torque_frac",
        "cube_yaw_unwrapped_rad",
    ]
    assert layout["finger_pos_m"][0] == slice(9, 129)
    assert layout["applied_torque_frac"][0] == slice(249, 257)
    # Distances are from the cube's nominal start (SoMoGym's), the scene's
    # cube body; the settled rest sits a hair lower.
    cube_body = ET.fromstring(u.mjcf()).find(".//body[@name='cube']")
    start = np.array([float(x) for x in cube_body.get("pos").split()])
    obs, info = env.reset(seed=2)
    rest = obs[layout["cube_pos_m"][0]].astype(np.float64)
    assert 0 < info["distance_cm"] == pytest.approx(100 * np.linalg.norm(rest - start), abs=1e-5)
    assert info["distance_cm"] < 0.1
    # Only finger 0's side motor: its applied torque alone moves off 0.
    action = np.zeros(8, np.float32)
    action[1] = 1.0
    for t in range(1, 101):
        obs, reward, terminated, truncated, info = env.step(action)
        torque = obs[layout["applied_torque_frac"][0]]
        assert torque[1] > 0 and np.all(np.delete(torque, 1) == 0)
        assert not terminated and truncated == (t == 100)
        assert set(info) >= {"success", "is_success", "distance_cm", "diverged"}
        assert "tip_to_block_cm" not in info
        cube = obs[layout["cube_pos_m"][0]].astype(np.float64)
        assert info["distance_cm"] == pytest.approx(100 * np.linalg.norm(cube - start), abs=1e-4)
        # SoMoGym's reward: 100 per radian of turn, -10 per SoMo unit (5 cm)
        # of L1 displacement.
        yaw = float(obs[layout["cube_yaw_unwrapped_rad"][0]][0])
        l1_units = float(np.abs(cube - start).sum()) * 20
        assert reward == pytest.approx(100 * yaw - 10 * l1_units, rel=1e-4, abs=1e-4)
    # Ten centre-line points per finger, the last the finger's end.
    points = obs[layout["finger_pos_m"][0]].reshape(4, 10, 3)
    assert np.all(np.isfinite(points)) and np.all(points[:, :, 2] > 0)


def test_hand_turns_the_cube_to_success():
    # Each finger closes and pushes sideways the same way round the palm
    # (fingers 0 and 2 face each other, as 1 and 3): the cube turns about z.
    env = cc.InHandManipulationEnv(segments=2)
    layout = env.layout
    root = ET.fromstring(env.mjcf())
    palm = root.find(".//geom[@name='palm']")
    palm_top = float(palm.get("pos").split()[2]) + float(palm.get("size").split()[1])
    env.reset(seed=0)
    action = np.array([1, 1, -1, -1, 1, 1, -1, -1], np.float32)
    successes = []
    for _ in range(100):
        obs, reward, terminated, truncated, info = env.step(action)
        yaw = float(obs[layout["cube_yaw_unwrapped_rad"][0]][0])
        z = float(obs[layout["cube_pos_m"][0]][2])
        # Success: turned 45 degrees with the cube above the palm's top.
        assert info["success"] == (np.degrees(yaw) >= 45 and z > palm_top)
        assert not terminated
        successes.append(info["success"])
    assert truncated and yaw > np.pi / 4 and successes[-1] and not successes[0]


def test_hand_render_rgb_array_draws_both_views_and_the_cube_turning():
    env = gymnasium.make(HAND, segments=2, render_mode="rgb_array")
    env.reset(seed=1)
    first = env.render()
    assert first.shape == (640, 640, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10
    # Close every finger and push every side axis the same way round: the
    # cube turns, and the frame changes.
    close_and_twist = np.array([-0.6, -0.8] * 4, np.float32)
    for _ in range(60):
        env.step(close_and_twist)
    later = env.render()
    assert later.shape == first.shape
    assert np.count_nonzero(np.any(later != first, axis=-1)) > 500
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array"]
