//! Env steps per second against a bare `mj_step` loop on the same model,
//! side by side in one run: the measuring core of `bench-env`, and of the
//! fidelity sweep's speed column.

use super::{ChunkWorker, EnvChunk, EnvModel, VecEnv};
use crate::config::Config;
use crate::error::Result;
use crate::mujoco::{Data, GeomId, TIMER_NAMES};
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
    /// Where the actions came from: `random` (uniform, the arm rarely
    /// touches anything) or `recorded` (a policy's, replayed).
    pub actions: String,
    /// Where one physics step's time goes (`--profile`), from an extra,
    /// untimed pass of the bare physics with MuJoCo's timers on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<PhysicsProfile>,
}

/// How `bench_env` measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvBenchOptions {
    /// Segments per actuator.
    pub segments: usize,
    /// Env steps per round (over all envs; recorded actions: their length).
    pub steps: usize,
    /// Worker threads.
    pub threads: usize,
    /// Environments.
    pub envs: usize,
    /// Rounds (env and raw alternate).
    pub rounds: usize,
    /// Also profile the physics with MuJoCo's timers.
    pub profile: bool,
}

/// A policy's actions on a VecEnv, one batch (all envs) per step, and the
/// env seed they were played from: replayed on a fresh VecEnv of that seed
/// they give the same episodes again (the physics is deterministic), so a
/// benchmark sees the contact a trained policy makes.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedActions {
    /// VecEnv seed of the recording.
    pub seed: u64,
    /// Environments (each batch holds `envs * act_dim` actions).
    pub envs: usize,
    /// One batch per env step.
    pub batches: Vec<Vec<f32>>,
}

/// Plays `act` on `envs` envs of `model` (VecEnv seed `seed`) for `steps`
/// steps of each env and keeps its actions.
pub fn record_actions(
    model: &Arc<EnvModel>,
    envs: usize,
    seed: u64,
    steps: usize,
    mut act: impl FnMut(&[f32]) -> Result<Vec<f32>>,
) -> Result<RecordedActions> {
    let mut vec = VecEnv::new(model.clone(), envs, 1, seed)?;
    vec.reset()?;
    let mut batches = Vec::with_capacity(steps);
    for _ in 0..steps {
        let a = act(vec.obs())?;
        vec.step(&a)?;
        batches.push(a);
    }
    Ok(RecordedActions {
        seed,
        envs,
        batches,
    })
}

/// Mean figures of one physics step of the bare physics, from MuJoCo's
/// own timers (`TIMER_NAMES`) and its contact and solver counters.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PhysicsProfile {
    /// Physics steps profiled.
    pub physics_steps: usize,
    /// Microseconds per physics step in each timed section, MuJoCo's order
    /// (`step` is the whole step; `integrate` its time outside `forward`).
    pub sections_us: Vec<(String, f64)>,
    /// Active contacts per physics step.
    pub contacts: f64,
    /// Constraint rows per physics step.
    pub constraint_rows: f64,
    /// Solver iterations per physics step.
    pub solver_iterations: f64,
    /// Share of physics steps with a contact on a geom the rest state does
    /// not touch with (the arm or a finger on the block or cube; any
    /// contact, for scenes where nothing rests).
    pub steps_with_contact: f64,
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
    counters: Option<StepCounters>,
}

/// Contact and solver counts summed over physics steps (a profile's).
#[derive(Debug, Clone, Default)]
struct StepCounters {
    steps: usize,
    contacts: usize,
    rows: usize,
    iterations: usize,
    with_more_contacts: usize,
    /// The geoms in contact in the rest state (a block on the floor, the
    /// cube on the palm's ring).
    resting: Vec<GeomId>,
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
            counters: None,
        })
    }

    /// Counts contacts, constraint rows and solver iterations at every
    /// physics step from now on (for a profile); `resting`: the geoms in
    /// contact in the rest state: a step touches when a contact has another
    /// (a count above the rest state's would miss a finger on a cube that
    /// rests on fewer of the ring's spheres than at rest).
    fn count_steps(&mut self, resting: Vec<GeomId>) {
        self.counters = Some(StepCounters {
            resting,
            ..StepCounters::default()
        });
    }

    /// One action's physics steps (`action` in [-1, 1] per actuator).
    pub fn step_action(&mut self, action: &[f32]) -> Result<()> {
        let m = &self.model;
        for _ in 0..m.substeps {
            for ((((&ctrl, applied), &a), &max), &max_step) in m
                .ctrl_index
                .iter()
                .zip(&mut self.applied_n_m)
                .zip(action)
                .zip(&m.max_torque_n_m)
                .zip(&m.torque_step_n_m)
            {
                let before = *applied;
                let target = f64::from(a.clamp(-1.0, 1.0)) * max;
                *applied += (target - before).clamp(-max_step, max_step);
                self.data.ctrl_mut()[ctrl] = 0.5 * (before + *applied);
            }
            self.data.step()?;
            if let Some(c) = &mut self.counters {
                let ncon = self.data.ncon();
                c.steps += 1;
                c.contacts += ncon;
                c.rows += self.data.nefc();
                c.iterations += self.data.solver_iterations();
                let touching = self
                    .data
                    .contact_geoms()
                    .any(|g| g.iter().any(|x| !c.resting.contains(x)));
                c.with_more_contacts += usize::from(touching);
            }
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

/// Steps one chunk of envs through the round's actions on its own thread,
/// as a rollout worker does: no barrier between the chunks.
struct StepWorker<'a> {
    actions: &'a [Vec<f32>],
    iters: usize,
    adim: usize,
}

impl ChunkWorker for StepWorker<'_> {
    fn run(&mut self, chunk: EnvChunk<'_>) -> Result<()> {
        let od = chunk.obs.len() / chunk.envs.len().max(1);
        for i in 0..self.iters {
            let a = &self.actions[i % self.actions.len()];
            for (k, env) in chunk.envs.iter_mut().enumerate() {
                let e = chunk.first_env + k;
                env.step(
                    &a[e * self.adim..(e + 1) * self.adim],
                    &mut chunk.obs[k * od..(k + 1) * od],
                    &mut chunk.final_obs[k * od..(k + 1) * od],
                )?;
            }
        }
        Ok(())
    }
}

fn env_rate(vec: &mut VecEnv, actions: &[Vec<f32>], steps: usize) -> Result<f64> {
    let n = vec.len();
    let iters = steps.div_ceil(n);
    let adim = vec.act_dim();
    let mut workers: Vec<StepWorker<'_>> = (0..vec.chunk_count())
        .map(|_| StepWorker {
            actions,
            iters,
            adim,
        })
        .collect();
    let start = Instant::now();
    vec.run_chunks(&mut workers)?;
    Ok((iters * n) as f64 / start.elapsed().as_secs_f64())
}

/// The bare physics of one thread over `actions` (env 0's column), with
/// MuJoCo's timers on: where a physics step's time goes.
fn profile_physics(model: &Arc<EnvModel>, actions: &[Vec<f32>]) -> Result<PhysicsProfile> {
    let adim = model.ctrl_index.len();
    let mut raw = RawPhysics::new(model)?;
    raw.data.forward()?;
    let mut resting: Vec<GeomId> = raw.data.contact_geoms().flatten().collect();
    resting.sort_by_key(|g| g.0);
    resting.dedup();
    raw.count_steps(resting);
    crate::mujoco::set_timers(true);
    raw.data.clear_timers();
    let mut timers = [crate::mujoco::TimerStat::default(); TIMER_NAMES.len()];
    let mut run = || -> Result<()> {
        for a in actions {
            raw.step_action(&a[..adim])?;
            // An episode's restart writes the state back; the timers stay,
            // but read them per action step all the same (nothing resets
            // them behind our back then).
            for (sum, t) in timers.iter_mut().zip(raw.data.timers()) {
                sum.duration_us += t.duration_us;
                sum.calls += t.calls;
            }
            raw.data.clear_timers();
        }
        Ok(())
    };
    let result = run();
    crate::mujoco::set_timers(false);
    result?;
    let c = raw.counters.take().unwrap_or_default();
    let steps = c.steps.max(1) as f64;
    let mut sections_us: Vec<(String, f64)> = TIMER_NAMES
        .iter()
        .zip(&timers)
        .filter(|(_, t)| t.calls > 0)
        .map(|(name, t)| (name.to_string(), t.duration_us / steps))
        .collect();
    let of = |name: &str| timers[TIMER_NAMES.iter().position(|n| *n == name).unwrap_or(0)];
    if of("step").calls > 0 {
        let integrate = (of("step").duration_us - of("forward").duration_us) / steps;
        sections_us.push(("integrate".into(), integrate));
    }
    Ok(PhysicsProfile {
        physics_steps: c.steps,
        sections_us,
        contacts: c.contacts as f64 / steps,
        constraint_rows: c.rows as f64 / steps,
        solver_iterations: c.iterations as f64 / steps,
        steps_with_contact: c.with_more_contacts as f64 / steps,
    })
}

/// The most random actions drawn per env (they repeat after that).
const RANDOM_ACTIONS_PER_ENV: usize = 4096;

/// Measures env steps per second against the bare physics, `opts.rounds`
/// rounds: on uniform random actions (`recorded` = None, `opts.steps` env
/// steps a round, the envs running on from round to round), or replaying a
/// policy's recorded actions (every round the same episodes from a fresh
/// VecEnv of the recording's seed).
pub fn bench_env(
    config: &Config,
    opts: &EnvBenchOptions,
    recorded: Option<&RecordedActions>,
) -> Result<EnvBenchReport> {
    let model = EnvModel::build(config, opts.segments)?;
    let envs = recorded.map_or(opts.envs, |r| r.envs);
    let seed = recorded.map_or(0, |r| r.seed);
    let mut vec = VecEnv::new(model.clone(), envs, opts.threads, seed)?;
    vec.reset()?;
    let actions: Vec<Vec<f32>> = match recorded {
        Some(r) => r.batches.clone(),
        None => {
            // Fresh actions for as long as a round runs (up to 4096 per
            // env, 41 episodes, then they repeat): a short cycle would
            // replay one draw's motion, and with it one draw's share of
            // steps that touch (on the hand, the costly ones), so the
            // figure would depend on how the draw was laid out over envs.
            let batches = opts.steps.div_ceil(envs).clamp(64, RANDOM_ACTIONS_PER_ENV);
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            (0..batches)
                .map(|_| {
                    (0..envs * vec.act_dim())
                        .map(|_| rng.gen_range(-1.0..=1.0))
                        .collect()
                })
                .collect()
        }
    };
    let steps = recorded.map_or(opts.steps, |r| r.batches.len() * r.envs);
    let threads = vec.threads();
    // Warm up caches and the pool.
    env_rate(&mut vec, &actions, envs * 10)?;
    let (mut env_rates, mut raw_rates) = (Vec::new(), Vec::new());
    for _ in 0..opts.rounds.max(1) {
        if recorded.is_some() {
            vec = VecEnv::new(model.clone(), envs, opts.threads, seed)?;
            vec.reset()?;
        }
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
    let profile = if opts.profile {
        let per_env = steps.div_ceil(envs).max(1);
        let column: Vec<Vec<f32>> = (0..per_env)
            .map(|i| actions[i % actions.len()].clone())
            .collect();
        Some(profile_physics(&model, &column)?)
    } else {
        None
    };
    Ok(EnvBenchReport {
        task: config.task.name().into(),
        segments: opts.segments,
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
        rounds: opts.rounds.max(1),
        actions: if recorded.is_some() {
            "recorded"
        } else {
            "random"
        }
        .into(),
        profile,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::TaskKind;

    /// The hand at N=2 over `actions` held for an episode.
    fn hand_profile(action: f32) -> PhysicsProfile {
        let config = Config::default_for(TaskKind::InHandManipulation);
        let model = EnvModel::build(&config, 2).unwrap();
        let actions = vec![vec![action; model.ctrl_index.len()]; config.env.episode_steps];
        profile_physics(&model, &actions).unwrap()
    }

    #[test]
    fn a_finger_on_the_resting_cube_counts_as_touching() {
        // At rest the cube sits on the palm's ring and nothing else touches.
        let rest = hand_profile(0.0);
        assert!(rest.contacts > 0.0, "{rest:?}");
        assert_eq!(rest.steps_with_contact, 0.0, "{rest:?}");
        // All four fingers closed on it: most of the episode touches,
        // although the cube may rest on fewer ring spheres than at rest.
        let grasp = hand_profile(-0.6);
        assert!(grasp.steps_with_contact > 0.3, "{grasp:?}");
    }
}
