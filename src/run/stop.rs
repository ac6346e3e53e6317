//! Why a training session ended, kept in the run folder as `stopped.json`
//! (and in a sweep's `done.json`), so a run that stopped early on
//! `train.until_success` can be told from one that spent its budget.

use crate::error::{Error, Result};
use crate::fsutil;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the stop record in the run folder.
pub const STOPPED_FILE: &str = "stopped.json";

/// Why training ended, with the step it ended at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "lowercase")]
pub enum Stopped {
    /// The stop rule fired: `evaluations` consecutive top-N evaluations
    /// scored at least `threshold` (`train.until_success`).
    Until {
        /// Env steps trained when it fired.
        step: u64,
        /// Top-N success of the evaluation that completed the streak (0..1).
        success: f64,
        /// The streak: consecutive evaluations at `threshold` or above.
        evaluations: usize,
        /// `train.until_success` in force.
        threshold: f64,
    },
    /// The step budget (`train.total_steps`) was spent.
    Budget {
        /// Env steps trained.
        step: u64,
    },
    /// Ctrl-C (or SIGTERM) stopped the session after a checkpoint;
    /// `train --resume` continues it.
    Interrupted {
        /// Env steps trained.
        step: u64,
    },
}

impl Stopped {
    /// The reason as `stopped.json` spells it.
    pub fn reason(&self) -> &'static str {
        match self {
            Stopped::Until { .. } => "until",
            Stopped::Budget { .. } => "budget",
            Stopped::Interrupted { .. } => "interrupted",
        }
    }

    /// Env steps trained when it stopped.
    pub fn step(&self) -> u64 {
        match *self {
            Stopped::Until { step, .. }
            | Stopped::Budget { step }
            | Stopped::Interrupted { step } => step,
        }
    }

    /// One phrase for the summary line.
    pub fn describe(&self) -> String {
        match *self {
            Stopped::Until {
                step,
                success,
                evaluations,
                threshold,
            } => format!(
                "stopped at step {step}: top-N success >= {:.0}% at {evaluations} evaluations in a row (last {:.0}%)",
                100.0 * threshold,
                100.0 * success
            ),
            Stopped::Budget { step } => format!("stopped at step {step}: the step budget is spent"),
            Stopped::Interrupted { step } => format!("stopped at step {step}: interrupted"),
        }
    }
}

/// Writes `root/stopped.json` atomically.
pub fn write_stopped(root: &Path, stopped: &Stopped) -> Result<()> {
    let text = serde_json::to_string_pretty(stopped).map_err(|e| Error::Internal(e.to_string()))?;
    fsutil::write_atomic(&root.join(STOPPED_FILE), text.as_bytes())
}

/// Reads `root/stopped.json`; None when the folder has none (a run still
/// training, killed, or from before the file existed).
pub fn read_stopped(root: &Path) -> Result<Option<Stopped>> {
    let path = root.join(STOPPED_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io("read", &path, e))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| Error::Usage(format!("{} is unreadable: {e}", path.display())))
}

/// Removes a stale `root/stopped.json` when a session starts: it spoke of
/// the session before.
pub fn clear_stopped(root: &Path) -> Result<()> {
    let path = root.join(STOPPED_FILE);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::io("remove", &path, e)),
    }
}

/// How many of the latest top-N evaluations in `evals` (oldest first)
/// scored at least `threshold` in a row: the streak the stop rule counts.
pub fn success_streak(evals: impl DoubleEndedIterator<Item = f64>, threshold: f64) -> usize {
    evals.rev().take_while(|&s| s >= threshold).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_streak_counts_only_the_latest_run_of_evaluations() {
        let evals = [0.95, 0.2, 0.9, 0.92, 0.97];
        assert_eq!(success_streak(evals.iter().copied(), 0.9), 3);
        assert_eq!(success_streak(evals.iter().copied(), 0.93), 1);
        assert_eq!(success_streak(evals.iter().copied(), 0.98), 0);
        assert_eq!(success_streak(std::iter::empty(), 0.5), 0);
    }

    #[test]
    fn the_record_reads_back_with_its_reason() {
        let dir = tempfile::tempdir().unwrap();
        let s = Stopped::Until {
            step: 4096,
            success: 0.5,
            evaluations: 2,
            threshold: 0.4,
        };
        write_stopped(dir.path(), &s).unwrap();
        let text = std::fs::read_to_string(dir.path().join(STOPPED_FILE)).unwrap();
        assert!(text.contains("\"reason\": \"until\""), "{text}");
        assert_eq!(read_stopped(dir.path()).unwrap(), Some(s));
        clear_stopped(dir.path()).unwrap();
        assert_eq!(read_stopped(dir.path()).unwrap(), None);
        clear_stopped(dir.path()).unwrap();
    }
}
