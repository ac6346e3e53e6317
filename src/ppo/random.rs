//! The learner's seeded random numbers: Gaussian samples and an RNG state
//! that can be written to and restored from a checkpoint exactly.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::collections::BTreeMap;

/// Stream of the RNG that initializes weights.
pub(crate) const INIT_STREAM: u64 = 0;
/// Stream of the RNG that shuffles minibatches (and samples the actions of
/// `Learner::act`; training's rollouts sample from [`ActionNoise`]).
pub(crate) const RUN_STREAM: u64 = 1;

/// The action-sampling noise of one rollout: one seeded stream per
/// (rollout, env), so an env's actions do not depend on which worker steps
/// it, nor on how many there are (the envs' own randomness is per env too,
/// and the policy's forward is row-wise), and a resumed run draws what an
/// uninterrupted one would have. What still depends on the machine: the
/// update's threads (two where there are two cores), whose halves sum the
/// gradient in another order, so one core and two give the same run only
/// to round-off.
#[derive(Debug, Clone)]
pub struct ActionNoise {
    streams: Vec<ChaCha8Rng>,
}

impl ActionNoise {
    /// The streams of envs `envs` (indices in the whole VecEnv) in rollout
    /// `rollout` of a run seeded `seed`.
    pub fn for_rollout(seed: u64, rollout: u64, envs: std::ops::Range<usize>) -> ActionNoise {
        let base = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_A11C_E000_0000);
        let streams = envs
            .map(|env| {
                let mut rng = base.clone();
                // Envs are at most 4096 (`ppo.num_envs`): 16 bits.
                rng.set_stream((rollout << 16) | env as u64);
                rng
            })
            .collect();
        ActionNoise { streams }
    }

    /// Envs (rows) it draws for.
    pub fn envs(&self) -> usize {
        self.streams.len()
    }

    /// Standard normal noise for one step, `act_dim` values per env, env
    /// `i`'s row from its own stream.
    pub(crate) fn draw(&mut self, act_dim: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.streams.len() * act_dim];
        for (rng, row) in self
            .streams
            .iter_mut()
            .zip(out.chunks_exact_mut(act_dim.max(1)))
        {
            fill_standard_normal(rng, row);
        }
        out
    }
}

/// A ChaCha8 generator for `seed` on `stream`.
pub(crate) fn rng_for(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Fills `out` with independent standard normal samples (rand_distr's
/// ziggurat: about 4x faster than the Box-Muller pairs it replaced, 1.0 vs
/// 4.7 us for 128 samples; each sample takes one or, rarely, more draws
/// from `rng`, and no state is carried between calls).
pub(crate) fn fill_standard_normal(rng: &mut ChaCha8Rng, out: &mut [f64]) {
    out.iter_mut().for_each(|x| *x = rng.sample(StandardNormal));
}

/// Writes the generator's exact position as metadata strings.
pub(crate) fn rng_to_meta(rng: &ChaCha8Rng, meta: &mut BTreeMap<String, String>) {
    let seed: String = rng.get_seed().iter().map(|b| format!("{b:02x}")).collect();
    meta.insert("rng.seed".into(), seed);
    meta.insert("rng.stream".into(), rng.get_stream().to_string());
    meta.insert("rng.word_pos".into(), rng.get_word_pos().to_string());
}

/// Rebuilds a generator at the position `rng_to_meta` wrote; the error
/// text names the bad key.
pub(crate) fn rng_from_meta(meta: &BTreeMap<String, String>) -> Result<ChaCha8Rng, String> {
    let get = |k: &str| meta.get(k).ok_or_else(|| format!("metadata lacks {k}"));
    let hex = get("rng.seed")?;
    if hex.len() != 64 || !hex.is_ascii() {
        return Err("metadata rng.seed is not 64 hex digits".into());
    }
    let mut seed = [0u8; 32];
    for (i, b) in seed.iter_mut().enumerate() {
        *b = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16)
            .map_err(|_| "metadata rng.seed is not 64 hex digits".to_string())?;
    }
    let stream: u64 = get("rng.stream")?
        .parse()
        .map_err(|_| "metadata rng.stream is not an integer".to_string())?;
    let word_pos: u128 = get("rng.word_pos")?
        .parse()
        .map_err(|_| "metadata rng.word_pos is not an integer".to_string())?;
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(stream);
    rng.set_word_pos(word_pos);
    Ok(rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_have_unit_moments_and_are_seeded() {
        let mut rng = rng_for(3, RUN_STREAM);
        let mut xs = vec![0.0; 100_001];
        fill_standard_normal(&mut rng, &mut xs);
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let kurt = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n / (var * var);
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "var {var}");
        assert!((kurt - 3.0).abs() < 0.1, "kurtosis {kurt}");

        let mut again = vec![0.0; 100_001];
        fill_standard_normal(&mut rng_for(3, RUN_STREAM), &mut again);
        assert_eq!(xs, again);
        fill_standard_normal(&mut rng_for(3, INIT_STREAM), &mut again);
        assert_ne!(xs, again);
    }

    #[test]
    fn rng_state_round_trips_through_metadata() {
        let mut rng = rng_for(11, RUN_STREAM);
        let mut skip = [0.0; 7];
        fill_standard_normal(&mut rng, &mut skip);
        let mut meta = BTreeMap::new();
        rng_to_meta(&rng, &mut meta);
        let mut restored = rng_from_meta(&meta).unwrap_or_else(|e| panic!("{e}"));
        let (mut a, mut b) = ([0.0; 9], [0.0; 9]);
        fill_standard_normal(&mut rng, &mut a);
        fill_standard_normal(&mut restored, &mut b);
        assert_eq!(a, b);
        meta.insert("rng.seed".into(), "zz".into());
        assert!(rng_from_meta(&meta).is_err());
    }
}
