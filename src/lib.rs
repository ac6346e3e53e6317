//! complexity-curriculum: PPO for soft robotic arms with a curriculum over
//! simulation fidelity (segments per actuator), on MuJoCo 2.2.
#![deny(unsafe_code)]

pub mod arm;
pub mod commands;
pub mod config;
pub mod curriculum;
pub mod env;
pub mod error;
pub mod eval;
pub mod fidelity;
pub mod fsutil;
#[allow(unsafe_code)]
pub mod mujoco;
pub mod ppo;
pub mod record;
pub mod run;
pub mod sweep;
pub mod task;
pub mod train;

pub use error::{Error, Result};
