//! The flat parameter vector θ the update works on: every weight, bias and
//! the log-std of the actor-critic in ONE buffer, so that the gradient is
//! one tensor, Adam is one loop over one buffer, and the first layers of
//! actor and critic (which read the same observations) are one matrix.
//!
//! Order in θ (each checkpoint tensor is one contiguous block of it):
//! ```text
//! [actor.0.weight; critic.0.weight]   the first layers, stacked: [a1 + c1, obs_dim]
//! [actor.0.bias, critic.0.bias]       [a1 + c1]
//! actor.2.weight, actor.2.bias, ...   the actor's later layers, in order
//! critic.2.weight, critic.2.bias, ... the critic's later layers
//! log_std                             [act_dim]
//! ```
//! Weights are `[out, in]` row-major, as `nn.Linear` (and the checkpoint)
//! stores them; the blocks carry PyTorch's names (`actor.0.weight`, ...,
//! `log_std`), so a checkpoint maps onto θ block by block.

use super::kernels::{bias_tanh_rows, tanh_backward_rows, Rows, RowsMut};

/// The hidden layers' activation (the heads are linear).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Activation {
    /// `tanh`, CleanRL's.
    Tanh,
}

impl Activation {
    /// `y = act(y + b)` on every row.
    pub(crate) fn bias_act_rows(self, y: &mut RowsMut, b: &[f32]) {
        match self {
            Activation::Tanh => bias_tanh_rows(y, b),
        }
    }

    /// The backward through it from its outputs `h`: `g = g * act'(h)`.
    pub(crate) fn backward_rows(self, g: &mut RowsMut, h: Rows) {
        match self {
            Activation::Tanh => tanh_backward_rows(g, h),
        }
    }
}

/// One dense layer's place in θ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Dense {
    /// Offset of the weight `[out, in]`.
    pub w: usize,
    /// Offset of the bias `[out]`.
    pub b: usize,
    /// Input width.
    pub inp: usize,
    /// Output width.
    pub out: usize,
}

/// Where each parameter lives in θ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ParamLayout {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// The stacked first layers: outputs `0..actor_first` are the actor's.
    pub first: Dense,
    /// Width of the actor's first layer.
    pub actor_first: usize,
    /// The hidden layers' activation.
    pub activation: Activation,
    /// The actor's layers after the first (the last is the mean head).
    pub actor: Vec<Dense>,
    /// The critic's layers after the first (the last is the value head).
    pub critic: Vec<Dense>,
    /// Offset of `log_std`.
    pub log_std: usize,
    /// Length of θ.
    pub len: usize,
    /// Every checkpoint tensor in checkpoint order: name, offset, dims.
    pub named: Vec<(String, usize, Vec<usize>)>,
}

impl ParamLayout {
    /// The layout of the actor-critic with these widths (hidden lists
    /// non-empty, as the config validates) and hidden activation.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        actor_hidden: &[usize],
        critic_hidden: &[usize],
        activation: Activation,
    ) -> ParamLayout {
        let widths = |hidden: &[usize], out: usize| {
            let mut w = vec![obs_dim];
            w.extend_from_slice(hidden);
            w.push(out);
            w
        };
        let (aw, cw) = (widths(actor_hidden, act_dim), widths(critic_hidden, 1));
        let (a1, c1) = (aw[1], cw[1]);
        let first = Dense {
            w: 0,
            b: (a1 + c1) * obs_dim,
            inp: obs_dim,
            out: a1 + c1,
        };
        let mut off = first.b + first.out;
        let mut later = |w: &[usize]| -> Vec<Dense> {
            w[1..]
                .windows(2)
                .map(|io| {
                    let d = Dense {
                        w: off,
                        b: off + io[0] * io[1],
                        inp: io[0],
                        out: io[1],
                    };
                    off = d.b + d.out;
                    d
                })
                .collect()
        };
        let actor = later(&aw);
        let critic = later(&cw);
        let log_std = off;
        let len = log_std + act_dim;

        let mut named = vec![
            ("actor.0.weight".to_string(), 0, vec![a1, obs_dim]),
            ("actor.0.bias".to_string(), first.b, vec![a1]),
        ];
        let push_later = |named: &mut Vec<(String, usize, Vec<usize>)>, net: &str, ls: &[Dense]| {
            for (i, d) in ls.iter().enumerate() {
                let k = 2 * (i + 1);
                named.push((format!("{net}.{k}.weight"), d.w, vec![d.out, d.inp]));
                named.push((format!("{net}.{k}.bias"), d.b, vec![d.out]));
            }
        };
        push_later(&mut named, "actor", &actor);
        named.push(("critic.0.weight".into(), a1 * obs_dim, vec![c1, obs_dim]));
        named.push(("critic.0.bias".into(), first.b + a1, vec![c1]));
        push_later(&mut named, "critic", &critic);
        named.push(("log_std".into(), log_std, vec![1, act_dim]));
        ParamLayout {
            obs_dim,
            act_dim,
            first,
            actor_first: a1,
            activation,
            actor,
            critic,
            log_std,
            len,
            named,
        }
    }

    /// Width of a row of the policy heads: mean, log-std, value.
    pub fn heads_width(&self) -> usize {
        2 * self.act_dim + 1
    }

    /// Largest layer output width after the first layers.
    pub fn widest_later(&self) -> usize {
        self.actor
            .iter()
            .chain(&self.critic)
            .map(|d| d.inp.max(d.out))
            .max()
            .unwrap_or(0)
    }

    /// The block of a flat buffer (θ or an Adam moment) holding checkpoint
    /// tensor `i`.
    pub fn block<'a>(&self, flat: &'a [f32], i: usize) -> &'a [f32] {
        let (_, off, dims) = &self.named[i];
        &flat[*off..*off + dims.iter().product::<usize>()]
    }

    /// The same block, writable.
    pub fn block_mut<'a>(&self, flat: &'a mut [f32], i: usize) -> &'a mut [f32] {
        let (_, off, dims) = &self.named[i];
        &mut flat[*off..*off + dims.iter().product::<usize>()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_tile_theta_in_checkpoint_order() {
        let layout = ParamLayout::new(4, 3, &[6, 5], &[7], Activation::Tanh);
        let names: Vec<&str> = layout.named.iter().map(|(n, _, _)| n.as_str()).collect();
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
        // Every element of θ belongs to exactly one tensor.
        let mut owner = vec![0usize; layout.len];
        for (i, (_, off, dims)) in layout.named.iter().enumerate() {
            for o in &mut owner[*off..*off + dims.iter().product::<usize>()] {
                assert_eq!(*o, 0);
                *o = i + 1;
            }
        }
        assert!(owner.iter().all(|&o| o > 0));
        // The first layers are stacked: actor rows, then critic rows.
        assert_eq!(layout.first.out, 6 + 7);
        assert_eq!(
            layout.named[6].1,
            6 * 4,
            "critic.0.weight follows actor.0.weight"
        );
        // A block reads and writes its own part of a flat buffer.
        let mut flat: Vec<f32> = (0..layout.len).map(|i| i as f32).collect();
        layout
            .block_mut(&mut flat, 10)
            .copy_from_slice(&[-1.0, -2.0, -3.0]);
        assert_eq!(layout.block(&flat, 10), [-1.0, -2.0, -3.0]);
        assert_eq!(layout.named[10].2, vec![1, 3]);
    }
}
