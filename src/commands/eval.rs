//! `eval`: a run's policy on fresh episodes at any N.

use crate::error::Result;
use crate::eval::{evaluate, load_policy, EvalReport};
use std::path::PathBuf;

/// The `eval` command's flags.
#[derive(Debug, Clone)]
pub struct EvalArgs {
    /// Run folder.
    pub run: PathBuf,
    /// Checkpoint file (the run's newest when `None`).
    pub checkpoint: Option<PathBuf>,
    /// Segments per actuator (the checkpoint's when `None`).
    pub segments: Option<usize>,
    /// Episodes.
    pub episodes: usize,
    /// Seed of the evaluation episodes.
    pub seed: u64,
    /// Env worker threads.
    pub threads: usize,
    /// Sample actions as in training instead of the policy's mean.
    pub stochastic: bool,
}

/// What `eval` reports: the evaluation and which checkpoint it was of.
#[derive(Debug, Clone)]
pub struct EvalOutcome {
    /// The evaluation (printed as JSON too).
    pub report: EvalReport,
    /// The checkpoint evaluated.
    pub checkpoint: PathBuf,
    /// The env steps it was trained for.
    pub step: u64,
}

impl EvalOutcome {
    /// The readable line above the JSON.
    pub fn summary_line(&self) -> String {
        let r = &self.report;
        format!(
            "{} at N={}: success {:.1}% over {} episodes ({} actions), mean return {:.1}, mean final distance {:.2} cm (checkpoint {}, step {})",
            r.task,
            r.segments,
            100.0 * r.success_rate,
            r.episodes,
            if r.deterministic { "mean" } else { "sampled" },
            r.mean_return,
            r.mean_final_distance_cm,
            self.checkpoint.display(),
            self.step
        )
    }
}

/// Loads the policy and evaluates it.
pub fn run_eval(args: &EvalArgs) -> Result<EvalOutcome> {
    let mut policy = load_policy(&args.run, args.checkpoint.as_deref())?;
    let segments = args.segments.unwrap_or(policy.meta.segments.max(1));
    let report = evaluate(
        &policy.config,
        &mut policy.learner,
        segments,
        args.episodes,
        args.seed,
        args.threads,
        !args.stochastic,
    )?;
    Ok(EvalOutcome {
        report,
        checkpoint: policy.checkpoint,
        step: policy.meta.step,
    })
}
