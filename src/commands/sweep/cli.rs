//! The flags of `sweep` and `compare` (clap derive); `main.rs` parses them
//! and calls [`super`]'s and [`crate::commands::compare`]'s functions.

use crate::task::TaskKind;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `sweep ...`.
#[derive(Subcommand)]
pub enum SweepCommand {
    /// Write DIR/plan.yaml: every run's arm, seed, config overrides and run
    /// folder (adds the missing entries to an existing plan).
    Plan {
        /// Task.
        #[arg(long, value_enum)]
        task: TaskKind,
        /// Arms, comma-separated (curriculum, constant, fixed, adaptive, gap, low).
        #[arg(long, value_delimiter = ',', default_value = "curriculum,constant")]
        arms: Vec<String>,
        /// Seeds per arm (0..seeds).
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=1000))]
        seeds: u64,
        /// Env steps per run.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        steps: u64,
        /// A config field and its values, FIELD=v1,v2 (repeatable; every
        /// combination is planned), e.g. ppo.learning_rate=3e-4,1e-3.
        #[arg(long)]
        grid: Vec<String>,
        /// Evaluation episodes at the top N after training.
        #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000))]
        episodes: u64,
        /// Config file merged over the task's defaults for every run.
        #[arg(long)]
        config: Option<PathBuf>,
        /// The sweep folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run plan entry I: skipped when finished, resumed when interrupted.
    Run {
        /// The sweep folder.
        dir: PathBuf,
        /// Plan entry (SLURM_ARRAY_TASK_ID under SLURM).
        #[arg(long)]
        index: usize,
    },
    /// Run the plan's unfinished entries on this machine, J at a time.
    Local {
        /// The sweep folder.
        dir: PathBuf,
        /// Runs at once.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
        jobs: u64,
    },
    /// Write DIR/sweep.sbatch, a SLURM array job over the plan; --submit
    /// submits its unfinished entries.
    Slurm {
        /// The sweep folder.
        dir: PathBuf,
        /// SLURM partition.
        #[arg(long)]
        partition: Option<String>,
        /// Time limit per task (MINUTES, HH:MM:SS or D-HH:MM:SS).
        #[arg(long)]
        time: Option<String>,
        /// CPUs per task (default: the plan's train.env_threads).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
        cpus: Option<u64>,
        /// Tasks running at once.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        max_parallel: Option<u64>,
        /// Submit with sbatch and print the job id.
        #[arg(long)]
        submit: bool,
    },
    /// Finished / running / queued / interrupted / missing runs of a sweep.
    Status {
        /// The sweep folder.
        dir: PathBuf,
    },
}

/// `compare`'s arguments.
#[derive(Args)]
pub struct CompareArgs {
    /// Task.
    #[arg(long, value_enum, required_unless_present = "from")]
    pub task: Option<TaskKind>,
    /// Arms, comma-separated (curriculum, constant, fixed, adaptive, gap, low); a
    /// rerun with more arms trains only the new ones.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "curriculum,constant",
        conflicts_with = "from"
    )]
    pub arms: Vec<String>,
    /// Seeds per arm (0..seeds); a rerun with more trains only the new ones.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub seeds: u64,
    /// Env steps per run.
    #[arg(long, required_unless_present = "from", value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Evaluation episodes at the top N.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub episodes: u64,
    /// Config file merged over the task's defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output (sweep) folder (default runs/compare-<task>-<UTC timestamp>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs trained at once.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub jobs: u64,
    /// Build the tables and figures from the finished runs of this sweep
    /// folder instead (nothing is trained).
    #[arg(long, conflicts_with_all = ["task", "steps", "config", "out"])]
    pub from: Option<PathBuf>,
}
