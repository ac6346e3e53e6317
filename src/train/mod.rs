//! The training loop: CleanRL's PPO over a `VecEnv`, writing a run folder
//! as it goes, checkpointing atomically and stopping cleanly on Ctrl-C.

mod config;
mod episodes;

pub use config::TrainConfig;
pub use episodes::EpisodeTally;

use crate::config::Config;
use crate::env::{EnvModel, VecEnv};
use crate::error::{Error, Result};
use crate::fsutil;
use crate::ppo::{CheckpointMeta, Learner, RolloutBuffer};
use crate::run::{draw_training, truncate_metrics, MetricsRow, MetricsWriter, RunDir};
use indicatif::{ProgressBar, ProgressStyle};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// How a training run is started.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Continue the run in this folder from its last checkpoint.
    pub resume: bool,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Set by the Ctrl-C handler: finish the update, checkpoint, stop.
    pub interrupt: Arc<AtomicBool>,
}

/// What a finished (or interrupted) run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSummary {
    /// Environment steps trained.
    pub steps: u64,
    /// Updates done.
    pub updates: u64,
    /// Wall time of the whole run, resumes included, s.
    pub wall_s: f64,
    /// Fraction of this session's wall time spent in the learner (action
    /// inference and PPO updates).
    pub learner_share: f64,
    /// The last row written to metrics.csv.
    pub last: Option<MetricsRow>,
    /// Whether Ctrl-C stopped the run early.
    pub interrupted: bool,
}

const META_WALL: &str = "wall_s";

/// Env seed of a segment of the run: distinct per stage and per resume, so a
/// resumed run does not replay the episodes it already saw.
fn env_seed(seed: u64, stage: usize, update: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((stage as u64) << 32)
        .wrapping_add(update)
}

/// Trains `config` into `run`. A fresh run writes `config.yaml`; a resumed
/// one reads its checkpoint and continues step count, metrics and schedule.
pub fn train(config: &Config, run: &RunDir, opts: &TrainOptions) -> Result<TrainSummary> {
    config.validate()?;
    let ppo = &config.ppo;
    let segments = config.train.segments;
    let stage = 0usize;

    let model = EnvModel::build(config, segments)?;
    let obs_dim = model.obs_dim();
    let act_dim = model.act_dim();

    let (mut learner, meta) = match (opts.resume, run.latest_checkpoint()?) {
        (true, Some(path)) => {
            let (l, m) = Learner::load(&path, ppo, obs_dim, act_dim)?;
            (l, Some(m))
        }
        (true, None) => {
            return Err(Error::Usage(format!(
                "--resume {}: no checkpoint to resume from",
                run.root().display()
            )))
        }
        (false, _) => (Learner::new(obs_dim, act_dim, ppo, config.train.seed)?, None),
    };
    let (mut step, mut update, wall_offset) = match &meta {
        Some(m) => (
            m.step,
            m.update,
            m.extra.get(META_WALL).and_then(|w| w.parse().ok()).unwrap_or(0.0),
        ),
        None => (0, 0, 0.0),
    };
    let mut history = if opts.resume {
        truncate_metrics(&run.metrics_path(), step)?
    } else {
        fsutil::write_atomic(&run.config_path(), config.to_yaml().as_bytes())?;
        Vec::new()
    };
    fsutil::write_atomic(&run.stage_mjcf_path(stage, segments), model.xml.as_bytes())?;
    let mut metrics = MetricsWriter::open(&run.metrics_path())?;

    let n = ppo.num_envs;
    let mut vec = VecEnv::new(model, n, config.train.env_threads, env_seed(config.train.seed, stage, update))?;
    vec.reset()?;
    learner.observe_obs(vec.obs());
    let mut buffer = RolloutBuffer::new(ppo.num_steps, n, obs_dim, act_dim);
    let batch = ppo.batch_size() as u64;
    let total_updates = config.train.total_steps.div_ceil(batch);

    let bar = progress_bar(opts.progress, config.train.total_steps, step);
    let session = Instant::now();
    let mut learner_s = 0.0;
    let mut prev_dones = vec![false; n];
    let mut interrupted = false;
    let divergences_before = meta
        .as_ref()
        .and_then(|m| m.extra.get("divergences"))
        .and_then(|d| d.parse::<u64>().ok())
        .unwrap_or(0);

    while update < total_updates {
        let t0 = Instant::now();
        let mut tally = EpisodeTally::default();
        let mut infer_s = 0.0;
        buffer.clear();
        for _ in 0..ppo.num_steps {
            let ti = Instant::now();
            let act = learner.act(vec.obs(), false)?;
            infer_s += ti.elapsed().as_secs_f64();
            let infos = vec.step(&act.actions)?;
            let rewards: Vec<f32> = infos.iter().map(|i| i.reward as f32).collect();
            let dones: Vec<bool> = infos.iter().map(|i| i.done()).collect();
            let cut: Vec<usize> = (0..n)
                .filter(|&i| infos[i].truncated && !infos[i].diverged)
                .collect();
            for info in infos {
                if let Some(e) = &info.episode {
                    tally.add(e);
                }
            }
            let mut scaled = learner.scale_rewards(&rewards, &dones);
            if !cut.is_empty() {
                // Time-limit cuts are not terminal: bootstrap with the value
                // of the episode's last observation.
                let rows: Vec<f32> = cut
                    .iter()
                    .flat_map(|&i| vec.final_obs()[i * obs_dim..(i + 1) * obs_dim].iter().copied())
                    .collect();
                let ti = Instant::now();
                let v = learner.values(&rows)?;
                infer_s += ti.elapsed().as_secs_f64();
                for (&i, v) in cut.iter().zip(v) {
                    scaled[i] += (ppo.gamma as f32) * v;
                }
            }
            buffer.push(&act.norm_obs, &act.actions, &act.log_probs, &scaled, &prev_dones, &act.values)?;
            prev_dones = dones;
            learner.observe_obs(vec.obs());
        }
        let rollout_s = t0.elapsed().as_secs_f64();
        let last_values = learner.values(vec.obs())?;
        buffer.compute_gae(&last_values, &prev_dones, ppo.gamma, ppo.gae_lambda)?;
        let stats = learner.update(&buffer, update as f64 / total_updates as f64)?;
        learner_s += infer_s + stats.learner_time_s;
        step += batch;
        update += 1;

        let divergences = divergences_before + vec.divergences();
        let row = MetricsRow {
            step,
            wall_s: wall_offset + session.elapsed().as_secs_f64(),
            stage,
            segments,
            episodes: tally.episodes(),
            mean_return: tally.mean_return(),
            success_rate: tally.success_rate(),
            mean_final_distance_cm: tally.mean_final_distance_cm(),
            policy_loss: stats.policy_loss,
            value_loss: stats.value_loss,
            entropy: stats.entropy,
            approx_kl: stats.approx_kl,
            clip_frac: stats.clip_frac,
            explained_variance: stats.explained_variance,
            learning_rate: stats.learning_rate,
            steps_per_s: batch as f64 / t0.elapsed().as_secs_f64(),
            rollout_s,
            learner_s: stats.learner_time_s,
            divergences,
        };
        metrics.append(&row)?;
        history.push(row.clone());
        bar.set_position(step.min(config.train.total_steps));
        bar.set_message(format!(
            "N={segments} {:.0} steps/s  return {:.1}  success {:.0}%",
            row.steps_per_s,
            row.mean_return,
            100.0 * row.success_rate
        ));

        interrupted = opts.interrupt.load(Ordering::SeqCst);
        let last = update == total_updates;
        if last || interrupted || update % config.train.checkpoint_every_updates == 0 {
            let mut meta = CheckpointMeta {
                step,
                update,
                stage,
                segments,
                ..Default::default()
            };
            meta.extra.insert(META_WALL.into(), row.wall_s.to_string());
            meta.extra.insert("divergences".into(), divergences.to_string());
            meta.extra.insert("task".into(), config.task.name().into());
            learner.save(&run.checkpoint_path(update), &meta)?;
            run.prune_checkpoints(config.train.keep_checkpoints)?;
        }
        if last || interrupted || update % config.train.plot_every_updates == 0 {
            let title = format!("{} - {}", config.task, run.root().display());
            draw_training(&history, &title, &run.plots_dir().join("training.png"))?;
        }
        if interrupted {
            break;
        }
    }
    bar.finish_and_clear();
    let session_s = session.elapsed().as_secs_f64();
    Ok(TrainSummary {
        steps: step,
        updates: update,
        wall_s: wall_offset + session_s,
        learner_share: if session_s > 0.0 { learner_s / session_s } else { 0.0 },
        last: history.last().cloned(),
        interrupted,
    })
}

fn progress_bar(show: bool, total: u64, at: u64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    let style = ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} steps (eta {eta}) {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_position(at);
    bar
}
