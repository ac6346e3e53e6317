//! The update's element-wise and thin-matrix loops, written as plain
//! slice loops and compiled a second time for AVX2+FMA: [`simd`] runs a
//! loop through `pulp`'s run-time dispatch, which calls it inside a
//! function built for the best instruction set this CPU has, so the
//! compiler vectorizes it 8 floats wide instead of the x86-64 baseline's 4
//! (measured: bias+tanh over 51k floats 91 us against 165 us, Adam over
//! 24k parameters 9.7 against 16.5 us, machine busy).
//!
//! No `mul_add` here: without FMA contraction each loop computes bit for
//! bit what the scalar code computes, on every CPU.

use super::tanh::tanh_f32;

/// Runs `f` compiled for the best SIMD level of this CPU.
#[inline(always)]
pub(crate) fn simd<R>(f: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(f)
}

/// A row-major matrix view: `rows` rows of `cols` contiguous values,
/// `stride` apart (a column block of a wider matrix has `stride > cols`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rows<'a> {
    pub data: &'a [f32],
    pub rows: usize,
    pub cols: usize,
    pub stride: usize,
}

/// A writable [`Rows`].
#[derive(Debug)]
pub(crate) struct RowsMut<'a> {
    pub data: &'a mut [f32],
    pub rows: usize,
    pub cols: usize,
    pub stride: usize,
}

impl<'a> Rows<'a> {
    /// A view of `data` (which must hold the last row: panics otherwise).
    pub fn new(data: &'a [f32], rows: usize, cols: usize, stride: usize) -> Self {
        assert!(
            rows == 0 || data.len() >= (rows - 1) * stride + cols,
            "view of {rows}x{cols} (stride {stride}) over {} values",
            data.len()
        );
        Rows {
            data,
            rows,
            cols,
            stride,
        }
    }

    /// A contiguous `rows x cols` view.
    pub fn dense(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self::new(data, rows, cols, cols)
    }

    /// Row `i`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> &'a [f32] {
        &self.data[i * self.stride..i * self.stride + self.cols]
    }
}

impl<'a> RowsMut<'a> {
    /// A writable view of `data` (which must hold the last row).
    pub fn new(data: &'a mut [f32], rows: usize, cols: usize, stride: usize) -> Self {
        assert!(
            rows == 0 || data.len() >= (rows - 1) * stride + cols,
            "view of {rows}x{cols} (stride {stride}) over {} values",
            data.len()
        );
        RowsMut {
            data,
            rows,
            cols,
            stride,
        }
    }

    /// A contiguous writable `rows x cols` view.
    pub fn dense(data: &'a mut [f32], rows: usize, cols: usize) -> Self {
        Self::new(data, rows, cols, cols)
    }

    /// Row `i`, writable.
    #[inline(always)]
    pub fn row_mut(&mut self, i: usize) -> &mut [f32] {
        &mut self.data[i * self.stride..i * self.stride + self.cols]
    }
}

/// `y = tanh(y + b)` on every row (`b` of the row width).
pub(crate) fn bias_tanh_rows(y: &mut RowsMut, b: &[f32]) {
    simd(
        #[inline(always)]
        || {
            for i in 0..y.rows {
                for (yi, &bi) in y.row_mut(i).iter_mut().zip(b) {
                    *yi = tanh_f32(*yi + bi);
                }
            }
        },
    )
}

/// `y = y + b` on every row.
pub(crate) fn bias_add_rows(y: &mut RowsMut, b: &[f32]) {
    simd(
        #[inline(always)]
        || {
            for i in 0..y.rows {
                for (yi, &bi) in y.row_mut(i).iter_mut().zip(b) {
                    *yi += bi;
                }
            }
        },
    )
}

/// tanh's backward from its output: `g = g * (1 - h^2)`.
pub(crate) fn tanh_backward_rows(g: &mut RowsMut, h: Rows) {
    simd(
        #[inline(always)]
        || {
            for i in 0..g.rows {
                for (gi, &hi) in g.row_mut(i).iter_mut().zip(h.row(i)) {
                    *gi *= 1.0 - hi * hi;
                }
            }
        },
    )
}

/// `out = sum over rows of x` (a bias gradient).
pub(crate) fn column_sums(x: Rows, out: &mut [f32]) {
    simd(
        #[inline(always)]
        || {
            out.iter_mut().for_each(|o| *o = 0.0);
            for i in 0..x.rows {
                for (o, &v) in out.iter_mut().zip(x.row(i)) {
                    *o += v;
                }
            }
        },
    )
}

/// Sum of squares in f64 (as `clip_grad_norm_` accumulates), 4 partial
/// sums so that the loop vectorizes.
pub(crate) fn sum_squares(x: &[f32]) -> f64 {
    simd(
        #[inline(always)]
        || {
            let mut acc = [0.0f64; 4];
            let chunks = x.chunks_exact(4);
            let tail = chunks.remainder();
            for c in chunks {
                for (a, &v) in acc.iter_mut().zip(c) {
                    *a += v as f64 * v as f64;
                }
            }
            let t: f64 = tail.iter().map(|&v| v as f64 * v as f64).sum();
            acc.iter().sum::<f64>() + t
        },
    )
}

/// `dst = a + b`, returning the sum of squares of the result.
pub(crate) fn add_with_sum_squares(a: &[f32], b: &[f32], dst: &mut [f32]) -> f64 {
    simd(
        #[inline(always)]
        || {
            for ((d, &x), &y) in dst.iter_mut().zip(a).zip(b) {
                *d = x + y;
            }
        },
    );
    sum_squares(dst)
}

/// `c[i][j] = a_i · w_j`: `C = A Wᵀ` by dot products of rows (for shapes
/// too thin for a blocked product, e.g. a 4-action head, and for acting,
/// whose rows must not depend on each other). Tiles of 2 rows x 4 outputs
/// share their loads; every element is computed as [`dot`] computes it, so
/// the tiling changes no bit, and a row's results never depend on the rows
/// beside it.
pub(crate) fn dots(a: Rows, w: Rows, c: &mut RowsMut) {
    simd(
        #[inline(always)]
        || {
            let (m, n) = (a.rows, w.rows);
            let mut i = 0;
            while i + 2 <= m {
                let (a0, a1) = (a.row(i), a.row(i + 1));
                let mut j = 0;
                while j + 4 <= n {
                    let ws = [w.row(j), w.row(j + 1), w.row(j + 2), w.row(j + 3)];
                    let [r0, r1] = dot_2x4(a0, a1, ws);
                    c.row_mut(i)[j..j + 4].copy_from_slice(&r0);
                    c.row_mut(i + 1)[j..j + 4].copy_from_slice(&r1);
                    j += 4;
                }
                for j in j..n {
                    let wj = w.row(j);
                    c.row_mut(i)[j] = dot(a0, wj);
                    c.row_mut(i + 1)[j] = dot(a1, wj);
                }
                i += 2;
            }
            if i < m {
                let ai = a.row(i);
                let ci = c.row_mut(i);
                for (j, cij) in ci.iter_mut().enumerate() {
                    *cij = dot(ai, w.row(j));
                }
            }
        },
    )
}

/// [`dot`] of two rows with four rows at once, sharing the loads: the
/// same partial sums in the same order for each of the eight results.
#[inline(always)]
fn dot_2x4(a0: &[f32], a1: &[f32], w: [&[f32]; 4]) -> [[f32; 4]; 2] {
    let (x0, t0) = a0.as_chunks::<8>();
    let (x1, t1) = a1.as_chunks::<8>();
    let (w0, u0) = w[0].as_chunks::<8>();
    let (w1, u1) = w[1].as_chunks::<8>();
    let (w2, u2) = w[2].as_chunks::<8>();
    let (w3, u3) = w[3].as_chunks::<8>();
    let z = [0.0f32; 8];
    let (mut c00, mut c01, mut c02, mut c03) = (z, z, z, z);
    let (mut c10, mut c11, mut c12, mut c13) = (z, z, z, z);
    // Every slice cut to the chunk count, so the loop has no bounds checks.
    let n = x0.len();
    let (x1, w0, w1, w2, w3) = (&x1[..n], &w0[..n], &w1[..n], &w2[..n], &w3[..n]);
    for c in 0..n {
        let (p, q) = (&x0[c], &x1[c]);
        let (r0, r1, r2, r3) = (&w0[c], &w1[c], &w2[c], &w3[c]);
        for l in 0..8 {
            c00[l] += p[l] * r0[l];
            c01[l] += p[l] * r1[l];
            c02[l] += p[l] * r2[l];
            c03[l] += p[l] * r3[l];
            c10[l] += q[l] * r0[l];
            c11[l] += q[l] * r1[l];
            c12[l] += q[l] * r2[l];
            c13[l] += q[l] * r3[l];
        }
    }
    // The eight partial-sum vectors added up lane by lane, all eight
    // results at once (as `hsum8` adds each).
    let accs = [c00, c01, c02, c03, c10, c11, c12, c13];
    let mut sums = [0.0f32; 8];
    for (s, acc) in sums.iter_mut().zip(&accs) {
        *s = acc[0];
    }
    for l in 1..8 {
        for (s, acc) in sums.iter_mut().zip(&accs) {
            *s += acc[l];
        }
    }
    if !t0.is_empty() {
        let tails = [
            (t0, u0),
            (t0, u1),
            (t0, u2),
            (t0, u3),
            (t1, u0),
            (t1, u1),
            (t1, u2),
            (t1, u3),
        ];
        for (s, (x, y)) in sums.iter_mut().zip(tails) {
            *s += tail(x, y);
        }
    }
    [
        [sums[0], sums[1], sums[2], sums[3]],
        [sums[4], sums[5], sums[6], sums[7]],
    ]
}

/// The sum of 8 partial sums, in lane order.
#[inline(always)]
fn hsum8(acc: &[f32; 8]) -> f32 {
    acc[1..].iter().fold(acc[0], |s, &x| s + x)
}

/// `Σ x_i y_i` in order (the remainder past the 8-wide chunks).
#[inline(always)]
fn tail(x: &[f32], y: &[f32]) -> f32 {
    x.iter().zip(y).fold(-0.0, |s, (&x, &y)| s + x * y)
}

/// `dw[j] = sum_i dz[i][j] * a_i`: `dW = dZᵀ A` by scaled row sums.
pub(crate) fn outer_sums(dz: Rows, a: Rows, dw: &mut RowsMut) {
    simd(
        #[inline(always)]
        || {
            for j in 0..dw.rows {
                dw.row_mut(j).iter_mut().for_each(|x| *x = 0.0);
            }
            for i in 0..dz.rows {
                let ai = a.row(i);
                for (j, &s) in dz.row(i).iter().enumerate() {
                    axpy(dw.row_mut(j), s, ai);
                }
            }
        },
    )
}

/// `da[i] = sum_j dz[i][j] * w_j`: `dA = dZ W` by scaled row sums.
pub(crate) fn row_combinations(dz: Rows, w: Rows, da: &mut RowsMut) {
    simd(
        #[inline(always)]
        || {
            for i in 0..dz.rows {
                let dai = da.row_mut(i);
                dai.iter_mut().for_each(|x| *x = 0.0);
                for (j, &s) in dz.row(i).iter().enumerate() {
                    axpy(dai, s, w.row(j));
                }
            }
        },
    )
}

/// `y += s * x`.
#[inline(always)]
fn axpy(y: &mut [f32], s: f32, x: &[f32]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi += s * xi;
    }
}

/// `a · b` with 8 partial sums (vectorizable), added up in lane order,
/// then the remainder's products in order.
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, ta) = a.as_chunks::<8>();
    let (cb, tb) = b.as_chunks::<8>();
    for (x, y) in ca.iter().zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let s = hsum8(&acc);
    if ta.is_empty() {
        s
    } else {
        s + tail(ta, tb)
    }
}

/// Adam's scalars for one step (PyTorch's formula, see `adam.rs`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct AdamStep {
    /// Gradient scale of the norm clip (1 when not clipping).
    pub grad_scale: f32,
    pub beta1: f32,
    pub beta2: f32,
    pub one_minus_beta1: f32,
    pub one_minus_beta2: f32,
    /// `lr / (1 - beta1^t)`.
    pub step_size: f32,
    /// `1 / sqrt(1 - beta2^t)`.
    pub inv_bc2_sqrt: f32,
    pub eps: f32,
}

/// One Adam step over flat parameters, gradients and moments, the clip's
/// scale applied to each gradient as it is read.
pub(crate) fn adam_update(s: AdamStep, x: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32]) {
    simd(
        #[inline(always)]
        || {
            let it = x.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut());
            for (((xi, &gi), mi), vi) in it {
                let gi = gi * s.grad_scale;
                *mi = s.beta1 * *mi + s.one_minus_beta1 * gi;
                *vi = s.beta2 * *vi + s.one_minus_beta2 * gi * gi;
                *xi -= s.step_size * *mi / (vi.sqrt() * s.inv_bc2_sqrt + s.eps);
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(n: usize, seed: u32) -> Vec<f32> {
        (0..n as u32)
            .map(|i| ((i.wrapping_mul(2654435761).wrapping_add(seed)) % 2001) as f32 / 1000.0 - 1.0)
            .collect()
    }

    #[test]
    fn thin_products_match_the_definition() {
        // Odd sizes: the 8-wide loops' remainders are exercised.
        let (m, k, n) = (7, 19, 3);
        let a = values(m * 21, 1); // rows of stride 21
        let w = values(n * k, 2);
        let dz = values(m * n, 3);
        let av = Rows::new(&a, m, k, 21);
        let mut c = vec![0.0; m * n];
        dots(av, Rows::dense(&w, n, k), &mut RowsMut::dense(&mut c, m, n));
        let mut dw = vec![0.0; n * k];
        outer_sums(
            Rows::dense(&dz, m, n),
            av,
            &mut RowsMut::dense(&mut dw, n, k),
        );
        let mut da = vec![0.0; m * k];
        row_combinations(
            Rows::dense(&dz, m, n),
            Rows::dense(&w, n, k),
            &mut RowsMut::dense(&mut da, m, k),
        );
        for i in 0..m {
            for j in 0..n {
                let want: f32 = (0..k).map(|p| a[i * 21 + p] * w[j * k + p]).sum();
                assert!((c[i * n + j] - want).abs() < 1e-5);
            }
            for p in 0..k {
                let want: f32 = (0..n).map(|j| dz[i * n + j] * w[j * k + p]).sum();
                assert!((da[i * k + p] - want).abs() < 1e-5);
            }
        }
        for j in 0..n {
            for p in 0..k {
                let want: f32 = (0..m).map(|i| dz[i * n + j] * a[i * 21 + p]).sum();
                assert!((dw[j * k + p] - want).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn tiled_dot_products_are_the_plain_dot_bit_for_bit() {
        // Rows and outputs that leave every kind of remainder (odd rows,
        // outputs not a multiple of 4, k not a multiple of 8).
        for (m, k, n) in [(7, 19, 3), (6, 88, 9), (5, 64, 4), (1, 8, 1), (9, 13, 11)] {
            let a = values(m * k, 7);
            let w = values(n * k, 8);
            let mut c = vec![0.0; m * n];
            let (av, wv) = (Rows::dense(&a, m, k), Rows::dense(&w, n, k));
            dots(av, wv, &mut RowsMut::dense(&mut c, m, n));
            for i in 0..m {
                for j in 0..n {
                    let want = simd(|| dot(av.row(i), wv.row(j)));
                    assert_eq!(
                        c[i * n + j].to_bits(),
                        want.to_bits(),
                        "{m}x{k}x{n} ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn row_loops_match_scalar_code() {
        let (m, n) = (5, 13);
        let z = values(m * n, 4);
        let b = values(n, 5);
        let mut y = z.clone();
        bias_tanh_rows(&mut RowsMut::dense(&mut y, m, n), &b);
        for (i, &yi) in y.iter().enumerate() {
            // Bit for bit the scalar tanh of the act path.
            assert_eq!(yi.to_bits(), tanh_f32(z[i] + b[i % n]).to_bits());
        }
        let mut g = values(m * n, 6);
        let g0 = g.clone();
        tanh_backward_rows(&mut RowsMut::dense(&mut g, m, n), Rows::dense(&y, m, n));
        for i in 0..m * n {
            assert_eq!(g[i], g0[i] * (1.0 - y[i] * y[i]));
        }
        let mut sums = vec![0.0; n];
        column_sums(Rows::dense(&g, m, n), &mut sums);
        for (j, s) in sums.iter().enumerate() {
            let want: f32 = (0..m).map(|i| g[i * n + j]).sum();
            assert!((s - want).abs() < 1e-6);
        }
        let sq = sum_squares(&g);
        let want: f64 = g.iter().map(|&x| x as f64 * x as f64).sum();
        assert!((sq - want).abs() < 1e-12);
    }
}
