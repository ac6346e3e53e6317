//! The training loop: CleanRL's PPO over a `VecEnv`, writing a run folder
//! as it goes, checkpointing atomically and stopping cleanly on Ctrl-C.

mod collect;
mod episodes;
mod rollout;
mod run_loop;
mod timing;
mod yardstick;

pub use run_loop::train;

pub use crate::config::TrainConfig;
pub use episodes::EpisodeTally;
pub use rollout::WorkerTiming;
pub use timing::TrainTiming;

use rollout::RolloutWorker;

use crate::config::Config;
use crate::curriculum::Schedule;
use crate::env::{EnvModel, VecEnv};
use crate::error::{Error, Result};
use crate::fsutil;
use crate::ppo::{CheckpointMeta, Learner, PpoError, RolloutBuffer};
use crate::run::{draw_training, truncate_metrics, MetricsRow, MetricsWriter, RunDir, RunLock};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// How a training run is started.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Continue the run in this folder from its last checkpoint.
    pub resume: bool,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Say on stderr what is trained where (and from which checkpoint),
    /// once the run folder is locked and the start point loaded.
    pub announce: bool,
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
    /// The last row of metrics.csv with finished episodes (or the last row).
    pub last: Option<MetricsRow>,
    /// Whether Ctrl-C stopped the run early.
    pub interrupted: bool,
}

const META_WALL: &str = "wall_s";
const META_EVAL_WALL: &str = "eval_wall_s";
const META_DIVERGENCES: &str = "divergences";
const META_STAGE_START: &str = "stage_start_step";
/// Set in a checkpoint written while a rollout was being collected
/// (`ppo.overlap`): that rollout is not in the checkpoint, so a resumed run
/// collects afresh.
const META_IN_FLIGHT: &str = "rollout_in_flight";

/// Env seed of a segment of the run: distinct per stage and per resume, so a
/// resumed run does not replay the episodes it already saw.
pub fn env_seed(seed: u64, stage: usize, update: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((stage as u64) << 32)
        .wrapping_add(update)
}

/// A training run in progress: the learner, the envs of the current stage,
/// the schedule and the run folder. `train` drives it; tests can step it.
pub struct Trainer {
    config: Config,
    run: RunDir,
    learner: Learner,
    vec: VecEnv,
    schedule: Schedule,
    buffer: RolloutBuffer,
    step: u64,
    update: u64,
    total_updates: u64,
    history: Vec<MetricsRow>,
    metrics: MetricsWriter,
    prev_dones: Vec<bool>,
    wall_offset_s: f64,
    session: Instant,
    learner_s: f64,
    divergences_before: u64,
    /// Rollout workers (empty on the synchronous path).
    workers: Vec<RolloutWorker>,
    /// A rollout for the next update was collected during the last update.
    in_flight: bool,
    /// Env steps collected and thrown away (in-flight rollouts at a stage
    /// switch).
    discarded_steps: u64,
    timing: TrainTiming,
    resume_note: Option<String>,
    /// The top-N scene of the yardstick evaluation, built at first use.
    eval_top_model: Option<Arc<EnvModel>>,
    /// Wall time of all evaluations, resumes included, s.
    eval_wall_s: f64,
    /// Wall time of this session's evaluations, s (excluded from `wall_s`).
    eval_session_s: f64,
    resumed_from: Option<PathBuf>,
    /// Held while the trainer lives: no other process trains into `run`.
    _lock: RunLock,
}

impl Trainer {
    /// Starts a fresh run (writing `config.yaml` and the first stage's
    /// scene) or resumes the one in `run` from its newest checkpoint.
    /// Locks the run folder first (see [`RunLock`]); the lock is released
    /// when the trainer is dropped.
    pub fn new(config: &Config, run: &RunDir, resume: bool) -> Result<Trainer> {
        config.validate()?;
        let lock = RunLock::acquire(run.root())?;
        if let Some(stale) = lock.taken_over() {
            eprintln!(
                "took over the stale lock {} of {stale}: that process has ended",
                lock.path().display()
            );
        }
        let ppo = &config.ppo;
        let obs_dim = config.task.layout().dim();
        let act_dim = config.arm.actuators;
        let (learner, meta, resumed_from) = if resume {
            let (l, m, path) = load_newest_readable(run, ppo, obs_dim, act_dim)?;
            (l, Some(m), Some(path))
        } else {
            let l = Learner::new(obs_dim, act_dim, ppo, config.train.seed)?;
            (l, None, None)
        };
        let extra = |k: &str| meta.as_ref().and_then(|m| m.extra.get(k)).cloned();
        let (step, update) = meta.as_ref().map_or((0, 0), |m| (m.step, m.update));
        let stage = meta.as_ref().map_or(0, |m| m.stage);
        let stage_start = extra(META_STAGE_START)
            .and_then(|s| s.parse().ok())
            .unwrap_or(0);
        let schedule = if config.curriculum.enabled {
            Schedule::new(
                config.curriculum.clone(),
                config.train.total_steps,
                stage,
                stage_start,
            )
        } else {
            Schedule::constant(config.train.segments, config.train.total_steps)
        };
        let history = if resume {
            truncate_metrics(&run.metrics_path(), step)?
        } else {
            fsutil::write_atomic(&run.config_path(), config.to_yaml().as_bytes())?;
            Vec::new()
        };
        let metrics = MetricsWriter::open(&run.metrics_path())?;
        let n = ppo.num_envs;
        let vec = Self::build_envs(config, run, &schedule, update)?;
        let resume_note = match extra(META_IN_FLIGHT).as_deref() {
            Some("discarded") => Some(format!(
                "resuming at update {update}: the rollout that was being collected at the stop \
                 (policy of update {}) is not in the checkpoint; collecting afresh",
                update.saturating_sub(1)
            )),
            _ => None,
        };
        let mut trainer = Trainer {
            total_updates: config.train.total_steps.div_ceil(ppo.batch_size() as u64),
            buffer: RolloutBuffer::new(ppo.num_steps, n, obs_dim, act_dim),
            wall_offset_s: extra(META_WALL).and_then(|w| w.parse().ok()).unwrap_or(0.0),
            divergences_before: extra(META_DIVERGENCES)
                .and_then(|d| d.parse().ok())
                .unwrap_or(0),
            config: config.clone(),
            run: run.clone(),
            learner,
            vec,
            schedule,
            step,
            update,
            history,
            metrics,
            prev_dones: vec![true; n],
            session: Instant::now(),
            learner_s: 0.0,
            workers: Vec::new(),
            in_flight: false,
            discarded_steps: 0,
            timing: TrainTiming::default(),
            resume_note,
            eval_top_model: None,
            eval_wall_s: extra(META_EVAL_WALL)
                .and_then(|w| w.parse().ok())
                .unwrap_or(0.0),
            eval_session_s: 0.0,
            resumed_from,
            _lock: lock,
        };
        trainer.learner.observe_obs(trainer.vec.obs());
        trainer.build_workers()?;
        Ok(trainer)
    }

    /// What a resumed run should tell the user (e.g. a discarded in-flight
    /// rollout), once.
    pub fn take_resume_note(&mut self) -> Option<String> {
        self.resume_note.take()
    }

    /// Where the wall time went so far (this session).
    pub fn timing(&self) -> TrainTiming {
        let mut t = self.timing.clone();
        t.workers = self.workers.iter().map(|w| w.timing()).collect();
        t
    }

    /// Whether a rollout for the next update is already collected (overlap).
    pub fn rollout_in_flight(&self) -> bool {
        self.in_flight
    }

    /// Env steps collected but not trained on (in-flight rollouts dropped at
    /// stage switches).
    pub fn discarded_steps(&self) -> u64 {
        self.discarded_steps
    }

    /// Builds the current stage's scene (writing it into the run folder),
    /// settles it and starts fresh episodes on it.
    fn build_envs(
        config: &Config,
        run: &RunDir,
        schedule: &Schedule,
        update: u64,
    ) -> Result<VecEnv> {
        let (stage, segments) = (schedule.stage(), schedule.segments());
        let model = EnvModel::build(config, segments)?;
        fsutil::write_atomic(&run.stage_mjcf_path(stage, segments), model.xml.as_bytes())?;
        let seed = env_seed(config.train.seed, stage, update);
        let mut vec = VecEnv::new(model, config.ppo.num_envs, config.train.env_threads, seed)?;
        vec.reset()?;
        Ok(vec)
    }

    /// The checkpoint a resumed run continued from.
    pub fn resumed_from(&self) -> Option<&Path> {
        self.resumed_from.as_deref()
    }
    /// The learner (policy, normalizer, optimizer).
    pub fn learner(&self) -> &Learner {
        &self.learner
    }
    /// The envs of the current stage.
    pub fn envs(&self) -> &VecEnv {
        &self.vec
    }
    /// The schedule.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }
    /// Env steps so far.
    pub fn step(&self) -> u64 {
        self.step
    }
    /// Updates so far.
    pub fn updates(&self) -> u64 {
        self.update
    }
    /// Whether the step budget is spent.
    pub fn finished(&self) -> bool {
        self.update >= self.total_updates
    }
    /// Rows written to metrics.csv so far (resumed ones included).
    pub fn history(&self) -> &[MetricsRow] {
        &self.history
    }

    /// Moves to the next stage: regenerates the scene at the new N and
    /// rebuilds the envs on it; the policy, optimizer and normalizers carry
    /// on (the observation layout does not depend on N).
    pub fn advance_stage(&mut self) -> Result<()> {
        self.divergences_before += self.vec.divergences();
        if self.in_flight {
            // Collected at the old N: not what the new stage trains on.
            self.in_flight = false;
            self.discarded_steps += self.config.ppo.batch_size() as u64;
        }
        self.schedule.advance(self.step);
        self.vec = Self::build_envs(&self.config, &self.run, &self.schedule, self.update)?;
        self.prev_dones.iter_mut().for_each(|d| *d = true);
        self.learner.observe_obs(self.vec.obs());
        self.workers
            .iter_mut()
            .for_each(RolloutWorker::restart_episodes);
        Ok(())
    }

    /// Collects one rollout, updates the policy and appends a metrics row.
    pub fn run_update(&mut self) -> Result<MetricsRow> {
        if !self.workers.is_empty() {
            return self.run_update_workers();
        }
        let ppo = self.config.ppo.clone();
        let n = ppo.num_envs;
        let obs_dim = self.vec.obs_dim();
        let t0 = Instant::now();
        let mut tally = EpisodeTally::default();
        let mut infer_s = 0.0;
        self.buffer.clear();
        for _ in 0..ppo.num_steps {
            let ti = Instant::now();
            let act = self.learner.act(self.vec.obs(), false)?;
            infer_s += ti.elapsed().as_secs_f64();
            let infos = self.vec.step(&act.actions)?;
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
            let mut scaled = self.learner.scale_rewards(&rewards, &dones);
            if !cut.is_empty() {
                // Time-limit cuts are not terminal: bootstrap with the value
                // of the episode's last observation.
                let final_obs = self.vec.final_obs();
                let rows: Vec<f32> = cut
                    .iter()
                    .flat_map(|&i| final_obs[i * obs_dim..(i + 1) * obs_dim].iter().copied())
                    .collect();
                let ti = Instant::now();
                let v = self.learner.values(&rows)?;
                infer_s += ti.elapsed().as_secs_f64();
                for (&i, v) in cut.iter().zip(v) {
                    scaled[i] += (ppo.gamma as f32) * v;
                }
            }
            self.buffer.push(
                &act.norm_obs,
                &act.actions,
                &act.log_probs,
                &scaled,
                &self.prev_dones,
                &act.values,
            )?;
            self.prev_dones = dones;
            self.learner.observe_obs(self.vec.obs());
        }
        let rollout_s = t0.elapsed().as_secs_f64();
        let last_values = self.learner.values(self.vec.obs())?;
        self.buffer
            .compute_gae(&last_values, &self.prev_dones, ppo.gamma, ppo.gae_lambda)?;
        let progress = self.update as f64 / self.total_updates as f64;
        let stats = self.learner.update(&self.buffer, progress)?;
        self.learner_s += infer_s + stats.learner_time_s;
        self.timing.main_update_s += stats.learner_time_s;
        self.timing.main_update_cpu_s += stats.learner_cpu_s;
        self.timing.main_inference_s += infer_s;
        self.timing.main_env_s += rollout_s - infer_s;
        self.timing.sync_env.add(self.vec.take_timing());
        self.finish_row(&ppo, t0, rollout_s, tally, stats)
    }

    /// Counts the update's steps and writes its metrics row.
    fn finish_row(
        &mut self,
        ppo: &crate::ppo::PpoConfig,
        t0: Instant,
        rollout_s: f64,
        tally: EpisodeTally,
        stats: crate::ppo::UpdateStats,
    ) -> Result<MetricsRow> {
        let batch = ppo.batch_size() as u64;
        let before = self.step;
        self.step += batch;
        self.update += 1;
        let every = self.config.train.eval_every_steps;
        let (eval_top, eval_current) =
            if every > 0 && (self.step / every > before / every || self.finished()) {
                let (top, current) = self.evaluate_now()?;
                (Some(top), Some(current))
            } else {
                (None, None)
            };
        let row = MetricsRow {
            step: self.step,
            wall_s: self.wall_s(),
            stage: self.schedule.stage(),
            segments: self.schedule.segments(),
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
            divergences: self.divergences_before + self.vec.divergences(),
            eval_top_success: eval_top.as_ref().map_or(f64::NAN, |r| r.success_rate),
            eval_top_return: eval_top.as_ref().map_or(f64::NAN, |r| r.mean_return),
            eval_current_success: eval_current.map_or(f64::NAN, |s| s),
            eval_wall_s: self.eval_wall_s,
        };
        self.timing.steps += batch;
        self.metrics.append(&row)?;
        self.history.push(row.clone());
        Ok(row)
    }

    /// Training wall time, resumes included, evaluations excluded, s.
    fn wall_s(&self) -> f64 {
        self.wall_offset_s + self.session.elapsed().as_secs_f64() - self.eval_session_s
    }

    /// Writes a checkpoint of the current state (atomically) and prunes old ones.
    pub fn checkpoint(&self) -> Result<()> {
        let mut meta = CheckpointMeta {
            step: self.step,
            update: self.update,
            stage: self.schedule.stage(),
            segments: self.schedule.segments(),
            ..Default::default()
        };
        let wall = self.history.last().map_or(self.wall_s(), |r| r.wall_s);
        meta.extra.insert(META_WALL.into(), wall.to_string());
        meta.extra
            .insert(META_EVAL_WALL.into(), self.eval_wall_s.to_string());
        meta.extra.insert(
            META_DIVERGENCES.into(),
            (self.divergences_before + self.vec.divergences()).to_string(),
        );
        meta.extra.insert(
            META_STAGE_START.into(),
            self.schedule.stage_start_step().to_string(),
        );
        meta.extra
            .insert("task".into(), self.config.task.name().into());
        if self.in_flight {
            meta.extra.insert(META_IN_FLIGHT.into(), "discarded".into());
        }
        self.learner
            .save(&self.run.checkpoint_path(self.update), &meta)?;
        self.run
            .prune_checkpoints(self.config.train.keep_checkpoints)
    }

    /// Redraws `plots/training.png`.
    pub fn plot(&self) -> Result<()> {
        draw_training(
            &self.history,
            &plot_title(&self.config, &self.run),
            &self.run.plots_dir().join("training.png"),
        )
    }
}

/// The run's newest checkpoint that loads, with its path. A damaged newer
/// one (a disk filled up, a copy cut short) is skipped, saying so on
/// stderr, rather than ending the run: the older one is a sound state.
fn load_newest_readable(
    run: &RunDir,
    ppo: &crate::ppo::PpoConfig,
    obs_dim: usize,
    act_dim: usize,
) -> Result<(Learner, CheckpointMeta, PathBuf)> {
    let mut skipped = 0;
    for path in run.checkpoints()?.into_iter().rev() {
        match Learner::load(&path, ppo, obs_dim, act_dim) {
            Ok((learner, meta)) => {
                if skipped > 0 {
                    eprintln!("resuming from {} instead", path.display());
                }
                return Ok((learner, meta, path));
            }
            // Unreadable or malformed: try the one before. A checkpoint of
            // another network shape is not damage; it stops the resume.
            Err(e @ (PpoError::Io { .. } | PpoError::Checkpoint { .. })) => {
                eprintln!("skipping an unreadable checkpoint: {e}");
                skipped += 1;
            }
            Err(e) => return Err(Error::input(e)),
        }
    }
    Err(Error::Usage(if skipped > 0 {
        format!(
            "--resume {}: none of its {skipped} checkpoint(s) is readable",
            run.root().display()
        )
    } else {
        format!(
            "--resume {}: no checkpoint to resume from",
            run.root().display()
        )
    }))
}

fn plot_title(config: &Config, run: &RunDir) -> String {
    format!("{} - {}", config.task, run.root().display())
}

/// Redraws a finished or running run's `plots/training.png` from its
/// `metrics.csv` (e.g. after a plotting change); returns the file written.
pub fn redraw_plots(root: &Path) -> Result<PathBuf> {
    let run = RunDir::open(root)?;
    let config = Config::load(&run.config_path(), None)?;
    let rows = crate::run::read_metrics(&run.metrics_path())?;
    let path = run.plots_dir().join("training.png");
    draw_training(&rows, &plot_title(&config, &run), &path)?;
    Ok(path)
}
