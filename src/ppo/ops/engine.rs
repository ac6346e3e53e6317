//! One minibatch step of the update as tensors: θ as one candle variable,
//! the heads op and a row loss forward, candle's `backward()` through both
//! (one flat gradient of θ), the global-norm clip and Adam as one pass over
//! θ, in place in the variable's storage.
//!
//! With two threads a minibatch is split in two halves that run forward
//! and backward at once, each on its own thread with its own workspace;
//! their gradients are summed (with the squared norm on the way) before
//! the clip and Adam. The loss's means are over the whole minibatch in
//! each half, so the sum is the one-thread gradient up to the order of
//! the sums. The split is per minibatch, not per product: a 2-thread
//! matmul pool was slower on these 200-row products (EXPERIMENTS.md).
//!
//! What a minibatch holds and which loss it takes are the caller's: it
//! describes each part as a job, gathers a job's rows ([`PartRows`]) and
//! gives the [`RowLoss`].

use super::adam::{Adam, AdamConfig, AdamState};
use super::heads::{policy_heads, with_data, WorkspacePool};
use super::kernels::{add_with_sum_squares, sum_squares};
use super::layout::ParamLayout;
use super::partner::Handoff;
use super::phases::{PhaseClock, UpdatePhases};
use super::row_loss::{row_loss, RowLoss};
use candle_core::{CpuStorage, Device, InplaceOp1, Layout, Result, Tensor, Var};
use std::cell::RefCell;
use std::ops::Range;
use std::sync::Arc;
use std::thread::Thread;

/// Minibatches smaller than this are not split across threads.
const MIN_SPLIT_ROWS: usize = 32;

/// θ as one candle variable, Adam over it, and the buffers reused across
/// minibatches.
#[derive(Debug)]
pub(crate) struct Engine {
    layout: Arc<ParamLayout>,
    /// θ during an update (copied in at its start, out at its end).
    theta: Var,
    adam: Adam,
    /// One workspace pool per thread.
    pools: [WorkspacePool; 2],
    /// Threads a minibatch step uses (1 or 2).
    threads: usize,
    /// The halves' summed gradient.
    grad_sum: Vec<f32>,
}

/// One part of a minibatch as the heads and the loss read it: `rows`
/// observation rows and as many batch rows (the loss's width).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PartRows {
    /// Rows.
    pub rows: usize,
    /// Observations, `[rows, obs_dim]`.
    pub obs: Vec<f32>,
    /// The loss's rows, `[rows, batch width]`.
    pub batch: Vec<f32>,
}

/// A minibatch step's figures, from the parameters before its step.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StepOutput {
    /// The loss's outputs, summed over the parts (each a mean over the
    /// whole minibatch, so the sums are the minibatch's).
    pub losses: Vec<f64>,
    /// The loss's diagnostics, summed over the parts.
    pub diagnostics: Vec<f64>,
    /// The global gradient norm before clipping.
    pub grad_norm: f64,
}

/// One part's results, computed on one thread.
struct Part {
    grad: Tensor,
    losses: Vec<f32>,
    diagnostics: Vec<f64>,
}

/// How a part's rows are gathered from its job.
type Gather<'a, J> = &'a (dyn Fn(&J) -> Result<PartRows> + Sync);

/// The partner thread as the main thread sees it.
struct PartnerRef<'a, J> {
    handoff: &'a Handoff<J, Result<Part>>,
    thread: Thread,
    alive: &'a dyn Fn() -> bool,
}

/// The update's minibatch steps while it runs (see [`Engine::run`]).
pub(crate) struct Session<'a, J, L> {
    theta: &'a Tensor,
    layout: &'a Arc<ParamLayout>,
    pool: &'a WorkspacePool,
    adam: &'a mut Adam,
    grad_sum: &'a mut Vec<f32>,
    loss: &'a L,
    gather: Gather<'a, J>,
    partner: Option<PartnerRef<'a, J>>,
    phases: &'a mut UpdatePhases,
}

impl Engine {
    /// An engine for θ laid out as `layout`, stepping with Adam `adam` on
    /// `threads` threads (1 or 2).
    pub(crate) fn new(layout: Arc<ParamLayout>, adam: AdamConfig, threads: usize) -> Result<Self> {
        let len = layout.len;
        Ok(Engine {
            theta: Var::zeros(len, candle_core::DType::F32, &Device::Cpu)?,
            adam: Adam::new(len, adam),
            layout,
            pools: Default::default(),
            threads,
            grad_sum: vec![0.0; len],
        })
    }

    /// Threads a minibatch step uses.
    pub(crate) fn threads(&self) -> usize {
        self.threads
    }

    /// Sets the threads (1 or 2; the caller checks).
    pub(crate) fn set_threads(&mut self, threads: usize) {
        self.threads = threads;
    }

    /// Adam's state (moments, step count).
    pub(crate) fn adam(&self) -> &AdamState {
        self.adam.state()
    }

    /// Adam's state, writable (a checkpoint restores it).
    pub(crate) fn adam_mut(&mut self) -> &mut AdamState {
        &mut self.adam.state
    }

    /// Runs `body` with minibatch steps on θ: `theta` is copied into the
    /// update's variable first and the stepped θ back into it last; Adam
    /// steps with size `lr`; the steps take `loss` over the parts that
    /// `gather` makes of their jobs. With two threads and minibatches of
    /// `minibatch_rows` rows worth splitting, a partner thread runs the
    /// second halves for the length of it. Times go to `phases`; returns
    /// `body`'s result and the partner's CPU time, s.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run<J, L, R>(
        &mut self,
        theta: &mut [f32],
        lr: f64,
        loss: &L,
        gather: Gather<'_, J>,
        minibatch_rows: usize,
        phases: &mut UpdatePhases,
        body: impl FnOnce(&mut Session<'_, J, L>) -> Result<R>,
    ) -> Result<(R, f64)>
    where
        J: Send,
        L: RowLoss,
    {
        if theta.len() != self.layout.len {
            candle_core::bail!("θ of {} values for {}", theta.len(), self.layout.len);
        }
        self.theta
            .set(&Tensor::from_slice(theta, self.layout.len, &Device::Cpu)?)?;
        self.adam.set_learning_rate(lr);
        let Engine {
            layout,
            theta: var,
            adam,
            pools,
            threads,
            grad_sum,
        } = self;
        let tensor = var.as_tensor();
        let result = if *threads > 1 && minibatch_rows >= MIN_SPLIT_ROWS {
            let handoff = Handoff::default();
            let (partner_theta, partner_layout) = (tensor.clone(), layout.clone());
            let partner_pool = pools[1].clone();
            std::thread::scope(|s| {
                let partner = s.spawn(|| {
                    let cpu = cpu_time::ThreadTime::now();
                    handoff.serve(|job: J| {
                        let (mut clock, mut ignored) =
                            (PhaseClock::start(), UpdatePhases::default());
                        run_part(
                            gather,
                            &job,
                            loss,
                            &partner_theta,
                            &partner_layout,
                            &partner_pool,
                            &mut clock,
                            &mut ignored,
                        )
                    });
                    cpu.elapsed().as_secs_f64()
                });
                let alive = || !partner.is_finished();
                let mut session = Session {
                    theta: tensor,
                    layout,
                    pool: &pools[0],
                    adam,
                    grad_sum,
                    loss,
                    gather,
                    partner: Some(PartnerRef {
                        handoff: &handoff,
                        thread: partner.thread().clone(),
                        alive: &alive,
                    }),
                    phases: &mut *phases,
                };
                let r = body(&mut session);
                handoff.stop(partner.thread());
                let cpu = partner.join().unwrap_or(0.0);
                r.map(|r| (r, cpu))
            })
        } else {
            let mut session = Session {
                theta: tensor,
                layout,
                pool: &pools[0],
                adam,
                grad_sum,
                loss,
                gather,
                partner: None,
                phases: &mut *phases,
            };
            body(&mut session).map(|r| (r, 0.0))
        }?;
        let mut clock = PhaseClock::start();
        with_data(self.theta.as_tensor(), |t| {
            theta.copy_from_slice(t);
            Ok(())
        })?;
        clock.lap(&mut phases.params_in_s);
        Ok(result)
    }
}

impl<J: Send, L: RowLoss> Session<'_, J, L> {
    /// One minibatch of `rows` rows: forward, backward, the gradient's
    /// norm and Adam (its second half on the partner, when there is one);
    /// `job(range)` describes its rows `range` for the gather.
    pub(crate) fn step(
        &mut self,
        rows: usize,
        job: impl Fn(Range<usize>) -> J,
    ) -> Result<StepOutput> {
        let mut clock = PhaseClock::start();
        let (theta, layout, pool) = (self.theta, self.layout, self.pool);
        let (gather, loss) = (self.gather, self.loss);
        let phases = &mut *self.phases;
        let parts = match &self.partner {
            Some(p) if rows >= MIN_SPLIT_ROWS => {
                let half = rows.div_ceil(2);
                p.handoff.submit(job(half..rows), &p.thread);
                let first = job(0..half);
                let a = run_part(
                    gather, &first, loss, theta, layout, pool, &mut clock, phases,
                )?;
                let b = match p.handoff.reclaim() {
                    // Not started: run it here, the same arithmetic.
                    Some(j) => run_part(gather, &j, loss, theta, layout, pool, &mut clock, phases),
                    None => {
                        let Some(b) = p.handoff.wait(p.alive) else {
                            candle_core::bail!("the update's partner thread died");
                        };
                        clock.lap(&mut phases.join_s);
                        b
                    }
                };
                vec![a, b?]
            }
            _ => {
                let all = job(0..rows);
                vec![run_part(
                    gather, &all, loss, theta, layout, pool, &mut clock, phases,
                )?]
            }
        };

        // The gradient's norm and Adam, in one pass each.
        match &parts[..] {
            [one] => with_data(&one.grad, |g| {
                let norm_sq = sum_squares(g);
                clock.lap(&mut phases.clip_s);
                adam_in_place(theta, self.adam, g, norm_sq)
            })?,
            [a, b] => {
                let sum = &mut *self.grad_sum;
                let norm_sq = with_data(&a.grad, |ga| {
                    with_data(&b.grad, |gb| Ok(add_with_sum_squares(ga, gb, sum)))
                })?;
                clock.lap(&mut phases.grads_out_s);
                adam_in_place(theta, self.adam, sum, norm_sq)?;
            }
            _ => candle_core::bail!("a minibatch step without parts"),
        }
        clock.lap(&mut phases.adam_s);

        let mut out = StepOutput {
            losses: Vec::new(),
            diagnostics: Vec::new(),
            grad_norm: self.adam.grad_norm(),
        };
        for p in &parts {
            add_into(&mut out.losses, p.losses.iter().map(|&x| x as f64));
            add_into(&mut out.diagnostics, p.diagnostics.iter().copied());
        }
        phases.minibatches += 1;
        clock.lap(&mut phases.other_s);
        Ok(out)
    }
}

/// `sums[k] += x_k`, growing `sums` to fit.
fn add_into(sums: &mut Vec<f64>, xs: impl Iterator<Item = f64>) {
    for (k, x) in xs.enumerate() {
        if k == sums.len() {
            sums.push(0.0);
        }
        sums[k] += x;
    }
}

/// Gather, forward, backward and diagnostics of one part of a minibatch.
#[allow(clippy::too_many_arguments)]
fn run_part<J, L: RowLoss>(
    gather: Gather<'_, J>,
    job: &J,
    loss: &L,
    theta: &Tensor,
    layout: &Arc<ParamLayout>,
    pool: &WorkspacePool,
    clock: &mut PhaseClock,
    phases: &mut UpdatePhases,
) -> Result<Part> {
    let part = gather(job)?;
    let (m, bw) = (part.rows, loss.widths().1);
    let dev = Device::Cpu;
    let obs = Tensor::from_vec(part.obs, (m, layout.obs_dim), &dev)?;
    let batch = Tensor::from_vec(part.batch, (m, bw), &dev)?;
    clock.lap(&mut phases.gather_s);
    let heads = policy_heads(&obs, theta, layout, pool)?;
    let (losses, diagnostics) = row_loss(&heads, &batch, loss)?;
    clock.lap(&mut phases.forward_s);
    // The first output is the loss minimized.
    let mut grads = losses.get(0)?.backward()?;
    let Some(grad) = grads.remove(theta) else {
        candle_core::bail!("the loss has no gradient for θ");
    };
    clock.lap(&mut phases.backward_s);
    let losses = losses.to_vec1::<f32>()?;
    clock.lap(&mut phases.other_s);
    Ok(Part {
        grad,
        losses,
        diagnostics,
    })
}

/// Adam's step of θ in place in the variable's storage.
fn adam_in_place(theta: &Tensor, adam: &mut Adam, grad: &[f32], norm_sq: f64) -> Result<()> {
    let op = AdamStep {
        adam: RefCell::new(adam),
        grad,
        norm_sq,
    };
    theta.inplace_op1(&op)
}

/// The step as a candle in-place op on θ's storage.
struct AdamStep<'a, 'b> {
    adam: RefCell<&'b mut Adam>,
    grad: &'a [f32],
    norm_sq: f64,
}

impl InplaceOp1 for AdamStep<'_, '_> {
    fn name(&self) -> &'static str {
        "adam-step"
    }

    fn cpu_fwd(&self, storage: &mut CpuStorage, layout: &Layout) -> Result<()> {
        let CpuStorage::F32(data) = storage else {
            candle_core::bail!("adam: only f32 parameters are supported");
        };
        let Some((start, end)) = layout.contiguous_offsets() else {
            candle_core::bail!("adam: parameters must be contiguous");
        };
        self.adam
            .borrow_mut()
            .step(&mut data[start..end], self.grad, self.norm_sq)
            .map_err(candle_core::Error::Msg)
    }
}
