//! Reaching around the obstacle behaves as SoMoGym's PlanarReachingObstacle:
//! the obstacle where its benchmark puts it, an arm that cannot pass through
//! it, its targets, its observation and reward terms and its action noise.

use complexity_curriculum::config::Config;
use complexity_curriculum::env::{Env, EnvModel};
use complexity_curriculum::task::planar_reach_obstacle::{
    orientation_error_rad, somogym_tip_angle_rad, wrap_angle_rad, OBSTACLE_CENTRE_M,
};
use complexity_curriculum::task::{ArmState, Goal, TaskKind};
use std::f64::consts::PI;
use std::sync::Arc;

const TASK: TaskKind = TaskKind::PlanarReachObstacle;
/// The obstacle's radius and the arm's, m.
const OBSTACLE_RADIUS_M: f64 = 0.01;
const ARM_RADIUS_M: f64 = 0.005;
/// How far the arm may sink into the obstacle while sweeping into it, m.
/// The contact is soft (the skin's solref 0.02 s, solimp 0.9-0.95 over 1
/// mm, pushing's defaults) and the step folds the arm's damping into the
/// contact solve (`physics.fold_damping`). Measured for the sweep below
/// (40 % of full torque after 1 s): deepest 0.08 / 0.11 / 0.12 mm at N = 2 /
/// 5 / 10 (mj_step's order, which let the contacts chatter: 2.5 / 3.6 /
/// 4.0 mm).
const MAX_PENETRATION_M: f64 = 0.0003;
/// How far it may sink once pressed against it at the end of the sweep, m
/// (measured 0.08 / 0.10 / 0.11 mm).
const MAX_PRESSED_PENETRATION_M: f64 = 0.0003;
/// How far the arm's path on the capsule obstacle may part from its path on
/// the cylinder, m (measured: 0.0029 mm at N=2, 0.0007 at N=10).
const MAX_CAPSULE_CYLINDER_M: f64 = 2e-5;

fn model(task: TaskKind, n: usize, noise: f64) -> Arc<EnvModel> {
    let mut c = Config::default_for(task);
    c.env.action_noise_std = noise;
    EnvModel::build(&c, n).unwrap()
}

fn default_model(n: usize) -> Arc<EnvModel> {
    EnvModel::build(&Config::default_for(TASK), n).unwrap()
}

/// The arm's centre line in plane coordinates: base, every hinge, tip.
fn centre_line(env: &mut Env) -> Vec<[f64; 2]> {
    env.sync_derived().unwrap();
    let m = env.env_model().clone();
    let frame = m.task_kind().frame();
    let d = env.data();
    let mut pts = vec![frame.to_plane(d.body_xpos(m.base_body))];
    pts.extend(m.arm_bodies.iter().map(|&b| frame.to_plane(d.body_xpos(b))));
    pts.push(frame.to_plane(d.site_xpos(m.tip_site)));
    pts
}

/// Distance of point `p` from the segment `a`-`b`, m.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ux * ux + uy * uy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * ux).hypot(p[1] - a[1] - t * uy)
}

/// Gap between the arm's surface and the obstacle's, m (negative: overlap).
fn clearance_m(line: &[[f64; 2]]) -> f64 {
    line.windows(2)
        .map(|w| segment_distance(OBSTACLE_CENTRE_M, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
        - OBSTACLE_RADIUS_M
        - ARM_RADIUS_M
}

#[test]
fn the_obstacle_is_where_somogyms_benchmark_puts_it_every_episode() {
    let m = default_model(5);
    let frame = TASK.frame();
    let g = m.model.geom("obstacle").unwrap();
    let mut env = Env::new(m.clone(), 4, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    let mut fin = obs.clone();
    // SoMoGym's (y, z) = (1.5, 6) cm mapped as reaching maps its targets:
    // world (0, 0.015, -0.06); radius 1 cm, half-length 1.5 cm, axis the
    // plane's normal; friction 0.25 (PyBullet's 0.5 x 0.5).
    let want = frame.to_world([0.015, 0.06]);
    assert_eq!(OBSTACLE_CENTRE_M, [0.015, 0.06]);
    let [radius, half_length, _] = m.model.geom_size(g);
    assert!((radius - 0.01).abs() < 1e-12 && (half_length - 0.015).abs() < 1e-12);
    assert_eq!(m.model.geom_friction(g)[0], 0.25);
    // The skin touches it through explicit pairs, one per sphere, each
    // with the contact's friction (MuJoCo orders pairs and their geoms by
    // body).
    let pairs = m.model.contact_pairs();
    let mut skins: Vec<_> = pairs
        .iter()
        .map(|(geoms, friction)| {
            assert_eq!(*friction, 0.25, "{geoms:?}");
            assert!(geoms.contains(&g), "{geoms:?}");
            if geoms[0] == g {
                geoms[1]
            } else {
                geoms[0]
            }
        })
        .collect();
    skins.sort_by_key(|s| s.index());
    let spheres: Vec<_> = (0..m.config.contact.skin_spheres)
        .map(|k| m.model.geom(&format!("skin{k}")).unwrap())
        .collect();
    assert_eq!(skins, spheres);
    for episode in 0..30 {
        env.reset(&mut obs).unwrap();
        for k in 0..10 {
            let a = [((episode + k) as f32).sin(), 0.7, -0.4, 0.2];
            env.step(&a, &mut obs, &mut fin).unwrap();
        }
        env.sync_derived().unwrap();
        let at = env.data().geom_xpos(g);
        for i in 0..3 {
            assert!((at[i] - want[i]).abs() < 1e-12, "moved to {at:?}");
        }
        let axis = env.data().geom_z_axis(g);
        let normal = frame.hinge_axis();
        let dot: f64 = (0..3).map(|i| axis[i] * normal[i]).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-12, "axis {axis:?}");
    }
    // The straight rest arm touches it: SoMoGym's disk is tangent to it.
    env.reset(&mut obs).unwrap();
    let c = clearance_m(&centre_line(&mut env));
    assert!(c.abs() < 1e-4, "rest clearance {c} m");
}

#[test]
fn targets_and_tip_angles_fill_somogyms_ranges_beyond_the_obstacle() {
    let m = default_model(1);
    let mut env = Env::new(m.clone(), 9, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    let (mut lo, mut hi) = ([1.0f64; 3], [-1.0f64; 3]);
    for _ in 0..1000 {
        env.reset(&mut obs).unwrap();
        let goal = env.goal();
        let [y, z] = goal.target_plane_m;
        let angle = goal.target_tip_angle_rad.expect("a target angle");
        assert!((0.0275..0.04).contains(&y) && (0.05..0.08).contains(&z));
        assert!((-PI..PI).contains(&angle));
        // Every target lies outside the obstacle (at least 0.25 cm past it).
        let off = (y - OBSTACLE_CENTRE_M[0]).hypot(z - OBSTACLE_CENTRE_M[1]);
        assert!(off >= 0.0125 - 1e-12, "target {y} {z}");
        for (k, v) in [y, z, angle].into_iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    assert!(lo[0] < 0.0285 && hi[0] > 0.039, "lateral {lo:?} {hi:?}");
    assert!(lo[1] < 0.052 && hi[1] > 0.078, "along {lo:?} {hi:?}");
    assert!(lo[2] < -3.0 && hi[2] > 3.0, "angle {lo:?} {hi:?}");
}

#[test]
fn a_sweep_into_the_obstacle_stops_at_its_surface() {
    for n in [2, 5, 10] {
        // The whole arm driven toward +lateral, where the obstacle is, until
        // full torque (the ramp reaches it after 2.5 s); no action noise.
        let sweep = |task: TaskKind| {
            let m = model(task, n, 0.0);
            let mut env = Env::new(m.clone(), 0, 0).unwrap();
            let mut obs = vec![0.0f32; m.obs_dim()];
            env.reset(&mut obs).unwrap();
            let mut deepest = f64::INFINITY;
            let mut last = f64::INFINITY;
            for _ in 0..99 {
                let info = env.step_held(&[1.0, 1.0, 1.0, 1.0], &mut obs);
                assert!(!info.diverged && !info.done());
                last = clearance_m(&centre_line(&mut env));
                deepest = deepest.min(last);
            }
            (deepest, last)
        };
        let (deepest, last) = sweep(TASK);
        let (free, _) = sweep(TaskKind::PlanarReach);
        println!(
            "N={n}: deepest {:.3} mm into the obstacle, {:.3} mm at the end (free arm: {:.1} mm)",
            -deepest * 1e3,
            -last * 1e3,
            -free * 1e3
        );
        assert!(
            deepest > -MAX_PENETRATION_M,
            "N={n}: the arm sank {:.3} mm into the obstacle",
            -deepest * 1e3
        );
        assert!(
            (-MAX_PRESSED_PENETRATION_M..0.0).contains(&last),
            "N={n}: at the end the arm is {:.3} mm into the obstacle, not pressed against it",
            -last * 1e3
        );
        // Without the obstacle the same sweep goes straight through its place.
        assert!(
            free < -0.01,
            "N={n}: the free arm only reached {:.3} mm into the obstacle's place",
            -free * 1e3
        );
    }
}

/// A fixed arm state: 20 backbone points on a slanted line ending at `tip`.
fn fixed_arm(tip: [f64; 2], hinge_sum_rad: f64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>, f64) {
    let pos = (1..=20)
        .map(|i| {
            let f = i as f64 / 20.0;
            [tip[0] * f, tip[1] * f]
        })
        .collect();
    let vel = (0..20)
        .map(|i| [0.01 * i as f64, -0.02 * i as f64])
        .collect();
    (pos, vel, hinge_sum_rad)
}

#[test]
fn observation_and_reward_terms_match_hand_computed_values() {
    let m = default_model(1);
    let env = Env::new(m.clone(), 0, 0).unwrap();
    let torque = [0.1, -0.2, 0.3, -0.4];
    // (tip m, hinge-angle sum rad, target m, target angle rad, expected
    // error rad, expected reward, success).
    let cases = [
        // d = sqrt(1^2 + 0.5^2) cm = 1.1180 (the 2 cm band only); SoMoGym's
        // tip angle is -0.5 (our +0.5 bends toward +lateral, SoMoGym's +x
        // rotation toward -y), so e = 3.0 - (-0.5) = 3.5, wrapped to
        // 3.5 - 2 pi.
        (
            [0.02, 0.07],
            0.5,
            [0.03, 0.075],
            3.0,
            3.5 - 2.0 * PI,
            -10.0 * 1.25f64.sqrt() + 50.0 - 0.1 * (2.0 * PI - 3.5),
            false,
        ),
        // The mirror: e = -3.0 - 0.5 = -3.5, wrapped to 2 pi - 3.5.
        (
            [0.02, 0.07],
            -0.5,
            [0.03, 0.075],
            -3.0,
            2.0 * PI - 3.5,
            -10.0 * 1.25f64.sqrt() + 50.0 - 0.1 * (2.0 * PI - 3.5),
            false,
        ),
        // No wrap, and the sign: e = 0.3 - (-0.2) = 0.5 (not 0.1). d =
        // 0.46 cm: all three bands, success.
        (
            [0.03, 0.0704],
            0.2,
            [0.03, 0.075],
            0.3,
            0.5,
            -4.6 + 300.0 - 0.05,
            true,
        ),
    ];
    for (tip, hinge_sum, target, angle, want_error, want_reward, want_success) in cases {
        let (pos, vel, sum) = fixed_arm(tip, hinge_sum);
        let arm = ArmState {
            backbone_pos_m: &pos,
            backbone_vel_m_s: &vel,
            applied_torque_frac: &torque,
            tip_angle_rad: sum,
            points_m: &[],
            points_vel_m_s: &[],
        };
        let goal = Goal {
            target_plane_m: target,
            target_tip_angle_rad: Some(angle),
            turn: Default::default(),
        };
        let mut obs = vec![0.0f32; 89];
        m.task.observe(&arm, env.data(), &goal, &mut obs);
        let mut want = vec![target[0], target[1]];
        want.extend(pos.iter().flatten());
        want.extend(vel.iter().flatten());
        want.extend([target[0] - tip[0], target[1] - tip[1]]);
        want.extend(torque);
        want.push(want_error);
        for (i, (got, w)) in obs.iter().zip(&want).enumerate() {
            assert!(
                (f64::from(*got) - w).abs() < 1e-6,
                "case {tip:?} {hinge_sum}: obs[{i}] = {got}, want {w}"
            );
        }
        let e = m.task.evaluate(&arm, env.data(), &goal);
        assert!(
            (e.reward - want_reward).abs() < 1e-9,
            "reward {} want {want_reward}",
            e.reward
        );
        assert_eq!(e.success, want_success);
        assert!(!e.terminated);
        assert!(
            (e.distance_cm - 100.0 * (target[0] - tip[0]).hypot(target[1] - tip[1])).abs() < 1e-9
        );
    }
    assert!((orientation_error_rad(3.0, 0.5) - (3.5 - 2.0 * PI)).abs() < 1e-12);
    assert_eq!(wrap_angle_rad(-PI), -PI);
    assert!((wrap_angle_rad(PI + 0.25) - (-PI + 0.25)).abs() < 1e-12);
}

#[test]
fn the_tip_angle_is_somogyms_positive_toward_minus_lateral() {
    // Bend away from the obstacle (toward -lateral): SoMoGym's tip angle
    // is then positive, and the observed error is target minus it.
    let m = model(TASK, 5, 0.0);
    let mut env = Env::new(m.clone(), 2, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    env.reset(&mut obs).unwrap();
    for _ in 0..60 {
        env.step_held(&[-0.8, -0.8, -0.8, -0.8], &mut obs);
    }
    let q = &env.data().qpos()[m.arm_qpos..m.arm_qpos + m.disc.joints];
    let hinge_sum: f64 = q.iter().sum();
    let tip = &obs[m.task.layout().range("backbone_pos_m").unwrap()][38..40];
    assert!(tip[0] < -0.01, "tip lateral {}", tip[0]);
    assert!(hinge_sum < -0.3 && somogym_tip_angle_rad(hinge_sum) > 0.3);
    let target = env.goal().target_tip_angle_rad.unwrap();
    let r = m.task.layout().range("tip_orientation_error_rad").unwrap();
    let want = wrap_angle_rad(target - somogym_tip_angle_rad(hinge_sum));
    assert!(
        (f64::from(obs[r.start]) - want).abs() < 1e-5,
        "{} vs {want}",
        obs[r.start]
    );
}

#[test]
fn action_noise_is_somogyms_and_only_this_tasks() {
    for task in [TaskKind::PlanarReach, TaskKind::BlockPush] {
        assert_eq!(Config::default_for(task).env.action_noise_std, 0.0);
    }
    let m = default_model(2);
    assert_eq!(m.config.env.action_noise_std, 0.1);
    let mut env = Env::new(m.clone(), 3, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    let mut fin = obs.clone();
    env.reset(&mut obs).unwrap();
    // Zero commands: the held command is the noise, N(0, 0.1) per actuator.
    let mut draws = Vec::new();
    for _ in 0..1000 {
        env.step(&[0.0; 4], &mut obs, &mut fin).unwrap();
        draws.extend(env.held_action().iter().map(|&x| f64::from(x)));
    }
    let mean = draws.iter().sum::<f64>() / draws.len() as f64;
    let std = (draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / draws.len() as f64).sqrt();
    assert!(
        mean.abs() < 0.005 && (std - 0.1).abs() < 0.005,
        "{mean} {std}"
    );
    // Near the limit the noisy command is clipped to [-1, 1].
    let mut clipped = 0;
    for _ in 0..200 {
        env.step(&[0.95, -0.95, 0.95, 2.0], &mut obs, &mut fin)
            .unwrap();
        let held = env.held_action();
        assert!(held.iter().all(|h| h.abs() <= 1.0), "{held:?}");
        clipped += held.iter().filter(|h| h.abs() == 1.0).count();
    }
    assert!(clipped > 200, "only {clipped} clipped commands");
    // Without noise the env holds the clipped command exactly.
    let quiet = model(TASK, 2, 0.0);
    let mut env = Env::new(quiet.clone(), 3, 0).unwrap();
    env.reset(&mut obs).unwrap();
    env.step(&[0.3, -2.0, f32::NAN, 0.7], &mut obs, &mut fin)
        .unwrap();
    assert_eq!(env.held_action(), &[0.3, -1.0, 0.0, 0.7]);
}

#[test]
fn the_capsule_meets_the_arm_as_the_cylinder_did() {
    // The arm collides with a capsule of the cylinder's radius and length
    // (MuJoCo 2.2's sphere-capsule test is analytic, its sphere-cylinder
    // test the general convex one). Where the planar arm can reach it the
    // two are one surface: the sweep into it and noisy random episodes
    // that press on it follow the same paths.
    let config = Config::default_for(TASK);
    for n in [2, 10] {
        let capsule = EnvModel::build(&config, n).unwrap();
        let xml = complexity_curriculum::scene::scene_xml(&config, n).unwrap();
        let cylinder_xml = xml.replacen(
            "name=\"obstacle\" type=\"capsule\"",
            "name=\"obstacle\" type=\"cylinder\"",
            1,
        );
        assert_ne!(xml, cylinder_xml, "the scene's obstacle is a capsule");
        let cylinder = EnvModel::from_xml(&config, n, cylinder_xml).unwrap();
        let mut worst_m = 0.0f64;
        let mut touching = 0;
        for episode in 0..4u64 {
            let mut paths = Vec::new();
            for m in [&capsule, &cylinder] {
                let mut env = Env::new(m.clone(), episode, 0).unwrap();
                let mut obs = vec![0.0f32; m.obs_dim()];
                let mut fin = obs.clone();
                env.reset(&mut obs).unwrap();
                let mut path = Vec::new();
                for k in 0..99 {
                    let a = if episode == 0 {
                        [1.0f32; 4]
                    } else {
                        let t = (episode * 100 + k) as f32;
                        [0.8 * (0.07 * t).sin() + 0.2, 0.6, (0.05 * t).cos(), 0.3]
                    };
                    env.step(&a, &mut obs, &mut fin).unwrap();
                    path.push(centre_line(&mut env));
                }
                paths.push(path);
            }
            for (a, b) in paths[0].iter().zip(&paths[1]) {
                touching += usize::from(clearance_m(a) < 1e-4);
                for (p, q) in a.iter().zip(b) {
                    worst_m = worst_m.max((p[0] - q[0]).hypot(p[1] - q[1]));
                }
            }
        }
        println!(
            "N={n}: capsule vs cylinder, worst {:.4} mm over {touching} touching steps",
            worst_m * 1e3
        );
        assert!(
            touching > 50,
            "N={n}: the episodes press on the obstacle ({touching})"
        );
        assert!(
            worst_m < MAX_CAPSULE_CYLINDER_M,
            "N={n}: {:.4} mm apart",
            worst_m * 1e3
        );
    }
}
