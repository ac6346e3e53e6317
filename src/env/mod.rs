//! Environments: one task over one MuJoCo data, and a vector of them.

mod bench;
mod model;
mod single;
mod vec_env;

pub use bench::{
    bench_env, record_actions, EnvBenchOptions, EnvBenchReport, PhysicsProfile, RawPhysics,
    RecordedActions,
};
pub use model::{EnvModel, SavedState};
pub use single::{Env, EnvSnapshot, EnvTiming, EpisodeStats, StepInfo};
pub use vec_env::{ChunkWorker, EnvChunk, VecEnv};
