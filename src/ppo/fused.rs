//! The bias add and activation of a layer as ONE candle op, `y = act(z + b)`
//! for `z [n, out]`, `b [out]`, with a hand-written backward.
//!
//! Why: with plain candle ops, the bias gradient comes from
//! `broadcast_add`'s backward, a `sum_keepdim` over the batch dimension that
//! candle's CPU reducer does with strided access; it took ~12% of a PPO
//! update. Here the backward sums rows in a contiguous, vectorizable loop,
//! and the forward does bias and tanh in one pass instead of two.

use super::tanh::tanh_f32;
use candle_core::{CpuStorage, CustomOp1, CustomOp2, Layout, Result, Shape, Tensor};

/// `tanh(z + b)` (hidden layers).
pub fn bias_tanh(z: &Tensor, b: &Tensor) -> Result<Tensor> {
    z.contiguous()?
        .apply_op2(&b.contiguous()?, BiasAct { tanh: true })
}

/// `z + b` (output layers).
pub fn bias_add(z: &Tensor, b: &Tensor) -> Result<Tensor> {
    z.contiguous()?
        .apply_op2(&b.contiguous()?, BiasAct { tanh: false })
}

/// The contiguous f32 slice of a custom op's input, or an error naming it.
pub(crate) fn f32_slice<'a>(
    op: &str,
    storage: &'a CpuStorage,
    layout: &Layout,
) -> Result<&'a [f32]> {
    let CpuStorage::F32(data) = storage else {
        candle_core::bail!("{op}: only f32 tensors are supported");
    };
    match layout.contiguous_offsets() {
        Some((start, end)) => Ok(&data[start..end]),
        None => candle_core::bail!("{op}: input must be contiguous"),
    }
}

/// `[n, out]` and `[out]` operands, checked.
fn dims(op: &str, l1: &Layout, l2: &Layout) -> Result<(usize, usize)> {
    let (n, out) = l1.shape().dims2()?;
    if l2.shape().dims() != [out] {
        candle_core::bail!("{op}: bias {:?} does not fit {:?}", l2.shape(), l1.shape());
    }
    Ok((n, out))
}

/// Forward op `act(z + b)`.
struct BiasAct {
    tanh: bool,
}

impl CustomOp2 for BiasAct {
    fn name(&self) -> &'static str {
        if self.tanh {
            "bias-tanh"
        } else {
            "bias-add"
        }
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (_, out) = dims(self.name(), l1, l2)?;
        let z = f32_slice(self.name(), s1, l1)?;
        let b = f32_slice(self.name(), s2, l2)?;
        let mut y = vec![0.0f32; z.len()];
        let rows = y
            .chunks_exact_mut(out.max(1))
            .zip(z.chunks_exact(out.max(1)));
        for (y_row, z_row) in rows {
            let it = y_row.iter_mut().zip(z_row).zip(b);
            if self.tanh {
                it.for_each(|((yi, &zi), &bi)| *yi = tanh_f32(zi + bi));
            } else {
                it.for_each(|((yi, &zi), &bi)| *yi = zi + bi);
            }
        }
        Ok((CpuStorage::F32(y), l1.shape().clone()))
    }

    fn bwd(
        &self,
        _z: &Tensor,
        _b: &Tensor,
        y: &Tensor,
        grad: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let grad = grad.contiguous()?;
        let gz = if self.tanh {
            y.contiguous()?.apply_op2_no_bwd(&grad, &TanhGrad)?
        } else {
            grad
        };
        let gb = gz.apply_op1_no_bwd(&ColumnSum)?;
        Ok((Some(gz), Some(gb)))
    }
}

/// `(y, g) -> g * (1 - y^2)`, tanh's derivative from its output.
pub(crate) struct TanhGrad;

impl CustomOp2 for TanhGrad {
    fn name(&self) -> &'static str {
        "tanh-grad"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        if l1.shape() != l2.shape() {
            candle_core::bail!(
                "{}: shapes differ ({:?} vs {:?})",
                self.name(),
                l1.shape(),
                l2.shape()
            );
        }
        let ys = f32_slice(self.name(), s1, l1)?;
        let gs = f32_slice(self.name(), s2, l2)?;
        let out: Vec<f32> = ys
            .iter()
            .zip(gs)
            .map(|(&y, &g)| g * (1.0 - y * y))
            .collect();
        Ok((CpuStorage::F32(out), l1.shape().clone()))
    }
}

/// `[n, out] -> [out]`, the sum over rows.
struct ColumnSum;

impl CustomOp1 for ColumnSum {
    fn name(&self) -> &'static str {
        "column-sum"
    }

    fn cpu_fwd(&self, storage: &CpuStorage, layout: &Layout) -> Result<(CpuStorage, Shape)> {
        let (_, out) = layout.shape().dims2()?;
        let xs = f32_slice(self.name(), storage, layout)?;
        let mut sum = vec![0.0f32; out];
        for row in xs.chunks_exact(out.max(1)) {
            sum.iter_mut().zip(row).for_each(|(s, &x)| *s += x);
        }
        Ok((CpuStorage::F32(sum), Shape::from(out)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Var};

    fn max_diff(a: &Tensor, b: &Tensor) -> Result<f32> {
        (a - b)?.abs()?.flatten_all()?.max(0)?.to_scalar::<f32>()
    }

    #[test]
    fn matches_candle_ops_forward_and_backward() -> Result<()> {
        let dev = Device::Cpu;
        for tanh in [true, false] {
            let z = Var::randn(0f32, 2.0, (33, 17), &dev)?;
            let b = Var::randn(0f32, 1.0, 17, &dev)?;
            // A non-uniform upstream gradient.
            let w = Tensor::randn(0f32, 1.0, (33, 17), &dev)?;
            let fused = if tanh {
                bias_tanh(z.as_tensor(), b.as_tensor())?
            } else {
                bias_add(z.as_tensor(), b.as_tensor())?
            };
            let pre = z.as_tensor().broadcast_add(b.as_tensor())?;
            let reference = if tanh { pre.tanh()? } else { pre };
            assert!(max_diff(&fused, &reference)? < 1e-6);

            let gf = (&fused * &w)?.sum_all()?.backward()?;
            let gr = (&reference * &w)?.sum_all()?.backward()?;
            for v in [&z, &b] {
                let (Some(a), Some(r)) = (gf.get(v.as_tensor()), gr.get(v.as_tensor())) else {
                    panic!("missing gradient (tanh {tanh})");
                };
                assert_eq!(a.dims(), v.dims());
                assert!(max_diff(a, r)? < 1e-5, "tanh {tanh}: {}", max_diff(a, r)?);
            }
        }
        Ok(())
    }

    #[test]
    fn rejects_a_bias_of_the_wrong_width() -> Result<()> {
        let dev = Device::Cpu;
        let z = Tensor::zeros((2, 3), candle_core::DType::F32, &dev)?;
        let b = Tensor::zeros(4, candle_core::DType::F32, &dev)?;
        assert!(bias_tanh(&z, &b).is_err());
        Ok(())
    }
}
