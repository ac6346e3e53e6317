//! The PPO learner: acting with the Gaussian policy and the clipped-surrogate
//! update of CleanRL's `ppo_continuous_action.py`.

use super::adam::AdamState;
use super::bench::UpdatePhases;
use super::buffer::RolloutBuffer;
use super::config::PpoConfig;
use super::layout::ParamLayout;
use super::loss_op::HALF_LN_2PI;
use super::normalize::{RewardScaler, RunningMeanStd};
use super::policy::Policy;
use super::random::{fill_standard_normal, rng_for, RUN_STREAM};
use super::threads::{init_threads, run_single};
use super::update::UpdateEngine;
use super::PpoError;
use candle_core::{Device, Tensor};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// What the policy did for one batch of observations.
#[derive(Debug, Clone, PartialEq)]
pub struct ActOutput {
    /// Sampled actions (not clipped to the action bounds), `[n * act_dim]`.
    pub actions: Vec<f32>,
    /// Log-probability of each row of `actions`, `[n]`.
    pub log_probs: Vec<f32>,
    /// Critic value of each observation, `[n]`.
    pub values: Vec<f32>,
    /// The normalized observations the policy saw; store these in the
    /// rollout buffer. `[n * obs_dim]`.
    pub norm_obs: Vec<f32>,
}

/// Diagnostics of one update, means over the minibatches that ran.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateStats {
    /// Clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss (including CleanRL's factor 0.5).
    pub value_loss: f64,
    /// Policy entropy per sample (nats).
    pub entropy: f64,
    /// Estimated KL(old || new), `mean((r - 1) - ln r)`.
    pub approx_kl: f64,
    /// Fraction of samples whose ratio left `1 ± clip_coef`.
    pub clip_frac: f64,
    /// `1 - Var(returns - values) / Var(returns)` over the rollout (NaN if
    /// the returns are constant).
    pub explained_variance: f64,
    /// Step size used.
    pub learning_rate: f64,
    /// Global gradient norm before clipping.
    pub grad_norm: f64,
    /// Epochs run (fewer than configured after a target-KL stop).
    pub epochs: usize,
    /// Wall-clock time of the update (s).
    pub learner_time_s: f64,
    /// CPU time of the thread that ran the update (s): its core work, which
    /// the wall time overstates when other threads share the core.
    pub learner_cpu_s: f64,
}

/// PPO agent: policy, optimizer, normalizers and its random generator.
/// Not `Clone`: candle variables share storage, so a clone would alias the
/// weights; save and load a checkpoint to copy a learner.
#[derive(Debug)]
pub struct Learner {
    pub(crate) config: PpoConfig,
    pub(crate) policy: Policy,
    /// θ, Adam and the update's buffers.
    pub(crate) engine: UpdateEngine,
    pub(crate) obs_rms: RunningMeanStd,
    pub(crate) reward_scaler: RewardScaler,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) seed: u64,
    /// Largest `in * out` over all layers (for the threading decision).
    widest_product: usize,
    /// Largest layer width, including the input.
    widest_layer: usize,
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
        let policy = Policy::new(obs_dim, act_dim, config, seed)?;
        let sizes: Vec<usize> = policy
            .named_vars()
            .iter()
            .map(|(_, v)| v.elem_count())
            .collect();
        let layout = ParamLayout::new(
            obs_dim,
            act_dim,
            &config.actor_hidden,
            &config.critic_hidden,
        );
        let engine = UpdateEngine::new(layout, &policy, config, default_update_threads())?;
        let mut widths = vec![obs_dim, act_dim];
        widths.extend(&config.actor_hidden);
        widths.extend(&config.critic_hidden);
        // Weights dominate the element counts: the largest is max(in * out).
        let widest_product = sizes.iter().copied().max().unwrap_or(0);
        Ok(Learner {
            config: config.clone(),
            engine,
            obs_rms: RunningMeanStd::new(obs_dim),
            reward_scaler: RewardScaler::new(config.gamma, config.reward_clip),
            rng: rng_for(seed, RUN_STREAM),
            seed,
            widest_product,
            widest_layer: widths.into_iter().max().unwrap_or(0),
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
        self.engine.adam.state()
    }

    /// Time per phase of all updates since this learner was made (for
    /// `bench-update`; differences between two calls time the updates
    /// between them).
    pub fn update_phases(&self) -> &UpdatePhases {
        &self.phases
    }

    /// Threads the update uses: 2 (a data-parallel minibatch, see
    /// `update.rs`) where the machine has two cores, else 1.
    pub fn update_threads(&self) -> usize {
        self.engine.threads
    }

    /// Sets the update's threads (1 or 2); the result is the same to
    /// round-off either way.
    pub fn set_update_threads(&mut self, threads: usize) -> Result<(), PpoError> {
        if !(1..=2).contains(&threads) {
            return Err(PpoError::OutOfRange(crate::value_error::OutOfRange::new(
                "update threads",
                threads.to_string(),
                "1 or 2",
            )));
        }
        self.engine.threads = threads;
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

    /// Action means and values of normalized observations.
    fn infer(&self, norm_obs: &[f32], n: usize) -> Result<(Vec<f32>, Vec<f32>), PpoError> {
        let policy = &self.policy;
        let od = self.obs_dim();
        run_single(n, self.widest_product, self.widest_layer, || {
            let x = Tensor::from_slice(norm_obs, (n, od), &Device::Cpu)?;
            let mean = policy.mean(&x, false)?.flatten_all()?.to_vec1::<f32>()?;
            let value = policy.value(&x, false)?.to_vec1::<f32>()?;
            Ok::<_, candle_core::Error>((mean, value))
        })?
        .map_err(PpoError::from)
    }

    /// Acts on RAW observations `[n * obs_dim]` (normalized inside with the
    /// current statistics, which this does not update). `deterministic`
    /// returns the mean action; otherwise actions are sampled with the
    /// learner's own seeded generator.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Result<ActOutput, PpoError> {
        let n = Self::rows(obs, self.obs_dim(), "obs")?;
        let ad = self.act_dim();
        let norm_obs = self.normalize_obs(obs);
        let (mean, values) = self.infer(&norm_obs, n)?;
        let log_std = self.policy.log_std_values()?;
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
        let (actions, log_probs) = sample_actions(&mean, &log_std, noise.as_deref());
        Ok(ActOutput {
            actions,
            log_probs,
            values,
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
        Ok(self.infer(&norm_obs, n)?.1)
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
        let mut stats = self.engine.update(
            &self.policy,
            &self.config,
            &mut self.rng,
            &mut self.phases,
            buffer,
            lr,
        )?;
        stats.explained_variance = explained_variance(buffer.values(), buffer.returns());
        stats.learner_time_s = start.elapsed().as_secs_f64();
        Ok(stats)
    }
}

/// Actions `mean + exp(log_std) * noise` (standard normal `noise`, one per
/// action value; the mean itself without it), i.e. drawn from
/// `N(mean, exp(log_std)^2)`, and their log-probabilities; shared by the
/// learner and the rollout workers' snapshots so both sample the same way.
pub(crate) fn sample_actions(
    mean: &[f32],
    log_std: &[f32],
    noise: Option<&[f64]>,
) -> (Vec<f32>, Vec<f32>) {
    let ad = log_std.len().max(1);
    let actions = match noise {
        None => mean.to_vec(),
        Some(noise) => {
            let std: Vec<f32> = log_std.iter().map(|l| l.exp()).collect();
            mean.iter()
                .zip(noise)
                .enumerate()
                .map(|(i, (&m, &e))| m + std[i % ad] * e as f32)
                .collect()
        }
    };
    let log_probs = gaussian_log_probs(&actions, mean, log_std);
    (actions, log_probs)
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

/// Sum over action dimensions of the diagonal Gaussian log-density.
pub(crate) fn gaussian_log_probs(actions: &[f32], mean: &[f32], log_std: &[f32]) -> Vec<f32> {
    let ad = log_std.len();
    let constant: f64 = log_std.iter().map(|&l| l as f64).sum::<f64>() + ad as f64 * HALF_LN_2PI;
    let inv_std: Vec<f32> = log_std.iter().map(|&l| (-l).exp()).collect();
    actions
        .chunks(ad)
        .zip(mean.chunks(ad))
        .map(|(a, m)| {
            let sq: f64 = (0..ad)
                .map(|j| {
                    let z = ((a[j] - m[j]) * inv_std[j]) as f64;
                    z * z
                })
                .sum();
            (-0.5 * sq - constant) as f32
        })
        .collect()
}

/// `1 - Var(y - y_pred) / Var(y)` (population variances), NaN if Var(y)=0.
fn explained_variance(pred: &[f32], y: &[f32]) -> f64 {
    let var = |it: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = it.collect();
        let n = v.len().max(1) as f64;
        let mean = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n
    };
    let var_y = var(&mut y.iter().map(|&x| x as f64));
    if var_y == 0.0 {
        return f64::NAN;
    }
    let var_res = var(&mut y.iter().zip(pred).map(|(&a, &b)| a as f64 - b as f64));
    1.0 - var_res / var_y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_probs_match_the_gaussian_density() {
        let log_std = [0.0f32, (0.5f32).ln()];
        let lp = gaussian_log_probs(&[1.0, 0.0, 0.0, 1.0], &[0.0, 0.0, 0.0, 0.5], &log_std);
        let n01 = |x: f64, s: f64| {
            (-(x * x) / (2.0 * s * s)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())
        };
        let p0 = n01(1.0, 1.0) * n01(0.0, 0.5);
        let p1 = n01(0.0, 1.0) * n01(0.5, 0.5);
        assert!((lp[0] as f64 - p0.ln()).abs() < 1e-6);
        assert!((lp[1] as f64 - p1.ln()).abs() < 1e-6);
    }

    #[test]
    fn explained_variance_of_perfect_and_useless_predictions() {
        let y = [1.0f32, 2.0, 3.0, 4.0];
        assert_eq!(explained_variance(&y, &y), 1.0);
        assert!(explained_variance(&[2.5; 4], &y).abs() < 1e-12);
        assert!(explained_variance(&y, &[1.0; 4]).is_nan());
    }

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
