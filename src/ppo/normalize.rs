//! Running statistics for observation normalization and reward scaling, as
//! gym's `NormalizeObservation` / `NormalizeReward` wrappers that CleanRL uses.
//!
//! One set of statistics is shared by all environments (like SB3's
//! `VecNormalize`): CleanRL wraps each env separately, which would give the
//! single policy differently normalized inputs per env.

/// Per-dimension running mean and variance (f64), merged batch-wise with the
/// parallel-variance formula (Chan et al.), as gym's `RunningMeanStd`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningMeanStd {
    /// Running mean per dimension.
    pub mean: Vec<f64>,
    /// Running (population) variance per dimension.
    pub var: Vec<f64>,
    /// Number of samples seen, starting at a tiny epsilon as gym does.
    pub count: f64,
}

/// gym's initial count, which keeps the first merge well defined.
const EPSILON_COUNT: f64 = 1e-4;

impl RunningMeanStd {
    /// Fresh statistics: mean 0, variance 1, count 1e-4.
    pub fn new(dim: usize) -> Self {
        RunningMeanStd {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: EPSILON_COUNT,
        }
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Merges a batch of rows (`xs.len() / dim` samples, row-major).
    /// A trailing partial row is ignored; an empty batch changes nothing.
    pub fn update(&mut self, xs: &[f32]) {
        let dim = self.dim();
        if dim == 0 {
            return;
        }
        let n = xs.len() / dim;
        if n == 0 {
            return;
        }
        let rows = || xs.chunks_exact(dim);
        let mut batch_mean = vec![0.0f64; dim];
        for row in rows() {
            for (m, &x) in batch_mean.iter_mut().zip(row) {
                *m += x as f64;
            }
        }
        batch_mean.iter_mut().for_each(|m| *m /= n as f64);
        let mut batch_var = vec![0.0f64; dim];
        for row in rows() {
            for ((v, &x), m) in batch_var.iter_mut().zip(row).zip(&batch_mean) {
                let d = x as f64 - m;
                *v += d * d;
            }
        }
        batch_var.iter_mut().for_each(|v| *v /= n as f64);
        self.merge(&batch_mean, &batch_var, n as f64);
    }

    /// Merges precomputed batch moments (population variance).
    fn merge(&mut self, batch_mean: &[f64], batch_var: &[f64], batch_count: f64) {
        let tot = self.count + batch_count;
        for i in 0..self.dim() {
            let delta = batch_mean[i] - self.mean[i];
            self.mean[i] += delta * batch_count / tot;
            let m2 = self.var[i] * self.count
                + batch_var[i] * batch_count
                + delta * delta * self.count * batch_count / tot;
            self.var[i] = m2 / tot;
        }
        self.count = tot;
    }

    /// `(x - mean) / sqrt(var + 1e-8)`, clipped to ±clip, for rows of `xs`.
    pub fn normalize(&self, xs: &[f32], clip: f64) -> Vec<f32> {
        let dim = self.dim().max(1);
        let scale: Vec<f64> = self.var.iter().map(|v| 1.0 / (v + 1e-8).sqrt()).collect();
        xs.chunks(dim)
            .flat_map(|row| {
                row.iter()
                    .zip(self.mean.iter().zip(&scale))
                    .map(|(&x, (m, s))| ((x as f64 - m) * s).clamp(-clip, clip) as f32)
            })
            .collect()
    }
}

/// gym's `NormalizeReward` plus clipping: rewards are divided by the running
/// std of each env's discounted return, so their scale is stable over
/// training whatever the task's reward units.
#[derive(Debug, Clone, PartialEq)]
pub struct RewardScaler {
    /// Statistics of the discounted return (one dimension).
    pub return_rms: RunningMeanStd,
    /// Per-env discounted return so far in the current episode.
    pub returns: Vec<f64>,
    /// Discount factor of the return.
    pub gamma: f64,
    /// Scaled rewards are clipped to ±this.
    pub clip: f64,
}

impl RewardScaler {
    /// A scaler for `gamma` and `clip` with fresh statistics.
    pub fn new(gamma: f64, clip: f64) -> Self {
        RewardScaler {
            return_rms: RunningMeanStd::new(1),
            returns: Vec::new(),
            gamma,
            clip,
        }
    }

    /// Scales one step's rewards (one per env). `dones[i]` ends env i's
    /// episode after this reward, so its return restarts at 0. A change in
    /// the number of envs restarts all returns.
    pub fn scale(&mut self, rewards: &[f32], dones: &[bool]) -> Vec<f32> {
        if self.returns.len() != rewards.len() {
            self.returns = vec![0.0; rewards.len()];
        }
        for (g, &r) in self.returns.iter_mut().zip(rewards) {
            *g = *g * self.gamma + r as f64;
        }
        let gs: Vec<f32> = self.returns.iter().map(|&g| g as f32).collect();
        self.return_rms.update(&gs);
        let std = (self.return_rms.var[0] + 1e-8).sqrt();
        for (g, &d) in self.returns.iter_mut().zip(dones) {
            if d {
                *g = 0.0;
            }
        }
        rewards
            .iter()
            .map(|&r| (r as f64 / std).clamp(-self.clip, self.clip) as f32)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn data(n: usize, dim: usize) -> Vec<f32> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        (0..n * dim)
            .map(|i| rng.gen_range(-1.0f32..1.0) * (1 + i % dim) as f32 + 3.0 * (i % dim) as f32)
            .collect()
    }

    /// Mean and population variance per column, computed directly.
    fn batch_moments(xs: &[f32], dim: usize) -> (Vec<f64>, Vec<f64>) {
        let n = (xs.len() / dim) as f64;
        let mut mean = vec![0.0; dim];
        for (i, &x) in xs.iter().enumerate() {
            mean[i % dim] += x as f64 / n;
        }
        let mut var = vec![0.0; dim];
        for (i, &x) in xs.iter().enumerate() {
            var[i % dim] += (x as f64 - mean[i % dim]).powi(2) / n;
        }
        (mean, var)
    }

    #[test]
    fn chunked_updates_equal_batch_statistics() {
        let dim = 3;
        let xs = data(1000, dim);
        let (mean, var) = batch_moments(&xs, dim);

        let mut chunked = RunningMeanStd::new(dim);
        for (k, chunk) in xs.chunks(dim * 37).enumerate() {
            chunked.update(chunk);
            if k == 3 {
                chunked.update(&[]);
            }
        }
        let mut whole = RunningMeanStd::new(dim);
        whole.update(&xs);

        assert!((chunked.count - (1000.0 + 1e-4)).abs() < 1e-9);
        for i in 0..dim {
            // The epsilon-count prior (mean 0, var 1, weight 1e-4) shifts the
            // result by O(1e-7) relative to the plain batch moments.
            assert!((chunked.mean[i] - mean[i]).abs() < 1e-5 * (1.0 + mean[i].abs()));
            assert!((chunked.var[i] - var[i]).abs() < 1e-5 * var[i].max(1.0));
            assert!((chunked.mean[i] - whole.mean[i]).abs() < 1e-12 * (1.0 + mean[i].abs()));
            assert!((chunked.var[i] - whole.var[i]).abs() < 1e-10 * var[i]);
        }
    }

    #[test]
    fn normalize_standardizes_and_clips() {
        let dim = 2;
        let xs = data(500, dim);
        let mut rms = RunningMeanStd::new(dim);
        rms.update(&xs);
        let z = rms.normalize(&xs, 10.0);
        let (m, v) = batch_moments(&z, dim);
        for i in 0..dim {
            assert!(m[i].abs() < 1e-4, "mean {}", m[i]);
            assert!((v[i] - 1.0).abs() < 1e-3, "var {}", v[i]);
        }
        let far = rms.normalize(&[1e9, -1e9], 5.0);
        assert_eq!(far, vec![5.0, -5.0]);
    }

    #[test]
    fn reward_scaler_tracks_discounted_return_and_resets_on_done() {
        let mut s = RewardScaler::new(0.5, 100.0);
        // Env 0 ends its episode at step 1, env 1 never does.
        s.scale(&[1.0, 1.0], &[false, false]);
        assert_eq!(s.returns, vec![1.0, 1.0]);
        s.scale(&[2.0, 2.0], &[true, false]);
        assert_eq!(s.returns, vec![0.0, 2.5]);
        s.scale(&[4.0, 4.0], &[false, false]);
        assert_eq!(s.returns, vec![4.0, 5.25]);

        // Output is reward / std of all returns seen (before reset).
        let mut expect = RunningMeanStd::new(1);
        expect.update(&[1.0, 1.0]);
        expect.update(&[2.5, 2.5]);
        expect.update(&[4.0, -2.75]);
        let mut t = RewardScaler::new(0.5, 100.0);
        t.scale(&[1.0, 1.0], &[false, false]);
        t.scale(&[2.0, 2.0], &[true, false]);
        let out = t.scale(&[4.0, -4.0], &[false, false]);
        let std = (expect.var[0] + 1e-8).sqrt();
        assert!((out[0] as f64 - 4.0 / std).abs() < 1e-5);
        assert!((out[1] as f64 + 4.0 / std).abs() < 1e-5);
    }

    #[test]
    fn reward_scaler_clips() {
        let mut s = RewardScaler::new(0.99, 2.0);
        s.scale(&[0.01; 4], &[false; 4]);
        let out = s.scale(&[1000.0, -1000.0, 0.0, 0.0], &[false; 4]);
        assert_eq!(&out[..2], &[2.0, -2.0]);
    }
}
