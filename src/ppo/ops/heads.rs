//! The whole actor-critic on θ: `(obs [m, obs_dim], θ [P]) -> heads [m,
//! 2·act_dim + 1]`, each row `[mean | log_std | value]`. One forward
//! ([`forward`], the network's only definition in code, from the layout):
//! acting calls it directly, and learning calls it as ONE candle op with a
//! hand-written backward giving the gradient of θ in one flat tensor.
//!
//! Why one op: built from candle ops, a minibatch of the 64x64 networks is
//! ~30 ops forward and ~60 backward, each allocating (and mostly zeroing)
//! its output, the backward's `zeros_like + add` per node, the weight
//! transposes' strided copies and the unneeded input gradient of the first
//! layer: per-operation overhead, not arithmetic, took most of the update
//! (issue 22). Here the forward is three matrix products per network (the
//! first layers of actor and critic stacked into one), bias and tanh fused
//! in place, activations kept for the backward in reused buffers; the
//! backward is the weight and input gradients by matrix products, tanh's
//! derivative from the saved outputs and the bias gradients as row sums.
//! log-std is state-independent: the op repeats it on every row, and its
//! gradient is the column sum.

use super::kernels::{bias_add_rows, column_sums, dots, Rows, RowsMut};
use super::layout::{Dense, ParamLayout};
use super::matmul::{matmul_nn, matmul_nt, matmul_tn};
use candle_core::{CpuStorage, CustomOp2, Layout, Result, Shape, Storage, Tensor};
use std::sync::{Arc, Mutex};

/// How the forward's matrix products run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Products {
    /// Each output row by dot products of its own input row: a row's heads
    /// do not depend on the rows beside it (acting: an env's action is the
    /// same whichever worker's batch it is in).
    RowWise,
    /// Blocked products where the shapes pay for it (`matmul.rs`): the
    /// update's minibatches.
    Blocked,
}

/// Activations of one forward, kept for its backward, and the backward's
/// scratch; reused across minibatches through a [`WorkspacePool`].
#[derive(Debug, Default)]
pub(crate) struct Workspace {
    /// Rows of the forward these activations belong to.
    rows: usize,
    /// tanh outputs of the stacked first layers, `[m, a1 + c1]`.
    first: Vec<f32>,
    /// tanh outputs of the actor's later hidden layers.
    actor: Vec<Vec<f32>>,
    /// tanh outputs of the critic's later hidden layers.
    critic: Vec<Vec<f32>>,
    /// Gradient at the first layers' pre-activations, `[m, a1 + c1]`.
    first_grad: Vec<f32>,
    /// Two gradient buffers the backward alternates between.
    scratch: [Vec<f32>; 2],
}

/// Workspaces for ops to borrow: a forward takes one (or makes one the
/// first time), the op returns it when the graph is dropped.
pub(crate) type WorkspacePool = Arc<Mutex<Vec<Workspace>>>;

fn take(pool: &WorkspacePool) -> Workspace {
    pool.lock()
        .map(|mut p| p.pop().unwrap_or_default())
        .unwrap_or_default()
}

fn resize(v: &mut Vec<f32>, n: usize) {
    if v.len() != n {
        v.resize(n, 0.0);
    }
}

/// The contiguous f32 slice of a custom op's input, or an error naming it.
pub(crate) fn contiguous<'a>(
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

/// Runs `f` on the f32 data of a contiguous tensor.
pub(crate) fn with_data<R>(t: &Tensor, f: impl FnOnce(&[f32]) -> Result<R>) -> Result<R> {
    let (storage, layout) = t.storage_and_layout();
    match &*storage {
        Storage::Cpu(cpu) => f(contiguous("tensor data", cpu, layout)?),
        _ => candle_core::bail!("the learner runs on the CPU only"),
    }
}

/// `c = a wᵀ` as `products` says.
fn product(products: Products, a: Rows, w: Rows, c: &mut RowsMut) {
    match products {
        Products::RowWise => dots(a, w, c),
        Products::Blocked => matmul_nt(a, w, c),
    }
}

/// The network: heads of the observation rows `x` under `theta` written to
/// `heads` (`[m, heads_width]`), the hidden activations to `ws` (what the
/// backward reads).
pub(crate) fn forward(
    layout: &ParamLayout,
    products: Products,
    x: Rows,
    theta: &[f32],
    ws: &mut Workspace,
    heads: &mut [f32],
) {
    let m = x.rows;
    let (ad, hw) = (layout.act_dim, layout.heads_width());
    let (f, act) = (layout.first, layout.activation);
    ws.rows = m;
    resize(&mut ws.first, m * f.out);
    {
        let mut first = RowsMut::dense(&mut ws.first, m, f.out);
        product(products, x, weight(theta, f), &mut first);
        act.bias_act_rows(&mut first, &theta[f.b..f.b + f.out]);
    }
    let a1 = layout.actor_first;
    let nets = [
        (&layout.actor, &mut ws.actor, 0, 0..ad),
        (&layout.critic, &mut ws.critic, a1, 2 * ad..2 * ad + 1),
    ];
    for (layers, hidden, col, head_cols) in nets {
        hidden.resize_with(layers.len() - 1, Vec::new);
        let mut input = Rows::new(&ws.first[col..], m, layers[0].inp, f.out);
        let (last, inner) = layers
            .split_last()
            .map_or((None, &[][..]), |(l, r)| (Some(l), r));
        for (d, h) in inner.iter().zip(hidden.iter_mut()) {
            resize(h, m * d.out);
            let mut out = RowsMut::dense(h, m, d.out);
            product(products, input, weight(theta, *d), &mut out);
            act.bias_act_rows(&mut out, &theta[d.b..d.b + d.out]);
            input = Rows::dense(h, m, d.out);
        }
        if let Some(d) = last {
            let mut out = RowsMut::new(&mut heads[head_cols.start..], m, d.out, hw);
            product(products, input, weight(theta, *d), &mut out);
            bias_add_rows(&mut out, &theta[d.b..d.b + d.out]);
        }
    }
    let log_std = &theta[layout.log_std..layout.log_std + ad];
    for row in heads.chunks_exact_mut(hw) {
        row[ad..2 * ad].copy_from_slice(log_std);
    }
}

/// The weight of `d` as a `[out, in]` view of θ.
fn weight(theta: &[f32], d: Dense) -> Rows<'_> {
    Rows::dense(&theta[d.w..d.w + d.out * d.inp], d.out, d.inp)
}

/// The backward: `grad` (θ's shape, any content) receives dLoss/dθ for
/// the upstream gradient `g_heads`.
fn backward(
    layout: &ParamLayout,
    x: Rows,
    theta: &[f32],
    ws: &mut Workspace,
    g_heads: Rows,
    grad: &mut [f32],
) {
    let m = x.rows;
    let ad = layout.act_dim;
    let f = layout.first;
    let a1 = layout.actor_first;
    resize(&mut ws.first_grad, m * f.out);
    let widest = layout.widest_later().max(ad + 1);
    for s in &mut ws.scratch {
        resize(s, m * widest);
    }
    let Workspace {
        first,
        actor,
        critic,
        first_grad,
        scratch,
        ..
    } = ws;
    let nets = [
        (&layout.actor, &*actor, 0, 0..ad),
        (&layout.critic, &*critic, a1, 2 * ad..2 * ad + 1),
    ];
    for (layers, hidden, col, head_cols) in nets {
        // The head's upstream gradient, copied dense into scratch[0].
        let n_out = head_cols.len();
        for i in 0..m {
            let src = &g_heads.row(i)[head_cols.clone()];
            scratch[0][i * n_out..(i + 1) * n_out].copy_from_slice(src);
        }
        let mut cur = 0;
        for (l, d) in layers.iter().enumerate().rev() {
            let (a, b) = scratch.split_at_mut(1);
            let (dz_buf, next_buf) = if cur == 0 {
                (&a[0], &mut b[0])
            } else {
                (&b[0], &mut a[0])
            };
            let dz = Rows::dense(&dz_buf[..m * d.out], m, d.out);
            let input = if l == 0 {
                Rows::new(&first[col..], m, d.inp, f.out)
            } else {
                Rows::dense(&hidden[l - 1], m, d.inp)
            };
            let (gw, gb) = grad_blocks(grad, *d);
            matmul_tn(dz, input, &mut RowsMut::dense(gw, d.out, d.inp));
            column_sums(dz, gb);
            let mut target = if l == 0 {
                RowsMut::new(&mut first_grad[col..], m, d.inp, f.out)
            } else {
                RowsMut::dense(&mut next_buf[..m * d.inp], m, d.inp)
            };
            matmul_nn(dz, weight(theta, *d), &mut target);
            layout.activation.backward_rows(&mut target, input);
            cur = 1 - cur;
        }
    }
    let dz0 = Rows::dense(first_grad, m, f.out);
    let (gw, gb) = grad_blocks(grad, f);
    matmul_tn(dz0, x, &mut RowsMut::dense(gw, f.out, f.inp));
    column_sums(dz0, gb);
    let log_std_cols = Rows::new(&g_heads.data[ad..], m, ad, g_heads.stride);
    column_sums(log_std_cols, &mut grad[layout.log_std..layout.log_std + ad]);
}

/// The weight and bias gradient blocks of `d` in θ's gradient.
fn grad_blocks(grad: &mut [f32], d: Dense) -> (&mut [f32], &mut [f32]) {
    let (w_part, rest) = grad[d.w..].split_at_mut(d.out * d.inp);
    let b_part = &mut rest[d.b - d.w - d.out * d.inp..][..d.out];
    (w_part, b_part)
}

/// The op: holds the activations of its forward until it is dropped.
struct PolicyHeads {
    layout: Arc<ParamLayout>,
    ws: Mutex<Workspace>,
    pool: WorkspacePool,
}

impl Drop for PolicyHeads {
    fn drop(&mut self) {
        let ws = match self.ws.get_mut() {
            Ok(ws) => std::mem::take(ws),
            Err(_) => return,
        };
        if let Ok(mut pool) = self.pool.lock() {
            pool.push(ws);
        }
    }
}

impl PolicyHeads {
    fn check(&self, l1: &Layout, l2: &Layout) -> Result<usize> {
        let (m, od) = l1.shape().dims2()?;
        if od != self.layout.obs_dim || l2.shape().dims() != [self.layout.len] {
            candle_core::bail!(
                "policy heads: obs {:?} and θ {:?} do not fit the layout ({} obs, {} params)",
                l1.shape(),
                l2.shape(),
                self.layout.obs_dim,
                self.layout.len
            );
        }
        Ok(m)
    }
}

impl CustomOp2 for PolicyHeads {
    fn name(&self) -> &'static str {
        "policy-heads"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let m = self.check(l1, l2)?;
        let x = contiguous(self.name(), s1, l1)?;
        let theta = contiguous(self.name(), s2, l2)?;
        let hw = self.layout.heads_width();
        let mut heads = vec![0.0f32; m * hw];
        let mut ws = self
            .ws
            .lock()
            .map_err(|_| candle_core::Error::Msg("policy heads: workspace poisoned".into()))?;
        let xv = Rows::dense(x, m, self.layout.obs_dim);
        forward(
            &self.layout,
            Products::Blocked,
            xv,
            theta,
            &mut ws,
            &mut heads,
        );
        Ok((CpuStorage::F32(heads), Shape::from((m, hw))))
    }

    fn bwd(
        &self,
        x: &Tensor,
        theta: &Tensor,
        _res: &Tensor,
        grad_res: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let mut ws = self
            .ws
            .lock()
            .map_err(|_| candle_core::Error::Msg("policy heads: workspace poisoned".into()))?;
        let (m, od) = x.dims2()?;
        if ws.rows != m {
            candle_core::bail!("policy heads: backward without its forward");
        }
        let layout = &self.layout;
        let g = grad_res.contiguous()?;
        let mut grad = vec![0.0f32; layout.len];
        with_data(x, |xd| {
            with_data(theta, |td| {
                with_data(&g, |gd| {
                    let gv = Rows::dense(gd, m, layout.heads_width());
                    backward(layout, Rows::dense(xd, m, od), td, &mut ws, gv, &mut grad);
                    Ok(())
                })
            })
        })?;
        Ok((
            None,
            Some(Tensor::from_vec(grad, layout.len, theta.device())?),
        ))
    }
}

/// The policy heads of `obs` under θ (`theta`, flat in `layout`'s order),
/// differentiable with respect to θ (not to `obs`). `pool` lends the
/// activation buffers.
pub(crate) fn policy_heads(
    obs: &Tensor,
    theta: &Tensor,
    layout: &Arc<ParamLayout>,
    pool: &WorkspacePool,
) -> Result<Tensor> {
    let op = PolicyHeads {
        layout: layout.clone(),
        ws: Mutex::new(take(pool)),
        pool: pool.clone(),
    };
    obs.contiguous()?.apply_op2(theta, op)
}

#[cfg(test)]
mod tests {
    use super::super::layout::Activation;
    use super::*;
    use candle_core::{Device, Var};

    fn max_diff(a: &[f32], b: &[f32]) -> f32 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max)
    }

    /// Heads and every parameter's gradient against the plain candle path
    /// (`matmul`, `broadcast_add`, candle's tanh and autodiff, one variable
    /// per checkpoint tensor), on random weights, biases, inputs and
    /// upstream gradients of several shapes (thin and blocked products, one
    /// and three hidden layers, unequal nets); both product paths.
    #[test]
    fn matches_the_plain_candle_networks() -> Result<()> {
        let dev = Device::Cpu;
        let shapes = [
            (37, 88, vec![64, 64], vec![64, 64], 4),
            (5, 3, vec![4], vec![6], 2),
            (50, 20, vec![16, 12, 10], vec![24], 3),
            (9, 12, vec![32], vec![9, 9], 1),
        ];
        for (m, od, actor_hidden, critic_hidden, ad) in shapes {
            let layout = Arc::new(ParamLayout::new(
                od,
                ad,
                &actor_hidden,
                &critic_hidden,
                Activation::Tanh,
            ));
            let theta = Tensor::randn(0f32, 0.5, layout.len, &dev)?.to_vec1::<f32>()?;
            // One variable per checkpoint tensor, holding θ's block.
            let vars = layout
                .named
                .iter()
                .enumerate()
                .map(|(i, (name, _, dims))| {
                    let v = Var::from_slice(layout.block(&theta, i), dims.as_slice(), &dev)?;
                    Ok((name.clone(), v))
                })
                .collect::<Result<Vec<_>>>()?;
            let x = Tensor::randn(0f32, 1.0, (m, od), &dev)?;
            let upstream = Tensor::randn(0f32, 1.0, (m, 2 * ad + 1), &dev)?;

            // Plain candle: x wᵀ + b, tanh between layers, broadcast log_std, cat.
            let net = |prefix: &str| -> Result<Tensor> {
                let layers: Vec<&Var> = vars
                    .iter()
                    .filter(|(n, _)| n.starts_with(prefix))
                    .map(|(_, v)| v)
                    .collect();
                let mut h = x.clone();
                for (k, wb) in layers.chunks(2).enumerate() {
                    h = h
                        .matmul(&wb[0].as_tensor().t()?)?
                        .broadcast_add(wb[1].as_tensor())?;
                    if k + 1 < layers.len() / 2 {
                        h = h.tanh()?;
                    }
                }
                Ok(h)
            };
            let Some((_, log_std)) = vars.last() else {
                panic!("no log_std");
            };
            let log_std = log_std.as_tensor().broadcast_as((m, ad))?;
            let reference = Tensor::cat(&[net("actor.")?, log_std, net("critic.")?], 1)?;
            let ref_grads = (&reference * &upstream)?.sum_all()?.backward()?;
            let reference = reference.flatten_all()?.to_vec1::<f32>()?;
            // float32 rounding grows with the heads' size (the critic's
            // value reaches ~10 on these random weights): a relative bound,
            // as the gradients' below.
            let head_scale = 1.0 + reference.iter().fold(0.0f32, |a, x| a.max(x.abs()));

            let theta_var = Var::from_vec(theta.clone(), layout.len, &dev)?;
            let pool = WorkspacePool::default();
            let heads = policy_heads(&x, theta_var.as_tensor(), &layout, &pool)?;
            let d = max_diff(&heads.flatten_all()?.to_vec1()?, &reference);
            assert!(
                d < 1e-5 * head_scale,
                "heads differ by {d} (m {m}, obs {od}, scale {head_scale})"
            );
            // Acting's row-wise products give the same heads.
            let mut row_wise = vec![0.0; m * layout.heads_width()];
            let xs = x.flatten_all()?.to_vec1::<f32>()?;
            let mut ws = Workspace::default();
            let rows = Rows::dense(&xs, m, od);
            forward(
                &layout,
                Products::RowWise,
                rows,
                &theta,
                &mut ws,
                &mut row_wise,
            );
            let d = max_diff(&row_wise, &reference);
            assert!(
                d < 1e-5 * head_scale,
                "row-wise heads differ by {d} (m {m}, obs {od}, scale {head_scale})"
            );

            let grads = (&heads * &upstream)?.sum_all()?.backward()?;
            let Some(g) = grads.get(theta_var.as_tensor()) else {
                panic!("no gradient for θ");
            };
            let g = g.to_vec1::<f32>()?;
            for (i, (name, var)) in vars.iter().enumerate() {
                let Some(r) = ref_grads.get(var.as_tensor()) else {
                    panic!("no reference gradient for {name}");
                };
                let r = r.flatten_all()?.to_vec1::<f32>()?;
                let scale = 1.0 + r.iter().fold(0.0f32, |a, x| a.max(x.abs()));
                let d = max_diff(layout.block(&g, i), &r);
                assert!(d < 1e-5 * scale, "{name}: gradient differs by {d} (m {m})");
            }
            // The workspace went back to the pool with the graph.
            drop((heads, grads));
            assert_eq!(pool.lock().map(|p| p.len()).unwrap_or(0), 1);
        }
        Ok(())
    }

    /// Acting's property: with row-wise products a row's heads are the same
    /// bit for bit whatever rows share its batch.
    #[test]
    fn row_wise_heads_do_not_depend_on_the_batch() -> Result<()> {
        let (od, ad) = (88, 4);
        let layout = ParamLayout::new(od, ad, &[64, 64], &[64, 64], Activation::Tanh);
        let dev = Device::Cpu;
        let theta = Tensor::randn(0f32, 0.3, layout.len, &dev)?.to_vec1::<f32>()?;
        let m = 37;
        let xs = Tensor::randn(0f32, 1.0, (m, od), &dev)?
            .flatten_all()?
            .to_vec1::<f32>()?;
        let hw = layout.heads_width();
        let run = |rows: std::ops::Range<usize>| {
            let n = rows.len();
            let mut heads = vec![0.0; n * hw];
            let x = Rows::dense(&xs[rows.start * od..rows.end * od], n, od);
            forward(
                &layout,
                Products::RowWise,
                x,
                &theta,
                &mut Workspace::default(),
                &mut heads,
            );
            heads
        };
        let all = run(0..m);
        for part in [0..1, 3..11, 11..37, 20..29] {
            let alone = run(part.clone());
            assert_eq!(alone, all[part.start * hw..part.end * hw], "rows {part:?}");
        }
        Ok(())
    }
}
