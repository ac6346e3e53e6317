//! The PPO update's loop, CleanRL's order: epochs of shuffled minibatches;
//! per minibatch the policy-heads op and the loss op forward, candle's
//! `backward()` through both (one flat gradient of θ), the global-norm clip
//! and Adam as one pass over θ.
//!
//! With two threads a minibatch is split in two halves that run forward
//! and backward at once, each on its own thread with its own workspace;
//! their gradients are summed (with the squared norm on the way) before
//! the clip and Adam. The loss's means are over the whole minibatch in
//! each half, so the sum is the one-thread gradient up to the order of
//! the sums. The split is per minibatch, not per product: a 2-thread
//! matmul pool was slower on these 200-row products (EXPERIMENTS.md).

use super::adam::{Adam, AdamConfig};
use super::bench::{PhaseClock, UpdatePhases};
use super::buffer::RolloutBuffer;
use super::config::PpoConfig;
use super::heads_op::{policy_heads, with_data, WorkspacePool};
use super::kernels::{add_with_sum_squares, sum_squares, Rows};
use super::layout::ParamLayout;
use super::learner::UpdateStats;
use super::loss_op::{ppo_loss, ratio_stats, LossConfig, BATCH_EXTRA};
use super::partner::Handoff;
use super::policy::Policy;
use super::PpoError;
use candle_core::{Device, Tensor, Var};
use candle_nn::Optimizer;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::thread::Thread;

/// Minibatches smaller than this are not split across threads.
const MIN_SPLIT_ROWS: usize = 32;

/// The update's state: θ as one candle variable, Adam over it, and the
/// buffers reused across minibatches.
#[derive(Debug)]
pub(crate) struct UpdateEngine {
    pub layout: Arc<ParamLayout>,
    /// θ during an update (gathered from the policy at its start, written
    /// back at its end).
    theta: Var,
    pub adam: Adam,
    /// One workspace pool per thread.
    pools: [WorkspacePool; 2],
    /// Threads the update uses (1 or 2).
    pub threads: usize,
    /// The halves' summed gradient.
    grad_sum: Vec<f32>,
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

/// The rollout as the minibatches read it.
struct Data<'a> {
    buffer: &'a RolloutBuffer,
    loss: LossConfig,
    norm_adv: bool,
}

/// A minibatch's second half for the partner: its rows and the
/// minibatch's advantage normalization.
type Job = (Vec<u32>, Option<(f64, f64)>);

/// The partner thread as the main thread sees it.
struct PartnerRef<'a> {
    handoff: &'a Handoff<Job, Result<Part, PpoError>>,
    thread: Thread,
    alive: &'a dyn Fn() -> bool,
}

/// One part of a minibatch, computed on one thread.
struct Part {
    grad: Tensor,
    /// `[total, policy, value, entropy]`, this part's share.
    losses: Vec<f32>,
    kl_sum: f64,
    clipped: usize,
}

impl UpdateEngine {
    pub fn new(
        layout: ParamLayout,
        policy: &Policy,
        config: &PpoConfig,
        threads: usize,
    ) -> Result<Self, PpoError> {
        let theta = Var::from_vec(layout.gather(policy)?, layout.len, &Device::Cpu)?;
        let adam = Adam::new(
            vec![theta.clone()],
            AdamConfig {
                learning_rate: config.learning_rate,
                eps: config.adam_eps,
                max_grad_norm: Some(config.max_grad_norm),
            },
        )?;
        Ok(UpdateEngine {
            grad_sum: vec![0.0; layout.len],
            layout: Arc::new(layout),
            theta,
            adam,
            pools: Default::default(),
            threads,
        })
    }

    /// One PPO update of `policy` on `buffer` with step size `lr`; times
    /// booked to `phases`. The returned stats lack the wall time and the
    /// explained variance (the caller's).
    pub fn update(
        &mut self,
        policy: &Policy,
        config: &PpoConfig,
        rng: &mut ChaCha8Rng,
        phases: &mut UpdatePhases,
        buffer: &RolloutBuffer,
        lr: f64,
    ) -> Result<UpdateStats, PpoError> {
        let mut theta = vec![0.0f32; self.layout.len];
        self.layout.gather_into(policy, &mut theta)?;
        self.theta
            .set(&Tensor::from_vec(theta, self.layout.len, &Device::Cpu)?)?;
        let cpu = cpu_time::ThreadTime::now();
        let (mut stats, partner_cpu_s) = self.epochs(config, rng, phases, buffer, lr)?;
        stats.learner_cpu_s = cpu.elapsed().as_secs_f64() + partner_cpu_s;
        let mut clock = PhaseClock::start();
        let theta = with_data(self.theta.as_tensor(), |t| Ok(t.to_vec()))?;
        self.layout.scatter(&theta, policy)?;
        clock.lap(&mut phases.params_in_s);
        stats.learning_rate = lr;
        Ok(stats)
    }

    /// The epochs x minibatches loop, with a partner thread for the second
    /// halves when `threads > 1`; also returns the partner's CPU time (s).
    fn epochs(
        &mut self,
        config: &PpoConfig,
        rng: &mut ChaCha8Rng,
        phases: &mut UpdatePhases,
        buffer: &RolloutBuffer,
        lr: f64,
    ) -> Result<(UpdateStats, f64), PpoError> {
        let b = buffer.capacity();
        let mb = (b / config.num_minibatches).max(2);
        let data = Data {
            buffer,
            loss: LossConfig {
                act_dim: buffer.act_dim(),
                rows_total: mb,
                clip_coef: config.clip_coef,
                clip_vloss: config.clip_vloss,
                vf_coef: config.vf_coef,
                ent_coef: config.ent_coef,
            },
            norm_adv: config.norm_adv,
        };
        self.adam.set_learning_rate(lr);
        let mut sums = Sums::default();
        let mut run = |engine: &mut Self, partner: Option<&PartnerRef>| {
            let mut perm: Vec<u32> = (0..b as u32).collect();
            let mut epochs = 0;
            for _ in 0..config.update_epochs {
                epochs += 1;
                perm.shuffle(rng);
                let mut last_kl = 0.0;
                for idx in perm.chunks(mb) {
                    last_kl = engine.minibatch_step(&data, idx, partner, phases, &mut sums)?;
                }
                if config.target_kl.is_some_and(|t| last_kl > t) {
                    break;
                }
            }
            Ok::<_, PpoError>(epochs)
        };
        let (epochs, partner_cpu_s) = if self.threads > 1 && mb >= MIN_SPLIT_ROWS {
            let handoff = Handoff::default();
            let (theta, layout) = (self.theta.as_tensor().clone(), self.layout.clone());
            let pool = self.pools[1].clone();
            let data = &data;
            std::thread::scope(|s| {
                let partner = s.spawn(|| {
                    let cpu = cpu_time::ThreadTime::now();
                    handoff.serve(|(idx, norm): Job| {
                        let (mut clock, mut ignored) =
                            (PhaseClock::start(), UpdatePhases::default());
                        run_part(
                            data,
                            &idx,
                            norm,
                            &theta,
                            &layout,
                            &pool,
                            &mut clock,
                            &mut ignored,
                        )
                    });
                    cpu.elapsed().as_secs_f64()
                });
                let alive = || !partner.is_finished();
                let p = PartnerRef {
                    handoff: &handoff,
                    thread: partner.thread().clone(),
                    alive: &alive,
                };
                let epochs = run(self, Some(&p));
                handoff.stop(partner.thread());
                let cpu = partner.join().unwrap_or(0.0);
                epochs.map(|e| (e, cpu))
            })?
        } else {
            (run(self, None)?, 0.0)
        };
        let n = sums.n.max(1) as f64;
        let stats = UpdateStats {
            policy_loss: sums.policy_loss / n,
            value_loss: sums.value_loss / n,
            entropy: sums.entropy / n,
            approx_kl: sums.approx_kl / n,
            clip_frac: sums.clip_frac / n,
            explained_variance: f64::NAN,
            learning_rate: lr,
            grad_norm: sums.grad_norm / n,
            epochs,
            learner_time_s: 0.0,
            learner_cpu_s: 0.0,
        };
        Ok((stats, partner_cpu_s))
    }

    /// Forward, backward, clip and Adam on one minibatch (its second half
    /// on the partner, when there is one); returns its approx KL.
    fn minibatch_step(
        &mut self,
        data: &Data,
        idx: &[u32],
        partner: Option<&PartnerRef>,
        phases: &mut UpdatePhases,
        sums: &mut Sums,
    ) -> Result<f64, PpoError> {
        let mut clock = PhaseClock::start();
        let m = idx.len();
        let norm = advantage_norm(&data.buffer.advantages, idx, data.norm_adv);
        let (theta, layout) = (self.theta.as_tensor(), &self.layout);
        let parts = match partner {
            Some(p) if m >= MIN_SPLIT_ROWS => {
                let (first, second) = idx.split_at(m.div_ceil(2));
                p.handoff.submit((second.to_vec(), norm), &p.thread);
                let pool = &self.pools[0];
                let a = run_part(data, first, norm, theta, layout, pool, &mut clock, phases)?;
                let b = match p.handoff.reclaim() {
                    // Not started: run it here, the same arithmetic.
                    Some((rows, norm)) => {
                        run_part(data, &rows, norm, theta, layout, pool, &mut clock, phases)
                    }
                    None => {
                        let Some(b) = p.handoff.wait(p.alive) else {
                            return Err(PpoError::ThreadPool(
                                "the update's partner thread died".into(),
                            ));
                        };
                        clock.lap(&mut phases.join_s);
                        b
                    }
                };
                vec![a, b?]
            }
            _ => vec![run_part(
                data,
                idx,
                norm,
                theta,
                layout,
                &self.pools[0],
                &mut clock,
                phases,
            )?],
        };

        // The gradient's norm and Adam, in one pass each.
        match &parts[..] {
            [one] => with_data(&one.grad, |g| {
                let norm_sq = sum_squares(g);
                clock.lap(&mut phases.clip_s);
                self.adam.step_flat(g, norm_sq)
            })?,
            [a, b] => {
                let norm_sq = with_data(&a.grad, |ga| {
                    with_data(&b.grad, |gb| {
                        Ok(add_with_sum_squares(ga, gb, &mut self.grad_sum))
                    })
                })?;
                clock.lap(&mut phases.grads_out_s);
                self.adam.step_flat(&self.grad_sum, norm_sq)?;
            }
            _ => return Err(PpoError::Candle(candle_core::Error::Msg("no parts".into()))),
        }
        clock.lap(&mut phases.adam_s);

        // Diagnostics, from the pre-step policy as in CleanRL.
        let mut losses = [0.0f64; 4];
        let (mut kl, mut clipped) = (0.0, 0);
        for p in &parts {
            for (s, &x) in losses.iter_mut().zip(&p.losses) {
                *s += x as f64;
            }
            kl += p.kl_sum;
            clipped += p.clipped;
        }
        let approx_kl = kl / m as f64;
        sums.n += 1;
        sums.policy_loss += losses[1];
        sums.value_loss += losses[2];
        sums.entropy += losses[3];
        sums.approx_kl += approx_kl;
        sums.clip_frac += clipped as f64 / m as f64;
        sums.grad_norm += self.adam.grad_norm();
        phases.minibatches += 1;
        clock.lap(&mut phases.other_s);
        Ok(approx_kl)
    }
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

/// The observation rows and batch rows (see `loss_op.rs`) of `idx`.
fn gather(
    data: &Data,
    idx: &[u32],
    norm: Option<(f64, f64)>,
) -> Result<(Tensor, Tensor), PpoError> {
    let buf = data.buffer;
    let (od, ad) = (buf.obs_dim(), buf.act_dim());
    let bw = ad + BATCH_EXTRA;
    let mut obs = Vec::with_capacity(idx.len() * od);
    let mut rows = Vec::with_capacity(idx.len() * bw);
    for &i in idx {
        let i = i as usize;
        obs.extend_from_slice(&buf.obs[i * od..(i + 1) * od]);
        rows.extend_from_slice(&buf.actions[i * ad..(i + 1) * ad]);
        let a = buf.advantages[i];
        let adv = match norm {
            Some((mean, inv)) => ((a as f64 - mean) * inv) as f32,
            None => a,
        };
        rows.extend_from_slice(&[buf.log_probs[i], adv, buf.returns[i], buf.values[i]]);
    }
    let dev = Device::Cpu;
    Ok((
        Tensor::from_vec(obs, (idx.len(), od), &dev)?,
        Tensor::from_vec(rows, (idx.len(), bw), &dev)?,
    ))
}

/// Gather, forward, backward of one part of a minibatch.
#[allow(clippy::too_many_arguments)]
fn run_part(
    data: &Data,
    idx: &[u32],
    norm: Option<(f64, f64)>,
    theta: &Tensor,
    layout: &Arc<ParamLayout>,
    pool: &WorkspacePool,
    clock: &mut PhaseClock,
    phases: &mut UpdatePhases,
) -> Result<Part, PpoError> {
    let (obs, batch) = gather(data, idx, norm)?;
    clock.lap(&mut phases.gather_s);
    let heads = policy_heads(&obs, theta, layout, pool)?;
    let losses = ppo_loss(&heads, &batch, data.loss)?;
    clock.lap(&mut phases.forward_s);
    let mut grads = losses.get(0)?.backward()?;
    let Some(grad) = grads.remove(theta) else {
        return Err(PpoError::Candle(candle_core::Error::Msg(
            "the loss has no gradient for θ".into(),
        )));
    };
    clock.lap(&mut phases.backward_s);
    let (m, hw) = heads.dims2()?;
    let bw = batch.dims2()?.1;
    let (kl_sum, clipped) = with_data(&heads, |h| {
        with_data(&batch, |b| {
            Ok(ratio_stats(
                &data.loss,
                Rows::dense(h, m, hw),
                Rows::dense(b, m, bw),
            ))
        })
    })?;
    let losses = losses.to_vec1::<f32>()?;
    clock.lap(&mut phases.other_s);
    Ok(Part {
        grad,
        losses,
        kl_sum,
        clipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ppo::{synthetic_rollout, Learner};

    fn weights(l: &Learner) -> Result<Vec<f32>, PpoError> {
        Ok(l.engine.layout.gather(l.policy())?)
    }

    /// The data-parallel update (each minibatch in two halves on two
    /// threads) against the one-thread update on the same rollout: same
    /// minibatches, so the same weights, moments and stats to round-off.
    #[test]
    fn two_threads_give_the_one_thread_update_to_round_off() -> Result<(), PpoError> {
        {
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
                let (w1, w2) = (weights(&one)?, weights(&two)?);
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
        }
        Ok(())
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
