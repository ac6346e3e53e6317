//! A minibatch loss that is a sum over rows as ONE candle op: `(heads [m,
//! h], batch [m, b]) -> losses [k]`, with a hand-written backward to the
//! heads. Which loss is the caller's ([`RowLoss`]: each row's terms from
//! its heads and its batch row, and their derivative); the op moves the
//! data in and out of candle, one pass over the rows each way instead of a
//! chain of ~35 tensor ops, each allocating its output.

use super::heads::{contiguous, with_data};
use super::kernels::{Rows, RowsMut};
use candle_core::{CpuStorage, CustomOp2, Layout, Result, Shape, Tensor};

/// A loss over the rows of a minibatch (or of a part of it).
pub(crate) trait RowLoss: Clone + Send + Sync + 'static {
    /// Widths of a heads row and of a batch row.
    fn widths(&self) -> (usize, usize);
    /// The losses of these rows.
    fn forward(&self, heads: Rows, batch: Rows) -> Vec<f32>;
    /// For `upstream`, the gradient of something with respect to each of
    /// the losses: its gradient with respect to every row of the heads,
    /// written to `grad` (the heads' shape).
    fn backward(&self, heads: Rows, batch: Rows, upstream: &[f32], grad: &mut RowsMut);
    /// Per-row sums the caller reports beside the losses (diagnostics; not
    /// differentiated).
    fn diagnostics(&self, heads: Rows, batch: Rows) -> Vec<f64>;
}

/// The op.
struct RowLossOp<L>(L);

impl<L: RowLoss> RowLossOp<L> {
    fn views<'a>(
        &self,
        s1: &'a CpuStorage,
        l1: &Layout,
        s2: &'a CpuStorage,
        l2: &Layout,
    ) -> Result<(Rows<'a>, Rows<'a>)> {
        let (hw, bw) = self.0.widths();
        let (m, h) = l1.shape().dims2()?;
        let (m2, b) = l2.shape().dims2()?;
        if h != hw || m2 != m || b != bw {
            candle_core::bail!(
                "row loss: heads {:?} and batch {:?} do not fit rows of {hw} and {bw}",
                l1.shape(),
                l2.shape()
            );
        }
        let heads = contiguous("row loss", s1, l1)?;
        let batch = contiguous("row loss", s2, l2)?;
        Ok((Rows::dense(heads, m, hw), Rows::dense(batch, m, bw)))
    }
}

impl<L: RowLoss> CustomOp2 for RowLossOp<L> {
    fn name(&self) -> &'static str {
        "row-loss"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (heads, batch) = self.views(s1, l1, s2, l2)?;
        let out = self.0.forward(heads, batch);
        let n = out.len();
        Ok((CpuStorage::F32(out), Shape::from(n)))
    }

    fn bwd(
        &self,
        heads: &Tensor,
        batch: &Tensor,
        _res: &Tensor,
        grad_res: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let upstream = grad_res.to_vec1::<f32>()?;
        let (hw, bw) = self.0.widths();
        let m = heads.dims2()?.0;
        let mut out = vec![0.0f32; m * hw];
        let (heads_c, batch_c) = (heads.contiguous()?, batch.contiguous()?);
        with_data(&heads_c, |hd| {
            with_data(&batch_c, |bd| {
                let g = &mut RowsMut::dense(&mut out, m, hw);
                let (h, b) = (Rows::dense(hd, m, hw), Rows::dense(bd, m, bw));
                self.0.backward(h, b, &upstream, g);
                Ok(())
            })
        })?;
        Ok((Some(Tensor::from_vec(out, (m, hw), heads.device())?), None))
    }
}

/// `loss`'s losses of `heads` on `batch`; differentiable with respect to
/// `heads`.
pub(crate) fn row_loss<L: RowLoss>(heads: &Tensor, batch: &Tensor, loss: &L) -> Result<Tensor> {
    heads
        .contiguous()?
        .apply_op2(&batch.contiguous()?, RowLossOp(loss.clone()))
}
