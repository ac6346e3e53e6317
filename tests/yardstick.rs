//! The top-N evaluation during training, the yardstick every arm of a
//! comparison shares: it is `eval` on the run's fixed evaluation episodes,
//! the same in every arm, excluded from the training wall time, and it does
//! not change what the run learns.

use complexity_curriculum::config::Config;
use complexity_curriculum::curriculum::SwitchRule;
use complexity_curriculum::eval::{evaluate, load_policy};
use complexity_curriculum::ppo::read_info;
use complexity_curriculum::run::{read_metrics, BestPolicy, ResumeState, RunDir};
use complexity_curriculum::task::TaskKind;
use complexity_curriculum::train::{train, TrainOptions};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

fn config(curriculum: bool, eval_every_steps: u64) -> Config {
    let mut c = Config::default_for(TaskKind::PlanarReach);
    c.ppo.num_envs = 4;
    c.ppo.num_steps = 32;
    c.ppo.num_minibatches = 2;
    c.ppo.update_epochs = 2;
    c.ppo.actor_hidden = vec![16];
    c.ppo.critic_hidden = vec![16];
    c.curriculum.enabled = curriculum;
    c.curriculum.stages = vec![1, 2];
    c.curriculum.rule = SwitchRule::Fixed {
        stage_fractions: vec![1.0, 1.0],
    };
    c.train.segments = 2;
    c.train.total_steps = 128 * 6;
    c.train.env_threads = 2;
    c.train.eval_every_steps = eval_every_steps;
    c.train.eval_episodes = 6;
    c.validate().unwrap();
    c
}

fn opts() -> TrainOptions {
    TrainOptions {
        resume: false,
        progress: false,
        announce: false,
        interrupt: Arc::new(AtomicBool::new(false)),
    }
}

#[test]
fn every_arm_evaluates_at_the_top_n_on_the_same_fixed_episodes() {
    for curriculum in [true, false] {
        let c = config(curriculum, 256);
        let dir = tempfile::tempdir().unwrap();
        let run = RunDir::create(&dir.path().join("run")).unwrap();
        train(&c, &run, &opts()).unwrap();
        let rows = read_metrics(&run.metrics_path()).unwrap();
        let evaluated: Vec<u64> = rows
            .iter()
            .filter(|r| r.eval_top_success.is_finite())
            .map(|r| r.step)
            .collect();
        assert_eq!(
            evaluated,
            vec![256, 512, 768],
            "the same steps in every arm, and at the end"
        );
        let last = rows.last().unwrap();
        // The yardstick is `eval` at the top N on the fixed episodes: the
        // final policy evaluated afresh gives the very same figures.
        let newest = run.latest_checkpoint().unwrap().unwrap();
        let mut policy = load_policy(run.root(), Some(&newest)).unwrap();
        let again = evaluate(
            &c,
            &mut policy.learner,
            2,
            c.train.eval_episodes,
            c.train.eval_seed,
            1,
            true,
        )
        .unwrap();
        assert_eq!(
            (again.success_rate, again.mean_return),
            (last.eval_top_success, last.eval_top_return),
            "curriculum {curriculum}"
        );
        assert_eq!(last.segments, 2);
        assert_eq!(last.eval_current_success, last.eval_top_success);
        if curriculum {
            // At N=1 the current-N figure comes from the same episodes at N=1.
            let first = &rows[1];
            assert_eq!((first.step, first.segments), (256, 1));
            assert!(first.eval_current_success.is_finite());
        }
        assert!(last.eval_wall_s > 0.0);
        assert!(rows
            .windows(2)
            .all(|w| w[1].eval_wall_s >= w[0].eval_wall_s));
    }
}

#[test]
fn the_yardstick_does_not_change_what_the_run_learns() {
    let mut finals = Vec::new();
    for every in [0, 128] {
        let c = config(true, every);
        let dir = tempfile::tempdir().unwrap();
        let run = RunDir::create(&dir.path().join("run")).unwrap();
        train(&c, &run, &opts()).unwrap();
        let rows = read_metrics(&run.metrics_path()).unwrap();
        let learned: Vec<(u64, u64, u64)> = rows
            .iter()
            .map(|r| (r.step, r.policy_loss.to_bits(), r.value_loss.to_bits()))
            .collect();
        if every == 0 {
            assert!(rows.iter().all(|r| r.eval_top_success.is_nan()));
        } else {
            assert!(rows.iter().all(|r| r.eval_top_success.is_finite()));
        }
        finals.push(learned);
    }
    assert_eq!(finals[0], finals[1]);
}

#[test]
fn the_run_hands_over_the_latest_policy_within_a_standard_error_of_its_best() {
    let mut c = config(false, 128);
    c.train.eval_episodes = 8;
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    train(&c, &run, &opts()).unwrap();
    let rows = read_metrics(&run.metrics_path()).unwrap();
    let evals: Vec<(u64, f64)> = rows
        .iter()
        .filter(|r| r.eval_top_success.is_finite())
        .map(|r| (r.step, r.eval_top_success))
        .collect();
    assert_eq!(evals.len(), 6);
    // The rule, replayed on the run's own evaluations.
    let mut want = None;
    for &(step, s) in &evals {
        want = Some(BestPolicy::consider(want, step, s, 8).0);
    }
    let want = want.unwrap();
    let best = run.best_checkpoint_path();
    let info = read_info(&best).unwrap();
    assert_eq!(
        info.meta.step, want.step,
        "best.safetensors holds that policy"
    );
    let state = ResumeState::from_meta(&info.meta).unwrap();
    assert_eq!(state.best, Some(want));
    // eval, export and compare take it unless a checkpoint is named; it is
    // not a checkpoint a resume would continue from.
    assert_eq!(load_policy(run.root(), None).unwrap().checkpoint, best);
    assert!(!run.checkpoints().unwrap().contains(&best));
    // Evaluated afresh on the yardstick's episodes it scores what it scored.
    let mut policy = load_policy(run.root(), None).unwrap();
    let again = evaluate(&c, &mut policy.learner, 2, 8, c.train.eval_seed, 1, true).unwrap();
    let at = evals.iter().find(|e| e.0 == want.step).unwrap();
    assert_eq!(again.success_rate, at.1);
}
