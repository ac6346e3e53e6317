//! `reachable`: the share of reaching targets an open-loop policy (a
//! constant or two-phase action) attains, with and without the obstacle:
//! the yardstick for success under the torque ramp and the action noise.

use complexity_curriculum::config::{Auto, Config};
use complexity_curriculum::env::{Env, EnvModel};
use complexity_curriculum::reachable::{
    final_tip, grid_action, reachable, reachable_with, OpenLoop, ReachableSpec, TwoPhaseSpec,
};
use complexity_curriculum::task::TaskKind;

#[test]
fn a_faster_ramp_reaches_more_targets_and_the_plot_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("reachable.png");
    let slow = Config::default_for(TaskKind::PlanarReach);
    let mut fast = slow.clone();
    fast.env.torque_rate_per_s = 20.0;
    // The relaxed ramp's faithful step is not measured: 1 ms, as its configs.
    fast.physics.physics_dt_s = Auto::Fixed(0.001);
    let r_slow = reachable(&slow, 2, 5, 400, 1, Some(&plot)).unwrap();
    let r_fast = reachable(&fast, 2, 5, 400, 1, None).unwrap();
    // The slow ramp caps an episode's torque at 0.4 of full; the fast one not.
    assert!((r_slow.reachable_torque_frac - 0.4).abs() < 1e-12);
    assert_eq!(r_fast.reachable_torque_frac, 1.0);
    assert_eq!(r_slow.actions_tried, 5usize.pow(4));
    assert!(
        r_fast.reachable_fraction > r_slow.reachable_fraction,
        "{r_slow:?} {r_fast:?}"
    );
    assert!(r_slow.reachable_fraction > 0.0 && r_slow.reachable_fraction < 1.0);
    let png = std::fs::read(&plot).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn pushing_and_a_degenerate_grid_are_refused() {
    let push = Config::default_for(TaskKind::BlockPush);
    assert!(reachable(&push, 2, 5, 10, 1, None).is_err());
    let reach = Config::default_for(TaskKind::PlanarReach);
    let e = reachable(&reach, 2, 1, 10, 1, None).unwrap_err();
    assert!(e.to_string().contains("--grid"), "{e}");
    assert_eq!(e.exit_code(), 2);
}

fn tiny_obstacle_spec() -> ReachableSpec {
    ReachableSpec {
        segments: 2,
        grid: 3,
        targets: 40,
        seed: 7,
        two_phase: Some(TwoPhaseSpec {
            switch_steps: vec![50],
            first_grid: 2,
            then_grid: 2,
        }),
        draws: 2,
        candidates: 2,
    }
}

#[test]
fn the_obstacle_report_on_a_tiny_grid_is_deterministic_and_scored_under_the_noise() {
    let config = Config::default_for(TaskKind::PlanarReachObstacle);
    assert!(config.env.action_noise_std > 0.0);
    let spec = tiny_obstacle_spec();
    let (a, outcomes_a) = reachable_with(&config, &spec, None).unwrap();
    let (b, outcomes_b) = reachable_with(&config, &spec, None).unwrap();
    assert_eq!(a, b);
    assert_eq!(outcomes_a, outcomes_b);
    assert_eq!(a.task, TaskKind::PlanarReachObstacle);
    assert_eq!(a.actions_tried, 81);
    let two = a.two_phase.as_ref().unwrap();
    assert_eq!(two.policies, 81 + 16 * 16);
    // Under the noise, shares are multiples of 1 / draws.
    let noisy = a.constant.noisy_success.unwrap();
    assert!((0.0..=1.0).contains(&noisy));
    for o in &outcomes_a {
        assert!([0.0, 0.5, 1.0].contains(&o.constant), "{o:?}");
    }
    assert_eq!(a.ceiling, two.noisy_success.unwrap());
    // Another seed draws other targets.
    let other = ReachableSpec { seed: 8, ..spec };
    assert_ne!(reachable_with(&config, &other, None).unwrap().1, outcomes_a);
}

#[test]
fn a_target_counts_as_reached_exactly_when_some_constant_action_ends_within_the_radius() {
    let mut config = Config::default_for(TaskKind::PlanarReachObstacle);
    config.env.action_noise_std = 0.0;
    let spec = ReachableSpec::constant(2, 4, 300, 3);
    let (report, outcomes) = reachable_with(&config, &spec, None).unwrap();
    assert_eq!(report.draws, 0);
    assert!(report.constant.noisy_success.is_none());
    // The final tips again, episode by episode through the public env.
    let model = EnvModel::build(&config, 2).unwrap();
    let mut env = Env::new(model.clone(), 0, 0).unwrap();
    let mut obs = vec![0.0f32; model.obs_dim()];
    let tips: Vec<[f64; 2]> = (0..4usize.pow(4))
        .map(|k| {
            let a = OpenLoop::constant(grid_action(k, 4, 4, report.reachable_torque_frac));
            final_tip(&mut env, &mut obs, &a, config.env.episode_steps).unwrap()
        })
        .collect();
    let reached = |g: [f64; 2]| {
        tips.iter()
            .any(|t| 100.0 * ((t[0] - g[0]).powi(2) + (t[1] - g[1]).powi(2)).sqrt() <= 1.0)
    };
    let mut count = 0;
    for o in &outcomes {
        assert_eq!(o.constant == 1.0, reached(o.target_m), "{o:?}");
        count += usize::from(o.constant == 1.0);
    }
    // Some targets beyond the obstacle are reached and some are not.
    assert!(count > 0 && count < outcomes.len(), "{count}");
    assert_eq!(
        report.reachable_fraction,
        count as f64 / outcomes.len() as f64
    );
}

#[test]
fn an_episode_branched_from_a_snapshot_steps_as_the_whole_episode_did() {
    // Contact and noise: the obstacle scene with its action noise.
    let config = Config::default_for(TaskKind::PlanarReachObstacle);
    let model = EnvModel::build(&config, 5).unwrap();
    let mut obs = vec![0.0f32; model.obs_dim()];
    let first = [0.3f32, 0.3, 0.3, 0.3];
    let then = [-0.2f32, 0.4, 0.1, 0.4];
    let run = |env: &mut Env, obs: &mut [f32], from: usize| {
        for s in from..100 {
            env.step_held(if s < 40 { &first } else { &then }, obs);
        }
        env.backbone_pos_m().to_vec()
    };
    let mut whole = Env::new(model.clone(), 11, 2).unwrap();
    whole.reset(&mut obs).unwrap();
    let straight = run(&mut whole, &mut obs, 0);
    let mut env = Env::new(model.clone(), 11, 2).unwrap();
    env.reset(&mut obs).unwrap();
    for _ in 0..40 {
        env.step_held(&first, &mut obs);
    }
    let at = env.snapshot();
    // A different continuation first, then back to the snapshot.
    for _ in 0..30 {
        env.step_held(&[-0.4, -0.4, -0.4, -0.4], &mut obs);
    }
    env.restore(&at, &mut obs);
    assert_eq!(env.step_in_episode(), 40);
    assert_eq!(run(&mut env, &mut obs, 40), straight);
}
