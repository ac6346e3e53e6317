//! `sweep`: plan a sweep folder, run one entry (`run`), all of them on this
//! machine (`local`) or as a SLURM job array (`slurm`), and see where they
//! stand (`status`). The plan format, run-folder rules and runners are in
//! [`crate::sweep`].

use super::interrupt::interrupt_on_ctrl_c;
use super::{seeds_arg, task_arg, Out};
use crate::error::{Error, Result};
use crate::sweep::arms::names as arm_names;
use crate::sweep::slurm::SbatchOptions;
use crate::sweep::{
    plan_sweep, run_entry, run_local, sweep_status, write_sbatch, EntryOutcome, GridAxis,
    LocalOptions, Plan, PlanRequest, RunEntryOptions, StatusKind,
};
use crate::task::TaskKind;
use std::path::PathBuf;

/// `sweep`'s subcommand.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// The sweep command.
    #[command(subcommand)]
    pub command: SweepCommand,
}

/// `sweep ...`.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum SweepCommand {
    /// Write DIR/plan.yaml: every run's arm, seed, config overrides and run
    /// folder (adds the missing entries to an existing plan).
    Plan(PlanArgs),
    /// Run plan entry I: skipped when finished, resumed when interrupted.
    Run(RunArgs),
    /// Run the plan's unfinished entries on this machine, J at a time.
    Local(LocalArgs),
    /// Write DIR/sweep.sbatch, a SLURM array job over the plan; --submit
    /// submits its unfinished entries.
    Slurm(SlurmArgs),
    /// Finished / running / queued / interrupted / missing runs of a sweep.
    Status(StatusArgs),
}

/// `sweep plan`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct PlanArgs {
    /// Task.
    #[arg(long, value_parser = task_arg())]
    pub task: TaskKind,
    /// Arms, comma-separated (curriculum, constant, fixed, adaptive, gap, low).
    #[arg(long, value_delimiter = ',', default_value = "curriculum,constant")]
    pub arms: Vec<String>,
    /// Seeds of every arm: a count (3: seeds 0..3), a range (100-104) or a
    /// list (0,3,7).
    #[arg(long, default_value = "3", value_parser = seeds_arg)]
    pub seeds: crate::sweep::Seeds,
    /// Env steps per run.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// A config field and its values, FIELD=v1,v2 (repeatable; every
    /// combination is planned), e.g. ppo.learning_rate=3e-4,1e-3.
    #[arg(long)]
    pub grid: Vec<String>,
    /// Evaluation episodes at the top N after training.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub episodes: u64,
    /// Config file merged over the task's defaults for every run.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The sweep folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// `sweep run`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct RunArgs {
    /// The sweep folder.
    pub dir: PathBuf,
    /// Plan entry (SLURM_ARRAY_TASK_ID under SLURM).
    #[arg(long)]
    pub index: usize,
}

/// `sweep local`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct LocalArgs {
    /// The sweep folder.
    pub dir: PathBuf,
    /// Runs at once.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub jobs: u64,
}

/// `sweep slurm`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct SlurmArgs {
    /// The sweep folder.
    pub dir: PathBuf,
    /// SLURM partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task (MINUTES, HH:MM:SS or D-HH:MM:SS).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task (default: the plan's train.env_threads).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub cpus: Option<u64>,
    /// Tasks running at once.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub max_parallel: Option<u64>,
    /// Submit with sbatch and print the job id.
    #[arg(long)]
    pub submit: bool,
}

/// `sweep status`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct StatusArgs {
    /// The sweep folder.
    pub dir: PathBuf,
}

/// The running executable (children run `sweep run` with it).
pub(super) fn exe() -> Result<PathBuf> {
    std::env::current_exe().map_err(|e| Error::io("find", "the running executable", e))
}

/// `LocalOptions` whose interrupt is set by Ctrl-C or SIGTERM (a second
/// one exits at once).
pub(super) fn local_options() -> Result<LocalOptions> {
    Ok(LocalOptions {
        exe: exe()?,
        interrupt: interrupt_on_ctrl_c(
            "interrupted: letting the runs checkpoint and stop (again to stop now)",
            None,
        ),
    })
}

/// Runs a `sweep` subcommand.
pub fn run(args: &SweepArgs, out: Out) -> Result<()> {
    match &args.command {
        SweepCommand::Plan(a) => plan(a, out),
        SweepCommand::Run(a) => run_one(a, out),
        SweepCommand::Local(a) => {
            let r = run_local(&a.dir, a.jobs as usize, &local_options()?)?;
            out(&format!(
                "{}: {} runs trained, {} finished before",
                a.dir.display(),
                r.finished,
                r.skipped
            ));
            Ok(())
        }
        SweepCommand::Slurm(a) => slurm(a, out),
        SweepCommand::Status(a) => status(a, out),
    }
}

fn plan(a: &PlanArgs, out: Out) -> Result<()> {
    let grid = a
        .grid
        .iter()
        .map(|g| GridAxis::parse(a.task, g).map_err(Error::Usage))
        .collect::<Result<Vec<_>>>()?;
    let arms: Vec<String> = a.arms.iter().map(|a| a.trim().to_string()).collect();
    if arms.iter().any(|a| a.is_empty()) {
        return Err(Error::Usage(format!(
            "--arms: an empty name (allowed: {})",
            arm_names()
        )));
    }
    let config = match &a.config {
        Some(p) => Plan::config_file(p)?,
        None => Default::default(),
    };
    let request = PlanRequest {
        task: a.task,
        arms,
        seeds: a.seeds.0.clone(),
        steps: a.steps,
        eval_episodes: a.episodes as usize,
        grid,
        config,
    };
    let r = plan_sweep(&request, &a.out)?;
    out(&format!(
        "wrote {}: {} entries ({} new)",
        r.path.display(),
        r.entries,
        r.added
    ));
    Ok(())
}

fn run_one(a: &RunArgs, out: Out) -> Result<()> {
    let opts = RunEntryOptions {
        progress: true,
        interrupt: interrupt_on_ctrl_c(
            "interrupted: finishing this update and writing a checkpoint (again to stop now)",
            None,
        ),
    };
    let index = a.index;
    match run_entry(&a.dir, index, &opts)? {
        EntryOutcome::AlreadyFinished(d) => out(&format!(
            "entry {index}: finished before ({} steps); nothing to do",
            d.steps
        )),
        EntryOutcome::Finished {
            resumed_from,
            record: d,
        } => out(&format!(
            "entry {index}: finished {} steps in {:.0} s{}; success {:.0}% at N={} ({} episodes)",
            d.steps,
            d.wall_s,
            resumed_from.map_or(String::new(), |s| format!(" (resumed from step {s})")),
            100.0 * d.eval.success_top_n,
            d.eval.top_n,
            d.eval.episodes
        )),
    }
    Ok(())
}

fn slurm(a: &SlurmArgs, out: Out) -> Result<()> {
    let opts = SbatchOptions {
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus: a.cpus.unwrap_or(1) as usize,
        max_parallel: a.max_parallel.map(|m| m as usize),
    };
    let r = write_sbatch(&a.dir, &opts, a.cpus.is_some(), &exe()?, a.submit)?;
    out(&format!(
        "wrote {} ({} array tasks)",
        r.script.display(),
        r.entries
    ));
    out(&match (&r.job_id, a.submit) {
        (Some(id), _) if r.submitted.len() < r.entries => format!(
            "submitted job {id}: {} of {} entries (the others are finished)",
            r.submitted.len(),
            r.entries
        ),
        (Some(id), _) => format!("submitted job {id}: all {} entries", r.entries),
        (None, true) => format!("all {} entries are finished; nothing submitted", r.entries),
        (None, false) => format!("submit with: sbatch {}", r.script.display()),
    });
    Ok(())
}

fn status(a: &StatusArgs, out: Out) -> Result<()> {
    let (entries, slurm) = sweep_status(&a.dir)?;
    for e in &entries {
        out(&format!(
            "{:<12} {:<40} {}",
            e.kind.name(),
            e.entry,
            e.detail
        ));
    }
    let count = |k: StatusKind| entries.iter().filter(|e| e.kind == k).count();
    out(&format!(
        "{} entries: {} finished, {} running, {} queued, {} interrupted, {} missing{}",
        entries.len(),
        count(StatusKind::Finished),
        count(StatusKind::Running),
        count(StatusKind::Queued),
        count(StatusKind::Interrupted),
        count(StatusKind::Missing),
        slurm.map_or(String::new(), |s| format!(" ({s})"))
    ));
    Ok(())
}
