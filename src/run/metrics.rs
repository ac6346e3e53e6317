//! `metrics.csv`: one row per PPO update, appended and flushed as training
//! goes, re-read on resume.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// One update's figures. Episode figures are over the episodes that ended
/// during the update's rollout (NaN when none did).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MetricsRow {
    /// Environment steps so far (all envs).
    pub step: u64,
    /// Wall time since the run started (resumes included), s.
    pub wall_s: f64,
    /// Curriculum stage index (0 without a curriculum).
    pub stage: usize,
    /// Segments per actuator of the arm trained on.
    pub segments: usize,
    /// Episodes that ended in this rollout.
    pub episodes: usize,
    /// Mean SoMoGym return of those episodes.
    pub mean_return: f64,
    /// Fraction of them whose last step met the success rule.
    pub success_rate: f64,
    /// Mean task distance at their last step, cm.
    pub mean_final_distance_cm: f64,
    /// PPO clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss.
    pub value_loss: f64,
    /// Policy entropy, nats.
    pub entropy: f64,
    /// Approximate KL between old and new policy, nats.
    pub approx_kl: f64,
    /// Fraction of samples whose ratio was clipped.
    pub clip_frac: f64,
    /// Explained variance of the value function.
    pub explained_variance: f64,
    /// Adam step size used.
    pub learning_rate: f64,
    /// Environment steps per second over this update (rollout + learning).
    pub steps_per_s: f64,
    /// Seconds spent collecting the rollout.
    pub rollout_s: f64,
    /// Seconds spent in the PPO update.
    pub learner_s: f64,
    /// Diverged episodes so far.
    pub divergences: u64,
    /// Success (0..1) of the deterministic policy at the top N on the run's
    /// fixed evaluation episodes (`train.eval_*`); NaN when this update did
    /// not evaluate. The yardstick every arm of a comparison shares.
    #[serde(default = "nan")]
    pub eval_top_success: f64,
    /// Mean return of the same evaluation; NaN when none ran.
    #[serde(default = "nan")]
    pub eval_top_return: f64,
    /// Success on the same episodes at the current stage's N (equal to the
    /// top-N figure at the top N); NaN when none ran.
    #[serde(default = "nan")]
    pub eval_current_success: f64,
    /// Wall time of all evaluations so far, s; excluded from `wall_s`.
    #[serde(default)]
    pub eval_wall_s: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// Appends rows to a CSV file, flushing each one so a kill loses nothing.
pub struct MetricsWriter {
    path: PathBuf,
    file: std::fs::File,
}

impl MetricsWriter {
    /// Opens `path` for appending; writes the header when the file is new.
    pub fn open(path: &Path) -> Result<MetricsWriter> {
        let existed = path.exists()
            && std::fs::metadata(path)
                .map(|m| m.len() > 0)
                .unwrap_or(false);
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| Error::io("open", path, e))?;
        if !existed {
            let mut w = csv_writer(Vec::new(), true);
            // An empty header-only row: serialize a dummy to get the header.
            w.serialize(MetricsRow::blank())
                .map_err(|e| Error::Usage(e.to_string()))?;
            let bytes = w.into_inner().map_err(|e| Error::Usage(e.to_string()))?;
            let header = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
            file.write_all(header)
                .and_then(|_| file.write_all(b"\n"))
                .map_err(|e| Error::io("write", path, e))?;
        }
        Ok(MetricsWriter {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Appends one row and flushes it to disk.
    pub fn append(&mut self, row: &MetricsRow) -> Result<()> {
        let mut w = csv_writer(Vec::new(), false);
        w.serialize(row).map_err(|e| Error::Usage(e.to_string()))?;
        let bytes = w.into_inner().map_err(|e| Error::Usage(e.to_string()))?;
        self.file
            .write_all(&bytes)
            .and_then(|_| self.file.flush())
            .map_err(|e| Error::io("write", &self.path, e))
    }
}

fn csv_writer<W: Write>(w: W, header: bool) -> csv::Writer<W> {
    csv::WriterBuilder::new().has_headers(header).from_writer(w)
}

impl MetricsRow {
    /// A row of zeros (the header probe; tests build rows from it).
    pub fn blank() -> MetricsRow {
        MetricsRow {
            step: 0,
            wall_s: 0.0,
            stage: 0,
            segments: 0,
            episodes: 0,
            mean_return: 0.0,
            success_rate: 0.0,
            mean_final_distance_cm: 0.0,
            policy_loss: 0.0,
            value_loss: 0.0,
            entropy: 0.0,
            approx_kl: 0.0,
            clip_frac: 0.0,
            explained_variance: 0.0,
            learning_rate: 0.0,
            steps_per_s: 0.0,
            rollout_s: 0.0,
            learner_s: 0.0,
            divergences: 0,
            eval_top_success: 0.0,
            eval_top_return: 0.0,
            eval_current_success: 0.0,
            eval_wall_s: 0.0,
        }
    }
}

/// Reads every row of a metrics file.
pub fn read_metrics(path: &Path) -> Result<Vec<MetricsRow>> {
    let mut r = csv::Reader::from_path(path)
        .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
    r.deserialize()
        .collect::<std::result::Result<Vec<MetricsRow>, _>>()
        .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))
}

/// Keeps the rows up to `step` (the checkpoint resumed from) and rewrites
/// the file atomically, so a resumed run continues without a gap or repeat.
pub fn truncate_metrics(path: &Path, step: u64) -> Result<Vec<MetricsRow>> {
    let rows: Vec<MetricsRow> = if path.exists() {
        read_metrics(path)?
            .into_iter()
            .filter(|r| r.step <= step)
            .collect()
    } else {
        Vec::new()
    };
    let mut w = csv_writer(Vec::new(), true);
    for row in &rows {
        w.serialize(row).map_err(|e| Error::Usage(e.to_string()))?;
    }
    let mut bytes = w.into_inner().map_err(|e| Error::Usage(e.to_string()))?;
    if rows.is_empty() {
        bytes.clear();
    }
    crate::fsutil::write_atomic(path, &bytes)?;
    Ok(rows)
}
