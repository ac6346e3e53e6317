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
///
/// With a hold of k steps (`ppo.noise_hold_steps`), each env's draw is kept
/// for k steps, or until its episode ends (and at a rollout's start, so a
/// resumed run still draws what an uninterrupted one would). Each step's
/// noise is still standard normal, so the per-step log-probabilities PPO
/// uses are those of the marginal Gaussian; what changes is that a draw
/// acts for k steps, which a rate-limited actuator needs before a draw
/// moves the torque it applies by more than one step's ramp.
#[derive(Debug, Clone)]
pub struct ActionNoise {
    streams: Vec<ChaCha8Rng>,
    hold_steps: usize,
    /// Each env's current draw (act_dim values per env) and the steps it
    /// still holds for (0: draw afresh).
    held: Vec<f64>,
    steps_left: Vec<usize>,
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
        ActionNoise {
            streams,
            hold_steps: 1,
            held: Vec::new(),
            steps_left: Vec::new(),
        }
    }

    /// The same streams, each draw held for `hold_steps` steps (at least 1).
    pub fn with_hold(mut self, hold_steps: usize) -> ActionNoise {
        self.hold_steps = hold_steps.max(1);
        self
    }

    /// Env `env`'s episode ended: its next step draws afresh.
    pub fn episode_ended(&mut self, env: usize) {
        if let Some(left) = self.steps_left.get_mut(env) {
            *left = 0;
        }
    }

    /// Envs (rows) it draws for.
    pub fn envs(&self) -> usize {
        self.streams.len()
    }

    /// Standard normal noise for one step, `act_dim` values per env, env
    /// `i`'s row from its own stream.
    /// With a hold, a row is drawn only when the env's previous draw has
    /// held its steps.
    pub(crate) fn draw(&mut self, act_dim: usize) -> Vec<f64> {
        let rows = self.streams.len();
        if self.held.len() != rows * act_dim {
            self.held = vec![0.0; rows * act_dim];
            self.steps_left = vec![0; rows];
        }
        let envs = self.streams.iter_mut().zip(&mut self.steps_left);
        for ((rng, left), row) in envs.zip(self.held.chunks_exact_mut(act_dim.max(1))) {
            if *left == 0 {
                fill_standard_normal(rng, row);
                *left = self.hold_steps;
            }
            *left -= 1;
        }
        self.held.clone()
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
    fn held_noise_repeats_for_its_steps_and_redraws_after_an_episode_ends() {
        let fresh: Vec<Vec<f64>> = {
            let mut n = ActionNoise::for_rollout(4, 2, 0..2);
            (0..3).map(|_| n.draw(3)).collect()
        };
        let mut held = ActionNoise::for_rollout(4, 2, 0..2).with_hold(3);
        let first = held.draw(3);
        assert_eq!(
            first, fresh[0],
            "a hold's first draw is the unheld stream's"
        );
        assert_eq!(held.draw(3), first);
        held.episode_ended(1);
        let third = held.draw(3);
        assert_eq!(&third[..3], &first[..3], "env 0 still holds");
        assert_eq!(
            &third[3..],
            &fresh[1][3..],
            "env 1 drew its stream's next row"
        );
        let fourth = held.draw(3);
        assert_eq!(&fourth[..3], &fresh[1][..3], "env 0 redraws after 3 steps");
        assert_eq!(&fourth[3..], &third[3..]);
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
