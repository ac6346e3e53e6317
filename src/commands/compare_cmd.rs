//! `compare`: arms side by side — a sweep planned and run on this machine,
//! or the tables and figures of a sweep folder (`--from`). The comparison
//! itself is [`crate::compare`].

use super::sweep_cmd::local_options;
use super::timestamp::utc_timestamp;
use super::{seeds_arg, task_arg, Out};
use crate::compare::{compare, compare_from, CompareRequest};
use crate::error::{Error, Result};
use crate::sweep::Plan;
use crate::task::TaskKind;
use std::path::{Path, PathBuf};

/// `compare`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct CompareArgs {
    /// Task.
    #[arg(long, value_parser = task_arg(), required_unless_present = "from")]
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
    /// Seeds of every arm: a count (3: seeds 0..3), a range (100-104) or a
    /// list (0,3,7); a rerun with more seeds trains only the new ones.
    #[arg(long, default_value = "3", value_parser = seeds_arg)]
    pub seeds: crate::sweep::Seeds,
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

/// Builds the tables of `dir` and prints `compare.md`.
fn print_compare(dir: &Path, out: Out) -> Result<()> {
    let report = compare_from(dir)?;
    let md = std::fs::read_to_string(&report.markdown)
        .map_err(|e| Error::io("read", &report.markdown, e))?;
    out(md.trim_end());
    if !report.unfinished.is_empty() {
        eprintln!(
            "compare: {} of {} runs not finished yet, left out (`sweep status {}`)",
            report.unfinished.len(),
            report.unfinished.len() + report.results.len(),
            dir.display()
        );
    }
    out(&format!("wrote {}", dir.display()));
    Ok(())
}

/// Runs `compare`.
pub fn run(args: &CompareArgs, out: Out) -> Result<()> {
    if let Some(dir) = &args.from {
        return print_compare(dir, out);
    }
    let (Some(task), Some(steps)) = (args.task, args.steps) else {
        return Err(Error::Usage(
            "--task and --steps are required without --from".into(),
        ));
    };
    let base = match &args.config {
        Some(p) => Plan::config_file(p)?,
        None => Default::default(),
    };
    let dir = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(format!("compare-{}-{}", task.name(), utc_timestamp()))
    });
    let request = CompareRequest {
        arms: args.arms.clone(),
        seeds: args.seeds.0.clone(),
        steps,
        episodes: args.episodes as usize,
        jobs: args.jobs as usize,
    };
    compare(task, base, &request, &dir, &local_options()?)?;
    print_compare(&dir, out)
}
