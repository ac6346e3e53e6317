//! The `sweep` subcommands and `compare`'s arguments: parsing and printing
//! only; the work is in `complexity_curriculum::commands::{sweep, compare}`.

use clap::{Args, Subcommand};
use complexity_curriculum::commands::compare::{compare, compare_from, CompareRequest};
use complexity_curriculum::commands::sweep::{
    plan_sweep, run_entry, run_local, sweep_status, write_sbatch, EntryOutcome, LocalOptions,
    RunEntryOptions, StatusKind,
};
use complexity_curriculum::sweep::arms::names as arm_names;
use complexity_curriculum::sweep::plan::PlanRequest;
use complexity_curriculum::sweep::slurm::SbatchOptions;
use complexity_curriculum::sweep::{GridAxis, Plan};
use complexity_curriculum::task::TaskKind;
use complexity_curriculum::{Error, Result};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// `sweep ...`.
#[derive(Subcommand)]
pub enum SweepCommand {
    /// Write DIR/plan.yaml: every run's arm, seed, config overrides and run
    /// folder (adds the missing entries to an existing plan).
    Plan {
        /// Task.
        #[arg(long, value_enum)]
        task: TaskKind,
        /// Arms, comma-separated (curriculum, constant).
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
    task: Option<TaskKind>,
    /// Seeds per arm (0..seeds); a rerun with more trains only the new ones.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100))]
    seeds: u64,
    /// Env steps per run.
    #[arg(long, required_unless_present = "from", value_parser = clap::value_parser!(u64).range(1..))]
    steps: Option<u64>,
    /// Evaluation episodes at the top N.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    episodes: u64,
    /// Config file merged over the task's defaults.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output (sweep) folder (default runs/compare-<task>-<UTC timestamp>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Runs trained at once.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
    jobs: u64,
    /// Build the tables and figures from the finished runs of this sweep
    /// folder instead (nothing is trained).
    #[arg(long, conflicts_with_all = ["task", "steps", "config", "out"])]
    from: Option<PathBuf>,
}

/// A flag set by Ctrl-C or SIGTERM (a second one exits at once).
fn interrupt_flag(what: &'static str) -> Arc<AtomicBool> {
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = interrupt.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: {what} (again to stop now)");
    });
    interrupt
}

fn exe() -> Result<PathBuf> {
    std::env::current_exe().map_err(|e| Error::io("find", "the running executable", e))
}

fn print_compare(dir: &Path) -> Result<()> {
    let report = compare_from(dir)?;
    let md = std::fs::read_to_string(&report.markdown)
        .map_err(|e| Error::io("read", &report.markdown, e))?;
    out!("{}", md.trim_end());
    if !report.unfinished.is_empty() {
        eprintln!(
            "compare: {} of {} runs not finished yet, left out (`sweep status {}`)",
            report.unfinished.len(),
            report.unfinished.len() + report.results.len(),
            dir.display()
        );
    }
    out!("wrote {}", dir.display());
    Ok(())
}

/// Runs `compare`.
pub fn run_compare(args: CompareArgs) -> Result<()> {
    if let Some(dir) = &args.from {
        return print_compare(dir);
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
    let out = args.out.unwrap_or_else(|| {
        PathBuf::from("runs").join(format!(
            "compare-{}-{}",
            task.name(),
            complexity_curriculum::commands::timestamp::utc_timestamp()
        ))
    });
    let local = LocalOptions {
        exe: exe()?,
        interrupt: interrupt_flag("letting the runs checkpoint and stop"),
    };
    let request = CompareRequest {
        seeds: args.seeds,
        steps,
        episodes: args.episodes as usize,
        jobs: args.jobs as usize,
    };
    compare(task, base, &request, &out, &local)?;
    print_compare(&out)
}

/// Runs a `sweep` subcommand.
pub fn run_sweep(cmd: SweepCommand) -> Result<()> {
    match cmd {
        SweepCommand::Plan {
            task,
            arms,
            seeds,
            steps,
            grid,
            episodes,
            config,
            out,
        } => {
            let grid = grid
                .iter()
                .map(|g| GridAxis::parse(task, g).map_err(Error::Usage))
                .collect::<Result<Vec<_>>>()?;
            let arms: Vec<String> = arms.iter().map(|a| a.trim().to_string()).collect();
            if arms.iter().any(|a| a.is_empty()) {
                return Err(Error::Usage(format!(
                    "--arms: an empty name (allowed: {})",
                    arm_names()
                )));
            }
            let config = match &config {
                Some(p) => Plan::config_file(p)?,
                None => Default::default(),
            };
            let request = PlanRequest {
                task,
                arms,
                seeds,
                steps,
                eval_episodes: episodes as usize,
                grid,
                config,
            };
            let r = plan_sweep(&request, &out)?;
            out!(
                "wrote {}: {} entries ({} new)",
                r.path.display(),
                r.entries,
                r.added
            );
            Ok(())
        }
        SweepCommand::Run { dir, index } => {
            let opts = RunEntryOptions {
                progress: true,
                interrupt: interrupt_flag("finishing this update and writing a checkpoint"),
            };
            match run_entry(&dir, index, &opts)? {
                EntryOutcome::AlreadyFinished(d) => out!(
                    "entry {index}: finished before ({} steps); nothing to do",
                    d.steps
                ),
                EntryOutcome::Finished { resumed_from, record: d } => out!(
                    "entry {index}: finished {} steps in {:.0} s{}; success {:.0}% at N={} ({} episodes)",
                    d.steps,
                    d.wall_s,
                    resumed_from.map_or(String::new(), |s| format!(" (resumed from step {s})")),
                    100.0 * d.eval.success_top_n,
                    d.eval.top_n,
                    d.eval.episodes
                ),
            }
            Ok(())
        }
        SweepCommand::Local { dir, jobs } => {
            let opts = LocalOptions {
                exe: exe()?,
                interrupt: interrupt_flag("letting the runs checkpoint and stop"),
            };
            let r = run_local(&dir, jobs as usize, &opts)?;
            out!(
                "{}: {} runs trained, {} finished before",
                dir.display(),
                r.finished,
                r.skipped
            );
            Ok(())
        }
        SweepCommand::Slurm {
            dir,
            partition,
            time,
            cpus,
            max_parallel,
            submit,
        } => {
            let opts = SbatchOptions {
                partition,
                time,
                cpus: cpus.unwrap_or(1) as usize,
                max_parallel: max_parallel.map(|m| m as usize),
            };
            let r = write_sbatch(&dir, &opts, cpus.is_some(), &exe()?, submit)?;
            out!("wrote {} ({} array tasks)", r.script.display(), r.entries);
            match (&r.job_id, submit) {
                (Some(id), _) if r.submitted.len() < r.entries => out!(
                    "submitted job {id}: {} of {} entries (the others are finished)",
                    r.submitted.len(),
                    r.entries
                ),
                (Some(id), _) => out!("submitted job {id}: all {} entries", r.entries),
                (None, true) => out!("all {} entries are finished; nothing submitted", r.entries),
                (None, false) => out!("submit with: sbatch {}", r.script.display()),
            }
            Ok(())
        }
        SweepCommand::Status { dir } => {
            let (entries, slurm) = sweep_status(&dir)?;
            for e in &entries {
                out!("{:<12} {:<40} {}", e.kind.name(), e.entry, e.detail);
            }
            let count = |k: StatusKind| entries.iter().filter(|e| e.kind == k).count();
            out!(
                "{} entries: {} finished, {} running, {} queued, {} interrupted, {} missing{}",
                entries.len(),
                count(StatusKind::Finished),
                count(StatusKind::Running),
                count(StatusKind::Queued),
                count(StatusKind::Interrupted),
                count(StatusKind::Missing),
                slurm.map_or(String::new(), |s| format!(" ({s})"))
            );
            Ok(())
        }
    }
}
