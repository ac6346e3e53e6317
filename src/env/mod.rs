//! Environments: one task over one MuJoCo data, and a vector of them.

mod model;
mod single;
mod vec_env;

pub use model::{EnvModel, SavedState};
pub use single::{Env, EnvTiming, EpisodeStats, StepInfo};
pub use vec_env::{ChunkWorker, EnvChunk, VecEnv};
