//! Sweeps: a folder with a plan (`plan.yaml`, every run's arm, seed, config
//! overrides and run folder), run anywhere the same way — one entry at a
//! time (`sweep run`), several at once on this machine (`sweep local`) or as
//! a SLURM job array (`sweep slurm`).
//!
//! ```text
//! DIR/
//!   plan.yaml          the plan (written by `sweep plan`, may grow later)
//!   <run>/             one ordinary `train` run folder per entry, plus
//!     done.json        written atomically after the final checkpoint and the
//!                      evaluation: the one rule for "finished"
//!   sweep.sbatch       the array job (`sweep slurm`)
//!   slurm-jobs         ids of the jobs submitted for this sweep
//!   logs/              one log per entry (`sweep local`, SLURM tasks)
//! ```

pub mod arms;
mod entry;
pub mod grid;
mod local;
pub mod plan;
mod sbatch;
mod seeds;
pub mod slurm;
pub mod state;
mod status;

pub use arms::{arm, Arm, ARMS};
pub use entry::{run_entry, EntryOutcome, RunEntryOptions};
pub use grid::GridAxis;
pub use local::{run_local, LocalOptions, LocalReport};
pub use plan::{Plan, PlanEntry, PlanRequest, PLAN_FILE};
pub use sbatch::{write_sbatch, SlurmReport};
pub use seeds::{parse_seeds, Seeds, MAX_SEEDS};
pub use state::{
    run_state, twice_top_segments, write_done, DoneRecord, EntryEval, RunState, CROSS_SEGMENTS,
    DONE_FILE,
};
pub use status::{sweep_status, EntryStatus, StatusKind};

use crate::error::Result;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What a sweep can fail with (besides training itself).
#[derive(Debug, Error)]
pub enum SweepError {
    /// `plan.yaml` is unusable; names the entry when one is at fault.
    #[error("{}{}: {message}", path.display(), entry.as_ref().map(|e| format!(" entry {e}")).unwrap_or_default())]
    Plan {
        /// The plan file.
        path: std::path::PathBuf,
        /// The entry at fault ("3 (constant, seed 1)"), if one is.
        entry: Option<String>,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// A run folder holds something else than its plan entry asks for.
    #[error("plan entry {entry}: {message}")]
    RunConflict {
        /// The entry ("3 (constant, seed 1)").
        entry: String,
        /// What differs and what to do.
        message: String,
    },
    /// A SLURM command failed or is missing.
    #[error("{command}: {message}")]
    Slurm {
        /// The command ("sbatch").
        command: String,
        /// Its error output or why it could not run.
        message: String,
    },
    /// A child `sweep run` of `sweep local` failed.
    #[error("{failed} of {total} runs failed (logs: {})", logs.display())]
    Local {
        /// Failed entries.
        failed: usize,
        /// Entries run.
        total: usize,
        /// The logs folder.
        logs: std::path::PathBuf,
    },
}

impl SweepError {
    /// Exit code: 2 for a bad plan or a conflicting run folder, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            SweepError::Plan { .. } | SweepError::RunConflict { .. } => 2,
            SweepError::Slurm { .. } | SweepError::Local { .. } => 1,
        }
    }
}

/// What `sweep plan` wrote.
#[derive(Debug, Clone)]
pub struct PlanReport {
    /// `DIR/plan.yaml`.
    pub path: PathBuf,
    /// Entries in the plan.
    pub entries: usize,
    /// Entries this call added (all of them for a new plan).
    pub added: usize,
}

/// Writes `dir/plan.yaml` for `request`, or adds the entries it lacks to the
/// plan already there (existing entries keep their index and run folder).
/// Writes nothing else, and nothing at all when the request is invalid.
pub fn plan_sweep(request: &PlanRequest, dir: &Path) -> Result<PlanReport> {
    let path = dir.join(PLAN_FILE);
    let new = Plan::build(request, &path)?;
    let (plan, added) = if path.exists() {
        let mut old = Plan::load(dir)?;
        let added = old.extend(new, &path)?;
        (old, added)
    } else {
        let n = new.entries.len();
        (new, n)
    };
    if added > 0 || !path.exists() {
        plan.save(dir)?;
    }
    Ok(PlanReport {
        path,
        entries: plan.entries.len(),
        added,
    })
}

/// The plan entry `index` of the sweep in `dir`, or a usage error naming
/// the range.
pub(crate) fn entry_at(plan: &Plan, index: usize) -> Result<&PlanEntry> {
    plan.entries.get(index).ok_or_else(|| {
        crate::Error::Usage(format!(
            "--index {index}: the plan has {} entries (0..={})",
            plan.entries.len(),
            plan.entries.len().saturating_sub(1)
        ))
    })
}
