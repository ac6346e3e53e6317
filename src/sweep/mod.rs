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
pub mod grid;
pub mod plan;
pub mod slurm;
pub mod state;

pub use arms::{arm, Arm, ARMS};
pub use grid::GridAxis;
pub use plan::{Plan, PlanEntry, PLAN_FILE};
pub use state::{run_state, write_done, DoneRecord, EntryEval, RunState, DONE_FILE};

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
