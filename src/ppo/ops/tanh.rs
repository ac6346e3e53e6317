//! A fast, exp-based tanh (and the exp it is made of) for the networks'
//! loops on CPU.
//!
//! candle's `Tensor::tanh` calls libm's `tanhf` per element (~40 ns here),
//! while libm's `expf` costs ~5 ns and the branch-free polynomial exp below
//! ~1.5 ns (the compiler vectorizes it with SSE2), so tanh here costs
//! ~2.5 ns per element instead of ~40. It is `1 - 2 / (exp(2x) + 1)`, which
//! - never produces NaN for finite or infinite x: the exp's input is
//!   clamped to [-87, 88], where the formula already rounds to exactly ±1;
//! - for |x| < 0.25 (where that form loses relative accuracy to
//!   cancellation) is replaced by the odd Taylor series up to x^9, whose
//!   truncation error there is below 1e-8 relative.
//!
//! A formula built from candle tensor ops would not do: it costs 4-5 passes
//! and its backward computes `0 * inf = NaN` once `exp` overflows (|x| > 44).
//! The networks apply it fused with the bias add (`kernels.rs`), and its
//! derivative `1 - y^2` comes from the saved output `y`: one pass each way.

/// `exp(x)` for f32 without libm: Cody-Waite range reduction and Cephes'
/// degree-5 polynomial (about 1 ulp), branch-free so that loops over
/// slices auto-vectorize. Inputs are clamped to [-87, 88], so the result
/// is always a finite normal number (or NaN for NaN).
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    let x = x.clamp(-87.0, 88.0);
    // n = round(x / ln 2) by the 1.5 * 2^23 trick: adding the constant
    // leaves n in the low mantissa bits (no float-to-int conversion, which
    // would block vectorization).
    let shifted = x * std::f32::consts::LOG2_E + 12_582_912.0;
    let n = shifted - 12_582_912.0;
    let r = x - n * 0.693_359_4 - n * -2.121_944_4e-4;
    let mut p = 1.987_569_1e-4;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let e = p * r * r + r + 1.0;
    // 2^n through the exponent bits; n + 127 lies in [1, 254].
    let biased = shifted
        .to_bits()
        .wrapping_sub(0x4B40_0000)
        .wrapping_add(127);
    e * f32::from_bits(biased << 23)
}

/// tanh of one f32 from one `exp`; within a few ulp of the exact value.
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    let x2 = x * x;
    let p = 62.0 / 2835.0;
    let p = -17.0 / 315.0 + x2 * p;
    let p = 2.0 / 15.0 + x2 * p;
    let p = -1.0 / 3.0 + x2 * p;
    let series = x + x * x2 * p;
    let closed = 1.0 - 2.0 / (exp_f32(2.0 * x) + 1.0);
    if x.abs() < 0.25 {
        series
    } else {
        closed
    }
}

#[cfg(test)]
mod tests {
    use super::super::kernels::{tanh_backward_rows, Rows, RowsMut};
    use super::*;

    fn samples() -> Vec<f32> {
        let mut xs: Vec<f32> = (-4000..=4000).map(|i| i as f32 * 0.005).collect();
        xs.extend([
            0.0,
            -0.0,
            1e-30,
            -1e-30,
            1e-8,
            -1e-7,
            30.0,
            -30.0,
            50.0,
            -50.0,
            100.0,
            1e6,
            -1e6,
            f32::MAX,
            -f32::MAX,
        ]);
        xs.push(f32::INFINITY);
        xs.push(f32::NEG_INFINITY);
        xs
    }

    #[test]
    fn polynomial_exp_is_accurate_and_saturates() {
        for i in -8700..=8800 {
            let x = i as f32 * 0.01;
            let exact = (x as f64).exp();
            let got = exp_f32(x) as f64;
            assert!(
                (got - exact).abs() <= 3.0 * f32::EPSILON as f64 * exact,
                "exp({x}) = {got}"
            );
        }
        assert_eq!(exp_f32(0.0), 1.0);
        assert!(exp_f32(1e9).is_finite() && exp_f32(-1e9) > 0.0);
        assert!(exp_f32(f32::NAN).is_nan());
    }

    #[test]
    fn matches_exact_tanh_including_extremes() {
        for x in samples() {
            let exact = (x as f64).tanh();
            let got = tanh_f32(x) as f64;
            let tol = 8.0 * f32::EPSILON as f64 * exact.abs() + 1e-37;
            assert!(
                (got - exact).abs() <= tol,
                "tanh({x}) = {got}, exact {exact}"
            );
        }
        assert!(tanh_f32(f32::NAN).is_nan());
    }

    #[test]
    fn its_derivative_from_the_output_is_finite_and_exact() {
        // What the networks' backward uses: g * (1 - y^2) from y = tanh(x),
        // finite where exp overflows and 1 - tanh^2 within 1e-6.
        let xs = samples();
        let n = xs.len();
        let ys: Vec<f32> = xs.iter().map(|&x| tanh_f32(x)).collect();
        let ws: Vec<f32> = (0..n).map(|i| 1.0 + (i % 7) as f32).collect();
        let mut g = ws.clone();
        tanh_backward_rows(&mut RowsMut::dense(&mut g, 1, n), Rows::dense(&ys, 1, n));
        for (i, &x) in xs.iter().enumerate() {
            assert!(g[i].is_finite(), "gradient at x={x} is {}", g[i]);
            let d = 1.0 - (x as f64).tanh().powi(2);
            let wi = ws[i] as f64;
            assert!((g[i] as f64 - wi * d).abs() < 1e-6 * wi, "d/dx at {x}");
        }
    }
}
