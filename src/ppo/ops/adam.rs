//! Adam over flat buffers, with visible state (moments and step count) so
//! that training can resume exactly from a checkpoint, and PyTorch-style
//! global gradient-norm clipping before each step.
//!
//! The moments are ONE flat buffer over all parameters (θ's order, see
//! `layout.rs`), and a step is one pass that reads each gradient, applies
//! the clip's scale, updates both moments and writes the parameter in
//! place: no copies of parameters or gradients, no per-tensor ops.

use super::kernels::{adam_update, AdamStep};

/// Adam's hyper-parameters.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AdamConfig {
    /// Step size.
    pub learning_rate: f64,
    /// Added to the bias-corrected root second moment.
    pub eps: f64,
    /// Gradients are scaled together to this global L2 norm before each
    /// step (PyTorch's `clip_grad_norm_`); `None` does not clip.
    pub max_grad_norm: Option<f64>,
}

/// What a checkpoint saves of Adam (PyTorch's formula, no weight decay).
#[derive(Debug, Clone, PartialEq)]
pub struct AdamState {
    /// Decay of the first moment.
    pub beta1: f64,
    /// Decay of the second moment.
    pub beta2: f64,
    /// Added to the bias-corrected root second moment.
    pub eps: f64,
    /// Steps taken so far.
    pub step: u64,
    /// First moment of every parameter, flat (θ's order, see `layout.rs`).
    pub m: Vec<f32>,
    /// Second moment, laid out as `m`.
    pub v: Vec<f32>,
}

/// Adam over one flat parameter buffer.
#[derive(Debug)]
pub(crate) struct Adam {
    learning_rate: f64,
    max_grad_norm: Option<f64>,
    /// Global gradient norm of the last step, before clipping.
    grad_norm: f64,
    pub(crate) state: AdamState,
}

impl Adam {
    /// Adam for `len` parameters, moments at zero.
    pub(crate) fn new(len: usize, config: AdamConfig) -> Adam {
        Adam {
            state: AdamState {
                beta1: 0.9,
                beta2: 0.999,
                eps: config.eps,
                step: 0,
                m: vec![0.0; len],
                v: vec![0.0; len],
            },
            learning_rate: config.learning_rate,
            max_grad_norm: config.max_grad_norm,
            grad_norm: 0.0,
        }
    }

    /// Sets the step size (annealing).
    pub(crate) fn set_learning_rate(&mut self, lr: f64) {
        self.learning_rate = lr;
    }

    /// The moments and step count.
    pub fn state(&self) -> &AdamState {
        &self.state
    }

    /// Global gradient norm (before clipping) of the last step.
    pub fn grad_norm(&self) -> f64 {
        self.grad_norm
    }

    /// One step of the parameters `x` from their gradient `grad`, whose
    /// squared L2 norm the caller already has (summing the data-parallel
    /// halves computes it on the way); an error names a length mismatch.
    pub(crate) fn step(&mut self, x: &mut [f32], grad: &[f32], norm_sq: f64) -> Result<(), String> {
        let n = self.state.m.len();
        if grad.len() != n || x.len() != n {
            return Err(format!(
                "adam: {} parameters and a gradient of {} for {n} moments",
                x.len(),
                grad.len()
            ));
        }
        let s = self.begin_step(norm_sq);
        adam_update(s, x, grad, &mut self.state.m, &mut self.state.v);
        Ok(())
    }

    /// Counts the step and returns its scalars, the clip's scale from the
    /// squared gradient norm (PyTorch's `clip_grad_norm_`, including its
    /// 1e-6).
    fn begin_step(&mut self, norm_sq: f64) -> AdamStep {
        self.grad_norm = norm_sq.sqrt();
        let grad_scale = match self.max_grad_norm {
            Some(max) => {
                let coef = max / (self.grad_norm + 1e-6);
                if coef < 1.0 {
                    coef as f32
                } else {
                    1.0
                }
            }
            None => 1.0,
        };
        let s = &mut self.state;
        s.step += 1;
        let t = s.step as f64;
        let bc1 = 1.0 - s.beta1.powf(t);
        let bc2_sqrt = (1.0 - s.beta2.powf(t)).sqrt();
        AdamStep {
            grad_scale,
            beta1: s.beta1 as f32,
            beta2: s.beta2 as f32,
            // As PyTorch: 1 - beta in f64, then f32 (1 - 0.999f32 is 4.7e-5 off).
            one_minus_beta1: (1.0 - s.beta1) as f32,
            one_minus_beta2: (1.0 - s.beta2) as f32,
            step_size: (self.learning_rate / bc1) as f32,
            inv_bc2_sqrt: (1.0 / bc2_sqrt) as f32,
            eps: s.eps as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-tensor Adam this one replaced: moments per tensor, the clip
    /// as its own pass, then a pass per tensor on copies.
    struct PerTensorAdam {
        lr: f64,
        eps: f64,
        max_norm: f64,
        step: u64,
        m: Vec<Vec<f32>>,
        v: Vec<Vec<f32>>,
    }

    impl PerTensorAdam {
        fn step(&mut self, params: &mut [Vec<f32>], grads: &[Vec<f32>]) {
            let mut grads = grads.to_vec();
            let total = grads
                .iter()
                .flatten()
                .map(|&x| x as f64 * x as f64)
                .sum::<f64>()
                .sqrt();
            let coef = self.max_norm / (total + 1e-6);
            if coef < 1.0 {
                grads.iter_mut().flatten().for_each(|x| *x *= coef as f32);
            }
            self.step += 1;
            let t = self.step as f64;
            let step_size = (self.lr / (1.0 - 0.9f64.powf(t))) as f32;
            let inv = (1.0 / (1.0 - 0.999f64.powf(t)).sqrt()) as f32;
            let (c1, c2) = ((1.0 - 0.9f64) as f32, (1.0 - 0.999f64) as f32);
            for (((p, g), m), v) in params
                .iter_mut()
                .zip(&grads)
                .zip(&mut self.m)
                .zip(&mut self.v)
            {
                for (((x, &gi), mi), vi) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut())
                {
                    *mi = 0.9f32 * *mi + c1 * gi;
                    *vi = 0.999f32 * *vi + c2 * gi * gi;
                    *x -= step_size * *mi / (vi.sqrt() * inv + self.eps as f32);
                }
            }
        }
    }

    fn sum_sq(g: &[f32]) -> f64 {
        g.iter().map(|&x| x as f64 * x as f64).sum()
    }

    #[test]
    fn flat_adam_equals_the_per_tensor_adam() {
        let sizes = [15, 7, 4];
        let init: Vec<Vec<f32>> = sizes
            .iter()
            .enumerate()
            .map(|(k, &n)| (0..n).map(|i| (i as f32 * 0.37 + k as f32).sin()).collect())
            .collect();
        let config = AdamConfig {
            learning_rate: 0.01,
            eps: 1e-5,
            max_grad_norm: Some(0.5),
        };
        let mut flat_x: Vec<f32> = init.iter().flatten().copied().collect();
        let mut flat = Adam::new(flat_x.len(), config);
        let mut reference = PerTensorAdam {
            lr: 0.01,
            eps: 1e-5,
            max_norm: 0.5,
            step: 0,
            m: init.iter().map(|x| vec![0.0; x.len()]).collect(),
            v: init.iter().map(|x| vec![0.0; x.len()]).collect(),
        };
        let mut params = init.clone();
        for step in 0..6 {
            // Gradients of growing size: clipped in the later steps only.
            let grads: Vec<Vec<f32>> = params
                .iter()
                .map(|p| p.iter().map(|x| 0.05 * step as f32 * (x + 0.3)).collect())
                .collect();
            let g: Vec<f32> = grads.iter().flatten().copied().collect();
            flat.step(&mut flat_x, &g, sum_sq(&g))
                .unwrap_or_else(|e| panic!("{e}"));
            reference.step(&mut params, &grads);
            let want: Vec<f32> = params.iter().flatten().copied().collect();
            assert_eq!(flat_x, want, "step {step}");
            let moments: Vec<f32> = reference.m.iter().flatten().copied().collect();
            assert_eq!(flat.state().m, moments);
        }
    }

    #[test]
    fn first_steps_match_the_closed_form() {
        // Step 1 of Adam moves each parameter by lr * g/(|g| + eps')
        // (bias correction makes m_hat = g, v_hat = g^2).
        let mut x = vec![1.0f32, -2.0, 0.5];
        let config = AdamConfig {
            learning_rate: 0.1,
            eps: 1e-8,
            max_grad_norm: None,
        };
        let mut adam = Adam::new(3, config);
        let g = [0.5f32, -4.0, 0.0];
        adam.step(&mut x, &g, sum_sq(&g))
            .unwrap_or_else(|e| panic!("{e}"));
        assert!((x[0] - 0.9).abs() < 1e-6);
        assert!((x[1] + 1.9).abs() < 1e-6);
        assert_eq!(x[2], 0.5);
        assert!((adam.grad_norm() - 0.5f64.hypot(4.0)).abs() < 1e-6);
        // Step 2 with the same gradient: m_hat = g, v_hat = g^2 again.
        adam.step(&mut x, &g, sum_sq(&g))
            .unwrap_or_else(|e| panic!("{e}"));
        assert!((x[0] - 0.8).abs() < 1e-5);
        assert!((x[1] + 1.8).abs() < 1e-5);
        let s = adam.state();
        assert_eq!(s.step, 2);
        // Moments are the exponential averages.
        assert!((s.m[0] - (0.1 * 0.5 * 0.9 + 0.1 * 0.5)).abs() < 1e-7);
        let v = 0.001f32 * 0.25 * 0.999 + 0.001 * 0.25;
        assert!((s.v[0] - v).abs() < 1e-9);
    }

    #[test]
    fn a_step_clips_the_global_norm_and_checks_lengths() {
        let mut x = vec![0.0f32; 3];
        let config = AdamConfig {
            learning_rate: 0.1,
            eps: 1e-8,
            max_grad_norm: Some(1.0),
        };
        let mut adam = Adam::new(3, config);
        // A zero gradient leaves its parameters and moments at zero.
        adam.step(&mut x, &[3.0, 0.0, 0.0], 9.0)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(adam.grad_norm(), 3.0);
        let s = adam.state();
        // Clipped to norm 1 before the moments: m = 0.1 * 3 / 3.
        assert!((s.m[0] - 0.1).abs() < 1e-6, "{}", s.m[0]);
        assert_eq!(s.m[1..], [0.0, 0.0]);
        assert_eq!(x[1..], [0.0, 0.0]);
        assert!(adam.step(&mut x, &[1.0], 1.0).is_err());
    }
}
