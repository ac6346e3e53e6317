//! CleanRL's PPO losses of a minibatch, row by row, as its page states
//! them: with `ratio = exp(new log-prob - old log-prob)`,
//! ```text
//! pg_loss = mean(max(-A ratio, -A clamp(ratio, 1 - clip_coef, 1 + clip_coef)))
//! v_loss  = 0.5 mean(max((V - R)^2, (V_old + clamp(V - V_old, ±clip_coef) - R)^2))
//!           (0.5 mean((V - R)^2) without clip_vloss)
//! entropy = mean(Σ log_std + act_dim (0.5 + 0.5 ln 2π))
//! loss    = pg_loss - ent_coef entropy + vf_coef v_loss
//! ```
//! and their derivative with respect to each row's heads `[mean | log_std |
//! value]`; `ops::row_loss` runs them as one candle op.
//!
//! A `batch` row is `[action (act_dim) | old log-prob | advantage | return
//! | old value]`: the ratio is taken against the log-probability of the
//! policy that acted.
//!
//! Means are over `rows_total` rows, so the losses of a minibatch's parts
//! (the data-parallel update's halves) add up to the whole minibatch's.
//! This computes what the candle op chain of the learner before it did
//! (`tests` compares them), in the chain's f32 order; where the chain's
//! `minimum`/`maximum` meet a tie, the gradient is split evenly as candle's
//! backward splits it.

use super::acting::HALF_LN_2PI;
use super::ops::{RowLoss, Rows, RowsMut};

/// Column of a batch row after the actions: old log-prob, advantage,
/// return, old value.
const OLD_LOG_PROB: usize = 0;
const ADVANTAGE: usize = 1;
const RETURN: usize = 2;
const OLD_VALUE: usize = 3;
/// Columns of a batch row beyond the action.
pub(crate) const BATCH_EXTRA: usize = 4;

/// The loss's hyper-parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LossConfig {
    pub act_dim: usize,
    /// Rows the means are over (the whole minibatch).
    pub rows_total: usize,
    pub clip_coef: f64,
    pub clip_vloss: bool,
    pub vf_coef: f64,
    pub ent_coef: f64,
}

/// Per-row scratch: `z = (a - mean) / std` per action dimension and the
/// `1 / std` it used, kept while rows share their log-std (the policy's is
/// state-independent, so every row of a minibatch does): one `exp` per
/// dimension per minibatch instead of per row.
struct Scratch {
    z: Vec<f32>,
    inv_std: Vec<f32>,
    /// The log-std `inv_std` belongs to, as bits (`None` before the first).
    log_std: Option<Vec<u32>>,
}

impl Scratch {
    fn new(act_dim: usize) -> Scratch {
        Scratch {
            z: vec![0.0; act_dim],
            inv_std: vec![0.0; act_dim],
            log_std: None,
        }
    }

    /// `exp(-log_std)` per dimension, computed only when it changed.
    #[inline]
    fn inv_std(&mut self, log_std: &[f32]) {
        let same = self
            .log_std
            .as_ref()
            .is_some_and(|bits| log_std.iter().zip(bits).all(|(x, &b)| x.to_bits() == b));
        if !same {
            let bits = self.log_std.get_or_insert_with(|| vec![0; log_std.len()]);
            for ((inv, b), &l) in self.inv_std.iter_mut().zip(bits.iter_mut()).zip(log_std) {
                *inv = (-l).exp();
                *b = l.to_bits();
            }
        }
    }
}

/// One row's log-probability of its action and log-ratio, computed in f32
/// in the candle chain's order; also fills `s.z` per action dimension.
#[inline]
fn log_ratio(c: &LossConfig, head: &[f32], row: &[f32], s: &mut Scratch) -> f32 {
    let ad = c.act_dim;
    let (mean, log_std) = (&head[..ad], &head[ad..2 * ad]);
    s.inv_std(log_std);
    let mut sq = 0.0f32;
    let mut ls_sum = 0.0f32;
    for j in 0..ad {
        s.z[j] = (row[j] - mean[j]) * s.inv_std[j];
        sq += s.z[j] * s.z[j];
        ls_sum += log_std[j];
    }
    let new_logp = sq * -0.5 + (-(ad as f64) * HALF_LN_2PI) as f32 - ls_sum;
    new_logp - row[ad + OLD_LOG_PROB]
}

/// A tie-splitting selector: the share of the gradient that `min`/`max`
/// sends to its first argument (1, 0, or 0.5 at a tie).
#[inline]
fn first_share(first: f32, second: f32, pick_smaller: bool) -> f32 {
    if first == second {
        0.5
    } else if (first < second) == pick_smaller {
        1.0
    } else {
        0.0
    }
}

/// The derivative of `clamp(x, lo, hi)` as candle's `maximum(lo).minimum(hi)`.
#[inline]
fn clamp_slope(x: f32, lo: f32, hi: f32) -> f32 {
    let up = if x > lo {
        1.0
    } else if x == lo {
        0.5
    } else {
        0.0
    };
    let down = if x.max(lo) < hi {
        1.0
    } else if x.max(lo) == hi {
        0.5
    } else {
        0.0
    };
    up * down
}

/// One row's terms.
struct Terms {
    /// The clipped surrogate, the value term, the entropy term.
    pg: f64,
    v: f64,
    e: f64,
    /// The log-ratio they came from.
    log_ratio: f32,
}

/// Per-row terms, and when `grad` is given, the row's gradient with
/// respect to its head for the weights `(w_pg, w_v, w_e)` of the three
/// means.
fn row_terms(
    c: &LossConfig,
    head: &[f32],
    row: &[f32],
    s: &mut Scratch,
    grad: Option<(&mut [f32], [f32; 3])>,
) -> Terms {
    let ad = c.act_dim;
    let lr = log_ratio(c, head, row, s);
    let z = &s.z;
    let ratio = lr.exp();
    let (lo, hi) = ((1.0 - c.clip_coef) as f32, (1.0 + c.clip_coef) as f32);
    let adv = row[ad + ADVANTAGE];
    let surr = ratio * adv;
    let surr_clipped = ratio.clamp(lo, hi) * adv;
    let surr_min = surr.min(surr_clipped);

    let value = head[2 * ad];
    let (ret, old_value) = (row[ad + RETURN], row[ad + OLD_VALUE]);
    let v_diff = value - ret;
    let v_err = v_diff * v_diff;
    let (v_term, v_clipped) = if c.clip_vloss {
        let cc = c.clip_coef as f32;
        let delta = (value - old_value).clamp(-cc, cc);
        let vc = old_value + delta - ret;
        (v_err.max(vc * vc), Some(vc))
    } else {
        (v_err, None)
    };
    let ls_sum: f64 = head[ad..2 * ad].iter().map(|&x| x as f64).sum();
    let ent_term = ls_sum + ad as f64 * (0.5 + HALF_LN_2PI);

    if let Some((g, [w_pg, w_v, w_e])) = grad {
        let inv_m = 1.0 / c.rows_total as f32;
        // pg = -mean(surr_min): d/d surr_min = -w_pg / M.
        let d_surr_min = -w_pg * inv_m;
        let share = first_share(surr, surr_clipped, true);
        let d_ratio = d_surr_min * (share * adv + (1.0 - share) * adv * clamp_slope(ratio, lo, hi));
        let d_logp = d_ratio * ratio;
        for j in 0..ad {
            g[j] = d_logp * z[j] * s.inv_std[j];
            g[ad + j] = d_logp * (z[j] * z[j] - 1.0) + w_e * inv_m;
        }
        // v = 0.5 * mean(v_term).
        let d_term = 0.5 * w_v * inv_m;
        g[2 * ad] = match v_clipped {
            None => d_term * 2.0 * v_diff,
            Some(vc) => {
                let share = first_share(v_err, vc * vc, false);
                let cc = c.clip_coef as f32;
                let slope = clamp_slope(value - old_value, -cc, cc);
                d_term * (share * 2.0 * v_diff + (1.0 - share) * 2.0 * vc * slope)
            }
        };
    }
    Terms {
        pg: surr_min as f64,
        v: v_term as f64,
        e: ent_term,
        log_ratio: lr,
    }
}

impl LossConfig {
    /// The weights of the three means for the upstream gradient of the
    /// outputs `[total, policy, value, entropy]`.
    fn weights(&self, upstream: [f32; 4]) -> [f32; 3] {
        let [g_total, g_pg, g_v, g_e] = upstream;
        [
            g_total + g_pg,
            self.vf_coef as f32 * g_total + g_v,
            -(self.ent_coef as f32) * g_total + g_e,
        ]
    }
}

impl RowLoss for LossConfig {
    fn widths(&self) -> (usize, usize) {
        (2 * self.act_dim + 1, self.act_dim + BATCH_EXTRA)
    }

    /// `[total, policy, value, entropy]`, with `total`'s gradient and the
    /// diagnostics `[approx KL sum, clipped count]` on the same pass (the
    /// approx KL is `(r - 1) - ln r`; clipped: `r` left `1 ± clip_coef`;
    /// both from the loss's own f32 log-ratio).
    fn forward(
        &self,
        heads: Rows,
        batch: Rows,
        mut grad: Option<&mut RowsMut>,
    ) -> (Vec<f32>, Vec<f64>) {
        let mut scratch = Scratch::new(self.act_dim);
        let weights = self.weights([1.0, 0.0, 0.0, 0.0]);
        let (mut pg, mut v, mut e) = (0.0f64, 0.0f64, 0.0f64);
        let (mut kl, mut clipped) = (0.0f64, 0usize);
        for i in 0..heads.rows {
            let g = grad.as_mut().map(|g| (g.row_mut(i), weights));
            let t = row_terms(self, heads.row(i), batch.row(i), &mut scratch, g);
            pg += t.pg;
            v += t.v;
            e += t.e;
            let l = t.log_ratio as f64;
            let r = l.exp();
            kl += (r - 1.0) - l;
            if (r - 1.0).abs() > self.clip_coef {
                clipped += 1;
            }
        }
        let n = self.rows_total as f64;
        let (pg, v, e) = (-pg / n, 0.5 * v / n, e / n);
        let total = pg + self.vf_coef * v - self.ent_coef * e;
        let losses = vec![total as f32, pg as f32, v as f32, e as f32];
        (losses, vec![kl, clipped as f64])
    }

    fn backward(&self, heads: Rows, batch: Rows, upstream: &[f32], grad: &mut RowsMut) {
        let [g_total, g_pg, g_v, g_e] = upstream[..] else {
            // The op's output has four values, so its gradient has too.
            return;
        };
        let weights = self.weights([g_total, g_pg, g_v, g_e]);
        let mut scratch = Scratch::new(self.act_dim);
        for i in 0..heads.rows {
            let g_row = grad.row_mut(i);
            row_terms(
                self,
                heads.row(i),
                batch.row(i),
                &mut scratch,
                Some((g_row, weights)),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ppo::ops::row_loss;
    use candle_core::{Device, Result, Tensor, Var};

    /// The candle op chain the learner used before this op (the reference).
    fn reference(
        heads: &Tensor,
        batch: &Tensor,
        c: &LossConfig,
    ) -> Result<(Tensor, Tensor, Tensor, Tensor, Tensor)> {
        let ad = c.act_dim;
        let mean = heads.narrow(1, 0, ad)?;
        let log_std = heads.narrow(1, ad, ad)?;
        let value = heads.narrow(1, 2 * ad, 1)?.squeeze(1)?;
        let col = |k: usize| batch.narrow(1, ad + k, 1).and_then(|t| t.squeeze(1));
        let actions = batch.narrow(1, 0, ad)?;
        let (old_logp, adv, ret, old_v) = (
            col(OLD_LOG_PROB)?,
            col(ADVANTAGE)?,
            col(RETURN)?,
            col(OLD_VALUE)?,
        );
        let ls_sum = log_std.sum(1)?;
        let z = ((actions - mean)? * log_std.neg()?.exp()?)?;
        let new_logp = (z.sqr()?.sum(1)?.affine(-0.5, -(ad as f64) * HALF_LN_2PI)? - &ls_sum)?;
        let log_ratio = (new_logp - old_logp)?;
        let ratio = log_ratio.exp()?;
        let surr = (&ratio * &adv)?;
        let surr_c = (ratio.clamp(1.0 - c.clip_coef, 1.0 + c.clip_coef)? * &adv)?;
        let n = c.rows_total as f64;
        let pg = surr.minimum(&surr_c)?.sum_all()?.affine(-1.0 / n, 0.0)?;
        let v_err = (&value - &ret)?.sqr()?;
        let v_term = if c.clip_vloss {
            let delta = (&value - &old_v)?.clamp(-c.clip_coef, c.clip_coef)?;
            let vc = ((old_v + delta)? - &ret)?.sqr()?;
            v_err.maximum(&vc)?
        } else {
            v_err
        };
        let v = v_term.sum_all()?.affine(0.5 / n, 0.0)?;
        let e = ls_sum
            .affine(1.0, ad as f64 * (0.5 + HALF_LN_2PI))?
            .sum_all()?
            .affine(1.0 / n, 0.0)?;
        let total = ((&pg + v.affine(c.vf_coef, 0.0)?)? - e.affine(c.ent_coef, 0.0)?)?;
        Ok((total, pg, v, e, log_ratio))
    }

    /// Random heads (every row's log-std its own, or one for all rows as
    /// the policy's) and batch rows.
    fn random_inputs(m: usize, ad: usize, shared: bool, dev: &Device) -> Result<(Var, Tensor)> {
        let mut heads = Tensor::randn(0f32, 0.7, (m, 2 * ad + 1), dev)?;
        if shared {
            let log_std = Tensor::randn(0f32, 0.7, (1, ad), dev)?.broadcast_as((m, ad))?;
            let mean = heads.narrow(1, 0, ad)?;
            let value = heads.narrow(1, 2 * ad, 1)?;
            heads = Tensor::cat(&[mean, log_std.contiguous()?, value], 1)?;
        }
        let heads = Var::from_tensor(&heads)?;
        let actions = Tensor::randn(0f32, 1.0, (m, ad), dev)?;
        // Old log-probs near the new ones so ratios straddle the clip.
        let old_logp = Tensor::randn(-(ad as f32) * 1.2, 0.6, (m, 1), dev)?;
        let rest = Tensor::randn(0f32, 1.0, (m, 3), dev)?;
        let batch = Tensor::cat(&[actions, old_logp, rest], 1)?;
        Ok((heads, batch))
    }

    /// Every loss and the gradient of each of them (and of a mix) against
    /// the candle chain, for several sizes and both value-loss forms.
    #[test]
    fn matches_the_candle_op_chain() -> Result<()> {
        let dev = Device::Cpu;
        let shapes = [(64, 4, true), (7, 1, false), (200, 3, true), (3, 2, false)];
        for ((m, ad, clip_vloss), shared) in
            shapes.into_iter().flat_map(|s| [(s, false), (s, true)])
        {
            let c = LossConfig {
                act_dim: ad,
                rows_total: m + 3,
                clip_coef: 0.2,
                clip_vloss,
                vf_coef: 0.5,
                ent_coef: 0.01,
            };
            let (heads, batch) = random_inputs(m, ad, shared, &dev)?;
            let (ours, diagnostics) = row_loss(heads.as_tensor(), &batch, &c)?;
            let (rt, rp, rv, re, log_ratio) = reference(heads.as_tensor(), &batch, &c)?;
            let want = [
                rt.to_scalar::<f32>()?,
                rp.to_scalar()?,
                rv.to_scalar()?,
                re.to_scalar()?,
            ];
            let got = ours.to_vec1::<f32>()?;
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-5 * (1.0 + w.abs()), "loss {g} vs {w}");
            }
            // The diagnostics: approx KL sum and clipped count.
            let (mut kl, mut clipped) = (0.0f64, 0.0);
            for l in log_ratio.to_vec1::<f32>()? {
                let (l, r) = (l as f64, (l as f64).exp());
                kl += (r - 1.0) - l;
                clipped += f64::from(u8::from((r - 1.0).abs() > c.clip_coef));
            }
            assert!(
                (diagnostics[0] - kl).abs() < 1e-4 * (1.0 + kl.abs()),
                "kl {diagnostics:?} vs {kl}"
            );
            assert_eq!(diagnostics[1], clipped);
            // d total, then a mix of all four outputs.
            let mix = Tensor::new(&[0.7f32, -0.3, 1.1, 0.4], &dev)?;
            let ref_mix = (((rt.affine(0.7, 0.0)? + rp.affine(-0.3, 0.0)?)?
                + rv.affine(1.1, 0.0)?)?
                + re.affine(0.4, 0.0)?)?;
            let cases = [
                (ours.get(0)?, rt.clone()),
                ((&ours * &mix)?.sum_all()?, ref_mix),
            ];
            for (k, (ours_loss, ref_loss)) in cases.into_iter().enumerate() {
                let g = ours_loss.backward()?;
                let r = ref_loss.backward()?;
                let (Some(g), Some(r)) = (g.get(heads.as_tensor()), r.get(heads.as_tensor()))
                else {
                    panic!("missing gradient");
                };
                let (g, r) = (
                    g.flatten_all()?.to_vec1::<f32>()?,
                    r.flatten_all()?.to_vec1::<f32>()?,
                );
                for (i, (x, y)) in g.iter().zip(&r).enumerate() {
                    assert!((x - y).abs() < 1e-5, "case {k} m {m}: grad[{i}] {x} vs {y}");
                }
            }
        }
        Ok(())
    }
}
