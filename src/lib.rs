//! complexity-curriculum: PPO for soft robotic arms with a curriculum over
//! simulation fidelity (segments per actuator), on MuJoCo 2.2.
//!
//! Layers, each using only those below it (`error` gathers the error types
//! of all of them; `main.rs` sits on top):
//!
//! ```text
//! commands            one module per CLI command (<command>_cmd.rs): its clap Args
//!                     and the function that takes it; orchestration and printing only
//! compare, reachable, analysis of finished runs (levels, intervals, tables, figures);
//! diagnose            the constant-action search of reaching targets; why a run stalls
//! sweep               sweeps as folders with a plan, run locally or under SLURM
//! train, eval         the training loop (rollout workers, one per env thread, then the
//!                     update); evaluating a policy
//! transfer            measured transfer across N (train's advice at a costly N)
//! fidelity            a physics setting or a coarser N judged against a reference
//! run                 run folder, lock, metrics CSV, checkpoints (strict resume), plots
//! record              MCAP recordings of episodes (Foxglove), PNG renders
//! env                 Env = model + data + task; VecEnv over one or several scenes
//! scene               the scene of a task at N: arm, task objects, physics options, MJCF
//! config              serde structs, embedded defaults, validation
//! curriculum, ppo     fidelity stages and the switch rules; PPO as CleanRL's page reads
//!                     (config, network and policy, acting, buffer and GAE, normalizers,
//!                     the update and its losses, checkpoints), and below it ppo::ops, the
//!                     tensor machinery (candle custom ops, kernels, flat Adam, threads)
//! physics_table       the measured step per task and N (`auto`)
//! task                one file per task: objects, observation, reward, success, reset
//! arm                 ArmSpec, discretization at N, the plane, the chain's MJCF, backbone
//! mujoco              the FFI wrapper (the only module allowed unsafe_code)
//! value_error, xml,   out-of-range and unknown-name errors; the XML writer; atomic
//! fsutil, progress    writes; progress bars
//! ```
#![deny(unsafe_code)]

pub mod arm;
pub mod commands;
pub mod compare;
pub mod config;
pub mod curriculum;
pub mod diagnose;
pub mod env;
pub mod error;
pub mod eval;
pub mod fidelity;
pub mod fsutil;
#[allow(unsafe_code)]
pub mod mujoco;
pub mod physics_table;
pub mod ppo;
pub mod progress;
pub mod reachable;
pub mod record;
pub mod run;
pub mod scene;
pub mod sweep;
pub mod task;
pub mod train;
pub mod transfer;
pub mod value_error;
pub mod xml;

pub use error::{Error, Result};
