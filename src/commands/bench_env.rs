//! `bench-env`: env steps per second against a bare `mj_step` loop on the
//! same model, side by side in one run.

use crate::config::Config;
use crate::env::{EnvModel, VecEnv};
use crate::error::Result;
use crate::mujoco::Data;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// What `bench-env` measures.
#[derive(Debug, Clone, Serialize)]
pub struct EnvBenchReport {
    /// Task name.
    pub task: String,
    /// Segments per actuator.
    pub segments: usize,
    /// Observation length.
    pub obs_dim: usize,
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Integrator.
    pub integrator: String,
    /// Physics steps per action.
    pub substeps: usize,
    /// Worker threads.
    pub threads: usize,
    /// Environments.
    pub envs: usize,
    /// Env (action) steps per second, all threads (median of rounds).
    pub env_steps_per_s: f64,
    /// Bare `mj_step` per second on the same model and threads (median).
    pub raw_mj_steps_per_s: f64,
    /// Env cost over the physics it wraps: raw / (substeps x env) - 1, %.
    pub overhead_pct: f64,
    /// Rounds measured (env and raw alternate, to share the machine's drift).
    pub rounds: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Bare loop: random controls held for `substeps`, `mj_step` in C.
fn raw_rate(model: &Arc<EnvModel>, threads: usize, actions_per_thread: usize) -> Result<f64> {
    let run = |seed: u64| -> Result<usize> {
        let mut data = Data::new(model.model.clone())?;
        model.settled.restore(&mut data);
        data.forward()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let max = model.max_torque_n_m;
        for _ in 0..actions_per_thread {
            for &c in &model.ctrl_index {
                data.ctrl_mut()[c] = rng.gen_range(-max..=max);
            }
            data.step_n(model.substeps)?;
        }
        Ok(actions_per_thread * model.substeps)
    };
    let start = Instant::now();
    let steps: usize = if threads == 1 {
        run(0)?
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|t| s.spawn(move || run(t as u64)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|_| Ok(0)))
                .sum::<Result<usize>>()
        })?
    };
    Ok(steps as f64 / start.elapsed().as_secs_f64())
}

fn env_rate(vec: &mut VecEnv, actions: &[Vec<f32>], steps: usize) -> Result<f64> {
    let n = vec.len();
    let iters = steps.div_ceil(n);
    let start = Instant::now();
    for i in 0..iters {
        vec.step(&actions[i % actions.len()])?;
    }
    Ok((iters * n) as f64 / start.elapsed().as_secs_f64())
}

/// Measures `steps` env steps (random actions) per round, `rounds` rounds.
pub fn bench_env(
    config: &Config,
    segments: usize,
    steps: usize,
    threads: usize,
    envs: usize,
    rounds: usize,
) -> Result<EnvBenchReport> {
    let model = EnvModel::build(config, segments)?;
    let mut vec = VecEnv::new(model.clone(), envs, threads, 0)?;
    vec.reset()?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let actions: Vec<Vec<f32>> = (0..64)
        .map(|_| {
            (0..envs * vec.act_dim())
                .map(|_| rng.gen_range(-1.0..=1.0))
                .collect()
        })
        .collect();
    let threads = vec.threads();
    // Warm up caches and the pool.
    env_rate(&mut vec, &actions, envs * 10)?;
    let (mut env_rates, mut raw_rates) = (Vec::new(), Vec::new());
    for _ in 0..rounds.max(1) {
        env_rates.push(env_rate(&mut vec, &actions, steps)?);
        raw_rates.push(raw_rate(&model, threads, steps.div_ceil(threads))?);
    }
    let env_steps_per_s = median(env_rates);
    let raw_mj_steps_per_s = median(raw_rates);
    Ok(EnvBenchReport {
        task: config.task.name().into(),
        segments,
        obs_dim: vec.obs_dim(),
        physics_dt_s: model.model.timestep_s(),
        integrator: model.model.integrator().mjcf_name().into(),
        substeps: model.substeps,
        threads,
        envs,
        overhead_pct: 100.0
            * (raw_mj_steps_per_s / (model.substeps as f64 * env_steps_per_s) - 1.0),
        env_steps_per_s,
        raw_mj_steps_per_s,
        rounds: rounds.max(1),
    })
}
