//! Why a run stalls, read from its run folder (`diagnose`): the learning
//! signals over training (success at the top N and at the N trained on,
//! the policy's log-std, approx KL, clip fraction, explained variance,
//! value loss, learning rate) and where its policy fails (the start of
//! every evaluated episode, coloured by its outcome), for one run or for a
//! stalled and a good run side by side.
//!
//! What the signals tell (PPO's usual suspects, Andrychowicz et al. 2021):
//! a log-std that has collapsed while success sits still is a policy that
//! stopped exploring; an approx KL and clip fraction near zero with a
//! learning rate annealed to a fraction of its start is a learner that no
//! longer moves; an explained variance falling at a stage switch is a
//! critic that has to relearn the new arm's returns. The failure map tells
//! a policy that fails everywhere a little (precision) from one that fails
//! a region (a target side, a block offset it never learned).

mod figures;

pub use figures::{draw_failures, draw_signals};

use crate::config::Config;
use crate::env::EnvModel;
use crate::error::{Error, Result};
use crate::eval::{evaluate_episodes, load_policy, EpisodeRecord};
use crate::run::{read_metrics, MetricsRow, RunDir};
use crate::task::TaskKind;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A gain of the top-N evaluation smaller than this (absolute success) does
/// not count as progress when finding where a run stalled.
pub const STALL_GAIN: f64 = 0.05;

/// `0.5 ln(2 pi e)`: a Gaussian's entropy per dimension is this plus its log-std.
const GAUSSIAN_ENTROPY_OFFSET: f64 = 1.418_938_533_204_672_7;

/// One run's diagnosis.
#[derive(Debug, Clone, Serialize)]
pub struct RunDiagnosis {
    /// The run folder.
    pub run: PathBuf,
    /// Task.
    pub task: String,
    /// Segments per actuator the failures were evaluated at.
    pub segments: usize,
    /// Env steps trained.
    pub steps: u64,
    /// The last top-N evaluation's success (the yardstick's episodes).
    pub final_top_success: f64,
    /// The best top-N evaluation and the step it came at.
    pub best_top_success: f64,
    /// Step of the best top-N evaluation.
    pub best_step: u64,
    /// The step after which the top-N evaluation never again gained
    /// [`STALL_GAIN`] over its best so far (None: still improving at the
    /// end, or no evaluations).
    pub stalled_from_step: Option<u64>,
    /// Mean log-std of the policy over the first and the last tenth of
    /// the updates (derived from the logged entropy).
    pub log_std_start_end: (f64, f64),
    /// Mean approx KL and clip fraction over the last tenth of the updates.
    pub kl_clip_end: (f64, f64),
    /// Mean explained variance over the last tenth.
    pub explained_variance_end: f64,
    /// Learning rate of the last update over that of the first.
    pub learning_rate_end_frac: f64,
    /// Success of the policy on the evaluated episodes.
    pub success: f64,
    /// Mean final distance of the failed episodes, cm.
    pub failed_distance_cm: f64,
    /// Every evaluated episode.
    #[serde(skip)]
    pub episodes: Vec<EpisodeRecord>,
    /// The run's metrics.
    #[serde(skip)]
    pub rows: Vec<MetricsRow>,
    /// Actuators (for the log-std from the entropy).
    #[serde(skip)]
    pub act_dim: usize,
}

/// What to diagnose.
#[derive(Debug, Clone)]
pub struct DiagnoseOptions {
    /// Segments per actuator to evaluate the policies at (None: each run's
    /// top N).
    pub segments: Option<usize>,
    /// Episodes to evaluate.
    pub episodes: usize,
    /// Seed of the evaluation episodes.
    pub seed: u64,
    /// Env threads.
    pub threads: usize,
    /// A checkpoint file name in each run's `checkpoints/` (None: the newest).
    pub checkpoint: Option<String>,
}

/// The policy's mean log-std from a logged Gaussian entropy (nats, summed
/// over `act_dim` dimensions).
pub fn log_std_of_entropy(entropy: f64, act_dim: usize) -> f64 {
    entropy / act_dim.max(1) as f64 - GAUSSIAN_ENTROPY_OFFSET
}

/// The step after which a sequence of (step, success) evaluations never
/// again improved on its best so far by `gain`: the step of the last such
/// improvement, None when it came at the last evaluation (or there is
/// none).
pub fn stalled_from(evals: &[(u64, f64)], gain: f64) -> Option<u64> {
    let (mut best, mut at) = (f64::NEG_INFINITY, None);
    for (i, &(_, s)) in evals.iter().enumerate() {
        if s >= best + gain || i == 0 {
            best = best.max(s);
            at = Some(i);
        }
    }
    at.filter(|&i| i + 1 < evals.len()).map(|i| evals[i].0)
}

fn tail_mean(rows: &[MetricsRow], f: impl Fn(&MetricsRow) -> f64, head: bool) -> f64 {
    let k = (rows.len() / 10).max(1).min(rows.len());
    let part = if head {
        &rows[..k]
    } else {
        &rows[rows.len() - k..]
    };
    let v: Vec<f64> = part.iter().map(f).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Diagnoses the run in `root`.
pub fn diagnose_run(root: &Path, opts: &DiagnoseOptions) -> Result<RunDiagnosis> {
    let dir = RunDir::open(root)?;
    let rows = read_metrics(&dir.metrics_path())?;
    if rows.is_empty() {
        return Err(Error::Usage(format!(
            "{} has no metrics yet (metrics.csv is empty)",
            root.display()
        )));
    }
    let checkpoint = opts
        .checkpoint
        .as_ref()
        .map(|name| dir.checkpoints_dir().join(name));
    let mut loaded = load_policy(root, checkpoint.as_deref())?;
    let config: &Config = &loaded.config;
    let segments = opts.segments.unwrap_or_else(|| config.top_segments());
    let model = EnvModel::build(config, segments)?;
    let learner = &mut loaded.learner;
    let (report, episodes) = evaluate_episodes(
        model,
        &loaded.config,
        opts.episodes,
        opts.seed,
        opts.threads,
        |obs| Ok(learner.act(obs, true)?.actions),
    )?;
    let evals: Vec<(u64, f64)> = rows
        .iter()
        .filter(|r| r.eval_top_success.is_finite())
        .map(|r| (r.step, r.eval_top_success))
        .collect();
    let (best_step, best_top_success) = evals.iter().fold((0, f64::NAN), |(bs, b), &(s, x)| {
        if b.is_nan() || x > b {
            (s, x)
        } else {
            (bs, b)
        }
    });
    let act_dim = loaded.config.act_dim();
    let failed: Vec<f64> = episodes
        .iter()
        .filter(|e| !e.success)
        .map(|e| e.final_distance_cm)
        .collect();
    let lr0 = rows[0].learning_rate;
    Ok(RunDiagnosis {
        run: root.to_path_buf(),
        task: loaded.config.task.name().into(),
        segments,
        steps: rows.last().map_or(0, |r| r.step),
        final_top_success: evals.last().map_or(f64::NAN, |e| e.1),
        best_top_success,
        best_step,
        stalled_from_step: stalled_from(&evals, STALL_GAIN),
        log_std_start_end: (
            tail_mean(&rows, |r| log_std_of_entropy(r.entropy, act_dim), true),
            tail_mean(&rows, |r| log_std_of_entropy(r.entropy, act_dim), false),
        ),
        kl_clip_end: (
            tail_mean(&rows, |r| r.approx_kl, false),
            tail_mean(&rows, |r| r.clip_frac, false),
        ),
        explained_variance_end: tail_mean(&rows, |r| r.explained_variance, false),
        learning_rate_end_frac: rows.last().map_or(f64::NAN, |r| r.learning_rate) / lr0,
        success: report.success_rate,
        failed_distance_cm: if failed.is_empty() {
            f64::NAN
        } else {
            failed.iter().sum::<f64>() / failed.len() as f64
        },
        episodes,
        rows,
        act_dim,
    })
}

/// The start of an episode the failure map places it by: the target for
/// the reaching tasks, the block's start for pushing (its target is fixed),
/// plane coordinates in cm; and the axis labels.
pub fn start_point(task: TaskKind, start_obs: &[f32]) -> Option<[f64; 2]> {
    let field = match task {
        TaskKind::BlockPush => "block_pos_m",
        TaskKind::PlanarReach | TaskKind::PlanarReachObstacle => "target_pos_m",
        // The hand's episodes all start alike: the cube's position.
        TaskKind::InHandManipulation => "cube_pos_m",
    };
    let r = task.layout().range(field)?;
    let p = start_obs.get(r)?;
    Some([f64::from(p[0]) * 100.0, f64::from(p[1]) * 100.0])
}

/// The runs' summary as a markdown table (what `diagnose` prints).
pub fn markdown(runs: &[RunDiagnosis]) -> String {
    let mut s = String::from(
        "| run | steps | top-N eval: last / best (at step) | stalled from step | log-std first / last tenth | approx KL / clip frac (last tenth) | explained variance | lr at end (x start) | success at N (episodes) | failed episodes' distance (cm) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        s += &format!(
            "| {} | {} | {:.0} % / {:.0} % ({}) | {} | {:.2} / {:.2} | {:.4} / {:.3} | {:.2} | {:.2} | {:.1} % at N={} ({}) | {:.2} |\n",
            r.run.display(),
            r.steps,
            100.0 * r.final_top_success,
            100.0 * r.best_top_success,
            r.best_step,
            r.stalled_from_step
                .map_or("- (still improving)".into(), |s| s.to_string()),
            r.log_std_start_end.0,
            r.log_std_start_end.1,
            r.kl_clip_end.0,
            r.kl_clip_end.1,
            r.explained_variance_end,
            r.learning_rate_end_frac,
            100.0 * r.success,
            r.segments,
            r.episodes.len(),
            r.failed_distance_cm,
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_stalls_after_its_last_real_gain() {
        let evals = [(1, 0.2), (2, 0.5), (3, 0.52), (4, 0.48), (5, 0.53)];
        assert_eq!(stalled_from(&evals, 0.05), Some(2));
        let rising = [(1, 0.2), (2, 0.5), (3, 0.6)];
        assert_eq!(stalled_from(&rising, 0.05), None);
        assert_eq!(stalled_from(&[], 0.05), None);
    }

    #[test]
    fn log_std_inverts_the_gaussian_entropy() {
        // Four dimensions at log-std -1: entropy 4 (1.4189 - 1).
        let h = 4.0 * (GAUSSIAN_ENTROPY_OFFSET - 1.0);
        assert!((log_std_of_entropy(h, 4) + 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_failure_map_places_pushing_by_the_block_and_reaching_by_the_target() {
        let mut obs = vec![0.0f32; TaskKind::BlockPush.layout().dim()];
        obs[0] = 0.03;
        obs[1] = 0.065;
        let p = start_point(TaskKind::BlockPush, &obs).unwrap_or([0.0; 2]);
        assert!((p[0] - 3.0).abs() < 1e-6 && (p[1] - 6.5).abs() < 1e-5);
        let mut obs = vec![0.0f32; TaskKind::PlanarReach.layout().dim()];
        obs[0] = -0.02;
        obs[1] = 0.05;
        let p = start_point(TaskKind::PlanarReach, &obs).unwrap_or([0.0; 2]);
        assert!((p[0] + 2.0).abs() < 1e-6 && (p[1] - 5.0).abs() < 1e-6);
    }
}
