//! The crate's error type and how each kind maps to an exit code.

use crate::arm::ArmError;
use crate::config::ConfigError;
use crate::mujoco::MjError;
use std::path::PathBuf;
use thiserror::Error;

/// `Error::Io` actions that write results: their failure is the work's
/// (a full disk), not the user's input.
const WRITE_ACTIONS: [&str; 3] = ["write", "remove", "open"];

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
    /// A file the user handed in (a recording, a checkpoint) is unreadable
    /// or not of its kind; the inner error names the file.
    #[error(transparent)]
    Input(Box<Error>),
    /// A command-line argument or input file is unusable.
    #[error("{0}")]
    Usage(String),
    /// The user interrupted the command (Ctrl-C); work was saved.
    #[error("interrupted; {0}")]
    Interrupted(String),
    /// A broken invariant of the program itself (a worker thread that
    /// panicked): a bug to report, not bad input.
    #[error("internal error: {0}")]
    Internal(String),
}

impl Error {
    /// Process exit code, one rule: 2 when what the user gave is wrong (an
    /// argument, a config, an input file that is missing, unreadable or of
    /// the wrong format, an output folder that cannot be made, a run folder
    /// in use); 1 when the work itself failed (MuJoCo, candle, writing
    /// results); 130 for an interrupt.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Arm(_)
            | Error::Config(_)
            | Error::Lock(_)
            | Error::Input(_)
            | Error::Usage(_) => 2,
            Error::Io { action, .. } if WRITE_ACTIONS.contains(action) => 1,
            Error::Io { .. } => 2,
            // An episode the recording does not have (`render --episode`).
            Error::Record(crate::record::RecordError::InvalidRender(_)) => 2,
            Error::Sweep(e) => e.exit_code(),
            Error::Interrupted(_) => 130,
            Error::Mujoco(_) | Error::Ppo(_) | Error::Record(_) | Error::Internal(_) => 1,
        }
    }

    /// Marks `e`, raised while reading a file the user handed in, as bad
    /// input (exit 2) rather than an internal failure.
    pub fn input(e: impl Into<Error>) -> Error {
        match e.into() {
            e @ Error::Input(_) => e,
            e => Error::Input(Box::new(e)),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reading_what_the_user_gave_is_bad_input_a_failed_write_is_the_works() {
        let os = || std::io::Error::other("disk full");
        assert_eq!(Error::io("read", "x", os()).exit_code(), 2);
        assert_eq!(Error::io("create folder", "x", os()).exit_code(), 2);
        assert_eq!(Error::io("write", "x", os()).exit_code(), 1);
        let bad_file = crate::ppo::PpoError::Checkpoint {
            path: "x.yaml".into(),
            message: "not a safetensors file".into(),
        };
        assert_eq!(Error::from(bad_file).exit_code(), 1, "inside a run");
        let bad_file = crate::ppo::PpoError::Checkpoint {
            path: "x.yaml".into(),
            message: "not a safetensors file".into(),
        };
        let input = Error::input(Error::input(bad_file));
        assert_eq!(input.exit_code(), 2);
        assert!(matches!(&input, Error::Input(inner) if matches!(**inner, Error::Ppo(_))));
        assert!(input.to_string().contains("x.yaml"));
    }
}
