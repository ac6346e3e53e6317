//! Environments behave as SoMoGym's, at every N, and reproducibly.

use complexity_curriculum::config::{Auto, Config};
use complexity_curriculum::env::{Env, EnvModel, VecEnv};
use complexity_curriculum::task::planar_reach::in_target_region;
use complexity_curriculum::task::reward::{distance_bonus, is_success, push_reward, reach_reward};
use complexity_curriculum::task::TaskKind;
use std::sync::Arc;

fn model(task: TaskKind, n: usize) -> Arc<EnvModel> {
    EnvModel::build(&Config::default_for(task), n).unwrap()
}

fn range(task: TaskKind, name: &str) -> std::ops::Range<usize> {
    task.layout()
        .range(name)
        .unwrap_or_else(|| panic!("{task} has no field {name}"))
}

#[test]
fn observation_layouts_have_somogym_lengths_and_named_ranges() {
    let reach = TaskKind::PlanarReach.layout();
    assert_eq!(reach.dim(), 88);
    assert_eq!(reach.range("target_pos_m"), Some(0..2));
    assert_eq!(reach.range("backbone_pos_m"), Some(2..42));
    assert_eq!(reach.range("backbone_vel_m_s"), Some(42..82));
    assert_eq!(reach.range("tip_to_target_m"), Some(82..84));
    assert_eq!(reach.range("applied_torque_frac"), Some(84..88));
    let obstacle = TaskKind::PlanarReachObstacle.layout();
    assert_eq!(obstacle.dim(), 89);
    for (field, range) in reach.ranges() {
        assert_eq!(obstacle.range(field.name), Some(range), "{}", field.name);
    }
    assert_eq!(obstacle.range("tip_orientation_error_rad"), Some(88..89));
    let push = TaskKind::BlockPush.layout();
    assert_eq!(push.dim(), 96);
    assert_eq!(push.range("block_pos_m"), Some(0..2));
    assert_eq!(push.range("block_yaw_cos_sin"), Some(2..4));
    assert_eq!(push.range("applied_torque_frac"), Some(92..96));
    for n in [1, 2, 5, 10] {
        for task in TaskKind::PLANAR {
            assert_eq!(model(task, n).obs_dim(), task.layout().dim());
        }
    }
}

fn run_steps(env: &mut Env, action: &[f32], steps: usize, obs: &mut [f32]) {
    let mut fin = vec![0.0; obs.len()];
    for _ in 0..steps {
        env.step(action, obs, &mut fin).unwrap();
    }
}

#[test]
fn every_field_means_what_its_name_says() {
    for task in TaskKind::PLANAR {
        let m = model(task, 5);
        let mut env = Env::new(m.clone(), 3, 0).unwrap();
        let mut obs = vec![0.0f32; m.obs_dim()];
        env.reset(&mut obs).unwrap();
        run_steps(&mut env, &[0.8, -0.5, 0.3, 0.9], 30, &mut obs);
        env.sync_derived().unwrap();
        let pos = &obs[range(task, "backbone_pos_m")];
        let tip = [pos[38] as f64, pos[39] as f64];
        let site = task
            .frame()
            .to_plane(env.data().site_xpos(m.model.site("tip").unwrap()));
        assert!(
            (tip[0] - site[0]).abs() < 1e-6 && (tip[1] - site[1]).abs() < 1e-6,
            "{task}: last backbone point {tip:?} is not the tip site {site:?}"
        );
        let target = &obs[range(task, "target_pos_m")];
        let goal = env.goal().target_plane_m;
        assert!((target[0] as f64 - goal[0]).abs() < 1e-7);
        let torque = &obs[range(task, "applied_torque_frac")];
        for (t, a) in torque.iter().zip(env.applied_torque_n_m()) {
            assert!((*t as f64 - a / m.max_torque_n_m[0]).abs() < 1e-6);
        }
        match task {
            TaskKind::PlanarReach | TaskKind::PlanarReachObstacle => {
                let d = &obs[range(task, "tip_to_target_m")];
                assert!((d[0] - (target[0] - tip[0] as f32)).abs() < 1e-6);
                assert!((d[1] - (target[1] - tip[1] as f32)).abs() < 1e-6);
            }
            TaskKind::BlockPush => {
                let block = &obs[range(task, "block_pos_m")];
                let body = task
                    .frame()
                    .to_plane(env.data().body_xpos(m.model.body("block").unwrap()));
                assert!(
                    (block[0] as f64 - body[0]).abs() < 1e-6
                        && (block[1] as f64 - body[1]).abs() < 1e-6
                );
                let tb = &obs[range(task, "tip_to_block_m")];
                assert!((tb[0] - (block[0] - tip[0] as f32)).abs() < 1e-6);
                let bt = &obs[range(task, "block_to_target_m")];
                assert!((bt[1] - (target[1] - block[1])).abs() < 1e-6);
                let cs = &obs[range(task, "block_yaw_cos_sin")];
                assert!(((cs[0] * cs[0] + cs[1] * cs[1]) - 1.0).abs() < 1e-5);
            }
            TaskKind::InHandManipulation => unreachable!("a planar task"),
        }
        // Backbone velocities agree with finite differences of positions.
        let before = obs[range(task, "backbone_pos_m")].to_vec();
        let vel = obs[range(task, "backbone_vel_m_s")].to_vec();
        run_steps(&mut env, &[0.8, -0.5, 0.3, 0.9], 1, &mut obs);
        let after = &obs[range(task, "backbone_pos_m")];
        let vel_after = &obs[range(task, "backbone_vel_m_s")];
        for i in 0..40 {
            let fd = (after[i] - before[i]) / 0.01;
            let mid = 0.5 * (vel[i] + vel_after[i]);
            assert!(
                (fd - mid).abs() < 0.02 + 0.1 * mid.abs(),
                "{task} point {i}: fd {fd} vs vel {mid}"
            );
        }
    }
}

#[test]
fn backbone_is_the_same_at_every_fidelity() {
    for task in TaskKind::PLANAR {
        let pos_at = |n: usize, action: [f32; 4], steps: usize| {
            let m = model(task, n);
            let mut env = Env::new(m.clone(), 1, 0).unwrap();
            let mut obs = vec![0.0f32; m.obs_dim()];
            env.reset(&mut obs).unwrap();
            run_steps(&mut env, &action, steps, &mut obs);
            obs[range(task, "backbone_pos_m")].to_vec()
        };
        let max_diff = |a: &[f32], b: &[f32]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max)
        };
        let rest2 = pos_at(2, [0.0; 4], 0);
        let rest20 = pos_at(20, [0.0; 4], 0);
        assert!(
            max_diff(&rest2, &rest20) < 5e-4,
            "{task} rest: {} m",
            max_diff(&rest2, &rest20)
        );
        // A constant action, held until the ramp and the arm have settled.
        let action = [0.5, -0.3, 0.2, 0.4];
        let a5 = pos_at(5, action, 300);
        let a20 = pos_at(20, action, 300);
        assert!(
            max_diff(&a5, &a20) < 1e-3,
            "{task} bent: {} m",
            max_diff(&a5, &a20)
        );
    }
}

#[test]
fn reward_bands_and_success_rule_match_somogym() {
    assert_eq!(distance_bonus(2.5), 0.0);
    assert_eq!(distance_bonus(2.0), 0.0);
    assert_eq!(distance_bonus(1.5), 50.0);
    assert_eq!(distance_bonus(1.0), 50.0);
    assert_eq!(distance_bonus(0.7), 150.0);
    assert_eq!(distance_bonus(0.5), 150.0);
    assert_eq!(distance_bonus(0.2), 300.0);
    assert_eq!(reach_reward(3.0), -30.0);
    assert_eq!(reach_reward(1.5), -15.0 + 50.0);
    assert_eq!(reach_reward(0.25), -2.5 + 300.0);
    assert_eq!(push_reward(2.0, 3.0), -20.0 - 30.0);
    assert_eq!(push_reward(1.0, 0.4), -10.0 - 4.0 + 300.0);
    assert!(is_success(1.0) && !is_success(1.000001) && is_success(0.3));
}

#[test]
fn torques_ramp_at_the_configured_rate_and_scale_with_max_torque() {
    let m = model(TaskKind::PlanarReach, 2);
    let mut env = Env::new(m.clone(), 0, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    env.reset(&mut obs).unwrap();
    // 0.4 of max torque per second, 0.01 s per action: 0.004 per step.
    run_steps(&mut env, &[1.0, -1.0, 0.001, 5.0], 10, &mut obs);
    let t = env.applied_torque_n_m();
    let max = m.max_torque_n_m[0];
    assert!((t[0] / max - 0.04).abs() < 1e-9, "{}", t[0] / max);
    assert!((t[1] / max + 0.04).abs() < 1e-9);
    assert!(
        (t[2] / max - 0.001).abs() < 1e-9,
        "a small command is reached, not overshot"
    );
    assert!(
        (t[3] / max - 0.04).abs() < 1e-9,
        "actions are clipped to [-1, 1]"
    );
    assert!((max - 2.86 * 5e-4 / 0.025).abs() < 1e-12);
    // The model's controls are what the env applies: each physics step the
    // ramp's mean over that step (half a ramp step behind its end value).
    let ramp_step = m.torque_step_n_m[0];
    assert!((env.data().ctrl()[0] - (t[0] - 0.5 * ramp_step)).abs() < 1e-15);
    assert!(
        (env.data().ctrl()[2] - t[2]).abs() < 1e-15,
        "settled: no ramp"
    );
}

#[test]
fn reset_restores_the_settled_state_bit_for_bit_and_seeds_reproduce_episodes() {
    for task in TaskKind::PLANAR {
        let m = model(task, 4);
        let mut env = Env::new(m.clone(), 11, 0).unwrap();
        let mut obs = vec![0.0f32; m.obs_dim()];
        env.reset(&mut obs).unwrap();
        run_steps(&mut env, &[1.0, 1.0, -1.0, 1.0], 20, &mut obs);
        env.reset(&mut obs).unwrap();
        let arm = m.arm_qpos..m.arm_qpos + m.disc.joints;
        assert_eq!(&env.data().qpos()[arm.clone()], &m.settled.qpos[arm]);
        assert_eq!(env.data().qvel(), &m.settled.qvel[..]);
        assert_eq!(env.data().time_s(), 0.0);

        let trajectory = |seed: u64| {
            let mut env = Env::new(m.clone(), seed, 0).unwrap();
            let mut obs = vec![0.0f32; m.obs_dim()];
            let mut fin = obs.clone();
            env.reset(&mut obs).unwrap();
            let mut out = obs.clone();
            for k in 0..120 {
                let a = [(k as f32 * 0.1).sin(), 0.5, -0.2, (k as f32 * 0.05).cos()];
                env.step(&a, &mut obs, &mut fin).unwrap();
                out.extend_from_slice(&obs);
            }
            out
        };
        assert_eq!(
            trajectory(5),
            trajectory(5),
            "{task}: same seed, different episode"
        );
        if task != TaskKind::BlockPush {
            assert_ne!(
                trajectory(5)[..2],
                trajectory(6)[..2],
                "targets do not depend on the seed"
            );
        }
    }
}

#[test]
fn reaching_targets_fill_somogyms_region() {
    let m = model(TaskKind::PlanarReach, 1);
    let mut env = Env::new(m.clone(), 2, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    let (mut min_y, mut max_y, mut max_z) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..500 {
        env.reset(&mut obs).unwrap();
        let [y, z] = env.goal().target_plane_m;
        assert!(
            in_target_region(y * 100.0, z * 100.0),
            "target {y} {z} outside the region"
        );
        min_y = min_y.min(y);
        max_y = max_y.max(y);
        max_z = max_z.max(z);
    }
    assert!(
        min_y < -0.05 && max_y > 0.05 && max_z > 0.085,
        "targets do not spread: {min_y} {max_y} {max_z}"
    );
}

#[test]
fn pushing_start_noise_is_bounded_and_on_by_default() {
    let m = model(TaskKind::BlockPush, 2);
    let noise = m.config.env.block_start_noise_m;
    assert!(noise > 0.0);
    let mut env = Env::new(m.clone(), 2, 0).unwrap();
    let mut obs = vec![0.0f32; m.obs_dim()];
    let r = range(TaskKind::BlockPush, "block_pos_m");
    let mut starts = Vec::new();
    for _ in 0..50 {
        env.reset(&mut obs).unwrap();
        let (x, y) = (obs[r.start] as f64, obs[r.start + 1] as f64);
        assert!((x - 0.03).abs() <= noise + 1e-4 && (y - 0.065).abs() <= noise + 1e-4);
        starts.push((x, y));
    }
    assert!(
        starts.iter().any(|s| (s.0 - starts[0].0).abs() > 1e-4),
        "no noise on the start"
    );
}

#[test]
fn vec_env_gives_identical_trajectories_on_one_and_two_threads() {
    for task in TaskKind::PLANAR {
        let m = model(task, 3);
        let run = |threads: usize| {
            let mut v = VecEnv::new(m.clone(), 5, threads, 42).unwrap();
            let mut out = v.reset().unwrap().to_vec();
            let mut rewards = Vec::new();
            for k in 0..230 {
                let actions: Vec<f32> = (0..5 * 4)
                    .map(|i| ((i * 7 + k) as f32 * 0.37).sin())
                    .collect();
                let infos = v.step(&actions).unwrap();
                rewards.extend(infos.iter().map(|i| i.reward));
                out.extend_from_slice(v.obs());
            }
            (out, rewards)
        };
        assert_eq!(run(1), run(2), "{task}");
    }
}

#[test]
fn a_diverging_simulation_is_truncated_counted_and_reset() {
    let mut config = Config::default_for(TaskKind::PlanarReach);
    // An absurd torque: the arm blows up within the first steps.
    config.arm.max_bend_rad = 1e9;
    config.env.torque_rate_per_s = 1e3;
    config.physics.physics_dt_s = Auto::Fixed(0.001);
    let m = EnvModel::build(&config, 2).unwrap();
    let mut v = VecEnv::new(m, 2, 1, 0).unwrap();
    v.reset().unwrap();
    let mut diverged = 0;
    for _ in 0..20 {
        let infos = v
            .step(&[1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0])
            .unwrap()
            .to_vec();
        for info in infos {
            if info.diverged {
                assert!(info.truncated && info.done());
                assert!(info.episode.is_some_and(|e| e.diverged));
                diverged += 1;
            }
        }
        assert!(
            v.obs().iter().all(|x| x.is_finite()),
            "a NaN reached the observation"
        );
    }
    assert!(diverged > 0, "the absurd torque never diverged");
    assert_eq!(v.divergences(), diverged);
}

#[test]
fn the_readme_observation_tables_are_the_declared_layouts() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    for task in TaskKind::PLANAR {
        let table = task.layout().markdown_table();
        assert!(
            readme.contains(&table),
            "README's {task} table differs from the layout; paste:\n{table}"
        );
    }
}

#[test]
fn one_vec_env_holds_envs_on_several_scenes_of_a_task() {
    // 3 envs at N=2 and 2 at N=5 (the observation layout does not depend
    // on N), stepped by 2 threads: each env follows its own scene and its
    // own RNG stream, exactly as a lone env on that scene would.
    let (low, high) = (
        model(TaskKind::PlanarReach, 2),
        model(TaskKind::PlanarReach, 5),
    );
    let seed = 11;
    let mut vec = VecEnv::with_scenes(&[(low.clone(), 3), (high.clone(), 2)], 2, seed).unwrap();
    assert_eq!(vec.len(), 5);
    let scenes: Vec<usize> = vec.envs().iter().map(|e| e.env_model().segments).collect();
    assert_eq!(scenes, vec![2, 2, 2, 5, 5]);
    let dim = vec.obs_dim();
    let mut lone: Vec<Env> = (0..5)
        .map(|i| {
            let m = if i < 3 { low.clone() } else { high.clone() };
            Env::new(m, seed, i as u64).unwrap()
        })
        .collect();
    let mut obs = vec![vec![0.0f32; dim]; 5];
    let mut final_obs = vec![0.0f32; dim];
    vec.reset().unwrap();
    for (e, o) in lone.iter_mut().zip(&mut obs) {
        e.reset(o).unwrap();
    }
    for step in 0..30 {
        let actions: Vec<f32> = (0..5 * 4)
            .map(|k| ((k + step) as f32 * 0.37).sin())
            .collect();
        vec.step(&actions).unwrap();
        for (i, e) in lone.iter_mut().enumerate() {
            e.step(&actions[4 * i..4 * i + 4], &mut obs[i], &mut final_obs)
                .unwrap();
            assert_eq!(&vec.obs()[i * dim..(i + 1) * dim], &obs[i][..], "env {i}");
        }
    }
    // N=2 and N=5 do move differently under the same actions.
    assert_ne!(&vec.obs()[..dim], &vec.obs()[3 * dim..4 * dim]);
    // One task per VecEnv.
    let push = model(TaskKind::BlockPush, 2);
    assert!(VecEnv::with_scenes(&[(low, 1), (push, 1)], 1, 0).is_err());
}
