//! The training loop: CleanRL's PPO over a `VecEnv`, writing a run folder
//! as it goes, checkpointing atomically and stopping cleanly on Ctrl-C.
//!
//! Files: this one (the loop [`train`] and the [`Trainer`] it drives: run
//! folder, learner, schedule, counters), `rollout.rs` (collecting a rollout
//! and updating on it), `worker.rs` (the rollout workers, one per env
//! thread), `step.rs` (one step of a worker and its commit to the learner),
//! `yardstick.rs` (the top-N evaluation), `episodes.rs`, `timing.rs`,
//! `bench.rs` (`bench-train`).

pub mod bench;
mod episodes;
mod rollout;
mod step;
mod timing;
mod worker;
mod yardstick;

pub use episodes::EpisodeTally;
pub use timing::TrainTiming;
pub use worker::WorkerTiming;

use rollout::Rollouts;
use yardstick::Yardstick;

use crate::config::Config;
use crate::curriculum::{Schedule, StageProgress};
use crate::env::{EnvModel, VecEnv};
use crate::error::Result;
use crate::fsutil;
use crate::ppo::Learner;
use crate::run::{
    clear_stopped, draw_training, load_newest_readable, success_streak, truncate_metrics,
    write_stopped, BestPolicy, MetricsRow, MetricsWriter, ResumeState, RunDir, RunLock, Stopped,
};
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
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
    /// Why training ended (also in the run folder's `stopped.json`).
    pub stopped: Stopped,
}

/// Env seed of a segment of the run: distinct per stage and per resume, so a
/// resumed run does not replay the episodes it already saw.
pub fn env_seed(seed: u64, stage: usize, update: u64) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((stage as u64) << 32)
        .wrapping_add(update)
}

/// Trains `config` into `run`. A fresh run writes `config.yaml`; a resumed
/// one reads its checkpoint and continues step count, metrics and schedule.
/// `config` must be valid ([`Config::validate`]; the loaders check it).
pub fn train(config: &Config, run: &RunDir, opts: &TrainOptions) -> Result<TrainSummary> {
    let mut t = Trainer::new(config, run, opts.resume)?;
    if opts.announce {
        let from = t.resumed_from().map_or(String::new(), |p| {
            format!(" (resuming from {}, step {})", p.display(), t.step())
        });
        eprintln!(
            "training {} for {} steps into {}{from}",
            config.task,
            config.train.total_steps,
            run.root().display()
        );
    }
    let bar = if opts.progress {
        let bar = crate::progress::bar(config.train.total_steps, "steps");
        bar.set_position(t.step());
        bar
    } else {
        ProgressBar::hidden()
    };
    let mut interrupted = false;
    while !t.finished() {
        let row = t.run_update()?;
        bar.set_position(row.step.min(config.train.total_steps));
        bar.set_message(format!(
            "N={} {:.0} steps/s  return {:.1}  success {:.0}%",
            row.segments,
            row.steps_per_s,
            row.mean_return,
            100.0 * row.success_rate
        ));
        let switch = t.schedule.observe(StageProgress {
            eval_top_success: row.eval_top_success,
            eval_top_return: row.eval_top_return,
            eval_current_success: row.eval_current_success,
            ..StageProgress::training(row.step, row.mean_return, row.success_rate)
        });
        interrupted = opts.interrupt.load(Ordering::SeqCst);
        let last = t.finished();
        let u = t.updates();
        if switch && !last {
            t.advance_stage()?;
            bar.println(format!(
                "step {}: stage {} -> N = {}",
                row.step,
                t.schedule().stage(),
                t.schedule().segments()
            ));
        }
        if last || interrupted || switch || u % config.train.checkpoint_every_updates == 0 {
            t.checkpoint()?;
        }
        if last || interrupted || switch || u % config.train.plot_every_updates == 0 {
            t.plot()?;
        }
        if interrupted {
            break;
        }
    }
    bar.finish_and_clear();
    let stopped = match t.until_fired() {
        Some(until) => until,
        None if interrupted => Stopped::Interrupted { step: t.step() },
        None => Stopped::Budget { step: t.step() },
    };
    write_stopped(run.root(), &stopped)?;
    let session_s = t.session.elapsed().as_secs_f64();
    Ok(TrainSummary {
        steps: t.step(),
        updates: t.updates(),
        wall_s: t.wall_s(),
        learner_share: if session_s > 0.0 {
            t.rollouts.learner_s() / session_s
        } else {
            0.0
        },
        last: t
            .history()
            .iter()
            .rev()
            .find(|r| r.episodes > 0)
            .or_else(|| t.history().last())
            .cloned(),
        interrupted,
        stopped,
    })
}

/// A training run in progress: the run folder, the learner, the schedule,
/// the rollouts of the current stage and the counters. [`train`] drives
/// it; tests can step it.
pub struct Trainer {
    config: Config,
    run: RunDir,
    learner: Learner,
    schedule: Schedule,
    rollouts: Rollouts,
    yardstick: Yardstick,
    step: u64,
    update: u64,
    total_updates: u64,
    history: Vec<MetricsRow>,
    metrics: MetricsWriter,
    /// Training wall time of the sessions before this one, s.
    wall_offset_s: f64,
    session: Instant,
    /// Divergences of the stages before the current one (and of the
    /// sessions before this one).
    divergences_before: u64,
    resumed_from: Option<PathBuf>,
    /// The policy `checkpoints/best.safetensors` holds.
    best: Option<BestPolicy>,
    /// Set once the stop rule (`train.until_success`) has fired.
    until: Option<Stopped>,
    /// Held while the trainer lives: no other process trains into `run`.
    _lock: RunLock,
}

impl Trainer {
    /// Starts a fresh run (writing `config.yaml` and the first stage's
    /// scene) or resumes the one in `run` from its newest readable
    /// checkpoint. Locks the run folder first (see [`RunLock`]); the lock is
    /// released when the trainer is dropped. `config` must be valid.
    pub fn new(config: &Config, run: &RunDir, resume: bool) -> Result<Trainer> {
        let lock = RunLock::acquire(run.root())?;
        if let Some(stale) = lock.taken_over() {
            eprintln!(
                "took over the stale lock {} of {stale}: that process has ended",
                lock.path().display()
            );
        }
        let ppo = &config.ppo;
        let obs_dim = config.task.layout().dim();
        let act_dim = config.act_dim();
        let (mut learner, state, resumed_from) = if resume {
            let (l, s, path) = load_newest_readable(run, ppo, obs_dim, act_dim)?;
            (l, Some(s), Some(path))
        } else {
            let l = Learner::new(obs_dim, act_dim, ppo, config.train.seed)?;
            (l, None, None)
        };
        let (step, update) = state.as_ref().map_or((0, 0), |s| (s.step, s.update));
        let schedule = if config.curriculum.enabled {
            let (stage, start) = state
                .as_ref()
                .map_or((0, 0), |s| (s.stage, s.stage_start_step));
            Schedule::new(
                config.curriculum.clone(),
                config.train.total_steps,
                stage,
                start,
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
        clear_stopped(run.root())?;
        let until = until_met(config, step, &history);
        let metrics = MetricsWriter::open(&run.metrics_path())?;
        let vec = Self::build_envs(config, run, &schedule, update)?;
        let rollouts = Rollouts::new(config, vec, &mut learner)?;
        Ok(Trainer {
            total_updates: config.train.total_steps.div_ceil(ppo.batch_size() as u64),
            wall_offset_s: state.as_ref().map_or(0.0, |s| s.wall_s),
            divergences_before: state.as_ref().map_or(0, |s| s.divergences),
            yardstick: Yardstick::new(state.as_ref().map_or(0.0, |s| s.eval_wall_s)),
            config: config.clone(),
            run: run.clone(),
            learner,
            schedule,
            rollouts,
            step,
            update,
            history,
            metrics,
            session: Instant::now(),
            resumed_from,
            best: if resume {
                resumed_best(run).or(state.as_ref().and_then(|s| s.best))
            } else {
                None
            },
            until,
            _lock: lock,
        })
    }

    /// Builds the current stage's envs: the scene at the stage's N (written
    /// into the run folder), settled, with fresh episodes started; with a
    /// mixed-fidelity stage (`curriculum.mix`), the scene of every N of the
    /// mix, its envs dealt evenly over the worker chunks.
    fn build_envs(
        config: &Config,
        run: &RunDir,
        schedule: &Schedule,
        update: u64,
    ) -> Result<VecEnv> {
        let stage = schedule.stage();
        // Config::validate refuses a mix with more N than envs.
        let mix = schedule.env_mix(config.ppo.num_envs).ok_or_else(|| {
            crate::error::Error::Internal(format!(
                "curriculum.mix of stage {stage}: more N than ppo.num_envs"
            ))
        })?;
        let mut models = Vec::with_capacity(mix.len());
        for &(segments, _) in &mix {
            let model = EnvModel::build(config, segments)?;
            fsutil::write_atomic(&run.stage_mjcf_path(stage, segments), model.xml.as_bytes())?;
            models.push(model);
        }
        let counts: Vec<usize> = mix.iter().map(|&(_, k)| k).collect();
        let threads = config.train.env_threads;
        let scenes: Vec<_> = VecEnv::balanced_order(&counts, threads)
            .into_iter()
            .map(|(i, k)| (models[i].clone(), k))
            .collect();
        let seed = env_seed(config.train.seed, stage, update);
        let mut vec = VecEnv::with_scenes(&scenes, threads, seed)?;
        vec.reset()?;
        Ok(vec)
    }

    /// Where the wall time went so far (this session).
    pub fn timing(&self) -> TrainTiming {
        self.rollouts.timing()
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
        self.rollouts.envs()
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
    /// Whether training is over: the step budget is spent or the stop
    /// rule has fired.
    pub fn finished(&self) -> bool {
        self.budget_spent() || self.until.is_some()
    }
    /// Whether the step budget is spent.
    pub fn budget_spent(&self) -> bool {
        self.update >= self.total_updates
    }
    /// The stop rule's record once it has fired (`train.until_success`).
    pub fn until_fired(&self) -> Option<Stopped> {
        self.until
    }
    /// Rows written to metrics.csv so far (resumed ones included).
    pub fn history(&self) -> &[MetricsRow] {
        &self.history
    }
    /// The top N the yardstick evaluates at.
    pub fn eval_top_segments(&self) -> usize {
        self.config.top_segments()
    }

    /// Moves to the next stage: regenerates the scene at the new N and
    /// rebuilds the envs on it; the policy, optimizer and normalizers carry
    /// on (the observation layout does not depend on N).
    pub fn advance_stage(&mut self) -> Result<()> {
        self.divergences_before += self.rollouts.envs().divergences();
        self.schedule.advance(self.step);
        let vec = Self::build_envs(&self.config, &self.run, &self.schedule, self.update)?;
        self.rollouts.switch_envs(vec, &mut self.learner);
        Ok(())
    }

    /// Collects one rollout, updates the policy and appends a metrics row.
    pub fn run_update(&mut self) -> Result<MetricsRow> {
        let t0 = Instant::now();
        let progress = if self.schedule.restarts_lr() {
            self.schedule.lr_progress(self.step)
        } else {
            self.update as f64 / self.total_updates as f64
        };
        let c = self
            .rollouts
            .collect_and_update(&mut self.learner, self.update, progress)?;
        let batch = self.config.ppo.batch_size() as u64;
        let before = self.step;
        self.step += batch;
        self.update += 1;
        let every = self.config.train.eval_every_steps;
        let evaluation = if every > 0 && (self.step / every > before / every || self.budget_spent())
        {
            Some(self.yardstick.evaluate(
                &self.config,
                &mut self.learner,
                self.rollouts.envs().env_model(),
            )?)
        } else {
            None
        };
        let (eval_top, eval_current) = match evaluation {
            Some((top, current)) => (Some(top), Some(current)),
            None => (None, None),
        };
        if let Some(top) = &eval_top {
            self.consider_best(top.success_rate)?;
        }
        let stats = c.stats;
        let row = MetricsRow {
            step: self.step,
            wall_s: self.wall_s(),
            stage: self.schedule.stage(),
            segments: self.schedule.segments(),
            episodes: c.tally.episodes(),
            mean_return: c.tally.mean_return(),
            success_rate: c.tally.success_rate(),
            mean_final_distance_cm: c.tally.mean_final_distance_cm(),
            policy_loss: stats.policy_loss,
            value_loss: stats.value_loss,
            entropy: stats.entropy,
            approx_kl: stats.approx_kl,
            clip_frac: stats.clip_frac,
            explained_variance: stats.explained_variance,
            learning_rate: stats.learning_rate,
            steps_per_s: batch as f64 / t0.elapsed().as_secs_f64(),
            rollout_s: c.rollout_s,
            learner_s: stats.learner_time_s,
            divergences: self.divergences(),
            eval_top_success: eval_top.as_ref().map_or(f64::NAN, |r| r.success_rate),
            eval_top_return: eval_top.as_ref().map_or(f64::NAN, |r| r.mean_return),
            eval_current_success: eval_current.map_or(f64::NAN, |s| s),
            eval_wall_s: self.yardstick.wall_s(),
        };
        self.rollouts.count_steps(batch);
        self.metrics.append(&row)?;
        self.history.push(row.clone());
        if eval_top.is_some() {
            self.until = until_met(&self.config, self.step, &self.history);
        }
        Ok(row)
    }

    /// Diverged episodes so far, over the whole run.
    fn divergences(&self) -> u64 {
        self.divergences_before + self.rollouts.envs().divergences()
    }

    /// Training wall time, resumes included, evaluations excluded, s.
    fn wall_s(&self) -> f64 {
        self.wall_offset_s + self.session.elapsed().as_secs_f64() - self.yardstick.session_s()
    }

    /// The policy the run hands over so far (`checkpoints/best.safetensors`).
    pub fn best(&self) -> Option<BestPolicy> {
        self.best
    }

    /// Saves the policy just evaluated (top-N success `success`) as the
    /// best one when [`BestPolicy::consider`] says so.
    fn consider_best(&mut self, success: f64) -> Result<()> {
        let episodes = self.config.train.eval_episodes;
        let (best, taken) = BestPolicy::consider(self.best, self.step, success, episodes);
        self.best = Some(best);
        if taken {
            self.learner.save(
                &self.run.best_checkpoint_path(),
                &self.resume_state().to_meta(self.config.task.name()),
            )?;
        }
        Ok(())
    }

    fn resume_state(&self) -> ResumeState {
        ResumeState {
            step: self.step,
            update: self.update,
            stage: self.schedule.stage(),
            segments: self.schedule.segments(),
            stage_start_step: self.schedule.stage_start_step(),
            wall_s: self.history.last().map_or(self.wall_s(), |r| r.wall_s),
            eval_wall_s: self.yardstick.wall_s(),
            divergences: self.divergences(),
            best: self.best,
        }
    }

    /// Writes a checkpoint of the current state (atomically) and prunes old ones.
    pub fn checkpoint(&self) -> Result<()> {
        let state = self.resume_state();
        self.learner.save(
            &self.run.checkpoint_path(self.update),
            &state.to_meta(self.config.task.name()),
        )?;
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

/// The stop rule's verdict on the evaluations in `history` at `step`:
/// fired when the latest `train.until_evals` of them all scored at least
/// `train.until_success` at the top N. A resumed run counts the
/// evaluations of its metrics.csv, under the threshold in force now.
fn until_met(config: &Config, step: u64, history: &[MetricsRow]) -> Option<Stopped> {
    let threshold = config.train.until_success?;
    let evals: Vec<f64> = history
        .iter()
        .map(|r| r.eval_top_success)
        .filter(|s| s.is_finite())
        .collect();
    let streak = success_streak(evals.iter().copied(), threshold);
    (streak >= config.train.until_evals).then(|| Stopped::Until {
        step,
        success: evals.last().copied().unwrap_or(f64::NAN),
        evaluations: streak,
        threshold,
    })
}

/// The best policy's own record, from `checkpoints/best.safetensors`: a run
/// stopped after saving a best policy but before its next checkpoint
/// resumes from the checkpoint, yet hands over that newer best.
fn resumed_best(run: &RunDir) -> Option<BestPolicy> {
    let info = crate::ppo::read_info(&run.best_checkpoint_path()).ok()?;
    ResumeState::from_meta(&info.meta).ok()?.best
}

fn plot_title(config: &Config, run: &RunDir) -> String {
    format!("{} - {}", config.task, run.root().display())
}

/// Redraws a finished or running run's `plots/training.png` from its
/// `metrics.csv` (e.g. after a plotting change); returns the file written.
pub fn redraw_plots(root: &Path) -> Result<PathBuf> {
    let run = RunDir::open(root)?;
    let config = Config::load_run(&run.config_path())?;
    let rows = crate::run::read_metrics(&run.metrics_path())?;
    let path = run.plots_dir().join("training.png");
    draw_training(&rows, &plot_title(&config, &run), &path)?;
    Ok(path)
}
