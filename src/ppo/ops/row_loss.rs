//! A minibatch loss that is a sum over rows as ONE candle op: `(heads [m,
//! h], batch [m, b]) -> losses [k]`, with a hand-written backward to the
//! heads. Which loss is the caller's ([`RowLoss`]: each row's terms from
//! its heads and its batch row, and their derivative); the op moves the
//! data in and out of candle, instead of a chain of ~35 tensor ops, each
//! allocating its output.
//!
//! The forward also computes the first loss's gradient on the same pass
//! over the rows (it needs the same log-ratios and exps), which is what the
//! update's backward asks for: then the backward only hands it over.

use super::heads::{contiguous, with_data};
use super::kernels::{Rows, RowsMut};
use candle_core::{CpuStorage, CustomOp2, Layout, Result, Shape, Tensor};
use std::sync::{Arc, Mutex};

/// A loss over the rows of a minibatch (or of a part of it).
pub(crate) trait RowLoss: Clone + Send + Sync + 'static {
    /// Widths of a heads row and of a batch row.
    fn widths(&self) -> (usize, usize);
    /// The losses of these rows (the first is the one minimized) and the
    /// per-row sums the caller reports beside them (diagnostics, not
    /// differentiated); with `grad`, also the first loss's gradient with
    /// respect to every row of the heads (written there, the heads' shape).
    fn forward(&self, heads: Rows, batch: Rows, grad: Option<&mut RowsMut>)
        -> (Vec<f32>, Vec<f64>);
    /// For `upstream`, the gradient of something with respect to each of
    /// the losses: its gradient with respect to every row of the heads,
    /// written to `grad` (the heads' shape).
    fn backward(&self, heads: Rows, batch: Rows, upstream: &[f32], grad: &mut RowsMut);
}

/// The op, with what its forward found.
struct RowLossOp<L> {
    loss: L,
    /// The first loss's gradient to the heads, from the forward.
    first_grad: Mutex<Vec<f32>>,
    /// The diagnostics, for the caller.
    diagnostics: Arc<Mutex<Vec<f64>>>,
}

impl<L: RowLoss> RowLossOp<L> {
    fn views<'a>(
        &self,
        s1: &'a CpuStorage,
        l1: &Layout,
        s2: &'a CpuStorage,
        l2: &Layout,
    ) -> Result<(Rows<'a>, Rows<'a>)> {
        let (hw, bw) = self.loss.widths();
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
        let mut grad = vec![0.0f32; heads.rows * heads.cols];
        let mut g = RowsMut::dense(&mut grad, heads.rows, heads.cols);
        let (out, diagnostics) = self.loss.forward(heads, batch, Some(&mut g));
        let poisoned = || candle_core::Error::Msg("row loss: state poisoned".into());
        *self.first_grad.lock().map_err(|_| poisoned())? = grad;
        *self.diagnostics.lock().map_err(|_| poisoned())? = diagnostics;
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
        let (hw, bw) = self.loss.widths();
        let m = heads.dims2()?.0;
        let first_only = upstream
            .split_first()
            .is_some_and(|(&first, rest)| first == 1.0 && rest.iter().all(|&g| g == 0.0));
        if first_only {
            let poisoned = || candle_core::Error::Msg("row loss: state poisoned".into());
            let grad = self.first_grad.lock().map_err(|_| poisoned())?;
            if grad.len() == m * hw {
                let t = Tensor::from_slice(&grad, (m, hw), heads.device())?;
                return Ok((Some(t), None));
            }
        }
        let mut out = vec![0.0f32; m * hw];
        let (heads_c, batch_c) = (heads.contiguous()?, batch.contiguous()?);
        with_data(&heads_c, |hd| {
            with_data(&batch_c, |bd| {
                let g = &mut RowsMut::dense(&mut out, m, hw);
                let (h, b) = (Rows::dense(hd, m, hw), Rows::dense(bd, m, bw));
                self.loss.backward(h, b, &upstream, g);
                Ok(())
            })
        })?;
        Ok((Some(Tensor::from_vec(out, (m, hw), heads.device())?), None))
    }
}

/// `loss`'s losses of `heads` on `batch`, differentiable with respect to
/// `heads`, and their diagnostics.
pub(crate) fn row_loss<L: RowLoss>(
    heads: &Tensor,
    batch: &Tensor,
    loss: &L,
) -> Result<(Tensor, Vec<f64>)> {
    let diagnostics = Arc::new(Mutex::new(Vec::new()));
    let op = RowLossOp {
        loss: loss.clone(),
        first_grad: Mutex::new(Vec::new()),
        diagnostics: diagnostics.clone(),
    };
    let losses = heads.contiguous()?.apply_op2(&batch.contiguous()?, op)?;
    let diagnostics = diagnostics
        .lock()
        .map(|mut d| std::mem::take(&mut *d))
        .map_err(|_| candle_core::Error::Msg("row loss: state poisoned".into()))?;
    Ok((losses, diagnostics))
}
