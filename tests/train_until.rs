//! `train.until_success` (`train --until S`): a run stops once the top-N
//! yardstick has held S over `until_evals` evaluations in a row, hands
//! over that policy and records why it stopped; otherwise it spends its
//! budget and says so. Small budgets, release build.

use complexity_curriculum::config::{Auto, Config};
use complexity_curriculum::ppo::read_info;
use complexity_curriculum::run::{read_metrics, read_stopped, RunDir, Stopped, STOPPED_FILE};
use complexity_curriculum::task::TaskKind;
use complexity_curriculum::train::{train, TrainOptions};
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Reaching at constant N=1 with the relaxed ramp (20/s: the first
/// successes come within ~10k steps), evaluated every 2048 steps on 20
/// episodes; ~10 s for the whole budget.
fn quick_config() -> Config {
    let mut c = Config::default_for(TaskKind::PlanarReach);
    c.ppo.num_envs = 8;
    c.ppo.num_steps = 64;
    c.ppo.num_minibatches = 4;
    c.ppo.update_epochs = 4;
    c.curriculum.enabled = false;
    c.train.segments = 1;
    c.train.total_steps = 512 * 80;
    c.train.env_threads = 2;
    c.train.eval_every_steps = 2048;
    c.train.eval_episodes = 20;
    c.env.torque_rate_per_s = 20.0;
    c.physics.physics_dt_s = Auto::Fixed(0.0025);
    c
}

fn opts(resume: bool) -> TrainOptions {
    TrainOptions {
        resume,
        progress: false,
        announce: false,
        interrupt: Arc::new(AtomicBool::new(false)),
    }
}

/// Top-N successes of the rows that evaluated, in step order.
fn evaluations(run: &RunDir) -> Vec<(u64, f64)> {
    read_metrics(&run.metrics_path())
        .unwrap()
        .iter()
        .filter(|r| r.eval_top_success.is_finite())
        .map(|r| (r.step, r.eval_top_success))
        .collect()
}

#[test]
fn a_reachable_threshold_stops_the_run_early_and_hands_over_a_policy_that_held_it() {
    let mut c = quick_config();
    c.train.until_success = Some(0.05);
    c.train.until_evals = 2;
    c.validate().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let summary = train(&c, &run, &opts(false)).unwrap();

    let Stopped::Until {
        step,
        success,
        evaluations: streak,
        threshold,
    } = summary.stopped
    else {
        panic!("the rule must fire: {:?}", summary.stopped);
    };
    assert!(step < c.train.total_steps, "stopped at {step}");
    assert_eq!(step, summary.steps);
    assert_eq!((streak, threshold), (2, 0.05));
    assert!(success >= 0.05);
    // It stopped at the first evaluation that completed the streak.
    let evals = evaluations(&run);
    assert_eq!(evals.last().unwrap().0, step, "the last row evaluated");
    let held: Vec<bool> = evals.iter().map(|&(_, s)| s >= 0.05).collect();
    assert!(held.ends_with(&[true, true]), "{evals:?}");
    assert!(
        !held[..held.len() - 1].windows(2).any(|w| w == [true, true]),
        "an earlier streak was missed: {evals:?}"
    );
    // The run folder says why, and ends as at the budget: a final
    // checkpoint at that step and the policy it hands over.
    assert_eq!(read_stopped(run.root()).unwrap(), Some(summary.stopped));
    let text = std::fs::read_to_string(run.root().join(STOPPED_FILE)).unwrap();
    assert!(text.contains("\"reason\": \"until\""), "{text}");
    let newest = run.latest_checkpoint().unwrap().unwrap();
    assert_eq!(read_info(&newest).unwrap().meta.step, step);
    let best = read_info(&run.best_checkpoint_path()).unwrap();
    let best_success = evals
        .iter()
        .find(|&&(s, _)| s == best.meta.step)
        .map(|&(_, success)| success)
        .unwrap();
    assert!(
        best_success >= 0.05,
        "the handed-over policy scored {best_success} at step {}",
        best.meta.step
    );

    // Resumed with more budget, the streak counts from metrics.csv: still
    // met, so it stops at once; `until_evals` raised, it trains on and the
    // streak keeps counting from the evaluations it had.
    let again = train(&c, &run, &opts(true)).unwrap();
    assert_eq!((again.steps, again.stopped.reason()), (step, "until"));
    c.train.until_evals = 1000;
    c.train.total_steps = step + 2048;
    let on = train(&c, &run, &opts(true)).unwrap();
    assert_eq!(on.stopped, Stopped::Budget { step: step + 2048 });
    assert_eq!(read_stopped(run.root()).unwrap(), Some(on.stopped));
}

#[test]
fn an_unreachable_threshold_spends_the_budget_and_records_budget() {
    let mut c = quick_config();
    c.train.total_steps = 512 * 8;
    c.train.until_success = Some(1.0);
    c.train.until_evals = 1;
    c.validate().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = RunDir::create(&dir.path().join("run")).unwrap();
    let summary = train(&c, &run, &opts(false)).unwrap();
    assert_eq!(summary.stopped, Stopped::Budget { step: 4096 });
    assert!(evaluations(&run).iter().all(|&(_, s)| s < 1.0));
    assert_eq!(read_stopped(run.root()).unwrap(), Some(summary.stopped));
    assert!(run.best_checkpoint_path().is_file());
}

fn assert_refused(args: &[&str], mentions: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let out = Command::new(env!("CARGO_BIN_EXE_complexity-curriculum"))
        .args(["train", "--task", "planar_reach", "--steps", "512", "--out"])
        .arg(&out_dir)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    for m in mentions {
        assert!(stderr.contains(m), "{args:?}: '{m}' not in: {stderr}");
    }
    assert!(!out_dir.exists(), "{args:?} wrote {}", out_dir.display());
}

#[test]
fn an_out_of_range_until_is_refused_naming_the_flag_and_its_range() {
    assert_refused(&["--until", "90"], &["--until", "0 < S <= 1"]);
    assert_refused(&["--until", "0"], &["--until", "0 < S <= 1"]);
    assert_refused(&["--until", "ninety"], &["--until", "not a number"]);
    assert_refused(
        &["--until", "0.9", "--until-evals", "0"],
        &["--until-evals"],
    );
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.yaml");
    std::fs::write(&cfg, "train:\n  until_success: 1.5\n").unwrap();
    assert_refused(
        &["--config", cfg.to_str().unwrap()],
        &["train.until_success", "0 < x <= 1"],
    );
    std::fs::write(&cfg, "train:\n  eval_every_steps: 0\n").unwrap();
    assert_refused(
        &["--config", cfg.to_str().unwrap(), "--until", "0.9"],
        &["train.eval_every_steps", "until_success"],
    );
}
