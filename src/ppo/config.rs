//! PPO hyper-parameters (CleanRL's `ppo_continuous_action.py` names) and
//! their validation.

use crate::value_error::OutOfRange;
use serde::{Deserialize, Serialize};

/// PPO hyper-parameters; defaults follow CleanRL except the larger nets and
/// rollout, which suit the arms' ~100-dimensional observations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Parallel environments per rollout (count).
    pub num_envs: usize,
    /// Rollout length per environment between updates (env steps).
    pub num_steps: usize,
    /// Minibatches per epoch (count); the batch is split evenly.
    pub num_minibatches: usize,
    /// Passes over the rollout per update (count).
    pub update_epochs: usize,
    /// Adam step size at the start of training (dimensionless).
    pub learning_rate: f64,
    /// Decay the step size linearly to 0 over training.
    pub anneal_lr: bool,
    /// Discount factor per env step (dimensionless, 0..1).
    pub gamma: f64,
    /// GAE lambda (dimensionless, 0..1).
    pub gae_lambda: f64,
    /// Normalize advantages per minibatch (zero mean, unit std).
    pub norm_adv: bool,
    /// Surrogate clipping range of the probability ratio (dimensionless).
    pub clip_coef: f64,
    /// Clip the value change per update to ±clip_coef as well.
    pub clip_vloss: bool,
    /// Weight of the entropy bonus in the loss (dimensionless).
    pub ent_coef: f64,
    /// Weight of the value loss in the loss (dimensionless).
    pub vf_coef: f64,
    /// Maximum global L2 norm of the gradient (dimensionless).
    pub max_grad_norm: f64,
    /// Stop the update's epochs early once approx KL exceeds this (nats).
    pub target_kl: Option<f64>,
    /// Actor hidden layer widths (units per layer).
    pub actor_hidden: Vec<usize>,
    /// Critic hidden layer widths (units per layer).
    pub critic_hidden: Vec<usize>,
    /// Initial log standard deviation of the Gaussian policy (log of action units).
    pub init_log_std: f64,
    /// Env steps each exploration draw is held for (1: a fresh draw every
    /// step). A rate-limited actuator integrates its command, so white
    /// per-step noise only random-walks the applied torque by one ramp step
    /// at a time; a held draw moves it by up to k ramp steps.
    pub noise_hold_steps: usize,
    /// Normalize observations with running statistics.
    pub norm_obs: bool,
    /// Scale rewards by the running std of the discounted return.
    pub norm_reward: bool,
    /// Normalized observations are clipped to ±this (standard deviations).
    pub obs_clip: f64,
    /// Scaled rewards are clipped to ±this (dimensionless).
    pub reward_clip: f64,
    /// Adam's epsilon (dimensionless).
    pub adam_eps: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            num_envs: 8,
            num_steps: 256,
            num_minibatches: 4,
            update_epochs: 10,
            learning_rate: 3e-4,
            anneal_lr: true,
            gamma: 0.99,
            gae_lambda: 0.95,
            norm_adv: true,
            clip_coef: 0.2,
            clip_vloss: true,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            target_kl: None,
            actor_hidden: vec![256, 256],
            critic_hidden: vec![256, 256],
            init_log_std: 0.0,
            noise_hold_steps: 1,
            norm_obs: true,
            norm_reward: true,
            obs_clip: 10.0,
            reward_clip: 10.0,
            adam_eps: 1e-5,
        }
    }
}

/// Largest accepted hidden width; far beyond what a CPU learner can train.
const MAX_WIDTH: usize = 1 << 14;

fn out_of_range(field: &str, value: impl ToString, allowed: impl ToString) -> OutOfRange {
    OutOfRange::new(format!("ppo.{field}"), value, allowed)
}

/// Checks `lo < x <= hi` (or `lo <= x` when `lo_inclusive`), NaN rejected.
fn check_f64(field: &str, x: f64, lo: f64, lo_inclusive: bool, hi: f64) -> Result<(), OutOfRange> {
    let above = if lo_inclusive { x >= lo } else { x > lo };
    if above && x <= hi {
        Ok(())
    } else {
        let op = if lo_inclusive { "<=" } else { "<" };
        let allowed = if hi.is_infinite() {
            format!("{lo} {op} x, finite")
        } else {
            format!("{lo} {op} x <= {hi}")
        };
        Err(out_of_range(field, x, allowed))
    }
}

fn check_hidden(field: &str, hidden: &[usize]) -> Result<(), OutOfRange> {
    if hidden.is_empty() || hidden.len() > 8 || hidden.iter().any(|&w| w == 0 || w > MAX_WIDTH) {
        return Err(out_of_range(
            field,
            format!("{hidden:?}"),
            format!("1 to 8 layers, each 1..={MAX_WIDTH} units"),
        ));
    }
    Ok(())
}

impl PpoConfig {
    /// Transitions per update: `num_envs * num_steps`.
    pub fn batch_size(&self) -> usize {
        self.num_envs * self.num_steps
    }

    /// Transitions per minibatch: `batch_size / num_minibatches` (validated
    /// to divide evenly).
    pub fn minibatch_size(&self) -> usize {
        self.batch_size() / self.num_minibatches.max(1)
    }

    /// Checks every range; the error names the field as `ppo.<field>`.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        let counts = [
            ("num_envs", self.num_envs, 4096),
            ("num_steps", self.num_steps, 1 << 20),
            ("num_minibatches", self.num_minibatches, 1 << 20),
            ("update_epochs", self.update_epochs, 1000),
            ("noise_hold_steps", self.noise_hold_steps, 10_000),
        ];
        for (field, n, max) in counts {
            if n == 0 || n > max {
                return Err(out_of_range(field, n, format!("1..={max}")));
            }
        }
        if !self.batch_size().is_multiple_of(self.num_minibatches) {
            return Err(out_of_range(
                "num_minibatches",
                self.num_minibatches,
                format!("a divisor of num_envs * num_steps ({})", self.batch_size()),
            ));
        }
        if self.minibatch_size() < 2 {
            return Err(out_of_range(
                "num_minibatches",
                self.num_minibatches,
                "at most num_envs * num_steps / 2 (minibatches of >= 2 samples)",
            ));
        }
        check_f64("learning_rate", self.learning_rate, 0.0, false, 1.0)?;
        check_f64("gamma", self.gamma, 0.0, true, 1.0)?;
        check_f64("gae_lambda", self.gae_lambda, 0.0, true, 1.0)?;
        check_f64("clip_coef", self.clip_coef, 0.0, false, 10.0)?;
        check_f64("ent_coef", self.ent_coef, 0.0, true, 1.0)?;
        check_f64("vf_coef", self.vf_coef, 0.0, true, 100.0)?;
        check_f64("max_grad_norm", self.max_grad_norm, 0.0, false, f64::MAX)?;
        if let Some(kl) = self.target_kl {
            check_f64("target_kl", kl, 0.0, false, f64::MAX)?;
        }
        check_hidden("actor_hidden", &self.actor_hidden)?;
        check_hidden("critic_hidden", &self.critic_hidden)?;
        check_f64("init_log_std", self.init_log_std, -10.0, true, 5.0)?;
        check_f64("obs_clip", self.obs_clip, 0.0, false, f64::MAX)?;
        check_f64("reward_clip", self.reward_clip, 0.0, false, f64::MAX)?;
        check_f64("adam_eps", self.adam_eps, 0.0, false, 1.0)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(e: OutOfRange) -> String {
        e.field
    }

    #[test]
    fn defaults_are_valid_and_sizes_derive() {
        let c = PpoConfig::default();
        assert!(c.validate().is_ok());
        assert_eq!(c.batch_size(), 2048);
        assert_eq!(c.minibatch_size(), 512);
    }

    #[test]
    fn bad_values_name_their_field() {
        type Edit = Box<dyn Fn(&mut PpoConfig)>;
        let cases: Vec<(Edit, &str)> = vec![
            (Box::new(|c| c.num_envs = 0), "ppo.num_envs"),
            (Box::new(|c| c.num_minibatches = 3), "ppo.num_minibatches"),
            (Box::new(|c| c.gamma = 1.5), "ppo.gamma"),
            (
                Box::new(|c| c.learning_rate = f64::NAN),
                "ppo.learning_rate",
            ),
            (Box::new(|c| c.target_kl = Some(0.0)), "ppo.target_kl"),
            (Box::new(|c| c.actor_hidden = vec![]), "ppo.actor_hidden"),
            (
                Box::new(|c| c.critic_hidden = vec![64, 0]),
                "ppo.critic_hidden",
            ),
            (Box::new(|c| c.obs_clip = f64::INFINITY), "ppo.obs_clip"),
            (Box::new(|c| c.adam_eps = 0.0), "ppo.adam_eps"),
            (Box::new(|c| c.noise_hold_steps = 0), "ppo.noise_hold_steps"),
        ];
        for (edit, field) in cases {
            let mut c = PpoConfig::default();
            edit(&mut c);
            let e = c.validate().expect_err(field);
            let text = e.to_string();
            assert_eq!(field_of(e), field, "{text}");
        }
    }

    #[test]
    fn yaml_rejects_unknown_keys_and_fills_defaults() {
        let c: PpoConfig = serde_yaml::from_str("num_envs: 4\ntarget_kl: 0.02\n")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.num_envs, 4);
        assert_eq!(c.target_kl, Some(0.02));
        assert_eq!(c.num_steps, PpoConfig::default().num_steps);
        assert!(serde_yaml::from_str::<PpoConfig>("num_env: 4\n").is_err());
    }
}
