//! Rollouts collected by workers that each own a chunk of the envs and a
//! frozen copy of the policy, taking [`step_envs`] for the whole rollout
//! with no barrier between them (one env thread: one worker with every
//! env).
//!
//! What each worker touches per step: its envs, its own snapshot, its envs'
//! sampling streams and its own rows; per update: one copy of the weights
//! and observation statistics into its snapshot. The main thread then
//! commits the rollout in step order ([`assemble`]) through the learner's
//! normalizers (observation statistics, reward scaling), so a run is
//! deterministic for a seed, and (every env sampling from its own streams)
//! the same for any number of workers.

use super::episodes::EpisodeTally;
use super::step::{commit_step, step_envs, ChunkBatch, SnapshotActor, StepRows};
use crate::env::{ChunkWorker, EnvChunk, EnvTiming, EpisodeStats, StepInfo};
use crate::error::{Error, Result};
use crate::ppo::{ActionNoise, ActorSnapshot, Learner, RolloutBuffer};
use std::time::Instant;

/// Where one worker's time went, s, summed over rollouts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WorkerTiming {
    /// Physics and observation of the worker's envs.
    pub env: EnvTiming,
    /// Policy inference (acting and bootstrap values) on the snapshot.
    pub inference_s: f64,
    /// Everything else the worker did (copying rows, bookkeeping).
    pub other_s: f64,
    /// CPU time of the worker's thread while collecting: its core work,
    /// which the wall-clock parts overstate when threads share a core.
    pub cpu_s: f64,
    /// Wall time of the collections it took part in; the part not spent
    /// busy is waiting (for the slowest worker).
    pub wall_s: f64,
}

impl WorkerTiming {
    /// Time the worker was busy, s.
    pub fn busy_s(&self) -> f64 {
        self.env.physics_s + self.env.observe_s + self.inference_s + self.other_s
    }
}

/// One worker: a snapshot of the policy and the steps it collects over its
/// own envs.
pub(crate) struct RolloutWorker {
    snapshot: ActorSnapshot,
    /// The run's seed and the rollout being collected (the noise streams').
    seed: u64,
    rollout: u64,
    /// Env steps each exploration draw is held for (`ppo.noise_hold_steps`).
    noise_hold_steps: usize,
    envs: usize,
    /// Step t's rows.
    steps: Vec<StepRows>,
    /// Step t's observations after the step (for the normalizer's replay).
    next_obs: Vec<Vec<f32>>,
    /// Whether each env's episode started with step t.
    prev_dones: Vec<Vec<bool>>,
    infos: Vec<StepInfo>,
    last_values: Vec<f32>,
    /// Whether the previous step ended each env's episode (carried over
    /// rollouts).
    episode_starts: Vec<bool>,
    episodes: Vec<EpisodeStats>,
    timing: WorkerTiming,
}

impl RolloutWorker {
    /// A worker for `envs` envs, acting with a copy of `learner`.
    pub(crate) fn new(
        learner: &Learner,
        envs: usize,
        num_steps: usize,
        noise_hold_steps: usize,
    ) -> Result<Self> {
        let (od, ad) = (learner.obs_dim(), learner.act_dim());
        let blank = StepInfo::default();
        Ok(RolloutWorker {
            snapshot: ActorSnapshot::of(learner, 0)?,
            seed: 0,
            rollout: 0,
            noise_hold_steps,
            envs,
            steps: vec![StepRows::new(envs, od, ad); num_steps],
            next_obs: vec![vec![0.0; envs * od]; num_steps],
            prev_dones: vec![vec![false; envs]; num_steps],
            infos: vec![blank; envs],
            last_values: vec![0.0; envs],
            episode_starts: vec![true; envs],
            episodes: Vec::new(),
            timing: WorkerTiming::default(),
        })
    }

    /// Prepares rollout `rollout` of a run seeded `seed`: the learner's
    /// current weights and statistics.
    pub(crate) fn begin(&mut self, learner: &Learner, seed: u64, rollout: u64) -> Result<()> {
        self.snapshot.refresh(learner, rollout)?;
        (self.seed, self.rollout) = (seed, rollout);
        Ok(())
    }

    /// Marks every env as starting an episode (new envs after a switch).
    pub(crate) fn restart_episodes(&mut self) {
        self.episode_starts.iter_mut().for_each(|s| *s = true);
    }

    /// Time spent so far.
    pub(crate) fn timing(&self) -> WorkerTiming {
        self.timing
    }

    fn collect(&mut self, chunk: EnvChunk<'_>) -> Result<()> {
        let start = Instant::now();
        let cpu = cpu_time::ThreadTime::now();
        let n = self.envs;
        if chunk.envs.len() != n {
            return Err(Error::Internal(format!(
                "worker built for {n} envs got a chunk of {}",
                chunk.envs.len()
            )));
        }
        self.episodes.clear();
        let mut inference_s = 0.0;
        let first = chunk.first_env;
        let mut noise = ActionNoise::for_rollout(self.seed, self.rollout, first..first + n)
            .with_hold(self.noise_hold_steps);
        let mut actor = SnapshotActor {
            snapshot: &self.snapshot,
            noise: &mut noise,
        };
        let mut batch = ChunkBatch {
            chunk,
            infos: &mut self.infos,
        };
        for t in 0..self.steps.len() {
            self.prev_dones[t].copy_from_slice(&self.episode_starts);
            let rows = &mut self.steps[t];
            inference_s += step_envs(&mut actor, &mut batch, rows, &mut self.episodes)?;
            self.episode_starts.copy_from_slice(&rows.dones);
            for (i, _) in rows.dones.iter().enumerate().filter(|(_, &d)| d) {
                actor.noise.episode_ended(i);
            }
            self.next_obs[t].copy_from_slice(batch.chunk.obs);
        }
        let ti = Instant::now();
        self.last_values = self.snapshot.values(batch.chunk.obs)?;
        inference_s += ti.elapsed().as_secs_f64();
        let mut env = EnvTiming::default();
        for e in batch.chunk.envs.iter_mut() {
            env.add(e.take_timing());
        }
        let busy = start.elapsed().as_secs_f64();
        self.timing.cpu_s += cpu.elapsed().as_secs_f64();
        self.timing.env.add(env);
        self.timing.inference_s += inference_s;
        self.timing.other_s += (busy - inference_s - env.physics_s - env.observe_s).max(0.0);
        Ok(())
    }

    /// Adds the wall time of a collection this worker took part in.
    pub(crate) fn add_wall(&mut self, wall_s: f64) {
        self.timing.wall_s += wall_s;
    }
}

impl ChunkWorker for RolloutWorker {
    fn run(&mut self, chunk: EnvChunk<'_>) -> Result<()> {
        self.collect(chunk)
    }
}

/// Commits the workers' rollout in step order to the learner and `buffer`
/// ([`commit_step`]: reward scaling, bootstrap, observation statistics) and
/// computes GAE; returns the tally of the episodes that ended (in worker
/// order, so deterministic).
pub(crate) fn assemble(
    workers: &[RolloutWorker],
    learner: &mut Learner,
    buffer: &mut RolloutBuffer,
    gamma: f64,
    gae_lambda: f64,
) -> Result<EpisodeTally> {
    let num_steps = workers.first().map_or(0, |w| w.steps.len());
    let total: usize = workers.iter().map(|w| w.envs).sum();
    let (od, ad) = (learner.obs_dim(), learner.act_dim());
    buffer.clear();
    let mut rows = StepRows::new(total, od, ad);
    let mut next_obs = Vec::with_capacity(total * od);
    let mut prev_dones = Vec::with_capacity(total);
    for t in 0..num_steps {
        next_obs.clear();
        prev_dones.clear();
        let mut at = 0;
        for w in workers {
            let (from, k) = (&w.steps[t], w.envs);
            let r = at..at + k;
            rows.norm_obs[r.start * od..r.end * od].copy_from_slice(&from.norm_obs);
            rows.actions[r.start * ad..r.end * ad].copy_from_slice(&from.actions);
            rows.log_probs[r.clone()].copy_from_slice(&from.log_probs);
            rows.values[r.clone()].copy_from_slice(&from.values);
            rows.rewards[r.clone()].copy_from_slice(&from.rewards);
            rows.dones[r.clone()].copy_from_slice(&from.dones);
            rows.cut_values[r].copy_from_slice(&from.cut_values);
            next_obs.extend_from_slice(&w.next_obs[t]);
            prev_dones.extend_from_slice(&w.prev_dones[t]);
            at += k;
        }
        commit_step(learner, buffer, &rows, &prev_dones, &next_obs, gamma)?;
    }
    let last_values: Vec<f32> = workers
        .iter()
        .flat_map(|w| w.last_values.iter().copied())
        .collect();
    let last_dones: Vec<bool> = workers
        .iter()
        .flat_map(|w| w.episode_starts.iter().copied())
        .collect();
    buffer.compute_gae(&last_values, &last_dones, gamma, gae_lambda)?;
    let mut tally = EpisodeTally::default();
    for e in workers.iter().flat_map(|w| &w.episodes) {
        tally.add(e);
    }
    Ok(tally)
}
