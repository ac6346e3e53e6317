//! The tensor machinery under the PPO algorithm: what makes `ppo`'s acting
//! and update fast on a CPU, and nothing of what PPO is. It imports nothing
//! of the algorithm room above it (`super`), only candle and the crate's
//! lower layers.
//!
//! - `layout.rs`: the actor-critic as ONE flat parameter vector θ (each
//!   layer's place, the activation, the blocks' PyTorch names);
//! - `heads.rs`: the network on θ, the crate's one definition of its
//!   forward (acting runs it directly, learning as a candle custom op) and
//!   the hand-written backward;
//! - `row_loss.rs`: a loss that is a sum over rows as one candle custom op
//!   (the rows' math comes from above, `ppo/loss.rs`);
//! - `engine.rs`: one minibatch step (forward, backward, gradient norm,
//!   Adam in place) on one thread or, in two halves, on two (`partner.rs`);
//! - `adam.rs`: Adam over flat buffers;
//! - `matmul.rs`, `kernels.rs`, `tanh.rs`: the products and the
//!   element-wise loops (SIMD through `pulp`);
//! - `phases.rs`: where a minibatch step's time goes;
//! - `threads.rs`: candle's own threads kept off the env threads.

mod adam;
mod engine;
mod heads;
mod kernels;
mod layout;
mod matmul;
mod partner;
mod phases;
mod row_loss;
mod tanh;
mod threads;

pub use adam::AdamState;
pub use phases::UpdatePhases;
pub use threads::init_threads;

pub(crate) use adam::AdamConfig;
pub(crate) use engine::{Engine, PartRows};
pub(crate) use heads::{forward, Products, Workspace};
pub(crate) use kernels::{Rows, RowsMut};
pub(crate) use layout::{Activation, ParamLayout};
#[cfg(test)]
pub(crate) use row_loss::row_loss;
pub(crate) use row_loss::RowLoss;
