//! Where a plan entry's run folder stands, read from the folder alone.
//!
//! The one rule for "finished": the folder holds `done.json`, which
//! `sweep run` writes atomically after the final checkpoint and the
//! evaluation. A folder with checkpoints but no `done.json` is an
//! interrupted run that `sweep run` resumes from its newest checkpoint.

use crate::error::{Error, Result};
use crate::fsutil;
use crate::ppo::read_info;
use crate::run::{RunDir, Stopped};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Segment counts every finished entry is evaluated at (`done.json`'s
/// cross-fidelity success, `compare`'s matrix).
pub const CROSS_SEGMENTS: [usize; 5] = [2, 5, 10, 15, 20];

/// The marker of a finished run.
pub const DONE_FILE: &str = "done.json";

/// The evaluation of a finished run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EntryEval {
    /// The N every arm is judged at (the curriculum's top stage).
    pub top_n: usize,
    /// Episodes at the top N.
    pub episodes: usize,
    /// Seed of the evaluation episodes.
    pub seed: u64,
    /// Deterministic success at the top N (0..1).
    pub success_top_n: f64,
    /// Mean return at the top N.
    pub return_top_n: f64,
    /// Success at each N of the cross-fidelity matrix: (N, success).
    pub cross_success: Vec<(usize, f64)>,
    /// The robustness check: (N, success) at twice the top N (at most 20,
    /// the finest committed scene), over as many episodes as the top N's.
    /// None in a `done.json` from before it.
    #[serde(default)]
    pub twice_top_n: Option<(usize, f64)>,
}

/// Twice the top N, at most 20: where a policy is checked to hold beyond
/// the arm it was judged on (pushing 10 -> 20, reaching 15 -> 20).
pub fn twice_top_segments(top: usize) -> usize {
    (2 * top).min(20)
}

/// What `done.json` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DoneRecord {
    /// Env steps trained.
    pub steps: u64,
    /// Updates.
    pub updates: u64,
    /// Wall time of the training, resumes included, s.
    pub wall_s: f64,
    /// The evaluation after training.
    pub eval: EntryEval,
    /// Why training ended (the budget, or `train.until_success`); None in
    /// a `done.json` from before it.
    #[serde(default)]
    pub stopped: Option<Stopped>,
}

/// Where a run folder stands.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    /// No run folder (or an empty one).
    Missing,
    /// Started, not finished.
    Partial {
        /// Env steps of the newest readable checkpoint (0 without one).
        step: u64,
        /// Whether the folder holds any checkpoint file: then `sweep run`
        /// resumes (training skips a damaged newest one); without one it
        /// starts the run afresh.
        checkpointed: bool,
    },
    /// Finished.
    Finished(DoneRecord),
}

/// Reads the state of the run folder `root`.
pub fn run_state(root: &Path) -> Result<RunState> {
    let done = root.join(DONE_FILE);
    if done.is_file() {
        let text = std::fs::read_to_string(&done).map_err(|e| Error::io("read", &done, e))?;
        let record = serde_json::from_str(&text).map_err(|e| {
            Error::Usage(format!(
                "{} is unreadable ({e}); remove it to rerun the evaluation",
                done.display()
            ))
        })?;
        return Ok(RunState::Finished(record));
    }
    if !root.join("config.yaml").is_file() {
        return Ok(RunState::Missing);
    }
    let run = RunDir::open(root)?;
    let checkpoints = run.checkpoints()?;
    let step = checkpoints
        .iter()
        .rev()
        .find_map(|p| read_info(p).ok())
        .map_or(0, |info| info.meta.step);
    Ok(RunState::Partial {
        step,
        checkpointed: !checkpoints.is_empty(),
    })
}

/// Writes `done.json` atomically: from now on the run counts as finished.
pub fn write_done(root: &Path, record: &DoneRecord) -> Result<()> {
    let text = serde_json::to_string_pretty(record).map_err(|e| Error::Usage(e.to_string()))?;
    fsutil::write_atomic(&root.join(DONE_FILE), text.as_bytes())
}
