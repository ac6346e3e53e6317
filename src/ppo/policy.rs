//! Actor-critic networks as in CleanRL's `ppo_continuous_action.py`: an
//! actor MLP giving the Gaussian mean, a state-independent log-std, and a
//! separate critic MLP; tanh hidden activations; orthogonal init.

use super::config::PpoConfig;
use super::fused::{bias_add, bias_tanh};
use super::init::orthogonal;
use super::random::{rng_for, INIT_STREAM};
use candle_core::{DType, Device, Result, Tensor, Var};
use rand_chacha::ChaCha8Rng;

/// One affine layer `y = x W^T + b`, weights `[out, in]` as PyTorch stores
/// them, so checkpoints map onto `nn.Linear` directly.
#[derive(Debug)]
pub struct Linear {
    /// Weight `[out, in]`.
    pub weight: Var,
    /// Bias `[out]`.
    pub bias: Var,
}

impl Linear {
    /// Orthogonal weights with `gain`, zero bias (CleanRL's `layer_init`).
    fn new(
        in_dim: usize,
        out_dim: usize,
        gain: f64,
        rng: &mut ChaCha8Rng,
        dev: &Device,
    ) -> Result<Self> {
        let w = orthogonal(out_dim, in_dim, gain, rng);
        Ok(Linear {
            weight: Var::from_vec(w, (out_dim, in_dim), dev)?,
            bias: Var::zeros(out_dim, DType::F32, dev)?,
        })
    }

    /// `act(x W^T + b)` with tanh or identity; `track` records the graph.
    fn forward(&self, x: &Tensor, tanh: bool, track: bool) -> Result<Tensor> {
        let (w, b) = if track {
            (
                self.weight.as_tensor().clone(),
                self.bias.as_tensor().clone(),
            )
        } else {
            (
                self.weight.as_detached_tensor(),
                self.bias.as_detached_tensor(),
            )
        };
        let z = x.matmul(&w.t()?)?;
        if tanh {
            bias_tanh(&z, &b)
        } else {
            bias_add(&z, &b)
        }
    }
}

/// A multilayer perceptron with tanh between layers and a linear output.
#[derive(Debug)]
pub struct Mlp {
    /// Layers from input to output.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// Hidden layers with gain sqrt(2), output layer with `head_gain`.
    fn new(
        in_dim: usize,
        hidden: &[usize],
        out_dim: usize,
        head_gain: f64,
        rng: &mut ChaCha8Rng,
        dev: &Device,
    ) -> Result<Self> {
        let mut widths = vec![in_dim];
        widths.extend_from_slice(hidden);
        widths.push(out_dim);
        let n = widths.len() - 1;
        let layers = (0..n)
            .map(|i| {
                let gain = if i + 1 == n { head_gain } else { 2f64.sqrt() };
                Linear::new(widths[i], widths[i + 1], gain, rng, dev)
            })
            .collect::<Result<_>>()?;
        Ok(Mlp { layers })
    }

    /// `x [n, in] -> [n, out]`; `track` records the graph for backprop.
    pub fn forward(&self, x: &Tensor, track: bool) -> Result<Tensor> {
        let mut h = x.clone();
        let last = self.layers.len().saturating_sub(1);
        for (i, layer) in self.layers.iter().enumerate() {
            h = layer.forward(&h, i < last, track)?;
        }
        Ok(h)
    }

    /// Parameters named as in a PyTorch `nn.Sequential(Linear, Tanh, ...)`:
    /// `<prefix>.0.weight`, `<prefix>.0.bias`, `<prefix>.2.weight`, ...
    fn named_vars(&self, prefix: &str, out: &mut Vec<(String, Var)>) {
        for (i, layer) in self.layers.iter().enumerate() {
            out.push((format!("{prefix}.{}.weight", 2 * i), layer.weight.clone()));
            out.push((format!("{prefix}.{}.bias", 2 * i), layer.bias.clone()));
        }
    }
}

/// The actor-critic: Gaussian policy `N(actor(obs), exp(log_std)^2)` and
/// value `critic(obs)`, both on already normalized observations.
#[derive(Debug)]
pub struct Policy {
    /// Maps observations to action means.
    pub actor: Mlp,
    /// Maps observations to state values.
    pub critic: Mlp,
    /// Log standard deviation per action dimension, `[1, act_dim]`.
    pub log_std: Var,
    obs_dim: usize,
    act_dim: usize,
}

impl Policy {
    /// Networks sized by `config`, initialized deterministically from `seed`.
    pub fn new(obs_dim: usize, act_dim: usize, config: &PpoConfig, seed: u64) -> Result<Self> {
        let dev = Device::Cpu;
        let mut rng = rng_for(seed, INIT_STREAM);
        let actor = Mlp::new(obs_dim, &config.actor_hidden, act_dim, 0.01, &mut rng, &dev)?;
        let critic = Mlp::new(obs_dim, &config.critic_hidden, 1, 1.0, &mut rng, &dev)?;
        let log_std = Var::from_vec(
            vec![config.init_log_std as f32; act_dim],
            (1, act_dim),
            &dev,
        )?;
        Ok(Policy {
            actor,
            critic,
            log_std,
            obs_dim,
            act_dim,
        })
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Action means `[n, act_dim]` of normalized observations `[n, obs_dim]`.
    pub fn mean(&self, obs: &Tensor, track: bool) -> Result<Tensor> {
        self.actor.forward(obs, track)
    }

    /// State values `[n]` of normalized observations `[n, obs_dim]`.
    pub fn value(&self, obs: &Tensor, track: bool) -> Result<Tensor> {
        self.critic.forward(obs, track)?.squeeze(1)
    }

    /// Every parameter with its checkpoint name, in a fixed order: actor
    /// layers, critic layers, `log_std`.
    pub fn named_vars(&self) -> Vec<(String, Var)> {
        let mut out = Vec::new();
        self.actor.named_vars("actor", &mut out);
        self.critic.named_vars("critic", &mut out);
        out.push(("log_std".into(), self.log_std.clone()));
        out
    }

    /// Current log standard deviations, one per action dimension.
    pub fn log_std_values(&self) -> Result<Vec<f32>> {
        self.log_std.as_tensor().flatten_all()?.to_vec1()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_names_and_cleanrl_init() -> Result<()> {
        let config = PpoConfig {
            actor_hidden: vec![32, 16],
            critic_hidden: vec![24],
            init_log_std: -0.5,
            ..PpoConfig::default()
        };
        let p = Policy::new(10, 3, &config, 0)?;
        let names: Vec<String> = p.named_vars().into_iter().map(|(n, _)| n).collect();
        assert_eq!(
            names,
            [
                "actor.0.weight",
                "actor.0.bias",
                "actor.2.weight",
                "actor.2.bias",
                "actor.4.weight",
                "actor.4.bias",
                "critic.0.weight",
                "critic.0.bias",
                "critic.2.weight",
                "critic.2.bias",
                "log_std"
            ]
        );
        assert_eq!(p.actor.layers[0].weight.dims(), &[32, 10]);
        assert_eq!(p.actor.layers[2].weight.dims(), &[3, 16]);
        assert_eq!(p.critic.layers[1].weight.dims(), &[1, 24]);
        assert_eq!(p.log_std_values()?, vec![-0.5; 3]);

        // Actor head gain 0.01: each output row has norm 0.01.
        let head = p.actor.layers[2].weight.as_tensor().to_vec2::<f32>()?;
        for row in head {
            let norm = row.iter().map(|x| x * x).sum::<f32>().sqrt();
            assert!((norm - 0.01).abs() < 1e-6, "{norm}");
        }
        let bias = p.actor.layers[0].bias.as_tensor().to_vec1::<f32>()?;
        assert!(bias.iter().all(|&b| b == 0.0));

        let x = Tensor::ones((5, 10), DType::F32, &Device::Cpu)?;
        assert_eq!(p.mean(&x, false)?.dims(), &[5, 3]);
        assert_eq!(p.value(&x, true)?.dims(), &[5]);
        Ok(())
    }
}
