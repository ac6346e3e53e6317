//! Environments: one task over one MuJoCo data, and a vector of them.

mod bench;
mod model;
mod single;
mod vec_env;

pub use bench::{bench_env, EnvBenchReport, RawPhysics};
pub use model::{EnvModel, SavedState};
pub use single::{Env, EpisodeStats, StepInfo};
pub use vec_env::VecEnv;
