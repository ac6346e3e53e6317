//! `sweep`: plan a sweep folder, run one entry (`run`), all of them on this
//! machine (`local`) or as a SLURM job array (`slurm`), and see where they
//! stand (`status`). The plan format and run-folder rules are in
//! [`crate::sweep`].

pub mod cli;
mod local;
mod run;
mod slurm;
mod status;

pub use local::{run_local, LocalOptions, LocalReport};
pub use run::{run_entry, EntryOutcome, RunEntryOptions};
pub use slurm::{write_sbatch, SlurmReport};
pub use status::{sweep_status, EntryStatus, StatusKind};

use crate::error::Result;
use crate::sweep::plan::PlanRequest;
use crate::sweep::{Plan, PLAN_FILE};
use std::path::{Path, PathBuf};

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
pub(crate) fn entry_at(plan: &Plan, index: usize) -> Result<&crate::sweep::PlanEntry> {
    plan.entries.get(index).ok_or_else(|| {
        crate::Error::Usage(format!(
            "--index {index}: the plan has {} entries (0..={})",
            plan.entries.len(),
            plan.entries.len().saturating_sub(1)
        ))
    })
}
