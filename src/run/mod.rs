//! The run folder a user can trust: resolved config, scenes, metrics,
//! checkpoints and plots, each written so a kill never leaves a torn file.
//!
//! ```text
//! runs/<task>-<timestamp>/
//!   config.yaml                 the resolved configuration
//!   mjcf/stage-<k>-n<NN>.xml    the scene of every stage trained on
//!   metrics.csv                 one row per update
//!   checkpoints/update-<u>.safetensors
//!   plots/training.png
//!   lock                        while a process trains here (see lock.rs)
//!   stopped.json                why the last session ended (see stop.rs)
//! ```

mod lock;
mod metrics;
mod plot;
mod resume;
mod stop;

pub use lock::{LockError, LockOwner, RunLock, LOCK_FILE};

/// File name of the best policy's checkpoint in `checkpoints/`.
pub const BEST_CHECKPOINT: &str = "best.safetensors";
pub use metrics::{read_metrics, truncate_metrics, MetricsRow, MetricsWriter};
pub(crate) use plot::{axis_label, draw_legend, palette, trailing_mean, write_png, TAB10};
pub use plot::{draw_training, PLOT_SIZE_PX};
pub use resume::{binomial_standard_error, load_newest_readable, BestPolicy, ResumeState};
pub use stop::{clear_stopped, read_stopped, success_streak, write_stopped, Stopped, STOPPED_FILE};

use crate::error::{Error, Result};
use crate::fsutil;
use std::path::{Path, PathBuf};

/// Paths inside one run folder.
#[derive(Debug, Clone)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// Creates a new run folder; refuses one that exists and is not empty,
    /// so a run never mixes with another's files.
    pub fn create(root: &Path) -> Result<RunDir> {
        if root.exists() {
            let empty = std::fs::read_dir(root)
                .map_err(|e| Error::io("read", root, e))?
                .next()
                .is_none();
            if !empty {
                return Err(Error::Usage(format!(
                    "--out {} already exists and is not empty (use --resume to continue a run)",
                    root.display()
                )));
            }
        }
        let dir = RunDir {
            root: root.to_path_buf(),
        };
        for d in [
            dir.root.clone(),
            dir.mjcf_dir(),
            dir.checkpoints_dir(),
            dir.plots_dir(),
        ] {
            fsutil::create_dir_all(&d)?;
        }
        Ok(dir)
    }

    /// Opens an existing run folder (it must hold `config.yaml`).
    pub fn open(root: &Path) -> Result<RunDir> {
        let dir = RunDir {
            root: root.to_path_buf(),
        };
        if !dir.config_path().is_file() {
            return Err(Error::Usage(format!(
                "{} is not a run folder (no config.yaml)",
                root.display()
            )));
        }
        Ok(dir)
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// `config.yaml`.
    pub fn config_path(&self) -> PathBuf {
        self.root.join("config.yaml")
    }
    /// `metrics.csv`.
    pub fn metrics_path(&self) -> PathBuf {
        self.root.join("metrics.csv")
    }
    /// `mjcf/`.
    pub fn mjcf_dir(&self) -> PathBuf {
        self.root.join("mjcf")
    }
    /// `checkpoints/`.
    pub fn checkpoints_dir(&self) -> PathBuf {
        self.root.join("checkpoints")
    }
    /// `plots/`.
    pub fn plots_dir(&self) -> PathBuf {
        self.root.join("plots")
    }
    /// The scene file of curriculum stage `stage` at `segments`.
    pub fn stage_mjcf_path(&self, stage: usize, segments: usize) -> PathBuf {
        self.mjcf_dir()
            .join(format!("stage-{stage}-n{segments:02}.xml"))
    }
    /// The checkpoint written after update `update`.
    pub fn checkpoint_path(&self, update: u64) -> PathBuf {
        self.checkpoints_dir()
            .join(format!("update-{update:06}.safetensors"))
    }

    /// The checkpoint of the policy the run hands over
    /// ([`BestPolicy`]): what `eval`, `export` and `compare` use unless a
    /// checkpoint is named. Not among [`RunDir::checkpoints`] (a resume
    /// continues from the newest, not from this).
    pub fn best_checkpoint_path(&self) -> PathBuf {
        self.checkpoints_dir().join(BEST_CHECKPOINT)
    }

    /// Checkpoints, oldest first.
    pub fn checkpoints(&self) -> Result<Vec<PathBuf>> {
        let dir = self.checkpoints_dir();
        if !dir.is_dir() {
            return Ok(Vec::new());
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| Error::io("read", &dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("update-") && n.ends_with(".safetensors"))
            })
            .collect();
        files.sort();
        Ok(files)
    }

    /// The newest checkpoint, if any.
    pub fn latest_checkpoint(&self) -> Result<Option<PathBuf>> {
        Ok(self.checkpoints()?.pop())
    }

    /// Deletes all but the newest `keep` checkpoints.
    pub fn prune_checkpoints(&self, keep: usize) -> Result<()> {
        let files = self.checkpoints()?;
        let n = files.len().saturating_sub(keep.max(1));
        for f in &files[..n] {
            std::fs::remove_file(f).map_err(|e| Error::io("remove", f, e))?;
        }
        Ok(())
    }
}
