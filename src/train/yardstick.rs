//! The yardstick: the trainer's evaluation of its deterministic policy at
//! the top N (and the current N) on the run's fixed evaluation episodes.

use super::Trainer;
use crate::env::EnvModel;
use crate::error::Result;
use std::time::Instant;

impl Trainer {
    /// The top N the yardstick evaluates at.
    pub fn eval_top_segments(&self) -> usize {
        let stages = &self.config.curriculum.stages;
        self.config
            .train
            .eval_segments
            .or(stages.last().copied())
            .unwrap_or(self.config.train.segments)
    }

    /// Evaluates the deterministic policy on the fixed evaluation episodes at
    /// the top N and at the current N; returns the top-N report and the
    /// current-N success. Does not touch the training state.
    pub(super) fn evaluate_now(&mut self) -> Result<(crate::eval::EvalReport, f64)> {
        let start = Instant::now();
        let top_n = self.eval_top_segments();
        let model = match &self.eval_top_model {
            Some(m) if m.segments == top_n => m.clone(),
            _ => {
                let m = EnvModel::build(&self.config, top_n)?;
                self.eval_top_model = Some(m.clone());
                m
            }
        };
        let c = self.config.train.clone();
        let learner = &mut self.learner;
        let mut policy = |obs: &[f32]| -> Result<Vec<f32>> { Ok(learner.act(obs, true)?.actions) };
        let top = crate::eval::evaluate_model(
            model,
            &self.config,
            c.eval_episodes,
            c.eval_seed,
            c.env_threads,
            &mut policy,
        )?;
        let current = if self.schedule.segments() == top_n {
            top.success_rate
        } else {
            crate::eval::evaluate_model(
                self.vec.env_model().clone(),
                &self.config,
                c.eval_episodes,
                c.eval_seed,
                c.env_threads,
                &mut policy,
            )?
            .success_rate
        };
        let dt = start.elapsed().as_secs_f64();
        self.eval_session_s += dt;
        self.eval_wall_s += dt;
        Ok((top, current))
    }
}
