//! How a training run collects its rollouts: one rollout worker per env
//! thread, each stepping its chunk of the envs with its own copy of the
//! policy for the whole rollout ([`super::worker`]); then the main thread
//! commits the steps in step order and updates the learner. One env thread
//! is one worker with every env: the synchronous PPO loop.

use super::episodes::EpisodeTally;
use super::timing::TrainTiming;
use super::worker::{assemble, RolloutWorker};
use crate::config::Config;
use crate::env::VecEnv;
use crate::error::Result;
use crate::ppo::{Learner, RolloutBuffer, UpdateStats};
use std::time::Instant;

/// One update's rollout and what the learner made of it.
pub(crate) struct Collected {
    /// The episodes that ended in the rollout.
    pub tally: EpisodeTally,
    /// The update's figures.
    pub stats: UpdateStats,
    /// Wall time of collecting, s.
    pub rollout_s: f64,
}

/// The envs of the current stage and everything a rollout over them needs.
pub(crate) struct Rollouts {
    vec: VecEnv,
    buffer: RolloutBuffer,
    /// One per chunk of the envs ([`VecEnv::chunk_count`]).
    workers: Vec<RolloutWorker>,
    gamma: f64,
    gae_lambda: f64,
    seed: u64,
    timing: TrainTiming,
}

impl Rollouts {
    /// Rollouts over `vec`, acting with copies of `learner`.
    pub(crate) fn new(config: &Config, vec: VecEnv, learner: &mut Learner) -> Result<Rollouts> {
        let ppo = &config.ppo;
        learner.observe_obs(vec.obs());
        let workers = VecEnv::chunk_sizes(vec.len(), vec.threads())
            .into_iter()
            .map(|envs| RolloutWorker::new(learner, envs, ppo.num_steps, ppo.noise_hold_steps))
            .collect::<Result<Vec<_>>>()?;
        Ok(Rollouts {
            buffer: RolloutBuffer::new(ppo.num_steps, vec.len(), vec.obs_dim(), vec.act_dim()),
            vec,
            workers,
            gamma: ppo.gamma,
            gae_lambda: ppo.gae_lambda,
            seed: config.train.seed,
            timing: TrainTiming::default(),
        })
    }

    /// Continues on new envs (the next stage's): every env starts an episode.
    pub(crate) fn switch_envs(&mut self, vec: VecEnv, learner: &mut Learner) {
        self.vec = vec;
        learner.observe_obs(self.vec.obs());
        self.workers
            .iter_mut()
            .for_each(RolloutWorker::restart_episodes);
    }

    /// The envs of the current stage.
    pub(crate) fn envs(&self) -> &VecEnv {
        &self.vec
    }

    /// The learner's time so far (inference and updates), s.
    pub(crate) fn learner_s(&self) -> f64 {
        let inference_s: f64 = self.workers.iter().map(|w| w.timing().inference_s).sum();
        inference_s + self.timing.main_update_s
    }

    /// Where the wall time went so far (steps counted by the caller).
    pub(crate) fn timing(&self) -> TrainTiming {
        let mut t = self.timing.clone();
        t.workers = self.workers.iter().map(|w| w.timing()).collect();
        t
    }

    /// Counts `steps` trained env steps in the timing.
    pub(crate) fn count_steps(&mut self, steps: u64) {
        self.timing.steps += steps;
    }

    /// Collects the rollout of update `update` (`progress` through training,
    /// 0..1) and updates `learner` on it.
    pub(crate) fn collect_and_update(
        &mut self,
        learner: &mut Learner,
        update: u64,
        progress: f64,
    ) -> Result<Collected> {
        let t0 = Instant::now();
        for w in &mut self.workers {
            w.begin(learner, self.seed, update)?;
        }
        self.vec.run_chunks(&mut self.workers)?;
        let rollout_s = t0.elapsed().as_secs_f64();
        self.workers.iter_mut().for_each(|w| w.add_wall(rollout_s));
        self.timing.main_wait_s += rollout_s;
        let ta = Instant::now();
        let tally = assemble(
            &self.workers,
            learner,
            &mut self.buffer,
            self.gamma,
            self.gae_lambda,
        )?;
        self.timing.main_assemble_s += ta.elapsed().as_secs_f64();
        let stats = learner.update(&self.buffer, progress)?;
        self.timing.main_update_s += stats.learner_time_s;
        self.timing.main_update_cpu_s += stats.learner_cpu_s;
        Ok(Collected {
            tally,
            stats,
            rollout_s,
        })
    }
}
