//! The crate's error type and how each kind maps to an exit code.

use crate::arm::ArmError;
use crate::config::ConfigError;
use crate::mujoco::MjError;
use std::path::PathBuf;
use thiserror::Error;

/// Anything a command can fail with.
#[derive(Debug, Error)]
pub enum Error {
    /// Bad arm description or segment count.
    #[error(transparent)]
    Arm(#[from] ArmError),
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// MuJoCo failed.
    #[error(transparent)]
    Mujoco(#[from] MjError),
    /// The learner failed (candle, checkpoint format).
    #[error(transparent)]
    Ppo(#[from] crate::ppo::PpoError),
    /// Writing or reading a recording failed.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// The run folder is in use by another process (or its lock is bad).
    #[error(transparent)]
    Lock(#[from] crate::run::LockError),
    /// A sweep's plan, run folder or SLURM command failed.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// A file or folder could not be read or written.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done ("write", "create folder", "read").
        action: &'static str,
        /// The path involved.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A command-line argument or input file is unusable.
    #[error("{0}")]
    Usage(String),
    /// The user interrupted the command (Ctrl-C); work was saved.
    #[error("interrupted; {0}")]
    Interrupted(String),
}

impl Error {
    /// Process exit code: 2 for bad input, 130 for an interrupt, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Arm(_)
            | Error::Config(_)
            | Error::Lock(_)
            | Error::Usage(_)
            | Error::Io { .. } => 2,
            Error::Sweep(e) => e.exit_code(),
            Error::Interrupted(_) => 130,
            Error::Mujoco(_) | Error::Ppo(_) | Error::Record(_) => 1,
        }
    }

    /// Wraps an I/O error with what was being done and the path.
    pub fn io(action: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            action,
            path: path.into(),
            source,
        }
    }
}

/// Result with the crate's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
