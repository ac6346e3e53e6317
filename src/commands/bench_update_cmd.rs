//! `bench-update`: the PPO update alone on a synthetic rollout (the measuring
//! is `ppo::bench_update`): us per env step, GFLOP/s and the time per
//! minibatch by phase, per learner thread count.

use super::{json_line, load_config, task_arg, Out};
use crate::error::Result;
use crate::ppo::{bench_update, UpdateBenchOptions};
use crate::task::TaskKind;
use std::path::PathBuf;

/// `bench-update`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchUpdateArgs {
    /// Task (its network shape and PPO settings).
    #[arg(long, value_parser = task_arg())]
    pub task: TaskKind,
    /// Updates timed per round and thread count.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub updates: u64,
    /// Learner thread counts to compare, comma-separated (1 or 2).
    #[arg(long, default_value = "1,2", value_delimiter = ',',
          value_parser = clap::value_parser!(u64).range(1..=2))]
    pub threads: Vec<u64>,
    /// Rounds; the thread counts alternate within each, medians are reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub rounds: u64,
    /// Config file (task defaults otherwise).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// Times the update and prints its table and a JSON line.
pub fn run(args: &BenchUpdateArgs, out: Out) -> Result<()> {
    let config = load_config(args.task, args.config.as_deref())?;
    let options = UpdateBenchOptions {
        rounds: args.rounds as usize,
        updates_per_round: args.updates as usize,
        threads: args.threads.iter().map(|&t| t as usize).collect(),
    };
    let (obs_dim, act_dim) = (args.task.layout().dim(), config.act_dim());
    let r = bench_update(&config.ppo, obs_dim, act_dim, &options)?;
    out(r.summary().trim_end());
    out(&json_line(&r)?);
    Ok(())
}
