//! Aggregates over seeds the way rliable does (Agarwal et al. 2021, "Deep
//! RL at the Edge of the Statistical Precipice"): the interquartile mean
//! (the mean of the middle half of the runs, robust to one lucky or unlucky
//! seed and less noisy than the median) with a stratified-bootstrap 95 %
//! interval (runs resampled with replacement within each task; one task
//! here, so a plain percentile bootstrap over the seeds).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Bootstrap resamples behind every interval (rliable's default is 50,000;
/// 10,000 puts the percentile endpoints within ~0.5 % of the spread).
pub const BOOTSTRAP_REPS: usize = 10_000;
/// Seed of the bootstrap's resampling: the same intervals on every rerun.
const BOOTSTRAP_SEED: u64 = 0x5eed_b007;

/// The interquartile mean: the mean after cutting a quarter of the sorted
/// values from each end (`scipy.stats.trim_mean(x, 0.25)`, what rliable's
/// IQM is: floor(n / 4) values cut from each end). NaN for no values.
pub fn iqm(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let cut = v.len() / 4;
    let kept = &v[cut..v.len() - cut];
    kept.iter().sum::<f64>() / kept.len() as f64
}

/// The `q` quantile (0..1) with linear interpolation between order
/// statistics (numpy's default); NaN for no values. `quantile(x, 0.25)` is
/// the lower quartile.
pub fn quantile_of(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    quantile(&v, q)
}

/// The plain mean; NaN for no values.
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// Percentile-bootstrap interval of `statistic` over `values` at `level`
/// (0.95 for 95 %): the statistic of [`BOOTSTRAP_REPS`] resamples of the
/// values with replacement, and the `(1-level)/2` and `(1+level)/2`
/// quantiles of those. With one value the interval is that value; with
/// none, NaN.
pub fn bootstrap_interval(
    values: &[f64],
    statistic: impl Fn(&[f64]) -> f64,
    level: f64,
) -> (f64, f64) {
    match values.len() {
        0 => return (f64::NAN, f64::NAN),
        1 => return (values[0], values[0]),
        _ => {}
    }
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let mut sample = vec![0.0; values.len()];
    let mut stats: Vec<f64> = (0..BOOTSTRAP_REPS)
        .map(|_| {
            for s in sample.iter_mut() {
                *s = values[rng.gen_range(0..values.len())];
            }
            statistic(&sample)
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    (
        quantile(&stats, (1.0 - level) / 2.0),
        quantile(&stats, (1.0 + level) / 2.0),
    )
}

/// Percentile-bootstrap interval of `statistic(a) - statistic(b)` at
/// `level`: `a` and `b` are resampled each within itself (the stratified
/// bootstrap of two arms' seeds). NaN when either is empty.
pub fn bootstrap_difference(
    a: &[f64],
    b: &[f64],
    statistic: impl Fn(&[f64]) -> f64,
    level: f64,
) -> (f64, f64) {
    if a.is_empty() || b.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let (mut sa, mut sb) = (vec![0.0; a.len()], vec![0.0; b.len()]);
    let mut diffs: Vec<f64> = (0..BOOTSTRAP_REPS)
        .map(|_| {
            for s in sa.iter_mut() {
                *s = a[rng.gen_range(0..a.len())];
            }
            for s in sb.iter_mut() {
                *s = b[rng.gen_range(0..b.len())];
            }
            statistic(&sa) - statistic(&sb)
        })
        .collect();
    diffs.sort_by(f64::total_cmp);
    (
        quantile(&diffs, (1.0 - level) / 2.0),
        quantile(&diffs, (1.0 + level) / 2.0),
    )
}

/// The `q`-quantile of sorted values, linearly interpolated (numpy's
/// default).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_iqm_cuts_a_quarter_from_each_end() {
        // scipy.stats.trim_mean([...], 0.25) for these.
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 4.0]), 2.5);
        assert_eq!(iqm(&[0.0, 10.0, 11.0, 12.0, 100.0]), 11.0);
        assert_eq!(iqm(&[5.0, 1.0, 9.0, 3.0, 7.0, 2.0, 8.0, 100.0]), 5.75);
        assert_eq!(iqm(&[3.0]), 3.0);
        assert!(iqm(&[]).is_nan());
    }

    #[test]
    fn bootstrap_intervals_bracket_the_statistic_and_narrow_with_more_seeds() {
        let few = [0.6, 0.7, 0.8, 0.65, 0.75];
        let (lo, hi) = bootstrap_interval(&few, iqm, 0.95);
        assert!(lo <= iqm(&few) && iqm(&few) <= hi, "{lo} {hi}");
        assert!(lo >= 0.6 && hi <= 0.8);
        let many: Vec<f64> = (0..40).map(|i| few[i % 5]).collect();
        let (lo2, hi2) = bootstrap_interval(&many, iqm, 0.95);
        assert!(hi2 - lo2 < hi - lo, "{lo2}..{hi2} vs {lo}..{hi}");
        // Repeatable: the same values give the same interval.
        assert_eq!(
            bootstrap_interval(&few, mean, 0.95),
            bootstrap_interval(&few, mean, 0.95)
        );
        assert_eq!(bootstrap_interval(&[0.4], iqm, 0.95), (0.4, 0.4));
    }

    #[test]
    fn a_difference_interval_covers_the_difference_and_excludes_zero_when_far() {
        let a = [0.8, 0.85, 0.9, 0.82, 0.88];
        let b = [0.5, 0.55, 0.6, 0.52, 0.58];
        let (lo, hi) = bootstrap_difference(&a, &b, iqm, 0.95);
        let d = iqm(&a) - iqm(&b);
        assert!(lo <= d && d <= hi && lo > 0.0, "{lo}..{hi} around {d}");
        let (lo, hi) = bootstrap_difference(&a, &a, iqm, 0.95);
        assert!(lo < 0.0 && hi > 0.0, "{lo}..{hi}");
        assert!(bootstrap_difference(&a, &[], mean, 0.95).0.is_nan());
    }

    #[test]
    fn the_mean_of_many_values_has_the_textbook_interval() {
        // 200 values spread evenly with standard deviation 1: the 95 %
        // interval of their mean is about +-1.96 / sqrt(200) = +-0.139.
        let values: Vec<f64> = (0..200)
            .map(|i| ((i as f64 + 0.5) / 200.0 - 0.5) * 12f64.sqrt())
            .collect();
        let (lo, hi) = bootstrap_interval(&values, mean, 0.95);
        let half = 0.5 * (hi - lo);
        assert!((half - 0.139).abs() < 0.015, "half width {half}");
    }
}
