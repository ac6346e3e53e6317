//! Acting with the Gaussian policy: actions `mean + std * noise` and their
//! log-probabilities (CleanRL's `get_action_and_value` without the
//! network, which is `policy.rs`), shared by the learner and the rollout
//! workers' snapshots so both sample the same way.

/// `0.5 * ln(2 pi)`, the Gaussian log-density constant per dimension.
pub(crate) const HALF_LN_2PI: f64 = 0.918_938_533_204_672_7;

/// What the policy did for one batch of observations.
#[derive(Debug, Clone, PartialEq)]
pub struct ActOutput {
    /// Sampled actions (not clipped to the action bounds), `[n * act_dim]`.
    pub actions: Vec<f32>,
    /// Log-probability of each row of `actions`, `[n]`.
    pub log_probs: Vec<f32>,
    /// Critic value of each observation, `[n]`.
    pub values: Vec<f32>,
    /// The normalized observations the policy saw; store these in the
    /// rollout buffer. `[n * obs_dim]`.
    pub norm_obs: Vec<f32>,
}

/// Actions `mean + exp(log_std) * noise` (standard normal `noise`, one per
/// action value; the mean itself without it), i.e. drawn from
/// `N(mean, exp(log_std)^2)`, and their log-probabilities.
pub(crate) fn sample_actions(
    mean: &[f32],
    log_std: &[f32],
    noise: Option<&[f64]>,
) -> (Vec<f32>, Vec<f32>) {
    let ad = log_std.len().max(1);
    let actions = match noise {
        None => mean.to_vec(),
        Some(noise) => {
            let std: Vec<f32> = log_std.iter().map(|l| l.exp()).collect();
            mean.iter()
                .zip(noise)
                .enumerate()
                .map(|(i, (&m, &e))| m + std[i % ad] * e as f32)
                .collect()
        }
    };
    let log_probs = gaussian_log_probs(&actions, mean, log_std);
    (actions, log_probs)
}

/// Sum over action dimensions of the diagonal Gaussian log-density.
pub(crate) fn gaussian_log_probs(actions: &[f32], mean: &[f32], log_std: &[f32]) -> Vec<f32> {
    let ad = log_std.len();
    let constant: f64 = log_std.iter().map(|&l| l as f64).sum::<f64>() + ad as f64 * HALF_LN_2PI;
    let inv_std: Vec<f32> = log_std.iter().map(|&l| (-l).exp()).collect();
    actions
        .chunks(ad)
        .zip(mean.chunks(ad))
        .map(|(a, m)| {
            let sq: f64 = (0..ad)
                .map(|j| {
                    let z = ((a[j] - m[j]) * inv_std[j]) as f64;
                    z * z
                })
                .sum();
            (-0.5 * sq - constant) as f32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_probs_match_the_gaussian_density() {
        let log_std = [0.0f32, (0.5f32).ln()];
        let lp = gaussian_log_probs(&[1.0, 0.0, 0.0, 1.0], &[0.0, 0.0, 0.0, 0.5], &log_std);
        let n01 = |x: f64, s: f64| {
            (-(x * x) / (2.0 * s * s)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())
        };
        let p0 = n01(1.0, 1.0) * n01(0.0, 0.5);
        let p1 = n01(0.0, 1.0) * n01(0.5, 0.5);
        assert!((lp[0] as f64 - p0.ln()).abs() < 1e-6);
        assert!((lp[1] as f64 - p1.ln()).abs() < 1e-6);
    }

    #[test]
    fn sampled_actions_are_the_mean_plus_the_scaled_noise() {
        let log_std = [0.0f32, 2f32.ln()];
        let mean = [1.0f32, 2.0, 3.0, 4.0];
        let (a, lp) = sample_actions(&mean, &log_std, Some(&[1.0, 0.5, -1.0, 0.0]));
        let two = 2f32.ln().exp();
        assert_eq!(a, [2.0, 2.0 + two * 0.5, 2.0, 4.0]);
        assert_eq!(lp, gaussian_log_probs(&a, &mean, &log_std));
        assert_eq!(sample_actions(&mean, &log_std, None).0, mean);
    }
}
