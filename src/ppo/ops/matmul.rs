//! The three matrix products of a dense layer's forward and backward, on
//! row-major views with row strides (so a column block of the stacked
//! first layers is read in place):
//!
//! - `C = A Wᵀ`   forward (`W` is `[out, in]`, as stored);
//! - `dW = dZᵀ A` weight gradient;
//! - `dA = dZ W`  input gradient.
//!
//! Blocked products go to `matrixmultiply` (through nalgebra's safe strided
//! views; it picks its AVX2+FMA kernel at run time): 65-82 GFLOP/s on this
//! machine's 200x88x128 and 200x64x64 products, against 75-89 for `gemm`
//! (candle's), which has no safe interface. A product with a side of at
//! most [`THIN`] (the 4-action and value heads, tiny test shapes) runs as
//! row loops instead, where blocking does not pay and nalgebra would take
//! its slower generic path.

use super::kernels::{dots, outer_sums, row_combinations, Rows, RowsMut};
use nalgebra::{DMatrixView, DMatrixViewMut, Dyn};

/// Products with a side this short or shorter use the row loops.
const THIN: usize = 8;

fn view<'a>(r: &Rows<'a>, transposed: bool) -> DMatrixView<'a, f32, Dyn, Dyn> {
    // `Rows::new` checked that the data holds every row.
    if transposed {
        DMatrixView::from_slice_with_strides_generic(
            r.data,
            Dyn(r.cols),
            Dyn(r.rows),
            Dyn(1),
            Dyn(r.stride),
        )
    } else {
        DMatrixView::from_slice_with_strides_generic(
            r.data,
            Dyn(r.rows),
            Dyn(r.cols),
            Dyn(r.stride),
            Dyn(1),
        )
    }
}

fn view_mut<'a>(r: &'a mut RowsMut) -> DMatrixViewMut<'a, f32, Dyn, Dyn> {
    let (rows, cols, stride) = (r.rows, r.cols, r.stride);
    DMatrixViewMut::from_slice_with_strides_generic(
        r.data,
        Dyn(rows),
        Dyn(cols),
        Dyn(stride),
        Dyn(1),
    )
}

fn check(what: &str, ok: bool) {
    assert!(ok, "{what}: operand shapes do not fit");
}

/// `c = a wᵀ` for `a [m, k]`, `w [n, k]`, `c [m, n]`.
pub(crate) fn matmul_nt(a: Rows, w: Rows, c: &mut RowsMut) {
    check(
        "A Wt",
        a.cols == w.cols && c.rows == a.rows && c.cols == w.rows,
    );
    if a.rows.min(a.cols).min(w.rows) <= THIN {
        dots(a, w, c);
    } else {
        view_mut(c).gemm(1.0, &view(&a, false), &view(&w, true), 0.0);
    }
}

/// `dw = dzᵀ a` for `dz [m, n]`, `a [m, k]`, `dw [n, k]`.
pub(crate) fn matmul_tn(dz: Rows, a: Rows, dw: &mut RowsMut) {
    check(
        "dZt A",
        dz.rows == a.rows && dw.rows == dz.cols && dw.cols == a.cols,
    );
    if dz.rows.min(dz.cols).min(a.cols) <= THIN {
        outer_sums(dz, a, dw);
    } else {
        view_mut(dw).gemm(1.0, &view(&dz, true), &view(&a, false), 0.0);
    }
}

/// `da = dz w` for `dz [m, n]`, `w [n, k]`, `da [m, k]`.
pub(crate) fn matmul_nn(dz: Rows, w: Rows, da: &mut RowsMut) {
    check(
        "dZ W",
        dz.cols == w.rows && da.rows == dz.rows && da.cols == w.cols,
    );
    if dz.rows.min(dz.cols).min(w.cols) <= THIN {
        row_combinations(dz, w, da);
    } else {
        view_mut(da).gemm(1.0, &view(&dz, false), &view(&w, false), 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(n: usize, seed: u32) -> Vec<f32> {
        (0..n as u32)
            .map(|i| ((i.wrapping_mul(2246822519).wrapping_add(seed)) % 1999) as f32 / 999.0 - 1.0)
            .collect()
    }

    /// Both paths (blocked and row loops) against the definitions, with a
    /// strided operand as the stacked first layers give.
    #[test]
    fn products_match_the_definitions_on_both_paths() {
        for (m, k, n) in [(33, 20, 17), (40, 9, 3), (2, 30, 12), (64, 88, 64)] {
            let stride = k + 5;
            let a = values((m - 1) * stride + k, 1);
            let av = Rows::new(&a, m, k, stride);
            let w = values(n * k, 2);
            let wv = Rows::dense(&w, n, k);
            let dz = values(m * n, 3);
            let dzv = Rows::dense(&dz, m, n);
            let (mut c, mut dw, mut da) = (vec![0.0; m * n], vec![0.0; n * k], vec![0.0; m * k]);
            matmul_nt(av, wv, &mut RowsMut::dense(&mut c, m, n));
            matmul_tn(dzv, av, &mut RowsMut::dense(&mut dw, n, k));
            matmul_nn(dzv, wv, &mut RowsMut::dense(&mut da, m, k));
            let close = |x: f32, y: f32| (x - y).abs() <= 1e-5 * (1.0 + y.abs());
            for i in 0..m {
                for j in 0..n {
                    let want: f32 = (0..k).map(|p| a[i * stride + p] * w[j * k + p]).sum();
                    assert!(close(c[i * n + j], want), "{m}x{k}x{n} C");
                }
                for p in 0..k {
                    let want: f32 = (0..n).map(|j| dz[i * n + j] * w[j * k + p]).sum();
                    assert!(close(da[i * k + p], want), "{m}x{k}x{n} dA");
                }
            }
            for j in 0..n {
                for p in 0..k {
                    let want: f32 = (0..m).map(|i| dz[i * n + j] * a[i * stride + p]).sum();
                    assert!(close(dw[j * k + p], want), "{m}x{k}x{n} dW");
                }
            }
        }
    }
}
