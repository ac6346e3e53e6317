//! The actor-critic's architecture, stated once: CleanRL's
//! `ppo_continuous_action.py` `Agent` with the config's widths. An actor
//! MLP gives the Gaussian mean, a state-independent log-std its spread, a
//! separate critic MLP the value; tanh between layers, linear heads;
//! `layer_init`'s orthogonal weights (gain sqrt(2), the actor's head 0.01,
//! the critic's 1) and zero biases.
//!
//! `ops::ParamLayout` places it in one flat θ under PyTorch's names
//! (`actor.0.weight`, ..., `log_std`); acting and learning both run
//! `ops::forward` on that layout, so a change here (a width, the
//! activation) is the whole change.

use super::config::PpoConfig;
use super::init::orthogonal;
use super::ops::{Activation, ParamLayout};
use super::random::{rng_for, INIT_STREAM};

/// The hidden layers' activation (the heads are linear).
pub(crate) const ACTIVATION: Activation = Activation::Tanh;

/// Gain of the hidden layers' orthogonal init.
const HIDDEN_GAIN: f64 = std::f64::consts::SQRT_2;
/// Gain of the actor's head: a nearly deterministic-mean initial policy.
const ACTOR_HEAD_GAIN: f64 = 0.01;
/// Gain of the critic's head.
const CRITIC_HEAD_GAIN: f64 = 1.0;

/// The layout of the network for these observation and action widths.
pub(crate) fn layout(obs_dim: usize, act_dim: usize, config: &PpoConfig) -> ParamLayout {
    ParamLayout::new(
        obs_dim,
        act_dim,
        &config.actor_hidden,
        &config.critic_hidden,
        ACTIVATION,
    )
}

/// The initial θ, deterministic in `seed`: every weight matrix orthogonal,
/// in checkpoint order (the actor's layers, then the critic's), from the
/// seed's init stream; biases 0; log-std `config.init_log_std`.
pub(crate) fn init(layout: &ParamLayout, config: &PpoConfig, seed: u64) -> Vec<f32> {
    let mut rng = rng_for(seed, INIT_STREAM);
    let mut theta = vec![0.0f32; layout.len];
    let heads = [
        last_weight(layout, "actor."),
        last_weight(layout, "critic."),
    ];
    for (i, (name, _, dims)) in layout.named.iter().enumerate() {
        if name == "log_std" {
            let init = config.init_log_std as f32;
            layout.block_mut(&mut theta, i).fill(init);
        } else if name.ends_with(".weight") {
            let gain = if Some(i) == heads[0] {
                ACTOR_HEAD_GAIN
            } else if Some(i) == heads[1] {
                CRITIC_HEAD_GAIN
            } else {
                HIDDEN_GAIN
            };
            let w = orthogonal(dims[0], dims[1], gain, &mut rng);
            layout.block_mut(&mut theta, i).copy_from_slice(&w);
        }
    }
    theta
}

/// The block index of the last weight whose name starts with `prefix`.
fn last_weight(layout: &ParamLayout, prefix: &str) -> Option<usize> {
    layout
        .named
        .iter()
        .rposition(|(n, _, _)| n.starts_with(prefix) && n.ends_with(".weight"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn init_is_the_seeded_orthogonal_sequence_of_cleanrl() {
        // The draws in the order of the candle-nn layers before θ: actor
        // layers, then critic layers, from the seed's INIT_STREAM.
        let config = PpoConfig {
            actor_hidden: vec![12, 6],
            critic_hidden: vec![9],
            init_log_std: -0.5,
            ..PpoConfig::default()
        };
        let layout = layout(5, 2, &config);
        let theta = init(&layout, &config, 42);
        let mut rng = rng_for(42, INIT_STREAM);
        let r2 = 2f64.sqrt();
        let weights = [
            ("actor.0.weight", 12, 5, r2),
            ("actor.2.weight", 6, 12, r2),
            ("actor.4.weight", 2, 6, 0.01),
            ("critic.0.weight", 9, 5, r2),
            ("critic.2.weight", 1, 9, 1.0),
        ];
        let block = |name: &str| {
            let i = layout.named.iter().position(|(n, _, _)| n == name);
            layout.block(&theta, i.unwrap_or(usize::MAX))
        };
        for (name, rows, cols, gain) in weights {
            assert_eq!(
                block(name),
                orthogonal(rows, cols, gain, &mut rng),
                "{name}"
            );
        }
        // Actor head gain 0.01: each output row has norm 0.01.
        for row in block("actor.4.weight").chunks(6) {
            let norm = row.iter().map(|x| x * x).sum::<f32>().sqrt();
            assert!((norm - 0.01).abs() < 1e-6, "{norm}");
        }
        for (name, _, _) in &layout.named {
            if name.ends_with(".bias") {
                assert!(block(name).iter().all(|&b| b == 0.0), "{name}");
            }
        }
        assert_eq!(block("log_std"), [-0.5, -0.5]);
    }
}
