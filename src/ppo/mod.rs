//! PPO in candle (CPU), following CleanRL's `ppo_continuous_action.py`:
//! Gaussian actor-critic with orthogonal init, observation and reward
//! normalization, GAE, clipped surrogate with value clipping, Adam with
//! global grad-norm clipping, and exact-resume checkpoints (one
//! `.safetensors` file).
//!
//! CleanRL's page in the crate's own calls (`obs` are raw env
//! observations; `train` runs the rollout on its workers' threads, each
//! acting for its chunk of the envs with its own snapshot and the envs'
//! own noise streams, then commits the steps in this order):
//! ```text
//! let mut learner = Learner::new(obs_dim, act_dim, &config, seed)?;  // the Agent and Adam
//! learner.observe_obs(envs.obs());
//! for update in 0..num_updates {
//!     let actor = ActorSnapshot::of(&learner, update)?;              // the policy as it acts
//!     let mut noise = ActionNoise::for_rollout(seed, update, 0..num_envs);
//!     for step in 0..num_steps {
//!         let out = actor.act(envs.obs(), Some(&mut noise))?;        // normalizes inside
//!         let (rewards, dones) = envs.step(&clip(out.actions));
//!         let mut r = learner.scale_rewards(&rewards, &dones);
//!         // time-limit cut: r[i] += gamma * actor.values(&final_obs_i)?[0]
//!         buffer.push(&out.norm_obs, &out.actions, &out.log_probs, &r,
//!                     &prev_dones, &out.values)?;
//!         learner.observe_obs(envs.obs());
//!         prev_dones = dones;
//!     }
//!     buffer.compute_gae(&actor.values(envs.obs())?, &prev_dones, gamma, lambda)?;
//!     let stats = learner.update(&buffer, update as f64 / num_updates as f64)?;
//!     buffer.clear();
//! }
//! learner.save(&path, &meta)?;
//! ```
//!
//! The page's parts, one file each: `config.rs` (the arguments),
//! `network.rs` (the `Agent`'s layers, defined once) and `policy.rs` (its
//! parameters θ and forward), `acting.rs` (sampling and log-probabilities),
//! `snapshot.rs` (the acting copy a rollout worker holds), `random.rs`
//! (seeded streams, the action noise), `normalize.rs` (gym's observation
//! and reward wrappers), `buffer.rs` (storage and GAE), `update.rs` (epochs
//! x minibatches) with `loss.rs` (the losses as the page states them),
//! `learner.rs` (the agent's state), `checkpoint.rs`, `init.rs`
//! (`layer_init`'s orthogonal weights) and `bench.rs` (`bench-update`).
//!
//! Below them, `ops/` is the tensor machinery none of that needs to read:
//! the network's forward and backward on one flat θ and the loss as candle
//! custom ops, the products and SIMD loops, flat Adam, and the update's
//! second thread. Call [`init_threads`] at the start of `main` (see
//! `ops/threads.rs` for why).

mod acting;
mod bench;
mod buffer;
mod checkpoint;
mod config;
mod error;
mod init;
mod learner;
mod loss;
mod network;
mod normalize;
mod ops;
mod policy;
mod random;
mod snapshot;
mod update;

pub use acting::ActOutput;
pub use bench::{
    bench_update, synthetic_rollout, update_flops, UpdateBenchOptions, UpdateBenchReport,
    UpdateBenchVariant,
};
pub use buffer::RolloutBuffer;
pub use checkpoint::{read_info, CheckpointInfo, CheckpointMeta};
pub use config::PpoConfig;
pub use error::PpoError;
pub use init::orthogonal;
pub use learner::Learner;
pub use normalize::{RewardScaler, RunningMeanStd};
pub use ops::{init_threads, AdamState, UpdatePhases};
pub use policy::{Heads, Param, Policy};
pub use random::ActionNoise;
pub use snapshot::ActorSnapshot;
pub use update::UpdateStats;
