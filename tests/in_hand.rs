//! In-hand manipulation: the finger converges to the arc about both axes,
//! the observation means what its names say at every N, the cube's turn is
//! counted across the seam, and the episode ends as SoMoGym's does.

use complexity_curriculum::arm::{Axis, HingeLayout};
use complexity_curriculum::config::{Auto, Config};
use complexity_curriculum::env::{Env, EnvModel};
use complexity_curriculum::fidelity::arc::free_tip_under_moment;
use complexity_curriculum::mujoco::Data;
use complexity_curriculum::task::in_hand::{pybullet_euler_rad, FAILURE_PENALTY, FINGER_POINTS};
use complexity_curriculum::task::TaskKind;
use rand::{Rng, SeedableRng};
use std::sync::Arc;

const TASK: TaskKind = TaskKind::InHandManipulation;

fn model(n: usize) -> Arc<EnvModel> {
    EnvModel::build(&Config::default_for(TASK), n).unwrap()
}

fn range(name: &str) -> std::ops::Range<usize> {
    TASK.layout()
        .range(name)
        .unwrap_or_else(|| panic!("no field {name}"))
}

#[test]
fn a_free_finger_bends_to_the_arc_about_either_axis_converging_as_one_over_n_squared() {
    let config = Config::default_for(TASK);
    for axis in [Axis::Bend, Axis::Side] {
        let rows = free_tip_under_moment(&config, &[5, 10, 20], axis, 0.3).unwrap();
        for r in &rows {
            assert!(
                r.error_mm < 0.5,
                "{axis:?} N={}: {} mm",
                r.segments,
                r.error_mm
            );
            assert!(r.deflection_mm > 10.0, "{axis:?}: it bends ({r:?})");
            assert!(r.max_rate_rad_s < 1e-6, "{axis:?}: at rest ({r:?})");
        }
        for w in rows.windows(2) {
            let ratio = w[0].error_mm / w[1].error_mm;
            assert!((3.8..4.2).contains(&ratio), "{axis:?}: ratio {ratio}");
        }
    }
}

#[test]
fn somos_alternating_hinges_converge_only_as_one_over_n() {
    // SoMo's layout (the boundaries take the axes in turn) puts each
    // axis's hinges a quarter spacing off their midpoints: first order.
    let mut config = Config::default_for(TASK);
    config.physics.physics_dt_s = Auto::Fixed(0.001);
    if let Some(side) = config.arm.side_axis.as_mut() {
        side.layout = HingeLayout::Alternating;
    }
    let coincident = Config::default_for(TASK);
    for axis in [Axis::Bend, Axis::Side] {
        let rows = free_tip_under_moment(&config, &[10, 20], axis, 0.3).unwrap();
        let ratio = rows[0].error_mm / rows[1].error_mm;
        assert!((1.8..2.2).contains(&ratio), "{axis:?}: ratio {ratio}");
        let ours = free_tip_under_moment(&coincident, &[10], axis, 0.3).unwrap();
        assert!(
            ours[0].error_mm * 10.0 < rows[0].error_mm,
            "{axis:?} at N=10: coincident {} mm, alternating {} mm",
            ours[0].error_mm,
            rows[0].error_mm
        );
    }
}

/// Steps `env` with seeded random actions.
fn random_steps(env: &mut Env, rng: &mut impl Rng, steps: usize, obs: &mut [f32]) {
    let mut fin = vec![0.0; obs.len()];
    for _ in 0..steps {
        let a: Vec<f32> = (0..8).map(|_| rng.gen_range(-1.0..=1.0)).collect();
        env.step(&a, obs, &mut fin).unwrap();
    }
}

#[test]
fn every_field_means_what_its_name_says_at_every_n() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for n in [1, 2, 5, 10, 20] {
        let m = model(n);
        assert_eq!(m.obs_dim(), 258);
        assert_eq!(m.act_dim(), 8);
        let mut env = Env::new(m.clone(), 3, 0).unwrap();
        let mut obs = vec![0.0f32; m.obs_dim()];
        env.reset(&mut obs).unwrap();
        random_steps(&mut env, &mut rng, 20, &mut obs);
        env.sync_derived().unwrap();
        let data = env.data();
        // Each finger's last point is its tip site; the first lies on the
        // finger a tenth of the way up.
        let pos = &obs[range("finger_pos_m")];
        for i in 0..4 {
            let tip = data.site_xpos(m.model.site(&format!("f{i}_tip")).unwrap());
            let last = &pos[3 * (FINGER_POINTS * i + FINGER_POINTS - 1)..][..3];
            for k in 0..3 {
                assert!(
                    (f64::from(last[k]) - tip[k]).abs() < 1e-6,
                    "N={n} finger {i}: {last:?} vs tip {tip:?}"
                );
            }
        }
        // The cube's fields are its freejoint's state.
        let cube = m.model.body("cube").unwrap();
        let xpos = data.body_xpos(cube);
        let got = &obs[range("cube_pos_m")];
        for k in 0..3 {
            assert!((f64::from(got[k]) - xpos[k]).abs() < 1e-6, "N={n}");
        }
        let euler = pybullet_euler_rad(data.body_xquat(cube));
        let got = &obs[range("cube_euler_rad")];
        for k in 0..3 {
            assert!((f64::from(got[k]) - euler[k]).abs() < 1e-5, "N={n}");
        }
        // Applied torques as fractions of the 0.1625 N m full torque.
        let torque = &obs[range("applied_torque_frac")];
        for (t, a) in torque.iter().zip(env.applied_torque_n_m()) {
            assert!(
                (f64::from(*t) - a / 0.1625).abs() < 1e-3,
                "N={n}: {t} vs {a}"
            );
        }
        // Point velocities agree with finite differences of positions.
        let before = obs[range("finger_pos_m")].to_vec();
        let vel = obs[range("finger_vel_m_s")].to_vec();
        let hold: Vec<f32> = env.held_action().to_vec();
        let mut fin = vec![0.0; obs.len()];
        env.step(&hold, &mut obs, &mut fin).unwrap();
        let after = &obs[range("finger_pos_m")];
        let vel_after = &obs[range("finger_vel_m_s")];
        for i in 0..before.len() {
            let fd = (after[i] - before[i]) / 0.01;
            let mid = 0.5 * (vel[i] + vel_after[i]);
            assert!(
                (fd - mid).abs() < 0.02 + 0.1 * mid.abs(),
                "N={n} entry {i}: fd {fd} vs vel {mid}"
            );
        }
    }
}

#[test]
fn the_finger_points_do_not_depend_on_n_at_rest_and_under_the_same_actions() {
    // The layout is N-free: the same actions put the points at nearly the
    // same places at N=10 and N=20 while the fingers move freely.
    let actions: Vec<Vec<f32>> = (0..15)
        .map(|k| {
            (0..8)
                .map(|j| {
                    if j % 2 == 0 {
                        0.5
                    } else {
                        0.2 * (k as f32 / 15.0)
                    }
                })
                .collect()
        })
        .collect();
    let points = |n: usize| {
        let m = model(n);
        let mut env = Env::new(m.clone(), 0, 0).unwrap();
        let mut obs = vec![0.0f32; m.obs_dim()];
        env.reset(&mut obs).unwrap();
        let mut fin = vec![0.0; obs.len()];
        for a in &actions {
            env.step(a, &mut obs, &mut fin).unwrap();
        }
        obs[range("finger_pos_m")].to_vec()
    };
    let (a, b) = (points(10), points(20));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-3, "N=10 vs N=20: {worst} m");
}

#[test]
fn the_cube_yaw_is_unwrapped_across_the_seam_and_drives_reward_and_success() {
    let m = model(5);
    let mut env = Env::new(m.clone(), 0, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    env.reset(&mut obs).unwrap();
    assert_eq!(obs[range("cube_yaw_unwrapped_rad")][0], 0.0);
    // Turn the cube in place, step by step, through 200 degrees: the
    // wrapped Euler yaw jumps at 180, the unwrapped one does not.
    let task = &m.task;
    let cube = m.model.joint("cube").unwrap();
    let q = m.model.jnt_qposadr(cube);
    let mut data = Data::new(m.model.clone()).unwrap();
    m.settled.restore(&mut data);
    let mut goal = task.start_episode(&mut data, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0));
    let arm_points = vec![[0.0; 3]; 40];
    let arm = complexity_curriculum::task::ArmState {
        backbone_pos_m: &[],
        backbone_vel_m_s: &[],
        points_m: &arm_points,
        points_vel_m_s: &arm_points,
        applied_torque_frac: &[0.0; 8],
        tip_angle_rad: 0.0,
    };
    let mut last_reward = f64::NEG_INFINITY;
    for deg in (0..=200).step_by(5) {
        let half = (deg as f64).to_radians() / 2.0;
        let qpos = data.qpos_mut();
        qpos[q..q + 3].copy_from_slice(&[0.0, 0.0, 0.1125]);
        qpos[q + 3..q + 7].copy_from_slice(&[half.cos(), 0.0, 0.0, half.sin()]);
        task.track(&data, &mut goal);
        let e = task.evaluate(&arm, &data, &goal);
        assert!(
            (goal.turn.yaw_unwrapped_rad - (deg as f64).to_radians()).abs() < 1e-9,
            "{deg}"
        );
        assert!(
            e.reward > last_reward,
            "{deg}: the reward grows with the turn"
        );
        last_reward = e.reward;
        assert_eq!(e.success, deg >= 45, "{deg}");
        assert!(!e.terminated);
    }
    // 200 degrees: 100 x 3.49 rad, no displacement.
    assert!((last_reward - 100.0 * 200f64.to_radians()).abs() < 1e-6);
    // Below the palm's top face it is no success, whatever the turn.
    data.qpos_mut()[q + 2] = 0.08;
    assert!(!task.evaluate(&arm, &data, &goal).success);
    // 25 cm from its start the episode ends, with SoMoGym's penalty.
    data.qpos_mut()[q..q + 3].copy_from_slice(&[0.0, 0.0, 0.1125 - 0.251]);
    let e = task.evaluate(&arm, &data, &goal);
    assert!(e.terminated);
    let position = -10.0 * 0.251 * 20.0;
    assert!((e.reward - (100.0 * 200f64.to_radians() + position - FAILURE_PENALTY)).abs() < 1e-6);
}

#[test]
fn a_cube_left_alone_rests_on_the_palm_for_the_whole_100_steps() {
    let m = model(5);
    let mut env = Env::new(m.clone(), 0, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    env.reset(&mut obs).unwrap();
    // Zero action: the cube rests on the palm for the whole episode.
    let mut last = None;
    for _ in 0..100 {
        let info = env.step_held(&[0.0; 8], &mut obs);
        last = Some(info);
        if info.done() {
            break;
        }
    }
    let info = last.unwrap();
    assert!(info.truncated && !info.terminated, "{info:?}");
    assert_eq!(env.step_in_episode(), 100);
    assert!(!info.success);
}

#[test]
fn three_seconds_of_random_actions_stay_finite_at_every_committed_n() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for n in complexity_curriculum::scene::COMMITTED_SEGMENTS {
        let m = model(n);
        let mut env = Env::new(m.clone(), 1, 0).unwrap();
        let mut obs = vec![0.0f32; m.obs_dim()];
        env.reset(&mut obs).unwrap();
        random_steps(&mut env, &mut rng, 300, &mut obs);
        assert_eq!(env.divergences(), 0, "N={n}");
        assert!(obs.iter().all(|x| x.is_finite()), "N={n}");
    }
}

#[test]
fn contacts_solved_on_islands_move_the_hand_as_the_whole_hands_solve_does() {
    // physics.resting_island (the default) solves a step's contacts over
    // the cube and the fingers touching it alone (the cube alone while it
    // only rests on the palm); the whole hand's Newton solve of the same
    // problem is the reference. An episode of random actions, then one
    // where fingers 0 and 2 close on the cube (a pinch: the cube and two
    // fingers' island) while the others move at random.
    let alone_config = Config::default_for(TASK);
    assert!(alone_config.physics.resting_island);
    let mut whole_config = alone_config.clone();
    whole_config.physics.resting_island = false;
    alone_config.validate().unwrap();
    for n in [2, 10] {
        let alone = EnvModel::build(&alone_config, n).unwrap();
        let whole = EnvModel::build(&whole_config, n).unwrap();
        assert_eq!(
            alone.model.contact_islands(),
            15,
            "the cube with 0-3 fingers"
        );
        assert_eq!(whole.model.contact_islands(), 0);
        let mut envs = [
            Env::new(alone.clone(), 3, 0).unwrap(),
            Env::new(whole, 3, 0).unwrap(),
        ];
        let mut obs = [vec![0.0f32; alone.obs_dim()], vec![0.0f32; alone.obs_dim()]];
        let mut fin = obs.clone();
        for (env, o) in envs.iter_mut().zip(&mut obs) {
            env.reset(o).unwrap();
        }
        let cube_geom = alone.model.geom("cube").unwrap();
        let ring_first = alone.model.geom("palm_ring0").unwrap().index();
        let ring = ring_first..=alone.model.geom("palm_ring7").unwrap().index();
        assert_eq!(ring.clone().count(), 8);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut worst_m, mut cube_moved_m, mut pinched_steps) = (0.0f64, 0.0f64, 0);
        let cube = alone.model.jnt_qposadr(alone.model.joint("cube").unwrap());
        let start = envs[1].data().qpos()[cube..cube + 3].to_vec();
        for step in 0..200 {
            let mut a: Vec<f32> = (0..8).map(|_| rng.gen_range(-1.0..=1.0)).collect();
            if step >= 100 {
                (a[0], a[4]) = (1.0, 1.0);
            }
            let mut infos = Vec::new();
            for ((env, o), f) in envs.iter_mut().zip(&mut obs).zip(&mut fin) {
                infos.push(env.step(&a, o, f).unwrap());
            }
            assert_eq!(infos[0].done(), infos[1].done(), "N={n}");
            // Fingers on the cube in this step (not the palm's ring).
            let touching = envs[0]
                .data()
                .contacts()
                .iter()
                .filter(|c| c.geoms.contains(&cube_geom))
                .filter(|c| !c.geoms.iter().any(|g| ring.contains(&g.index())))
                .count();
            pinched_steps += usize::from(step >= 100 && touching > 0);
            let (qa, qw) = (envs[0].data().qpos(), envs[1].data().qpos());
            for k in 0..3 {
                worst_m = worst_m.max((qa[cube + k] - qw[cube + k]).abs());
                if !infos[1].done() {
                    cube_moved_m = cube_moved_m.max((qw[cube + k] - start[k]).abs());
                }
            }
            for (x, y) in envs[0].points_m().iter().zip(envs[1].points_m()) {
                for k in 0..3 {
                    worst_m = worst_m.max((x[k] - y[k]).abs());
                }
            }
        }
        assert!(
            cube_moved_m > 1e-3,
            "N={n}: the fingers never moved the cube"
        );
        assert!(
            pinched_steps > 20,
            "N={n}: the pinch touched in {pinched_steps} steps"
        );
        assert!(worst_m < 1e-9, "N={n}: {worst_m} m apart");
        eprintln!(
            "N={n}: cube and finger points within {worst_m:.2e} m ({pinched_steps} pinched steps)"
        );
    }
}

#[test]
fn an_island_unlike_the_scene_is_refused_naming_what_differs() {
    use complexity_curriculum::mujoco::Model;
    let config = Config::default_for(TASK);
    let xml = complexity_curriculum::scene::scene_xml(&config, 2).unwrap();
    let islands = complexity_curriculum::scene::island_xmls(&config, 2)
        .unwrap()
        .unwrap();
    assert_eq!(islands.len(), 15);
    let compile = |texts: &[String]| -> Vec<Model> {
        texts.iter().map(|x| Model::from_xml(x).unwrap()).collect()
    };
    // The generated islands match.
    let mut ok = Model::from_xml(&xml).unwrap();
    ok.set_contact_islands(compile(&islands)).unwrap();
    assert_eq!(ok.contact_islands(), 15);
    // The cube's island (no finger) and finger 0's (the cube and finger 0).
    let (cube_island, finger_island) = (&islands[0], &islands[1]);
    assert!(!cube_island.contains("f0_") && finger_island.contains("f0_"));
    // A heavier cube, another timestep, a missing pair, a finger hinge
    // damped otherwise, a finger body the scene does not have, too few rows
    // for its pairs: each refused.
    let mass = regex_free_replace(
        cube_island,
        "<inertial pos=\"0 0 0\" mass=\"",
        "<inertial pos=\"0 0 0\" mass=\"1",
    );
    let timestep = regex_free_replace(cube_island, "timestep=\"", "timestep=\"1");
    let first_pair = cube_island.find("<pair").unwrap();
    let end = first_pair + cube_island[first_pair..].find("/>").unwrap() + 2;
    let no_pair = format!("{}{}", &cube_island[..first_pair], &cube_island[end..]);
    let damping = regex_free_replace(finger_island, "damping=\"", "damping=\"1");
    let cramped = regex_free_replace(cube_island, "njmax=\"24\"", "njmax=\"12\"");
    let renamed = regex_free_replace(finger_island, "name=\"f0_fingertip\"", "name=\"f0_tip\"");
    for (edited, says) in [
        (mass, "inertia differs"),
        (timestep, "<option> differs"),
        (no_pair, "is not in the island"),
        (damping, "differs in the island"),
        (renamed, "island body f0_tip is not in the scene"),
        (
            cramped,
            "has room for 8 contacts and 12 rows, its pairs need 8 and 24",
        ),
    ] {
        let mut m = Model::from_xml(&xml).unwrap();
        let err = m
            .set_contact_islands(vec![Model::from_xml(&edited).unwrap()])
            .err()
            .unwrap_or_else(|| panic!("an island with {says} was accepted"))
            .to_string();
        assert!(err.contains(says), "{err}");
        assert_eq!(m.contact_islands(), 0);
    }
}

/// `text` with the first `from` replaced by `to` (which must change it).
fn regex_free_replace(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "no {from}");
    text.replacen(from, to, 1)
}
