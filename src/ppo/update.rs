//! The PPO update, CleanRL's loop: `update_epochs` passes over the rollout
//! in shuffled minibatches; per minibatch the advantages normalized
//! (`norm_adv`), the losses of `loss.rs` on the policy heads, and one Adam
//! step on their gradient clipped to `max_grad_norm`; the epochs stop early
//! once a minibatch's approx KL passes `target_kl`. How a minibatch step
//! runs (one flat θ, the custom ops, two threads) is `ops::Engine`'s.

use super::buffer::RolloutBuffer;
use super::config::PpoConfig;
use super::error::PpoError;
use super::loss::{LossConfig, BATCH_EXTRA};
use super::ops::{Engine, PartRows, UpdatePhases};
use super::policy::Policy;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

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

/// One part of a minibatch: its rows of the rollout and the minibatch's
/// advantage normalization.
struct Part {
    rows: Vec<u32>,
    norm: Option<(f64, f64)>,
}

/// Running sums of per-minibatch diagnostics.
#[derive(Default)]
struct Sums {
    n: usize,
    policy_loss: f64,
    value_loss: f64,
    entropy: f64,
    approx_kl: f64,
    clip_frac: f64,
    grad_norm: f64,
}

/// One PPO update of `policy` on `buffer` with step size `lr`, shuffling
/// with `rng`; times booked to `phases`. The returned stats lack the wall
/// time (the caller's).
pub(crate) fn update(
    engine: &mut Engine,
    policy: &mut Policy,
    config: &PpoConfig,
    rng: &mut ChaCha8Rng,
    phases: &mut UpdatePhases,
    buffer: &RolloutBuffer,
    lr: f64,
) -> Result<UpdateStats, PpoError> {
    let cpu = cpu_time::ThreadTime::now();
    let b = buffer.capacity();
    let mb = (b / config.num_minibatches).max(2);
    let loss = LossConfig {
        act_dim: buffer.act_dim(),
        rows_total: mb,
        clip_coef: config.clip_coef,
        clip_vloss: config.clip_vloss,
        vf_coef: config.vf_coef,
        ent_coef: config.ent_coef,
    };
    let rows_of = |part: &Part| -> candle_core::Result<PartRows> { Ok(gather(buffer, part)) };
    let mut sums = Sums::default();
    let (epochs, partner_cpu_s) = engine.run(
        policy.theta_mut(),
        lr,
        &loss,
        &rows_of,
        mb,
        phases,
        |minibatches| {
            let mut perm: Vec<u32> = (0..b as u32).collect();
            let mut epochs = 0;
            for _ in 0..config.update_epochs {
                epochs += 1;
                perm.shuffle(rng);
                let mut last_kl = 0.0;
                for idx in perm.chunks(mb) {
                    let norm = advantage_norm(&buffer.advantages, idx, config.norm_adv);
                    let step = minibatches.step(idx.len(), |r| Part {
                        rows: idx[r].to_vec(),
                        norm,
                    })?;
                    // Figures from the pre-step policy, as in CleanRL.
                    let m = idx.len() as f64;
                    let (losses, diag) = (&step.losses, &step.diagnostics);
                    last_kl = diag[0] / m;
                    sums.n += 1;
                    sums.policy_loss += losses[1];
                    sums.value_loss += losses[2];
                    sums.entropy += losses[3];
                    sums.approx_kl += last_kl;
                    sums.clip_frac += diag[1] / m;
                    sums.grad_norm += step.grad_norm;
                }
                if config.target_kl.is_some_and(|t| last_kl > t) {
                    break;
                }
            }
            Ok(epochs)
        },
    )?;
    let n = sums.n.max(1) as f64;
    Ok(UpdateStats {
        policy_loss: sums.policy_loss / n,
        value_loss: sums.value_loss / n,
        entropy: sums.entropy / n,
        approx_kl: sums.approx_kl / n,
        clip_frac: sums.clip_frac / n,
        explained_variance: explained_variance(buffer.values(), buffer.returns()),
        learning_rate: lr,
        grad_norm: sums.grad_norm / n,
        epochs,
        learner_time_s: 0.0,
        learner_cpu_s: cpu.elapsed().as_secs_f64() + partner_cpu_s,
    })
}

/// The minibatch's advantage mean and inverse std (unbiased, + 1e-8, as
/// `torch.std`), or `None` when not normalizing.
fn advantage_norm(all: &[f32], idx: &[u32], normalize: bool) -> Option<(f64, f64)> {
    if !normalize || idx.len() < 2 {
        return None;
    }
    let n = idx.len() as f64;
    let mean = idx.iter().map(|&i| all[i as usize] as f64).sum::<f64>() / n;
    let var = idx
        .iter()
        .map(|&i| (all[i as usize] as f64 - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    Some((mean, 1.0 / (var.sqrt() + 1e-8)))
}

/// The observation rows and the loss's rows (see `loss.rs`) of a part.
fn gather(buf: &RolloutBuffer, part: &Part) -> PartRows {
    let (od, ad) = (buf.obs_dim(), buf.act_dim());
    let bw = ad + BATCH_EXTRA;
    let mut obs = Vec::with_capacity(part.rows.len() * od);
    let mut rows = Vec::with_capacity(part.rows.len() * bw);
    for &i in &part.rows {
        let i = i as usize;
        obs.extend_from_slice(&buf.obs[i * od..(i + 1) * od]);
        rows.extend_from_slice(&buf.actions[i * ad..(i + 1) * ad]);
        let a = buf.advantages[i];
        let adv = match part.norm {
            Some((mean, inv)) => ((a as f64 - mean) * inv) as f32,
            None => a,
        };
        rows.extend_from_slice(&[buf.log_probs[i], adv, buf.returns[i], buf.values[i]]);
    }
    PartRows {
        rows: part.rows.len(),
        obs,
        batch: rows,
    }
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
    use crate::ppo::{synthetic_rollout, Learner};

    fn weights(l: &Learner) -> Vec<f32> {
        l.policy().theta().to_vec()
    }

    /// The data-parallel update (each minibatch in two halves on two
    /// threads) against the one-thread update on the same rollout: same
    /// minibatches, so the same weights, moments and stats to round-off.
    #[test]
    fn two_threads_give_the_one_thread_update_to_round_off() -> Result<(), PpoError> {
        let config = PpoConfig {
            num_envs: 8,
            num_steps: 32,
            num_minibatches: 4,
            update_epochs: 3,
            actor_hidden: vec![32, 24],
            critic_hidden: vec![32, 16],
            ..PpoConfig::default()
        };
        let (od, ad) = (7, 3);
        let mut source = Learner::new(od, ad, &config, 4)?;
        let buf = synthetic_rollout(&mut source, 9)?;
        let mut one = Learner::new(od, ad, &config, 4)?;
        one.set_update_threads(1)?;
        let mut two = Learner::new(od, ad, &config, 4)?;
        two.set_update_threads(2)?;
        for round in 0..2 {
            let s1 = one.update(&buf, 0.1)?;
            let s2 = two.update(&buf, 0.1)?;
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * (1.0 + a.abs());
            for (what, a, b) in [
                ("policy loss", s1.policy_loss, s2.policy_loss),
                ("value loss", s1.value_loss, s2.value_loss),
                ("entropy", s1.entropy, s2.entropy),
                ("approx kl", s1.approx_kl, s2.approx_kl),
                ("grad norm", s1.grad_norm, s2.grad_norm),
            ] {
                assert!(close(a, b), "round {round} {what}: {a} vs {b}");
            }
            assert_eq!(s1.epochs, s2.epochs);
            let (w1, w2) = (weights(&one), weights(&two));
            let diff = w1
                .iter()
                .zip(&w2)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f32::max);
            assert!(diff < 1e-5, "round {round}: weights differ by {diff}");
            // The halves really ran: the sums differ in order somewhere.
            if round == 1 {
                assert_ne!(w1, w2, "the two-thread update took the one-thread path");
            }
            assert_eq!(one.adam().step, two.adam().step);
        }
        Ok(())
    }

    #[test]
    fn explained_variance_of_perfect_and_useless_predictions() {
        let y = [1.0f32, 2.0, 3.0, 4.0];
        assert_eq!(explained_variance(&y, &y), 1.0);
        assert!(explained_variance(&[2.5; 4], &y).abs() < 1e-12);
        assert!(explained_variance(&y, &[1.0; 4]).is_nan());
    }

    #[test]
    fn advantages_are_standardized_per_minibatch() {
        let all = [1.0f32, 100.0, 3.0, 5.0];
        let Some((mean, inv)) = advantage_norm(&all, &[0, 2, 3], true) else {
            panic!("normalizing");
        };
        // Mean 3, unbiased std 2.
        assert_eq!(mean, 3.0);
        assert!((inv - 0.5).abs() < 1e-8);
        assert!(advantage_norm(&all, &[1, 0], false).is_none());
        assert!(advantage_norm(&all, &[1], true).is_none());
    }
}
