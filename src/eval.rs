//! Evaluation of a trained policy on fresh episodes, at any N: the policy's
//! mean actions (what `eval` reports by default) or sampled ones.

use crate::config::Config;
use crate::env::{EnvModel, VecEnv};
use crate::error::{Error, Result};
use crate::ppo::{CheckpointMeta, Learner};
use crate::run::RunDir;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What `eval` reports.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EvalReport {
    /// Task name.
    pub task: String,
    /// Segments per actuator evaluated at.
    pub segments: usize,
    /// Episodes run.
    pub episodes: usize,
    /// Fraction of episodes whose last step met the success rule (0..1).
    pub success_rate: f64,
    /// Mean SoMoGym return.
    pub mean_return: f64,
    /// Mean task distance at the last step, cm.
    pub mean_final_distance_cm: f64,
    /// Seed of the evaluation episodes.
    pub seed: u64,
    /// False when [`evaluate`] sampled the policy's actions; true for its
    /// mean actions and for any actor given to [`evaluate_with`].
    pub deterministic: bool,
}

/// A trained policy with the config it was trained under.
pub struct LoadedPolicy {
    /// The run's resolved config.
    pub config: Config,
    /// The learner (weights and observation normalizer).
    pub learner: Learner,
    /// The checkpoint's bookkeeping.
    pub meta: CheckpointMeta,
    /// The checkpoint file.
    pub checkpoint: PathBuf,
}

/// Loads a run's config and the policy it hands over: `checkpoint` when
/// given, else its best (`checkpoints/best.safetensors`, see
/// [`crate::run::BestPolicy`]), else its newest checkpoint (a run from
/// before best policies, or one that has not evaluated yet).
pub fn load_policy(run: &Path, checkpoint: Option<&Path>) -> Result<LoadedPolicy> {
    let dir = RunDir::open(run)?;
    let config = Config::load_run(&dir.config_path())?;
    let best = dir.best_checkpoint_path();
    let path = match checkpoint {
        Some(p) => p.to_path_buf(),
        None if best.is_file() => best,
        None => dir
            .latest_checkpoint()?
            .ok_or_else(|| Error::Usage(format!("{} has no checkpoint yet", run.display())))?,
    };
    let dim = config.task.layout().dim();
    let (learner, meta) =
        Learner::load(&path, &config.ppo, dim, config.act_dim()).map_err(Error::input)?;
    Ok(LoadedPolicy {
        config,
        learner,
        meta,
        checkpoint: path,
    })
}

/// Runs `episodes` episodes at `segments` with the policy's mean actions
/// (`deterministic`, what `eval` reports) or with actions sampled as in
/// training, seeded by `seed` (training's success is measured on those; this
/// tells the two apart). Episode k goes to env k mod n, so the result does
/// not depend on the thread count.
pub fn evaluate(
    config: &Config,
    learner: &mut Learner,
    segments: usize,
    episodes: usize,
    seed: u64,
    threads: usize,
    deterministic: bool,
) -> Result<EvalReport> {
    if !deterministic {
        learner.reseed(seed);
    }
    let report = evaluate_with(config, segments, episodes, seed, threads, |obs| {
        Ok(learner.act(obs, deterministic)?.actions)
    })?;
    Ok(EvalReport {
        deterministic,
        ..report
    })
}

/// Like [`evaluate`] with any actor: `act` maps the envs' observations
/// (`n * obs_dim`) to actions (`n * act_dim`). The same seed gives the same
/// episodes (targets, starts) whatever the actor.
pub fn evaluate_with(
    config: &Config,
    segments: usize,
    episodes: usize,
    seed: u64,
    threads: usize,
    act: impl FnMut(&[f32]) -> Result<Vec<f32>>,
) -> Result<EvalReport> {
    let model = EnvModel::build(config, segments)?;
    evaluate_model(model, config, episodes, seed, threads, act)
}

/// Like [`evaluate_with`] on an already built scene (a training run keeps
/// its evaluation scenes instead of rebuilding them at every evaluation).
pub fn evaluate_model(
    model: Arc<EnvModel>,
    config: &Config,
    episodes: usize,
    seed: u64,
    threads: usize,
    act: impl FnMut(&[f32]) -> Result<Vec<f32>>,
) -> Result<EvalReport> {
    Ok(evaluate_episodes(model, config, episodes, seed, threads, act)?.0)
}

/// One evaluated episode: how it started and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRecord {
    /// The episode's first observation (the task's layout: its target,
    /// block and arm at the start).
    pub start_obs: Vec<f32>,
    /// Whether its last step met the success rule.
    pub success: bool,
    /// Task distance at its last step, cm.
    pub final_distance_cm: f64,
    /// SoMoGym return.
    pub episode_return: f64,
}

/// [`evaluate_model`] with every episode's record, in the order of the
/// episodes (env k's j-th episode is episode k + j n).
pub fn evaluate_episodes(
    model: Arc<EnvModel>,
    config: &Config,
    episodes: usize,
    seed: u64,
    threads: usize,
    mut act: impl FnMut(&[f32]) -> Result<Vec<f32>>,
) -> Result<(EvalReport, Vec<EpisodeRecord>)> {
    if episodes == 0 {
        return Err(Error::Usage("--episodes must be at least 1".into()));
    }
    let segments = model.segments;
    let od = model.obs_dim();
    let n = episodes.min(16);
    let mut vec = VecEnv::new(model, n, threads, seed ^ 0xE7A1)?;
    vec.reset()?;
    let quota: Vec<usize> = (0..n).map(|i| (episodes - i).div_ceil(n)).collect();
    let mut done = vec![0usize; n];
    let mut starts: Vec<Vec<f32>> = vec.obs().chunks(od).map(<[f32]>::to_vec).collect();
    let mut records: Vec<Option<EpisodeRecord>> = vec![None; episodes];
    while done.iter().zip(&quota).any(|(d, q)| d < q) {
        let actions = act(vec.obs())?;
        let infos = vec.step(&actions)?.to_vec();
        for (i, info) in infos.iter().enumerate() {
            if let Some(e) = &info.episode {
                if done[i] < quota[i] {
                    records[i + done[i] * n] = Some(EpisodeRecord {
                        start_obs: std::mem::take(&mut starts[i]),
                        success: e.success,
                        final_distance_cm: e.final_distance_cm,
                        episode_return: e.episode_return,
                    });
                    done[i] += 1;
                }
                starts[i] = vec.obs()[i * od..(i + 1) * od].to_vec();
            }
        }
    }
    let records: Vec<EpisodeRecord> = records.into_iter().flatten().collect();
    let e = episodes as f64;
    let report = EvalReport {
        task: config.task.name().into(),
        segments,
        episodes,
        success_rate: records.iter().filter(|r| r.success).count() as f64 / e,
        mean_return: records.iter().map(|r| r.episode_return).sum::<f64>() / e,
        mean_final_distance_cm: records.iter().map(|r| r.final_distance_cm).sum::<f64>() / e,
        seed,
        deterministic: true,
    };
    Ok((report, records))
}
