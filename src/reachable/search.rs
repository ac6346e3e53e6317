//! The open-loop episodes `reachable` runs: constant actions and two-phase
//! actions (one held for the first k steps, another after) on grids, noise
//! free, and any of them again under the task's action noise.

use crate::env::{Env, EnvModel};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::sync::Arc;

/// An open-loop policy: `first` held for `switch_step` action steps, then
/// `then` to the episode's end (a constant action has `switch_step` 0).
#[derive(Debug, Clone, PartialEq)]
pub struct OpenLoop {
    /// Action steps `first` is held for.
    pub switch_step: usize,
    /// The first phase's command per actuator, fraction of max torque.
    pub first: Vec<f32>,
    /// The command after the switch, fraction of max torque.
    pub then: Vec<f32>,
}

impl OpenLoop {
    /// One action held for the whole episode.
    pub fn constant(action: Vec<f32>) -> OpenLoop {
        OpenLoop {
            switch_step: 0,
            first: action.clone(),
            then: action,
        }
    }

    /// The command at action step `step` (0-based).
    pub fn action(&self, step: usize) -> &[f32] {
        if step < self.switch_step {
            &self.first
        } else {
            &self.then
        }
    }
}

/// The `k`-th point of the grid of `grid` (>= 2) values per actuator in
/// [-limit, limit], where the ramp reaches at most `limit` of full torque
/// in the time the command is held. The grid's ends then command full
/// torque (+-1): noise free the same as +-limit (the ramp gets no further
/// in time), and under action noise they keep the ramp at its full rate,
/// where a command of +-limit plus noise would slow it near the end.
pub fn grid_action(k: usize, grid: usize, actuators: usize, limit: f64) -> Vec<f32> {
    let mut rest = k;
    (0..actuators)
        .map(|_| {
            let i = rest % grid;
            rest /= grid;
            if i == 0 {
                return -1.0;
            }
            if i == grid - 1 {
                return 1.0;
            }
            let u = i as f64 / (grid - 1) as f64;
            (limit * (2.0 * u - 1.0)) as f32
        })
        .collect()
}

/// The tip (plane, m) as of the env's last observation.
fn tip_of(env: &Env) -> Result<[f64; 2]> {
    env.backbone_pos_m()
        .last()
        .copied()
        .ok_or_else(|| Error::Usage("the arm has no backbone points".into()))
}

/// Steps `policy` from the env's current step to the episode's end (or
/// until it stops early) and returns the final tip.
fn finish(env: &mut Env, obs: &mut [f32], policy: &OpenLoop, steps: usize) -> Result<[f64; 2]> {
    while env.step_in_episode() < steps {
        let info = env.step_held(policy.action(env.step_in_episode()), obs);
        if info.done() {
            break;
        }
    }
    tip_of(env)
}

/// Final tip (plane, m) of one episode of `policy` from a reset.
pub fn final_tip(
    env: &mut Env,
    obs: &mut [f32],
    policy: &OpenLoop,
    steps: usize,
) -> Result<[f64; 2]> {
    env.reset(obs)?;
    finish(env, obs, policy, steps)
}

/// The final tips of every constant action of a `grid`^actuators grid over
/// [-limit, limit], in grid order.
pub fn constant_tips(
    model: &Arc<EnvModel>,
    grid: usize,
    limit: f64,
    bar: &indicatif::ProgressBar,
) -> Result<(Vec<OpenLoop>, Vec<[f64; 2]>)> {
    let actuators = model.act_dim();
    let steps = model.config.env.episode_steps;
    let policies: Vec<OpenLoop> = (0..grid.pow(actuators as u32))
        .map(|k| OpenLoop::constant(grid_action(k, grid, actuators, limit)))
        .collect();
    // One env per chunk of grid points, chunks spread over the threads.
    const CHUNK: usize = 256;
    let chunks: Vec<Vec<[f64; 2]>> = policies
        .par_chunks(CHUNK)
        .map(|chunk| -> Result<Vec<[f64; 2]>> {
            let mut env = Env::new(model.clone(), 0, 0)?;
            let mut obs = vec![0.0f32; model.obs_dim()];
            chunk
                .iter()
                .map(|p| {
                    let tip = final_tip(&mut env, &mut obs, p, steps);
                    bar.inc(1);
                    tip
                })
                .collect()
        })
        .collect::<Result<_>>()?;
    Ok((policies, chunks.concat()))
}

/// The final tips of every two-phase action: for each switch step k, each
/// first command on a `first_grid`^actuators grid over what the ramp
/// reaches by step k, then each command on a `then_grid`^actuators grid
/// over [-limit, limit]. The first phase is stepped once per first command
/// and switch step and each continuation branches from it
/// ([`Env::snapshot`]), which gives the same tips as whole episodes.
pub fn two_phase_tips(
    model: &Arc<EnvModel>,
    switch_steps: &[usize],
    first_grid: usize,
    then_grid: usize,
    limit: f64,
    bar: &indicatif::ProgressBar,
) -> Result<(Vec<OpenLoop>, Vec<[f64; 2]>)> {
    let actuators = model.act_dim();
    let steps = model.config.env.episode_steps;
    let rate = model.config.env.torque_rate_per_s;
    let dt = model.config.env.action_time_s;
    let firsts = first_grid.pow(actuators as u32);
    let thens: Vec<Vec<f32>> = (0..then_grid.pow(actuators as u32))
        .map(|k| grid_action(k, then_grid, actuators, limit))
        .collect();
    let prefixes: Vec<(usize, Vec<f32>)> = switch_steps
        .iter()
        .flat_map(|&k| {
            // Inside what the ramp reaches by step k (`grid_action`).
            let reach = (rate * k as f64 * dt).min(1.0);
            (0..firsts).map(move |i| (k, grid_action(i, first_grid, actuators, reach)))
        })
        .collect();
    let per_prefix: Vec<Vec<(OpenLoop, [f64; 2])>> = prefixes
        .par_iter()
        .map(|(k, first)| -> Result<Vec<(OpenLoop, [f64; 2])>> {
            let mut env = Env::new(model.clone(), 0, 0)?;
            let mut obs = vec![0.0f32; model.obs_dim()];
            env.reset(&mut obs)?;
            let head = OpenLoop::constant(first.clone());
            let mut stopped = false;
            while env.step_in_episode() < *k && !stopped {
                stopped = env.step_held(first, &mut obs).done();
            }
            let at_switch = env.snapshot();
            thens
                .iter()
                .map(|then| {
                    let policy = OpenLoop {
                        switch_step: *k,
                        first: head.first.clone(),
                        then: then.clone(),
                    };
                    env.restore(&at_switch, &mut obs);
                    let tip = if stopped {
                        tip_of(&env)
                    } else {
                        finish(&mut env, &mut obs, &policy, steps)
                    };
                    bar.inc(1);
                    Ok((policy, tip?))
                })
                .collect()
        })
        .collect::<Result<_>>()?;
    Ok(per_prefix.into_iter().flatten().unzip())
}

/// Final tips of `draws` episodes of each policy under the model's action
/// noise, each episode's noise from its own stream (`seed`, policy index x
/// draws + draw), so the tips do not depend on the thread count.
pub fn noisy_tips(
    model: &Arc<EnvModel>,
    policies: &[&OpenLoop],
    draws: usize,
    seed: u64,
    bar: &indicatif::ProgressBar,
) -> Result<Vec<Vec<[f64; 2]>>> {
    let steps = model.config.env.episode_steps;
    policies
        .par_iter()
        .enumerate()
        .map(|(i, policy)| {
            let mut obs = vec![0.0f32; model.obs_dim()];
            (0..draws)
                .map(|d| {
                    let mut env = Env::new(model.clone(), seed, (i * draws + d) as u64)?;
                    let tip = final_tip(&mut env, &mut obs, policy, steps);
                    bar.inc(1);
                    tip
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_spans_every_corner_once_its_ends_at_full_command() {
        let grid = 3;
        let all: Vec<Vec<f32>> = (0..grid * grid)
            .map(|k| grid_action(k, grid, 2, 0.4))
            .collect();
        assert_eq!(all[0], vec![-1.0, -1.0]);
        assert_eq!(all[8], vec![1.0, 1.0]);
        assert_eq!(all[4], vec![0.0, 0.0]);
        let mut sorted = all.clone();
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        sorted.dedup();
        assert_eq!(sorted.len(), 9);
        // Inside, the grid spans the ramp's reach evenly.
        assert_eq!(grid_action(1, 5, 1, 0.4), vec![-0.2]);
        assert_eq!(grid_action(3, 5, 1, 0.4), vec![0.2]);
    }

    #[test]
    fn a_two_phase_action_switches_at_its_step() {
        let p = OpenLoop {
            switch_step: 2,
            first: vec![0.1],
            then: vec![-0.3],
        };
        assert_eq!(p.action(0), &[0.1]);
        assert_eq!(p.action(1), &[0.1]);
        assert_eq!(p.action(2), &[-0.3]);
        assert_eq!(OpenLoop::constant(vec![0.2]).action(0), &[0.2]);
    }
}
