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
    /// Evaluate the deterministic policy at the top N (and at the current
    /// N) on the run's fixed evaluation episodes every this many env steps,
    /// and at the end; 0 = never. The yardstick shared by every arm of a
    /// comparison; its wall time is excluded from `wall_s`.
    #[serde(default)]
    pub eval_every_steps: u64,
    /// Episodes of each evaluation (count).
    #[serde(default = "default_eval_episodes")]
    pub eval_episodes: usize,
    /// Seed of the evaluation episodes: the same in every arm and at every
    /// evaluation, disjoint from the training episodes.
    #[serde(default = "default_eval_seed")]
    pub eval_seed: u64,
    /// The top N to evaluate at (segments per actuator); null = the
    /// curriculum's last stage, whether or not the curriculum is on.
    #[serde(default)]
    pub eval_segments: Option<usize>,
}

fn default_eval_episodes() -> usize {
    50
}

fn default_eval_seed() -> u64 {
    777_001
}

impl TrainConfig {
    /// Checks the evaluation fields: `(field, value, allowed)` on failure.
    pub fn validate_eval(&self) -> Result<(), (String, String, String)> {
        if !(1..=100_000).contains(&self.eval_episodes) {
            return Err((
                "train.eval_episodes".into(),
                self.eval_episodes.to_string(),
                "1..=100000".into(),
            ));
        }
        if let Some(n) = self.eval_segments {
            if !(1..=crate::arm::MAX_SEGMENTS).contains(&n) {
                return Err((
                    "train.eval_segments".into(),
                    n.to_string(),
                    format!("1..={} or null", crate::arm::MAX_SEGMENTS),
                ));
            }
        }
        Ok(())
    }
}
