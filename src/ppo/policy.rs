//! The actor-critic's parameters and its forward for acting: θ, one flat
//! vector laid out by `network.rs` (the architecture), run through the same
//! `ops::forward` the update learns through.

use super::config::PpoConfig;
use super::network;
use super::ops::{forward, ParamLayout, Products, Rows, Workspace};
use std::sync::Arc;

/// One parameter tensor of the policy as a checkpoint names it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param<'a> {
    /// PyTorch's name: `actor.0.weight`, `actor.0.bias`, ..., `log_std`.
    pub name: &'a str,
    /// Its shape (weights `[out, in]`, as `nn.Linear` stores them;
    /// `log_std` `[1, act_dim]`).
    pub shape: &'a [usize],
    /// Its values, row-major.
    pub values: &'a [f32],
}

/// The actor-critic: Gaussian policy `N(actor(obs), exp(log_std)^2)` and
/// value `critic(obs)`, both on already normalized observations.
#[derive(Debug, Clone)]
pub struct Policy {
    layout: Arc<ParamLayout>,
    theta: Vec<f32>,
}

/// What the networks make of a batch of observations.
#[derive(Debug, Clone, PartialEq)]
pub struct Heads {
    /// Action means, `[n * act_dim]`.
    pub mean: Vec<f32>,
    /// State values, `[n]`.
    pub value: Vec<f32>,
}

impl Policy {
    /// Networks sized by `config`, initialized deterministically from `seed`
    /// (see `network.rs`).
    pub fn new(obs_dim: usize, act_dim: usize, config: &PpoConfig, seed: u64) -> Policy {
        let layout = network::layout(obs_dim, act_dim, config);
        let theta = network::init(&layout, config, seed);
        Policy {
            layout: Arc::new(layout),
            theta,
        }
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.layout.obs_dim
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.layout.act_dim
    }

    /// Where each parameter lives in θ.
    pub(crate) fn layout(&self) -> &Arc<ParamLayout> {
        &self.layout
    }

    /// Action means and values of `n` rows of NORMALIZED observations
    /// (`norm_obs.len() == n * obs_dim`, which the caller checks). A row's
    /// results do not depend on the rows beside it.
    pub fn heads(&self, norm_obs: &[f32], n: usize) -> Heads {
        let (od, ad) = (self.obs_dim(), self.act_dim());
        let hw = self.layout.heads_width();
        let mut heads = vec![0.0f32; n * hw];
        let x = Rows::dense(norm_obs, n, od);
        let mut ws = Workspace::default();
        forward(
            &self.layout,
            Products::RowWise,
            x,
            &self.theta,
            &mut ws,
            &mut heads,
        );
        let rows = heads.chunks_exact(hw);
        Heads {
            mean: rows.clone().flat_map(|r| r[..ad].iter().copied()).collect(),
            value: rows.map(|r| r[2 * ad]).collect(),
        }
    }

    /// Current log standard deviations, one per action dimension.
    pub fn log_std_values(&self) -> Vec<f32> {
        let l = self.layout.log_std;
        self.theta[l..l + self.act_dim()].to_vec()
    }

    /// Every parameter with its checkpoint name, in a fixed order: actor
    /// layers, critic layers, `log_std` (PyTorch's names and shapes).
    pub fn params(&self) -> Vec<Param<'_>> {
        self.layout
            .named
            .iter()
            .enumerate()
            .map(|(i, (name, _, shape))| Param {
                name,
                shape,
                values: self.layout.block(&self.theta, i),
            })
            .collect()
    }

    /// θ: every parameter in one flat vector (see `ops::ParamLayout`).
    pub fn theta(&self) -> &[f32] {
        &self.theta
    }

    /// θ, writable (the update, a checkpoint, a snapshot's refresh).
    pub(crate) fn theta_mut(&mut self) -> &mut [f32] {
        &mut self.theta
    }

    /// Parameter `i` (in [`Policy::params`]' order), writable.
    pub(crate) fn param_mut(&mut self, i: usize) -> &mut [f32] {
        self.layout.block_mut(&mut self.theta, i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_names_and_heads() {
        let config = PpoConfig {
            actor_hidden: vec![32, 16],
            critic_hidden: vec![24],
            init_log_std: -0.5,
            ..PpoConfig::default()
        };
        let p = Policy::new(10, 3, &config, 0);
        let params = p.params();
        let names: Vec<&str> = params.iter().map(|q| q.name).collect();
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
        assert_eq!(params[0].shape, [32, 10]);
        assert_eq!(params[4].shape, [3, 16]);
        assert_eq!(params[8].shape, [1, 24]);
        assert_eq!(params[10].shape, [1, 3]);
        let total: usize = params.iter().map(|q| q.values.len()).sum();
        assert_eq!(total, p.theta().len());
        assert_eq!(p.log_std_values(), vec![-0.5; 3]);

        let heads = p.heads(&[1.0; 50], 5);
        assert_eq!((heads.mean.len(), heads.value.len()), (15, 5));
        // Zero biases and equal rows: equal outputs.
        assert!(heads.value.iter().all(|&v| v == heads.value[0]));
    }
}
