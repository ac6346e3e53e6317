//! Training steps per second (`bench-train`) of the rollout workers, with
//! the wall time per step split by thread into physics, observation,
//! inference, update and waiting, so a user sees what sets the pace.

use super::{TrainTiming, Trainer};
use crate::config::Config;
use crate::error::Result;
use crate::run::RunDir;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// What `bench-train` measures.
#[derive(Debug, Clone, Serialize)]
pub struct TrainBenchReport {
    /// Task name.
    pub task: String,
    /// Segments per actuator.
    pub segments: usize,
    /// Env threads (rollout workers).
    pub threads: usize,
    /// Cores the machine offers.
    pub cores: usize,
    /// Steps trained per round.
    pub steps: u64,
    /// Training env steps per second, median over rounds.
    pub steps_per_s: f64,
    /// Every round's figure, in the order run.
    pub rounds_steps_per_s: Vec<f64>,
    /// Work per step (physics, observation, inference, update as core
    /// time; waits excluded), us, median round.
    pub work_us_per_step: f64,
    /// The process's CPU time per step (work plus spinning and overheads), us.
    pub cpu_us_per_step: f64,
    /// What the cores could do at best: cores / work, steps/s.
    pub core_limit_steps_per_s: f64,
    /// The per-thread split of the median round, as a markdown table.
    #[serde(skip)]
    pub table: String,
}

/// One measured run.
#[derive(Debug, Clone)]
struct Round {
    steps_per_s: f64,
    cpu_us_per_step: f64,
    timing: TrainTiming,
}

fn median_index(v: &[f64]) -> usize {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    idx[idx.len() / 2]
}

/// Trains `steps` steps at constant N in a scratch folder; returns steps/s
/// (envs built beforehand, so only training counts) and the timing.
fn one_round(config: &Config, scratch: &std::path::Path) -> Result<Round> {
    let run = RunDir::create(scratch)?;
    let result = (|| {
        let mut t = Trainer::new(config, &run, false)?;
        let start = Instant::now();
        let cpu = cpu_time::ProcessTime::now();
        while !t.finished() {
            t.run_update()?;
        }
        let wall = start.elapsed().as_secs_f64();
        Ok(Round {
            steps_per_s: t.step() as f64 / wall,
            cpu_us_per_step: 1e6 * cpu.elapsed().as_secs_f64() / t.step() as f64,
            timing: t.timing(),
        })
    })();
    let _ = std::fs::remove_dir_all(scratch);
    result
}

/// Trains `steps` steps at constant N, `rounds` times; reports the median.
pub fn bench_train(
    config: &Config,
    segments: usize,
    steps: u64,
    threads: usize,
    rounds: usize,
) -> Result<TrainBenchReport> {
    let mut base = config.clone();
    base.curriculum.enabled = false;
    base.train.segments = segments;
    base.train.total_steps = steps;
    base.train.env_threads = threads;
    base.train.checkpoint_every_updates = u64::MAX;
    base.train.plot_every_updates = u64::MAX;
    // Training only: the yardstick's evaluations would be timed too.
    base.train.eval_every_steps = 0;
    base.validate()?;
    let scratch_root: PathBuf =
        std::env::temp_dir().join(format!("cc-bench-train-{}", std::process::id()));
    let mut results: Vec<Round> = Vec::new();
    let bar = crate::progress::bar(rounds.max(1) as u64, "runs");
    for round in 0..rounds.max(1) {
        let dir = scratch_root.join(format!("round-{round}"));
        results.push(one_round(&base, &dir)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let _ = std::fs::remove_dir_all(&scratch_root);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rates: Vec<f64> = results.iter().map(|r| r.steps_per_s).collect();
    let mid = &results[median_index(&rates)];
    let work_us = mid.timing.work_us_per_step();
    Ok(TrainBenchReport {
        task: config.task.name().into(),
        segments,
        threads,
        cores,
        steps,
        steps_per_s: mid.steps_per_s,
        rounds_steps_per_s: rates,
        work_us_per_step: work_us,
        cpu_us_per_step: mid.cpu_us_per_step,
        core_limit_steps_per_s: 1e6 * cores.min(threads + 1) as f64 / work_us,
        table: mid.timing.table(),
    })
}
