//! Env steps per second against a bare `mj_step` loop on the same model,
//! side by side in one run: the measuring core of `bench-env`, and of the
//! fidelity sweep's speed column.

use super::{EnvModel, VecEnv};
use crate::config::Config;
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
    /// Bare physics steps per second on the same model and threads
    /// ([`RawPhysics`]: the env's controls and resets, nothing else; the
    /// step is `Data::step`, i.e. `mj_step` or its folded Euler form).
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

/// The physics an env does, without the env: the same ramped controls
/// (rate limit, mean over each physics step) for the same actions, the same
/// settled restart every episode, and nothing else: no observation, reward,
/// backbone or divergence check. What `overhead_pct` compares against.
pub struct RawPhysics {
    model: Arc<EnvModel>,
    data: Data,
    applied_n_m: Vec<f64>,
    step_in_episode: usize,
}

impl RawPhysics {
    /// A fresh loop at the model's settled state.
    pub fn new(model: &Arc<EnvModel>) -> Result<Self> {
        let mut data = Data::new(model.model.clone())?;
        model.settled.restore(&mut data);
        Ok(RawPhysics {
            applied_n_m: vec![0.0; model.ctrl_index.len()],
            model: model.clone(),
            data,
            step_in_episode: 0,
        })
    }

    /// One action's physics steps (`action` in [-1, 1] per actuator).
    pub fn step_action(&mut self, action: &[f32]) -> Result<()> {
        let m = &self.model;
        let max_step = m.torque_step_n_m;
        for _ in 0..m.substeps {
            for ((&ctrl, applied), &a) in m.ctrl_index.iter().zip(&mut self.applied_n_m).zip(action)
            {
                let before = *applied;
                let target = f64::from(a.clamp(-1.0, 1.0)) * m.max_torque_n_m;
                *applied += (target - before).clamp(-max_step, max_step);
                self.data.ctrl_mut()[ctrl] = 0.5 * (before + *applied);
            }
            self.data.step()?;
        }
        self.step_in_episode += 1;
        if self.step_in_episode >= m.config.env.episode_steps {
            m.settled.restore(&mut self.data);
            self.applied_n_m.iter_mut().for_each(|t| *t = 0.0);
            self.step_in_episode = 0;
        }
        Ok(())
    }
}

/// `mj_step`s per second of [`RawPhysics`] on `threads` threads, each
/// replaying the action stream of one env.
fn raw_rate(
    model: &Arc<EnvModel>,
    actions: &[Vec<f32>],
    threads: usize,
    actions_per_thread: usize,
) -> Result<f64> {
    let adim = model.ctrl_index.len();
    let run = |thread: usize| -> Result<usize> {
        let mut raw = RawPhysics::new(model)?;
        for i in 0..actions_per_thread {
            let a = &actions[i % actions.len()];
            let env = thread % (a.len() / adim);
            raw.step_action(&a[env * adim..(env + 1) * adim])?;
        }
        Ok(actions_per_thread * model.substeps)
    };
    let start = Instant::now();
    let steps: usize = if threads == 1 {
        run(0)?
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads).map(|t| s.spawn(move || run(t))).collect();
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
        raw_rates.push(raw_rate(
            &model,
            &actions,
            threads,
            steps.div_ceil(threads),
        )?);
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
