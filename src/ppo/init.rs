//! Orthogonal weight initialization, as PyTorch's `nn.init.orthogonal_`
//! which CleanRL's `layer_init` uses: it keeps activations' scale through
//! deep tanh stacks and makes the initial policy nearly deterministic-mean
//! (head gain 0.01).

use super::random::fill_standard_normal;
use rand_chacha::ChaCha8Rng;

/// A `rows x cols` matrix (row-major, f32) with orthonormal rows (when
/// rows <= cols) or columns (otherwise), times `gain`.
///
/// As PyTorch: a Gaussian matrix, transposed to be tall, is factored
/// `Q R` with diag(R) > 0 (modified Gram-Schmidt, run twice for accuracy)
/// and Q is transposed back.
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let (m, k) = (rows.max(cols), rows.min(cols));
    if k == 0 {
        return Vec::new();
    }
    // Gaussian draws in (rows, cols) order, as torch fills its tensor.
    let mut g = vec![0.0f64; rows * cols];
    fill_standard_normal(rng, &mut g);
    // Columns of the tall m x k matrix A, each contiguous.
    let mut a: Vec<Vec<f64>> = if rows >= cols {
        (0..k)
            .map(|j| (0..m).map(|i| g[i * cols + j]).collect())
            .collect()
    } else {
        (0..k)
            .map(|j| g[j * cols..(j + 1) * cols].to_vec())
            .collect()
    };
    for j in 0..k {
        let (done, rest) = a.split_at_mut(j);
        let col = &mut rest[0];
        for _ in 0..2 {
            for q in done.iter() {
                let dot: f64 = q.iter().zip(col.iter()).map(|(x, y)| x * y).sum();
                col.iter_mut().zip(q).for_each(|(c, x)| *c -= dot * x);
            }
        }
        let norm = col.iter().map(|x| x * x).sum::<f64>().sqrt();
        // A Gaussian column is almost surely independent of the others; a
        // zero norm would take an astronomically unlikely draw.
        let inv = if norm > 0.0 { 1.0 / norm } else { 0.0 };
        col.iter_mut().for_each(|x| *x *= inv);
    }
    let mut w = vec![0.0f32; rows * cols];
    for (j, q) in a.iter().enumerate() {
        for (i, &x) in q.iter().enumerate() {
            let (r, c) = if rows >= cols { (i, j) } else { (j, i) };
            w[r * cols + c] = (gain * x) as f32;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ppo::random::{rng_for, INIT_STREAM};

    /// max |(W W^T or W^T W) - gain^2 I| over the small side.
    fn max_gram_error(w: &[f32], rows: usize, cols: usize, gain: f64) -> f64 {
        let mut worst: f64 = 0.0;
        if rows <= cols {
            for a in 0..rows {
                for b in 0..rows {
                    let dot: f64 = (0..cols)
                        .map(|c| w[a * cols + c] as f64 * w[b * cols + c] as f64)
                        .sum();
                    let want = if a == b { gain * gain } else { 0.0 };
                    worst = worst.max((dot - want).abs());
                }
            }
        } else {
            for a in 0..cols {
                for b in 0..cols {
                    let dot: f64 = (0..rows)
                        .map(|r| w[r * cols + a] as f64 * w[r * cols + b] as f64)
                        .sum();
                    let want = if a == b { gain * gain } else { 0.0 };
                    worst = worst.max((dot - want).abs());
                }
            }
        }
        worst
    }

    #[test]
    fn rows_or_columns_are_orthonormal_times_gain() {
        let mut rng = rng_for(5, INIT_STREAM);
        for (rows, cols, gain) in [
            (64, 96, 2f64.sqrt()),
            (96, 64, 2f64.sqrt()),
            (4, 64, 0.01),
            (1, 64, 1.0),
            (50, 50, 1.0),
        ] {
            let w = orthogonal(rows, cols, gain, &mut rng);
            assert_eq!(w.len(), rows * cols);
            let err = max_gram_error(&w, rows, cols, gain);
            assert!(err < 1e-5 * gain * gain, "{rows}x{cols}: {err}");
        }
    }

    #[test]
    fn is_deterministic_per_seed_and_not_trivial() {
        let a = orthogonal(8, 16, 1.0, &mut rng_for(1, INIT_STREAM));
        let b = orthogonal(8, 16, 1.0, &mut rng_for(1, INIT_STREAM));
        let c = orthogonal(8, 16, 1.0, &mut rng_for(2, INIT_STREAM));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Not an identity-like pattern: most entries are non-zero.
        assert!(a.iter().filter(|x| x.abs() > 1e-6).count() > 100);
    }
}
