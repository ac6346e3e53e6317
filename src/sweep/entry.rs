//! `sweep run DIR --index I`: trains and evaluates one plan entry, and is
//! idempotent — a finished run is skipped, an interrupted one resumes from
//! its newest checkpoint (a preempted or requeued SLURM task continues).

use super::{entry_at, twice_top_segments, CROSS_SEGMENTS};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::eval::{evaluate, load_policy};
use crate::run::{RunDir, RunLock, Stopped, LOCK_FILE};
use crate::sweep::state::write_done;
use crate::sweep::{run_state, DoneRecord, EntryEval, Plan, RunState, SweepError, PLAN_FILE};
use crate::train::{train, TrainOptions};
use serde_yaml::Value;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How `sweep run` runs.
#[derive(Debug, Clone)]
pub struct RunEntryOptions {
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Set on Ctrl-C / SIGTERM: checkpoint and stop.
    pub interrupt: Arc<AtomicBool>,
}

/// What `sweep run` did.
#[derive(Debug, Clone, PartialEq)]
pub enum EntryOutcome {
    /// The run was finished before: nothing was trained or evaluated.
    AlreadyFinished(DoneRecord),
    /// Trained (from scratch, or resumed from a checkpoint at `resumed_from`
    /// steps) and evaluated.
    Finished {
        /// The step training resumed from, if it did.
        resumed_from: Option<u64>,
        /// What `done.json` now says.
        record: DoneRecord,
    },
}

/// The first dotted field where two YAML trees differ.
fn first_difference(a: &Value, b: &Value, prefix: &str) -> Option<String> {
    match (a, b) {
        (Value::Mapping(x), Value::Mapping(y)) => {
            for (k, v) in x {
                let key = k.as_str().unwrap_or("?");
                let path = if prefix.is_empty() {
                    key.to_string()
                } else {
                    format!("{prefix}.{key}")
                };
                match y.get(k) {
                    Some(w) => {
                        if let Some(d) = first_difference(v, w, &path) {
                            return Some(d);
                        }
                    }
                    None => return Some(path),
                }
            }
            None
        }
        _ if a == b => None,
        _ => Some(if prefix.is_empty() {
            "config".into()
        } else {
            prefix.into()
        }),
    }
}

/// Refuses a run folder trained under another config than the entry's.
fn check_same_config(run: &Path, want: &Config, entry: &str) -> Result<()> {
    let have = Config::load_run(&run.join("config.yaml"))?;
    if &have == want {
        return Ok(());
    }
    let (a, b) = (
        serde_yaml::to_value(&have).ok(),
        serde_yaml::to_value(want).ok(),
    );
    let field = match (a, b) {
        (Some(a), Some(b)) => first_difference(&a, &b, "").unwrap_or_else(|| "config".into()),
        _ => "config".into(),
    };
    Err(SweepError::RunConflict {
        entry: entry.into(),
        message: format!(
            "run folder {} was trained with another config ({field} differs from the plan's); restore the plan, or move the folder away to rerun it",
            run.display()
        ),
    }
    .into())
}

/// Empties a run folder that holds no checkpoint (a run killed before its
/// first one), under its lock so a live run is never touched.
fn clear_unstarted(root: &Path) -> Result<()> {
    let lock = RunLock::acquire(root)?;
    let entries = std::fs::read_dir(root).map_err(|e| Error::io("read", root, e))?;
    for e in entries.flatten() {
        let path = e.path();
        if path.file_name().is_some_and(|n| n == LOCK_FILE) {
            continue;
        }
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.map_err(|e| Error::io("remove", &path, e))?;
    }
    drop(lock);
    Ok(())
}

/// Evaluates the run's final policy at the top N and across
/// [`CROSS_SEGMENTS`] (as `compare` reports them) and writes `done.json`.
fn evaluate_and_finish(
    plan: &Plan,
    config: &Config,
    root: &Path,
    steps: u64,
    updates: u64,
    wall_s: f64,
    stopped: Stopped,
) -> Result<DoneRecord> {
    let _lock = RunLock::acquire(root)?;
    let mut policy = load_policy(root, None)?;
    let n = config.top_segments();
    let seed = 10_000 + config.train.seed;
    let threads = config.train.env_threads;
    let top = evaluate(
        config,
        &mut policy.learner,
        n,
        plan.eval_episodes,
        seed,
        threads,
        true,
    )?;
    let twice = twice_top_segments(n);
    let twice_top_n = if twice == n {
        (n, top.success_rate)
    } else {
        let r = evaluate(
            config,
            &mut policy.learner,
            twice,
            plan.eval_episodes,
            seed,
            threads,
            true,
        )?;
        (twice, r.success_rate)
    };
    let mut cross = Vec::new();
    for &m in &CROSS_SEGMENTS {
        let r = evaluate(
            config,
            &mut policy.learner,
            m,
            plan.eval_episodes.min(50),
            seed,
            threads,
            true,
        )?;
        cross.push((m, r.success_rate));
    }
    let record = DoneRecord {
        steps,
        updates,
        wall_s,
        eval: EntryEval {
            top_n: n,
            episodes: plan.eval_episodes,
            seed,
            success_top_n: top.success_rate,
            return_top_n: top.mean_return,
            cross_success: cross,
            twice_top_n: Some(twice_top_n),
        },
        stopped: Some(stopped),
    };
    write_done(root, &record)?;
    Ok(record)
}

/// Runs plan entry `index` of the sweep in `dir` (see the module docs).
pub fn run_entry(dir: &Path, index: usize, opts: &RunEntryOptions) -> Result<EntryOutcome> {
    let plan = Plan::load(dir)?;
    let entry = entry_at(&plan, index)?;
    let config = plan.entry_config(entry, &dir.join(PLAN_FILE))?;
    let root = plan.run_dir(dir, entry);
    let what = entry.describe();
    let state = run_state(&root)?;
    if root.join("config.yaml").is_file() {
        check_same_config(&root, &config, &what)?;
    }
    let resume = match state {
        RunState::Finished(record) => return Ok(EntryOutcome::AlreadyFinished(record)),
        RunState::Partial {
            step,
            checkpointed: true,
        } => Some(step),
        RunState::Partial { .. } | RunState::Missing => None,
    };
    let run = match resume {
        Some(step) => {
            eprintln!(
                "sweep: entry {what}: resuming {} from step {step} of {}",
                root.display(),
                plan.steps
            );
            RunDir::open(&root)?
        }
        None => {
            if root.is_dir() {
                clear_unstarted(&root)?;
            }
            eprintln!(
                "sweep: entry {what}: training {} steps into {}",
                plan.steps,
                root.display()
            );
            RunDir::create(&root)?
        }
    };
    let summary = train(
        &config,
        &run,
        &TrainOptions {
            resume: resume.is_some(),
            progress: opts.progress,
            announce: false,
            interrupt: opts.interrupt.clone(),
        },
    )?;
    if summary.interrupted {
        return Err(Error::Interrupted(format!(
            "entry {what} stopped at step {} with a checkpoint; `sweep run {} --index {index}` resumes it",
            summary.steps,
            dir.display()
        )));
    }
    let record = evaluate_and_finish(
        &plan,
        &config,
        &root,
        summary.steps,
        summary.updates,
        summary.wall_s,
        summary.stopped,
    )?;
    Ok(EntryOutcome::Finished {
        resumed_from: resume,
        record,
    })
}
