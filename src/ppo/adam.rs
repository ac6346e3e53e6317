//! Adam with visible state (moments and step count) so that training can
//! resume exactly from a checkpoint; candle-nn's optimizer keeps its state
//! private. Includes PyTorch-style global gradient-norm clipping.
//!
//! The update runs on flat `Vec<f32>` copies in one fused pass per
//! parameter rather than as ~10 candle tensor ops per parameter per step.

use candle_core::{Result, Tensor, Var};

/// Adam (Kingma & Ba) with PyTorch's exact formula, without weight decay.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    /// Decay of the first moment.
    pub beta1: f64,
    /// Decay of the second moment.
    pub beta2: f64,
    /// Added to the bias-corrected root second moment.
    pub eps: f64,
    /// Steps taken so far.
    pub step: u64,
    /// First moment per parameter (flattened, same order as the params).
    pub m: Vec<Vec<f32>>,
    /// Second moment per parameter.
    pub v: Vec<Vec<f32>>,
}

impl Adam {
    /// Zeroed state for parameters of the given element counts.
    pub fn new(sizes: &[usize], eps: f64) -> Self {
        Adam {
            beta1: 0.9,
            beta2: 0.999,
            eps,
            step: 0,
            m: sizes.iter().map(|&n| vec![0.0; n]).collect(),
            v: sizes.iter().map(|&n| vec![0.0; n]).collect(),
        }
    }

    /// One step: `params[i] -= lr * m_hat / (sqrt(v_hat) + eps)` using
    /// `grads[i]` (flattened, same order; must match the sizes given to
    /// `new`).
    pub fn step(&mut self, params: &[Var], grads: &[Vec<f32>], lr: f64) -> Result<()> {
        if params.len() != self.m.len() || grads.len() != self.m.len() {
            candle_core::bail!(
                "adam: {} params / {} grads for {} moment buffers",
                params.len(),
                grads.len(),
                self.m.len()
            );
        }
        self.step += 1;
        let t = self.step as f64;
        let bc1 = 1.0 - self.beta1.powf(t);
        let bc2_sqrt = (1.0 - self.beta2.powf(t)).sqrt();
        let step_size = (lr / bc1) as f32;
        // As PyTorch: 1 - beta in f64, then f32 (1 - 0.999f32 is 4.7e-5 off).
        let (b1, b2) = (self.beta1 as f32, self.beta2 as f32);
        let (c1, c2) = ((1.0 - self.beta1) as f32, (1.0 - self.beta2) as f32);
        let inv_bc2_sqrt = (1.0 / bc2_sqrt) as f32;
        let eps = self.eps as f32;
        for (((p, g), m), v) in params.iter().zip(grads).zip(&mut self.m).zip(&mut self.v) {
            let mut data = p.as_tensor().flatten_all()?.to_vec1::<f32>()?;
            if data.len() != g.len() || data.len() != m.len() {
                candle_core::bail!(
                    "adam: parameter of {} elements, gradient {}, moments {}",
                    data.len(),
                    g.len(),
                    m.len()
                );
            }
            for (((x, &gi), mi), vi) in data.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                *mi = b1 * *mi + c1 * gi;
                *vi = b2 * *vi + c2 * gi * gi;
                *x -= step_size * *mi / (vi.sqrt() * inv_bc2_sqrt + eps);
            }
            p.set(&Tensor::from_vec(data, p.shape(), p.device())?)?;
        }
        Ok(())
    }
}

/// Scales all gradients together so their global L2 norm is at most
/// `max_norm` (PyTorch's `clip_grad_norm_`, including its 1e-6); returns
/// the norm before clipping.
pub fn clip_grad_norm(grads: &mut [Vec<f32>], max_norm: f64) -> f64 {
    let total: f64 = grads
        .iter()
        .flat_map(|g| g.iter())
        .map(|&x| (x as f64) * (x as f64))
        .sum::<f64>()
        .sqrt();
    let coef = max_norm / (total + 1e-6);
    if coef < 1.0 {
        let c = coef as f32;
        grads.iter_mut().flatten().for_each(|x| *x *= c);
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;

    #[test]
    fn first_steps_match_the_closed_form() -> Result<()> {
        // Step 1 of Adam moves each parameter by lr * g/(|g| + eps')
        // (bias correction makes m_hat = g, v_hat = g^2).
        let p = Var::from_vec(vec![1.0f32, -2.0, 0.5], 3, &Device::Cpu)?;
        let mut adam = Adam::new(&[3], 1e-8);
        adam.step(std::slice::from_ref(&p), &[vec![0.5, -4.0, 0.0]], 0.1)?;
        let x = p.as_tensor().to_vec1::<f32>()?;
        assert!((x[0] - 0.9).abs() < 1e-6);
        assert!((x[1] + 1.9).abs() < 1e-6);
        assert_eq!(x[2], 0.5);
        // Step 2 with the same gradient: m_hat = g, v_hat = g^2 again.
        adam.step(std::slice::from_ref(&p), &[vec![0.5, -4.0, 0.0]], 0.1)?;
        let x = p.as_tensor().to_vec1::<f32>()?;
        assert!((x[0] - 0.8).abs() < 1e-5);
        assert!((x[1] + 1.8).abs() < 1e-5);
        assert_eq!(adam.step, 2);
        // Moments are the exponential averages.
        assert!((adam.m[0][0] - (0.1 * 0.5 * 0.9 + 0.1 * 0.5)).abs() < 1e-7);
        let v = 0.001f32 * 0.25 * 0.999 + 0.001 * 0.25;
        assert!((adam.v[0][0] - v).abs() < 1e-9);
        Ok(())
    }

    #[test]
    fn clipping_scales_only_when_the_norm_exceeds_the_limit() {
        let mut g = vec![vec![3.0f32], vec![4.0, 0.0]];
        let n = clip_grad_norm(&mut g, 10.0);
        assert_eq!(n, 5.0);
        assert_eq!(g, vec![vec![3.0], vec![4.0, 0.0]]);
        let n = clip_grad_norm(&mut g, 1.0);
        assert_eq!(n, 5.0);
        let after: f64 = g
            .iter()
            .flatten()
            .map(|&x| (x as f64).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((after - 1.0).abs() < 1e-6);
        assert!((g[0][0] / g[1][0] - 0.75).abs() < 1e-6);
    }
}
