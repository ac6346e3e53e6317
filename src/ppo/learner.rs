//! The PPO learner: the agent of CleanRL's `ppo_continuous_action.py` with
//! its state (policy, Adam, normalizers, random generator), acting with the
//! Gaussian policy and the update of `update.rs`.

use super::acting::{sample_actions, ActOutput};
use super::buffer::RolloutBuffer;
use super::config::PpoConfig;
use super::error::PpoError;
use super::normalize::{RewardScaler, RunningMeanStd};
use super::ops::{init_threads, AdamConfig, AdamState, Engine, UpdatePhases};
use super::policy::Policy;
use super::random::{fill_standard_normal, rng_for, RUN_STREAM};
use super::update::{update, UpdateStats};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// PPO agent: policy, optimizer, normalizers and its random generator.
/// Not `Clone` (its update's engine holds buffers and a candle variable);
/// save and load a checkpoint to copy a learner.
#[derive(Debug)]
pub struct Learner {
    pub(crate) config: PpoConfig,
    pub(crate) policy: Policy,
    /// Adam and the update's machinery.
    pub(crate) engine: Engine,
    pub(crate) obs_rms: RunningMeanStd,
    pub(crate) reward_scaler: RewardScaler,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) seed: u64,
    /// Time per phase of every update so far.
    phases: UpdatePhases,
}

impl Learner {
    /// A fresh learner; weights and all later sampling follow from `seed`.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        config: &PpoConfig,
        seed: u64,
    ) -> Result<Learner, PpoError> {
        config.validate()?;
        for (what, n) in [("obs_dim", obs_dim), ("act_dim", act_dim)] {
            if n == 0 || n > 1 << 20 {
                return Err(PpoError::OutOfRange(crate::value_error::OutOfRange::new(
                    what,
                    n.to_string(),
                    "1..=1048576",
                )));
            }
        }
        init_threads();
        let policy = Policy::new(obs_dim, act_dim, config, seed);
        let adam = AdamConfig {
            learning_rate: config.learning_rate,
            eps: config.adam_eps,
            max_grad_norm: Some(config.max_grad_norm),
        };
        let engine = Engine::new(policy.layout().clone(), adam, default_update_threads())?;
        Ok(Learner {
            config: config.clone(),
            engine,
            obs_rms: RunningMeanStd::new(obs_dim),
            reward_scaler: RewardScaler::new(config.gamma, config.reward_clip),
            rng: rng_for(seed, RUN_STREAM),
            seed,
            phases: UpdatePhases::default(),
            policy,
        })
    }

    /// The hyper-parameters in use.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.policy.obs_dim()
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.policy.act_dim()
    }

    /// The networks (e.g. to export or inspect weights).
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// Observation statistics.
    pub fn obs_rms(&self) -> &RunningMeanStd {
        &self.obs_rms
    }

    /// Reward scaler state.
    pub fn reward_scaler(&self) -> &RewardScaler {
        &self.reward_scaler
    }

    /// Adam state.
    pub fn adam(&self) -> &AdamState {
        self.engine.adam()
    }

    /// Time per phase of all updates since this learner was made (for
    /// `bench-update`; differences between two calls time the updates
    /// between them).
    pub fn update_phases(&self) -> &UpdatePhases {
        &self.phases
    }

    /// Threads the update uses: 2 (a data-parallel minibatch, see
    /// `ops/engine.rs`) where the machine has two cores, else 1.
    pub fn update_threads(&self) -> usize {
        self.engine.threads()
    }

    /// Sets the update's threads (1 or 2); the result is the same to
    /// round-off either way (not bit for bit: the halves' gradients are
    /// summed in another order).
    pub fn set_update_threads(&mut self, threads: usize) -> Result<(), PpoError> {
        if !(1..=2).contains(&threads) {
            return Err(PpoError::OutOfRange(crate::value_error::OutOfRange::new(
                "update threads",
                threads.to_string(),
                "1 or 2",
            )));
        }
        self.engine.set_threads(threads);
        Ok(())
    }

    /// Rows in `xs` of width `dim`, or a length error.
    fn rows(xs: &[f32], dim: usize, what: &'static str) -> Result<usize, PpoError> {
        if xs.is_empty() || !xs.len().is_multiple_of(dim) {
            return Err(PpoError::Length {
                what,
                expected: dim * (xs.len() / dim).max(1),
                got: xs.len(),
            });
        }
        Ok(xs.len() / dim)
    }

    /// Raw observations as the networks see them.
    pub fn normalize_obs(&self, obs: &[f32]) -> Vec<f32> {
        if self.config.norm_obs {
            self.obs_rms.normalize(obs, self.config.obs_clip)
        } else {
            obs.to_vec()
        }
    }

    /// Updates the observation statistics with one step of RAW observations
    /// (`[n * obs_dim]`); call once per env step, as gym's
    /// `NormalizeObservation` does, including for reset observations.
    pub fn observe_obs(&mut self, obs: &[f32]) {
        if self.config.norm_obs {
            self.obs_rms.update(obs);
        }
    }

    /// Scales one step's rewards (one per env) by the running std of the
    /// discounted return and clips them; `dones[i]`: THIS step ended env
    /// i's episode. Identity when `norm_reward` is off.
    pub fn scale_rewards(&mut self, rewards: &[f32], dones: &[bool]) -> Vec<f32> {
        if self.config.norm_reward {
            self.reward_scaler.scale(rewards, dones)
        } else {
            rewards.to_vec()
        }
    }

    /// Acts on RAW observations `[n * obs_dim]` (normalized inside with the
    /// current statistics, which this does not update). `deterministic`
    /// returns the mean action; otherwise actions are sampled with the
    /// learner's own seeded generator.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Result<ActOutput, PpoError> {
        let n = Self::rows(obs, self.obs_dim(), "obs")?;
        let ad = self.act_dim();
        let norm_obs = self.normalize_obs(obs);
        let heads = self.policy.heads(&norm_obs, n);
        let log_std = self.policy.log_std_values();
        let rng = if deterministic {
            None
        } else {
            Some(&mut self.rng)
        };
        let noise = rng.map(|rng| {
            let mut noise = vec![0.0f64; n * ad];
            fill_standard_normal(rng, &mut noise);
            noise
        });
        let (actions, log_probs) = sample_actions(&heads.mean, &log_std, noise.as_deref());
        Ok(ActOutput {
            actions,
            log_probs,
            values: heads.value,
            norm_obs,
        })
    }

    /// Restarts the action-sampling generator from `seed` (evaluation with
    /// sampled actions; training keeps the generator of its own seed).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = rng_for(seed, RUN_STREAM);
    }

    /// Critic values of RAW observations `[n * obs_dim]`, e.g. to bootstrap
    /// episodes cut by a time limit or the rollout's last observations.
    pub fn values(&self, obs: &[f32]) -> Result<Vec<f32>, PpoError> {
        let n = Self::rows(obs, self.obs_dim(), "obs")?;
        let norm_obs = self.normalize_obs(obs);
        Ok(self.policy.heads(&norm_obs, n).value)
    }

    /// One PPO update on a full buffer with advantages computed.
    /// `progress` is the fraction of training done before this update, in
    /// [0, 1]; with `anneal_lr` the step size is `(1 - progress) * lr`.
    pub fn update(
        &mut self,
        buffer: &RolloutBuffer,
        progress: f64,
    ) -> Result<UpdateStats, PpoError> {
        let start = Instant::now();
        if buffer.obs_dim() != self.obs_dim() || buffer.act_dim() != self.act_dim() {
            return Err(PpoError::BufferShape {
                buffer: (buffer.obs_dim(), buffer.act_dim()),
                learner: (self.obs_dim(), self.act_dim()),
            });
        }
        if !buffer.has_advantages() {
            return Err(PpoError::NoAdvantages);
        }
        let lr = if self.config.anneal_lr {
            (1.0 - progress.clamp(0.0, 1.0)) * self.config.learning_rate
        } else {
            self.config.learning_rate
        };
        let mut stats = update(
            &mut self.engine,
            &mut self.policy,
            &self.config,
            &mut self.rng,
            &mut self.phases,
            buffer,
            lr,
        )?;
        stats.learner_time_s = start.elapsed().as_secs_f64();
        Ok(stats)
    }
}

/// Threads of a new learner's update: two on a machine with two or more
/// cores (the rollout workers are idle while it runs).
fn default_update_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if cores < 2 {
        1
    } else {
        2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn act_is_seeded_and_checks_lengths() -> Result<(), PpoError> {
        let config = PpoConfig {
            actor_hidden: vec![8],
            critic_hidden: vec![8],
            ..PpoConfig::default()
        };
        let mut a = Learner::new(3, 2, &config, 9)?;
        let mut b = Learner::new(3, 2, &config, 9)?;
        let obs = [0.1, -0.2, 0.3, 1.0, 2.0, 3.0];
        let (x, y) = (a.act(&obs, false)?, b.act(&obs, false)?);
        assert_eq!(x, y);
        assert_eq!(x.actions.len(), 4);
        assert_eq!(x.values.len(), 2);
        // Sampling advances the generator; the mean action does not change.
        assert_ne!(a.act(&obs, false)?.actions, x.actions);
        assert_eq!(a.act(&obs, true)?.actions, b.act(&obs, true)?.actions);
        assert_eq!(a.values(&obs)?, x.values);
        assert!(matches!(
            a.act(&obs[..5], false),
            Err(PpoError::Length { .. })
        ));
        Ok(())
    }
}
