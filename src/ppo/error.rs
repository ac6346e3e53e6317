//! What can go wrong in the learner: bad configs and input sizes, candle,
//! checkpoint files.

use std::path::PathBuf;
use thiserror::Error;

/// Failures of the learner (bad config, wrong input sizes, candle errors,
/// checkpoint files).
#[derive(Debug, Error)]
pub enum PpoError {
    /// An error inside candle.
    #[error("candle: {0}")]
    Candle(#[from] candle_core::Error),
    /// A hyper-parameter or dimension is out of its allowed range.
    #[error(transparent)]
    OutOfRange(#[from] crate::value_error::OutOfRange),
    /// An input slice has the wrong number of values.
    #[error("{what} has {got} values, expected {expected}")]
    Length {
        /// Which argument.
        what: &'static str,
        /// Values expected (for row inputs: a multiple of the row width).
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// `push` on a full rollout buffer.
    #[error("rollout buffer is full ({num_steps} steps); clear it after the update")]
    BufferFull {
        /// Its capacity in steps.
        num_steps: usize,
    },
    /// GAE asked for before the rollout is complete.
    #[error("rollout buffer holds {len} of {num_steps} steps; GAE needs a full rollout")]
    BufferNotFull {
        /// Steps stored.
        len: usize,
        /// Steps needed.
        num_steps: usize,
    },
    /// `update` on a buffer without advantages.
    #[error("rollout buffer has no advantages; call compute_gae before update")]
    NoAdvantages,
    /// The buffer was made for other observation/action sizes.
    #[error("rollout buffer has (obs_dim, act_dim) {buffer:?} but the learner {learner:?}")]
    BufferShape {
        /// The buffer's (obs_dim, act_dim).
        buffer: (usize, usize),
        /// The learner's (obs_dim, act_dim).
        learner: (usize, usize),
    },
    /// A checkpoint file could not be read or written.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done ("write", "read", ...).
        action: &'static str,
        /// The path involved.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A checkpoint file is malformed or incomplete.
    #[error("checkpoint {}: {message}", path.display())]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A checkpoint was made for another network shape.
    #[error("checkpoint {} has {what} = {file}, but {expected} is required", path.display())]
    CheckpointMismatch {
        /// The file.
        path: PathBuf,
        /// Which quantity (`obs_dim`, `ppo.actor_hidden`, ...).
        what: &'static str,
        /// Its value in the file.
        file: String,
        /// The value the caller's config or environment requires.
        expected: String,
    },
}
