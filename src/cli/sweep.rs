//! `sweep` and `compare`: calling the library and printing only; the work
//! is in `complexity_curriculum::commands::{sweep, compare}`.

use complexity_curriculum::commands::compare::{compare, compare_from, CompareRequest};
use complexity_curriculum::commands::interrupt::interrupt_on_ctrl_c;
use complexity_curriculum::commands::sweep::cli::{CompareArgs, SweepCommand};
use complexity_curriculum::commands::sweep::{
    plan_sweep, run_entry, run_local, sweep_status, write_sbatch, EntryOutcome, LocalOptions,
    RunEntryOptions, StatusKind,
};
use complexity_curriculum::sweep::arms::names as arm_names;
use complexity_curriculum::sweep::plan::PlanRequest;
use complexity_curriculum::sweep::slurm::SbatchOptions;
use complexity_curriculum::sweep::{GridAxis, Plan};
use complexity_curriculum::{Error, Result};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// A flag set by Ctrl-C or SIGTERM (a second one exits at once).
fn interrupt_flag(what: &'static str) -> Arc<AtomicBool> {
    interrupt_on_ctrl_c(what, None)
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
        interrupt: interrupt_flag(
            "interrupted: letting the runs checkpoint and stop (again to stop now)",
        ),
    };
    let request = CompareRequest {
        arms: args.arms,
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
                interrupt: interrupt_flag("interrupted: finishing this update and writing a checkpoint (again to stop now)"),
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
                interrupt: interrupt_flag(
                    "interrupted: letting the runs checkpoint and stop (again to stop now)",
                ),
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
