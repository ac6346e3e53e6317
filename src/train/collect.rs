//! The trainer's workers' path: rollout workers built per stage, and the
//! update that collects with them (with `ppo.overlap`, while it learns).

use super::rollout::{assemble, RolloutWorker};
use super::Trainer;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::run::MetricsRow;
use std::time::Instant;

impl Trainer {
    /// Whether rollouts are collected by workers (see `ppo.rollout_workers`):
    /// one env thread without overlap keeps the synchronous path, exactly.
    fn uses_workers(config: &Config) -> bool {
        config.ppo.overlap || (config.ppo.rollout_workers && config.train.env_threads > 1)
    }

    /// One worker per chunk of the current envs.
    pub(super) fn build_workers(&mut self) -> Result<()> {
        self.workers.clear();
        if !Self::uses_workers(&self.config) {
            return Ok(());
        }
        let (n, chunks) = (self.vec.len(), self.vec.chunk_count());
        let per = n.div_ceil(chunks);
        for k in 0..chunks {
            let envs = per.min(n - k * per);
            self.workers.push(RolloutWorker::new(
                &self.learner,
                envs,
                self.config.ppo.num_steps,
                self.config.ppo.overlap,
            )?);
        }
        Ok(())
    }

    /// Starts every worker on rollout `rollout` with the current policy.
    fn begin_rollout(&mut self, rollout: u64) -> Result<()> {
        let seed = self.config.train.seed;
        for (k, w) in self.workers.iter_mut().enumerate() {
            w.begin(&self.learner, seed, rollout, k)?;
        }
        Ok(())
    }

    /// Collects with the workers (blocking) and records the wall time.
    fn collect_now(&mut self) -> Result<()> {
        let t = Instant::now();
        self.vec.run_chunks(&mut self.workers)?;
        let wall = t.elapsed().as_secs_f64();
        self.workers.iter_mut().for_each(|w| w.add_wall(wall));
        self.timing.main_wait_s += wall;
        Ok(())
    }

    /// The update on the workers' path; with overlap, collects the next
    /// rollout while it learns.
    pub(super) fn run_update_workers(&mut self) -> Result<MetricsRow> {
        let ppo = self.config.ppo.clone();
        let t0 = Instant::now();
        if !self.in_flight {
            self.begin_rollout(self.update)?;
            self.collect_now()?;
        }
        self.in_flight = false;
        let rollout_s = t0.elapsed().as_secs_f64();
        let ta = Instant::now();
        let tally = assemble(
            &self.workers,
            &mut self.learner,
            &mut self.buffer,
            ppo.gamma,
            ppo.gae_lambda,
        )?;
        self.timing.main_assemble_s += ta.elapsed().as_secs_f64();
        let progress = self.update as f64 / self.total_updates as f64;
        let last = self.update + 1 >= self.total_updates;
        let stats = if ppo.overlap && !last {
            // Rollout k+1 with the policy from before update k.
            self.begin_rollout(self.update + 1)?;
            let (vec, workers, learner, buffer) = (
                &mut self.vec,
                &mut self.workers,
                &mut self.learner,
                &self.buffer,
            );
            let tc = Instant::now();
            let (collected, updated, update_s) = std::thread::scope(|s| {
                let collector = s.spawn(move || -> Result<f64> {
                    let t = Instant::now();
                    vec.run_chunks(workers)?;
                    Ok(t.elapsed().as_secs_f64())
                });
                let tu = Instant::now();
                let updated = learner.update(buffer, progress);
                let update_s = tu.elapsed().as_secs_f64();
                let collected = collector.join().unwrap_or_else(|_| {
                    Err(Error::Internal("a rollout worker thread panicked".into()))
                });
                (collected, updated, update_s)
            });
            let wall = collected?;
            let stats = updated?;
            self.workers.iter_mut().for_each(|w| w.add_wall(wall));
            self.timing.main_update_s += update_s;
            self.timing.main_update_cpu_s += stats.learner_cpu_s;
            self.timing.main_wait_s += (tc.elapsed().as_secs_f64() - update_s).max(0.0);
            self.in_flight = true;
            stats
        } else {
            let stats = self.learner.update(&self.buffer, progress)?;
            self.timing.main_update_s += stats.learner_time_s;
            self.timing.main_update_cpu_s += stats.learner_cpu_s;
            stats
        };
        let inference_s: f64 = self.workers.iter().map(|w| w.timing().inference_s).sum();
        self.learner_s = inference_s + self.timing.main_update_s;
        self.finish_row(&ppo, t0, rollout_s, tally, stats)
    }
}
