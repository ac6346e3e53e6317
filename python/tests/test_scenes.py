"""The committed scenes (``mjcf/*.xml``) in the official ``mujoco`` package
(today's MuJoCo from PyPI, not the MuJoCo 2.2 the Rust crate links): each
compiles and steps, has the names users rely on, collides only through its
explicit ``<pair>``s, and a free arm's (finger's) tip at rest under a pure
moment is where the Rust CLI's ``arc`` puts it in MuJoCo 2.2."""

from __future__ import annotations

import json
import pathlib
import re
import subprocess
from typing import Dict, List, Set, Tuple

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENES = sorted((REPO / "mjcf").glob("*.xml"))
TASKS = ("planar_reach", "block_push", "planar_reach_obstacle", "in_hand_manipulation")
HAND = "in_hand_manipulation"
FINGERS = 4
#: Seconds the free arm is given to come to rest (the CLI's ``arc``: 75
#: damping times of 0.04 s).
SETTLE_S = 3.0
#: The moment, fraction of the motor's full torque (the CLI's default).
FRACTION = 0.3
#: How close MuJoCo 2.2 (Rust) and today's MuJoCo must put the tip, m.
#: Measured: 1e-16 on the planar arm; 1e-10 on the finger, whose full
#: torque the scene writes to 9 digits (0.162500042) while the CLI applies
#: the config's (0.16250004203 N m).
TIP_TOLERANCE_M = 1e-9


def scene_id(path: pathlib.Path) -> str:
    return path.stem


def task_and_segments(path: pathlib.Path) -> Tuple[str, int]:
    """(task, N) from a scene's file name ``<task>_nNN.xml``."""
    m = re.fullmatch(r"(.+)_n(\d+)", path.stem)
    assert m is not None, f"{path.name} is not named <task>_nNN.xml"
    return m.group(1), int(m.group(2))


def names(model: "mujoco.MjModel", obj: "mujoco.mjtObj", count: int) -> Set[str]:
    """The names of the model's ``count`` objects of type ``obj``."""
    return {mujoco.mj_id2name(model, obj, i) for i in range(count)}


def header(path: pathlib.Path) -> str:
    """The scene's leading comment (every number it was built from)."""
    text = path.read_text()
    m = re.match(r"\s*<!--(.*?)-->", text, re.S)
    assert m is not None, f"{path.name} has no header comment"
    return m.group(1)


def expected_pairs(path: pathlib.Path, task: str) -> Set[Tuple[str, str]]:
    """The contact pairs the header describes, as (geom1, geom2) names."""
    text = header(path)
    if task == HAND:
        m = re.search(r"skin of (\d+) x (\d+) spheres", text)
        assert m is not None, f"{path.name}: no finger skin in the header"
        per_finger = int(m.group(1)) * int(m.group(2))
        m = re.search(r"the cube on (\d+) spheres", text)
        assert m is not None, f"{path.name}: no palm ring in the header"
        ring = int(m.group(1))
        pairs = {(f"palm_ring{k}", "cube") for k in range(ring)}
        for i in range(FINGERS):
            pairs |= {(f"f{i}_skin{k}", "cube") for k in range(per_finger)}
            pairs.add((f"f{i}_fingertip", "cube"))
        return pairs
    m = re.search(r"a skin of (\d+) spheres", text)
    if m is None:
        assert task == "planar_reach", f"{path.name}: no skin in the header"
        return set()
    skin = int(m.group(1))
    other = {"block_push": "block", "planar_reach_obstacle": "obstacle"}[task]
    pairs = {(f"skin{k}", other) for k in range(skin)}
    if task == "block_push":
        pairs.add(("block", "floor"))
    return pairs


def model_pairs(model: "mujoco.MjModel") -> List[Tuple[str, str]]:
    """The model's explicit pairs as (geom1, geom2) names, in order."""
    g = mujoco.mjtObj.mjOBJ_GEOM
    return [
        (
            mujoco.mj_id2name(model, g, int(model.pair_geom1[k])),
            mujoco.mj_id2name(model, g, int(model.pair_geom2[k])),
        )
        for k in range(model.npair)
    ]


def test_every_task_has_committed_scenes():
    found = {task_and_segments(p)[0] for p in SCENES}
    assert found == set(TASKS)
    for task in TASKS:
        ns = {n for p in SCENES for t, n in [task_and_segments(p)] if t == task}
        assert 5 in ns and len(ns) >= 2, (task, sorted(ns))


@pytest.mark.parametrize("path", SCENES, ids=scene_id)
def test_scene_compiles_and_steps_in_official_mujoco(path):
    task, n = task_and_segments(path)
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=200)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 0
    assert data.time == pytest.approx(200 * model.opt.timestep)

    bodies = names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody)
    joints = names(model, mujoco.mjtObj.mjOBJ_JOINT, model.njnt)
    geoms = names(model, mujoco.mjtObj.mjOBJ_GEOM, model.ngeom)
    sites = names(model, mujoco.mjtObj.mjOBJ_SITE, model.nsite)
    actuators = names(model, mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu)
    tendons = names(model, mujoco.mjtObj.mjOBJ_TENDON, model.ntendon)
    if task == HAND:
        motors = {f"f{i}_act0{s}" for i in range(FINGERS) for s in ("", "_side")}
        assert actuators == motors and tendons == motors
        for i in range(FINGERS):
            hinges = {f"f{i}_a0s{j}{s}" for j in range(n) for s in ("", "_side")}
            assert hinges <= joints, sorted(hinges - joints)
            assert f"f{i}_tip" in sites and f"f{i}_base" in bodies
        # Every finger's joint, body, site and motor carries its prefix.
        prefixed = re.compile(r"f[0-3]_")
        assert all(prefixed.match(j) for j in joints - {"cube"})
        assert all(prefixed.match(s) for s in sites)
        assert len(joints) == 1 + FINGERS * 2 * n
        assert "cube" in joints and "palm" in geoms and "cube" in bodies
        cube = model.joint("cube")
        assert cube.type[0] == mujoco.mjtJoint.mjJNT_FREE
    else:
        motors = {f"act{k}" for k in range(4)}
        assert actuators == motors and tendons == motors
        hinges = {f"a{k}s{j}" for k in range(4) for j in range(n)}
        assert hinges == joints - {"block"}, sorted(joints ^ hinges)
        assert {"tip", "target"} <= sites
        assert ("block" in bodies) == (task == "block_push")
        assert ("obstacle" in geoms) == (task == "planar_reach_obstacle")


@pytest.mark.parametrize("path", SCENES, ids=scene_id)
def test_scene_collides_only_through_its_pairs(path):
    task, _ = task_and_segments(path)
    model = mujoco.MjModel.from_xml_path(str(path))
    # (MuJoCo may swap a pair's geoms when it compiles: compared unordered.)
    pairs = [frozenset(p) for p in model_pairs(model)]
    assert len(pairs) == len(set(pairs)), "a pair is listed twice"
    assert set(pairs) == {frozenset(p) for p in expected_pairs(path, task)}
    if model.npair == 0:
        assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
        return
    # No dynamic collisions: every geom's bit masks are 0.
    g = mujoco.mjtObj.mjOBJ_GEOM
    colliding = [
        mujoco.mj_id2name(model, g, k)
        for k in range(model.ngeom)
        if model.geom_contype[k] != 0 or model.geom_conaffinity[k] != 0
    ]
    assert colliding == []
    # The contacts of a short run are among the pairs (the hand's cube
    # rests on the palm's ring from the start).
    data = mujoco.MjData(model)
    listed = set(pairs)
    seen: Set[frozenset] = set()
    for _ in range(50):
        mujoco.mj_step(model, data)
        for c in data.contact[: data.ncon]:
            a, b = int(c.geom1), int(c.geom2)
            seen.add(frozenset((mujoco.mj_id2name(model, g, a), mujoco.mj_id2name(model, g, b))))
    assert seen <= listed, [sorted(p) for p in seen - listed]
    if task in (HAND, "block_push"):
        assert seen, "the resting body touches nothing"


def cli_arc(cli_bin: pathlib.Path, task: str, segments: List[int], axis: str) -> List[Dict]:
    """The rows of ``complexity-curriculum arc`` (its last line is JSON)."""
    run = subprocess.run(
        [
            str(cli_bin), "arc", "--task", task,
            "--segments", ",".join(str(n) for n in segments),
            "--axis", axis, "--fraction", str(FRACTION),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    lines = [line for line in run.stdout.splitlines() if line.strip()]
    assert lines and lines[0].startswith("| N |"), run.stdout
    rows = json.loads(lines[-1])
    assert [r["segments"] for r in rows] == segments
    return rows


def free_tip_m(path: pathlib.Path, motor: str, tip_site: str) -> Tuple[np.ndarray, float]:
    """The tip of the committed scene in today's MuJoCo with gravity and
    contacts off and FRACTION of ``motor``'s full torque (its ctrlrange's
    upper bound), at rest after SETTLE_S; and the largest joint rate then."""
    model = mujoco.MjModel.from_xml_path(str(path))
    model.opt.gravity[:] = 0.0
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    act = model.actuator(motor)
    assert act.ctrllimited[0] and act.ctrlrange[0] == -act.ctrlrange[1]
    data.ctrl[act.id] = FRACTION * act.ctrlrange[1]
    mujoco.mj_step(model, data, nstep=int(round(SETTLE_S / model.opt.timestep)))
    mujoco.mj_forward(model, data)
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 0
    return data.site(tip_site).xpos.copy(), float(np.abs(data.qvel).max())


ARCS = [(task, "bend") for task in TASKS] + [(HAND, "side")]
ARC_SEGMENTS = [2, 5, 10]


@pytest.mark.parametrize("task,axis", ARCS)
def test_free_tip_matches_the_rust_cli(cli_bin, task, axis):
    # The same statics in MuJoCo 2.2 and today's: the spring's balance of
    # the moment does not depend on the version, and 3 s leave no motion.
    rows = cli_arc(cli_bin, task, ARC_SEGMENTS, axis)
    hand = task == HAND
    motor = ("f0_act0" if axis == "bend" else "f0_act0_side") if hand else "act0"
    site = "f0_tip" if hand else "tip"
    for row in rows:
        n = row["segments"]
        path = REPO / "mjcf" / f"{task}_n{n:02d}.xml"
        tip, rate = free_tip_m(path, motor, site)
        want = np.array(row["tip_m"])
        # The arm moved: a comparison of two rest poses would prove little.
        assert row["deflection_mm"] > 1.0, row
        assert rate < 1e-6 and row["max_rate_rad_s"] < 1e-6
        err = float(np.linalg.norm(tip - want))
        assert err < TIP_TOLERANCE_M, f"N={n}: {err:.3g} m apart ({tip} vs {want})"
