//! The `train:` section of a run configuration.

use serde::{Deserialize, Serialize};

/// How long to train and how the run folder is kept up to date.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Environment steps to train for, over all envs (`--steps`).
    pub total_steps: u64,
    /// Segments per actuator when training at one fidelity (`--segments`);
    /// used when the curriculum is off.
    pub segments: usize,
    /// Worker threads stepping the envs (`--threads`); the learner runs on
    /// one thread of its own between rollouts.
    pub env_threads: usize,
    /// Seed of the policy init, action noise and episode sampling (`--seed`).
    pub seed: u64,
    /// Write a checkpoint every this many updates (and always at the end
    /// and on Ctrl-C).
    pub checkpoint_every_updates: u64,
    /// Checkpoints kept in the run folder (older ones are deleted).
    pub keep_checkpoints: usize,
    /// Redraw `plots/training.png` every this many updates.
    pub plot_every_updates: u64,
}
