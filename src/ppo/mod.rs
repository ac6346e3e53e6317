//! PPO in candle (CPU), following CleanRL's `ppo_continuous_action.py`:
//! Gaussian actor-critic with orthogonal init, observation and reward
//! normalization, GAE, clipped surrogate with value clipping, Adam with
//! global grad-norm clipping, and exact-resume checkpoints (one
//! `.safetensors` file).
//!
//! Call [`init_threads`] at the start of `main` (see `threads.rs` for why).
//!
//! Acting uses the candle-nn layers of `policy.rs`; the update (`update.rs`)
//! works on one flat parameter vector θ (`layout.rs`) through two candle
//! custom ops with hand-written backward passes, the whole actor-critic
//! (`heads_op.rs`) and the PPO loss (`loss_op.rs`), each tested against the
//! plain candle op chain, then Adam in one pass over θ (`adam.rs`); with two
//! cores a minibatch's halves run on two threads. `bench-update`
//! (`bench.rs`) times it by phase.
//!
//! One iteration, in CleanRL's order (`obs` are raw env observations):
//! ```text
//! for step in 0..num_steps {
//!     let out = learner.act(&obs, false)?;             // normalizes inside
//!     let (next_obs, rewards, dones) = envs.step(&clip(out.actions));
//!     let mut r = learner.scale_rewards(&rewards, &dones);
//!     // time-limit cut: r[i] += gamma * learner.values(&final_obs_i)?[0]
//!     buffer.push(&out.norm_obs, &out.actions, &out.log_probs, &r,
//!                 &prev_dones, &out.values)?;
//!     learner.observe_obs(&next_obs);
//!     (obs, prev_dones) = (next_obs, dones);
//! }
//! buffer.compute_gae(&learner.values(&obs)?, &prev_dones, gamma, lambda)?;
//! let stats = learner.update(&buffer, (iteration - 1) as f64 / iterations as f64)?;
//! buffer.clear();
//! ```

mod adam;
mod bench;
mod buffer;
mod checkpoint;
mod config;
mod fused;
mod heads_op;
mod init;
mod kernels;
mod layout;
mod learner;
mod loss_op;
mod matmul;
mod normalize;
mod partner;
mod policy;
mod random;
mod snapshot;
mod tanh;
mod threads;
mod update;

pub use adam::{Adam, AdamConfig, AdamState};
pub use bench::{
    bench_update, synthetic_rollout, update_flops, UpdateBenchOptions, UpdateBenchReport,
    UpdateBenchVariant, UpdatePhases,
};
pub use buffer::RolloutBuffer;
pub use checkpoint::{read_info, CheckpointInfo, CheckpointMeta};
pub use config::PpoConfig;
pub use fused::{bias_add, bias_tanh};
pub use init::orthogonal;
pub use learner::{ActOutput, Learner, UpdateStats};
pub use normalize::{RewardScaler, RunningMeanStd};
pub use policy::{Mlp, Policy};
pub use random::ActionNoise;
pub use snapshot::ActorSnapshot;
pub use tanh::{exp_f32, fast_tanh, tanh_f32};
pub use threads::init_threads;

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
    /// The learner's private thread could not be started.
    #[error("cannot start the learner thread: {0}")]
    ThreadPool(String),
}
