//! One step of a rollout as a worker takes it: act on its envs'
//! observations, step the envs, note the episodes that ended and the value
//! of each episode the time limit cut (its bootstrap); and the same step as
//! the main thread hands it to the learner ([`commit_step`]: reward
//! scaling, the bootstrap, the buffer and the observation statistics).

use crate::env::{Env, EnvChunk, EpisodeStats, StepInfo};
use crate::error::Result;
use crate::ppo::{ActionNoise, ActorSnapshot, Learner, RolloutBuffer};
use std::time::Instant;

/// A worker's frozen copy of the policy with its envs' sampling streams.
pub(crate) struct SnapshotActor<'a> {
    /// The weights and statistics at the start of the rollout.
    pub snapshot: &'a ActorSnapshot,
    /// One stream per env of the worker, for this rollout.
    pub noise: &'a mut ActionNoise,
}

/// One worker's chunk of envs, stepped one after the other on its thread.
pub(crate) struct ChunkBatch<'a, 'b> {
    /// The envs and their observation rows.
    pub chunk: EnvChunk<'a>,
    /// Room for one step's results, one per env.
    pub infos: &'b mut [StepInfo],
}

impl ChunkBatch<'_, '_> {
    /// Steps every env with its row of `actions` (resetting ended ones).
    fn step(&mut self, actions: &[f32]) -> Result<&[StepInfo]> {
        let c = &mut self.chunk;
        let n = c.envs.len();
        let (od, ad) = (c.obs.len() / n.max(1), actions.len() / n.max(1));
        let rows = c.envs.iter_mut().zip(self.infos.iter_mut()).enumerate();
        for (i, (env, info)) in rows {
            let row = i * od..(i + 1) * od;
            *info = Env::step(
                env,
                &actions[i * ad..(i + 1) * ad],
                &mut c.obs[row.clone()],
                &mut c.final_obs[row],
            )?;
        }
        Ok(self.infos)
    }
}

/// One step of a rollout as the learner replays it: one row per env.
#[derive(Debug, Clone, Default)]
pub(crate) struct StepRows {
    /// Normalized observations the actor saw.
    pub norm_obs: Vec<f32>,
    /// Sampled actions.
    pub actions: Vec<f32>,
    /// Their log-probabilities under the acting policy.
    pub log_probs: Vec<f32>,
    /// Critic values of the observations.
    pub values: Vec<f32>,
    /// Raw rewards.
    pub rewards: Vec<f32>,
    /// Whether the step ended the env's episode.
    pub dones: Vec<bool>,
    /// The value of the last observation of an episode the time limit cut
    /// (0 elsewhere): the bootstrap of a cut that is not terminal.
    pub cut_values: Vec<f32>,
}

impl StepRows {
    /// Rows for `envs` envs.
    pub fn new(envs: usize, obs_dim: usize, act_dim: usize) -> StepRows {
        StepRows {
            norm_obs: vec![0.0; envs * obs_dim],
            actions: vec![0.0; envs * act_dim],
            log_probs: vec![0.0; envs],
            values: vec![0.0; envs],
            rewards: vec![0.0; envs],
            dones: vec![false; envs],
            cut_values: vec![0.0; envs],
        }
    }
}

/// Acts on `envs` with `actor`, steps them and fills `rows`; the episodes
/// that ended go to `episodes` (in env order). Returns the inference time, s.
pub(crate) fn step_envs(
    actor: &mut SnapshotActor,
    envs: &mut ChunkBatch,
    rows: &mut StepRows,
    episodes: &mut Vec<EpisodeStats>,
) -> Result<f64> {
    let ti = Instant::now();
    let out = actor.snapshot.act(envs.chunk.obs, Some(actor.noise))?;
    let mut inference_s = ti.elapsed().as_secs_f64();
    rows.norm_obs.copy_from_slice(&out.norm_obs);
    rows.actions.copy_from_slice(&out.actions);
    rows.log_probs.copy_from_slice(&out.log_probs);
    rows.values.copy_from_slice(&out.values);
    let infos = envs.step(&out.actions)?;
    let mut cut = Vec::new();
    for (i, info) in infos.iter().enumerate() {
        rows.rewards[i] = info.reward as f32;
        rows.dones[i] = info.done();
        rows.cut_values[i] = 0.0;
        if info.truncated && !info.diverged {
            // A time-limit cut is not terminal: bootstrap below.
            cut.push(i);
        }
        if let Some(e) = info.episode {
            episodes.push(e);
        }
    }
    if !cut.is_empty() {
        let final_obs = &*envs.chunk.final_obs;
        let od = final_obs.len() / rows.dones.len().max(1);
        let cut_rows: Vec<f32> = cut
            .iter()
            .flat_map(|&i| final_obs[i * od..(i + 1) * od].iter().copied())
            .collect();
        let ti = Instant::now();
        let v = actor.snapshot.values(&cut_rows)?;
        inference_s += ti.elapsed().as_secs_f64();
        for (&i, v) in cut.iter().zip(v) {
            rows.cut_values[i] = v;
        }
    }
    Ok(inference_s)
}

/// Hands one collected step to the learner: scales the rewards (running
/// return statistics), adds `gamma` x the bootstrap value of time-limit cuts,
/// stores the step with `prev_dones` (whether each env's episode started
/// with it) and feeds `next_obs` to the observation statistics.
pub(crate) fn commit_step(
    learner: &mut Learner,
    buffer: &mut RolloutBuffer,
    rows: &StepRows,
    prev_dones: &[bool],
    next_obs: &[f32],
    gamma: f64,
) -> Result<()> {
    let mut scaled = learner.scale_rewards(&rows.rewards, &rows.dones);
    for (s, &v) in scaled.iter_mut().zip(&rows.cut_values) {
        // Zero unless the env's episode was cut by the time limit.
        *s += gamma as f32 * v;
    }
    buffer.push(
        &rows.norm_obs,
        &rows.actions,
        &rows.log_probs,
        &scaled,
        prev_dones,
        &rows.values,
    )?;
    learner.observe_obs(next_obs);
    Ok(())
}
