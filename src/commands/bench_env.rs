//! `bench-env`: env steps per second against a bare `mj_step` loop on the
//! same model (the measuring is `env::bench_env`; this adds the command's
//! defaults and its summary).

use crate::config::Config;
pub use crate::env::{EnvBenchReport, RawPhysics};
use crate::error::Result;

/// Environments per worker thread when `--envs` is not given.
pub const ENVS_PER_THREAD: usize = 4;

/// Measures `rounds` rounds of `steps` env steps on `threads` threads over
/// `envs` environments ([`ENVS_PER_THREAD`] per thread when `None`).
pub fn bench_env(
    config: &Config,
    segments: usize,
    steps: usize,
    threads: usize,
    envs: Option<usize>,
    rounds: usize,
) -> Result<EnvBenchReport> {
    let envs = envs.unwrap_or(ENVS_PER_THREAD * threads);
    crate::env::bench_env(config, segments, steps, threads, envs, rounds)
}

/// The two lines `bench-env` prints above its JSON line.
pub fn summary(r: &EnvBenchReport) -> String {
    format!(
        "{} N={} ({} hinges), dt {} s {}, {} physics steps/action, {} envs on {} thread(s)\n  env steps/s {:>10.0}   raw mj_step/s {:>10.0}   overhead {:+.1}%   (median of {} rounds)",
        r.task,
        r.segments,
        4 * r.segments,
        r.physics_dt_s,
        r.integrator,
        r.substeps,
        r.envs,
        r.threads,
        r.env_steps_per_s,
        r.raw_mj_steps_per_s,
        r.overhead_pct,
        r.rounds
    )
}
