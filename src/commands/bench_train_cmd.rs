//! `bench-train`: training steps per second of the rollout workers, with
//! the time per step split by thread (the measuring is
//! `crate::train::bench`).

use super::{json_line, load_config, segments_arg, task_arg, Out};
use crate::error::Result;
use crate::task::TaskKind;
use crate::train::bench::{bench_train, TrainBenchReport};
use std::path::PathBuf;

/// `bench-train`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchTrainArgs {
    /// Task.
    #[arg(long, value_parser = task_arg())]
    pub task: TaskKind,
    /// Segments per actuator (constant N).
    #[arg(long, value_parser = segments_arg())]
    pub segments: usize,
    /// Env steps trained per round.
    #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// Env threads (rollout workers).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub threads: u64,
    /// Rounds; the median is reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub rounds: u64,
    /// Config file (task defaults otherwise).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// Measures and prints one line and the per-thread table, then the JSON
/// report.
pub fn run(args: &BenchTrainArgs, out: Out) -> Result<()> {
    let config = load_config(args.task, args.config.as_deref())?;
    let r = bench_train(
        &config,
        args.segments,
        args.steps,
        args.threads as usize,
        args.rounds as usize,
    )?;
    out(summary(&r).trim_end());
    out(&json_line(&r)?);
    Ok(())
}

/// The report as text: one line with the per-thread table.
pub fn summary(r: &TrainBenchReport) -> String {
    let rounds: Vec<i64> = r
        .rounds_steps_per_s
        .iter()
        .map(|x| x.round() as i64)
        .collect();
    format!(
        "{} N={} {} env threads: {:.0} steps/s (rounds {rounds:?}); work {:.1} us/step \
         (process CPU {:.1}), limit of {} cores {:.0} steps/s ({:.0}%)\n{}",
        r.task,
        r.segments,
        r.threads,
        r.steps_per_s,
        r.work_us_per_step,
        r.cpu_us_per_step,
        r.cores,
        r.core_limit_steps_per_s,
        100.0 * r.steps_per_s / r.core_limit_steps_per_s,
        r.table
    )
}
