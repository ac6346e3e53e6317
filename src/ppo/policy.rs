//! Actor-critic networks as in CleanRL's `ppo_continuous_action.py`: an
//! actor MLP giving the Gaussian mean, a state-independent log-std, and a
//! separate critic MLP; tanh hidden activations; orthogonal init.

use super::config::PpoConfig;
use super::fused::{bias_add, bias_tanh};
use super::init::orthogonal;
use super::random::{rng_for, INIT_STREAM};
use candle_core::{DType, Device, Result, Tensor, Var};
use candle_nn::{Init, Linear, VarBuilder, VarMap};
use rand_chacha::ChaCha8Rng;

/// A multilayer perceptron with tanh between layers and a linear output.
#[derive(Debug)]
pub struct Mlp {
    /// Layers from input to output, weights `[out, in]` as PyTorch's
    /// `nn.Linear` stores them, so checkpoints map onto it directly.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// Layers `<prefix>.0`, `<prefix>.2`, ... (the indices of a PyTorch
    /// `nn.Sequential(Linear, Tanh, ...)`) created in `vb`'s VarMap:
    /// orthogonal weights (hidden gain sqrt(2), output `head_gain`) and
    /// zero biases, CleanRL's `layer_init`.
    fn new(
        vb: &VarBuilder,
        varmap: &VarMap,
        widths: &[usize],
        head_gain: f64,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self> {
        let n = widths.len() - 1;
        let layers = (0..n)
            .map(|i| {
                let (in_dim, out_dim) = (widths[i], widths[i + 1]);
                let gain = if i + 1 == n { head_gain } else { 2f64.sqrt() };
                let vb = vb.pp(2 * i);
                let weight = vb.get_with_hints((out_dim, in_dim), "weight", Init::Const(0.0))?;
                let w = orthogonal(out_dim, in_dim, gain, rng);
                var(varmap, &format!("{}.weight", vb.prefix()))?.set(&Tensor::from_vec(
                    w,
                    (out_dim, in_dim),
                    vb.device(),
                )?)?;
                let bias = vb.get_with_hints(out_dim, "bias", Init::Const(0.0))?;
                Ok(Linear::new(weight, Some(bias)))
            })
            .collect::<Result<_>>()?;
        Ok(Mlp { layers })
    }

    /// `x [n, in] -> [n, out]`; `track` records the graph for backprop.
    ///
    /// Not `candle_nn::Linear::forward` + `tanh`: with the fused bias+tanh
    /// ops of `fused.rs` a production-sized update (`ppo::smoke::timing`)
    /// takes 23 ms per minibatch against 44 ms, and `act` 220 us against
    /// 420 us (medians of 3 alternating runs, with the loop body swapped
    /// for `Module::forward` and `tanh`; machine busy, load 5.5).
    pub fn forward(&self, x: &Tensor, track: bool) -> Result<Tensor> {
        let mut h = x.clone();
        let last = self.layers.len().saturating_sub(1);
        for (i, layer) in self.layers.iter().enumerate() {
            let Some(b) = layer.bias() else {
                candle_core::bail!("policy layer {i} has no bias");
            };
            let w = layer.weight();
            let (w, b) = if track {
                (w.clone(), b.clone())
            } else {
                (w.detach(), b.detach())
            };
            let z = h.matmul(&w.t()?)?;
            h = if i < last {
                bias_tanh(&z, &b)?
            } else {
                bias_add(&z, &b)?
            };
        }
        Ok(h)
    }
}

/// The variable `name` of `varmap`.
fn var(varmap: &VarMap, name: &str) -> Result<Var> {
    let map = varmap
        .data()
        .lock()
        .map_err(|_| candle_core::Error::Msg("policy VarMap lock poisoned".into()))?;
    match map.get(name) {
        Some(v) => Ok(v.clone()),
        None => candle_core::bail!("policy has no parameter {name}"),
    }
}

/// The actor-critic: Gaussian policy `N(actor(obs), exp(log_std)^2)` and
/// value `critic(obs)`, both on already normalized observations.
pub struct Policy {
    /// Maps observations to action means.
    pub actor: Mlp,
    /// Maps observations to state values.
    pub critic: Mlp,
    /// Log standard deviation per action dimension, `[1, act_dim]`.
    pub log_std: Var,
    /// Every parameter, by checkpoint name (candle-nn's store, which the
    /// `VarBuilder` created them in).
    varmap: VarMap,
    /// The same variables in checkpoint order.
    params: Vec<(String, Var)>,
    obs_dim: usize,
    act_dim: usize,
}

impl std::fmt::Debug for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // VarMap has no Debug; `params` shows the same variables.
        f.debug_struct("Policy")
            .field("actor", &self.actor)
            .field("critic", &self.critic)
            .field("log_std", &self.log_std)
            .field("params", &self.params)
            .field("obs_dim", &self.obs_dim)
            .field("act_dim", &self.act_dim)
            .finish_non_exhaustive()
    }
}

impl Policy {
    /// Networks sized by `config`, initialized deterministically from `seed`.
    pub fn new(obs_dim: usize, act_dim: usize, config: &PpoConfig, seed: u64) -> Result<Self> {
        let dev = Device::Cpu;
        let mut rng = rng_for(seed, INIT_STREAM);
        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &dev);
        let widths = |hidden: &[usize], out: usize| {
            let mut w = vec![obs_dim];
            w.extend_from_slice(hidden);
            w.push(out);
            w
        };
        let actor_widths = widths(&config.actor_hidden, act_dim);
        let actor = Mlp::new(&vb.pp("actor"), &varmap, &actor_widths, 0.01, &mut rng)?;
        let critic_widths = widths(&config.critic_hidden, 1);
        let critic = Mlp::new(&vb.pp("critic"), &varmap, &critic_widths, 1.0, &mut rng)?;
        vb.get_with_hints((1, act_dim), "log_std", Init::Const(config.init_log_std))?;
        // Checkpoint order: actor layers, critic layers, log_std.
        let mut names = Vec::new();
        for (prefix, mlp) in [("actor", &actor), ("critic", &critic)] {
            for i in 0..mlp.layers.len() {
                names.push(format!("{prefix}.{}.weight", 2 * i));
                names.push(format!("{prefix}.{}.bias", 2 * i));
            }
        }
        names.push("log_std".into());
        let params = names
            .into_iter()
            .map(|n| var(&varmap, &n).map(|v| (n, v)))
            .collect::<Result<Vec<_>>>()?;
        Ok(Policy {
            actor,
            critic,
            log_std: var(&varmap, "log_std")?,
            varmap,
            params,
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
    /// layers, critic layers, `log_std` (PyTorch's names: `actor.0.weight`,
    /// `actor.0.bias`, `actor.2.weight`, ...).
    pub fn named_vars(&self) -> Vec<(String, Var)> {
        self.params.clone()
    }

    /// The parameters as candle-nn's store, under the same names (e.g. for
    /// `VarMap::save`, or a `VarBuilder` over them).
    pub fn varmap(&self) -> &VarMap {
        &self.varmap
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
        assert_eq!(p.actor.layers[0].weight().dims(), &[32, 10]);
        assert_eq!(p.actor.layers[2].weight().dims(), &[3, 16]);
        assert_eq!(p.critic.layers[1].weight().dims(), &[1, 24]);
        assert_eq!(p.log_std_values()?, vec![-0.5; 3]);

        // Actor head gain 0.01: each output row has norm 0.01.
        let head = p.actor.layers[2].weight().to_vec2::<f32>()?;
        for row in head {
            let norm = row.iter().map(|x| x * x).sum::<f32>().sqrt();
            assert!((norm - 0.01).abs() < 1e-6, "{norm}");
        }
        for layer in p.actor.layers.iter().chain(&p.critic.layers) {
            let bias = layer.bias().map(|b| b.to_vec1::<f32>()).transpose()?;
            assert!(bias.is_some_and(|b| b.iter().all(|&x| x == 0.0)));
        }

        let x = Tensor::ones((5, 10), DType::F32, &Device::Cpu)?;
        assert_eq!(p.mean(&x, false)?.dims(), &[5, 3]);
        assert_eq!(p.value(&x, true)?.dims(), &[5]);

        // The VarMap holds exactly these variables under these names.
        let map = p
            .varmap()
            .data()
            .lock()
            .map_err(|_| candle_core::Error::Msg("lock".into()))?;
        assert_eq!(map.len(), names.len());
        for (name, v) in p.named_vars() {
            assert!(
                map.get(&name)
                    .is_some_and(|m| m.as_tensor().id() == v.as_tensor().id()),
                "{name}"
            );
        }
        Ok(())
    }

    #[test]
    fn init_is_the_seeded_orthogonal_sequence() -> Result<()> {
        // Same draws in the same order as before the VarMap: actor layers,
        // then critic layers, from the seed's INIT_STREAM.
        let config = PpoConfig {
            actor_hidden: vec![12, 6],
            critic_hidden: vec![9],
            ..PpoConfig::default()
        };
        let p = Policy::new(5, 2, &config, 42)?;
        let mut rng = rng_for(42, INIT_STREAM);
        let r2 = 2f64.sqrt();
        let shapes = [
            (12, 5, r2),
            (6, 12, r2),
            (2, 6, 0.01),
            (9, 5, r2),
            (1, 9, 1.0),
        ];
        let layers = p.actor.layers.iter().chain(&p.critic.layers);
        for (layer, &(rows, cols, gain)) in layers.zip(&shapes) {
            let want = orthogonal(rows, cols, gain, &mut rng);
            assert_eq!(layer.weight().flatten_all()?.to_vec1::<f32>()?, want);
        }
        Ok(())
    }

    #[test]
    fn forward_matches_candle_nn_linear_and_tanh() -> Result<()> {
        use candle_nn::Module;
        let config = PpoConfig {
            actor_hidden: vec![16, 8],
            ..PpoConfig::default()
        };
        let p = Policy::new(7, 3, &config, 1)?;
        // A non-zero bias so that the bias path is exercised too.
        for (name, v) in p.named_vars() {
            if name.ends_with("bias") {
                v.set(&Tensor::rand(-1f32, 1.0, v.shape(), &Device::Cpu)?)?;
            }
        }
        let x = Tensor::randn(0f32, 1.0, (11, 7), &Device::Cpu)?;
        let mut reference = x.clone();
        let last = p.actor.layers.len() - 1;
        for (i, layer) in p.actor.layers.iter().enumerate() {
            reference = layer.forward(&reference)?;
            if i < last {
                reference = reference.tanh()?;
            }
        }
        for track in [false, true] {
            let diff = (p.mean(&x, track)? - &reference)?
                .abs()?
                .flatten_all()?
                .max(0)?;
            assert!(diff.to_scalar::<f32>()? < 1e-5, "track {track}");
        }
        Ok(())
    }
}
