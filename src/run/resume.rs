//! What a checkpoint records beside the learner so a run resumes exactly
//! where it stopped (steps, stage, wall clocks, divergences), and reading
//! it back strictly: a missing or malformed field makes the checkpoint
//! unreadable, and the resume falls back to the one before, as it does for
//! a damaged file.

use super::RunDir;
use crate::error::{Error, Result};
use crate::ppo::{CheckpointMeta, Learner, PpoConfig, PpoError};
use std::path::{Path, PathBuf};

const META_WALL: &str = "wall_s";
const META_EVAL_WALL: &str = "eval_wall_s";
const META_DIVERGENCES: &str = "divergences";
const META_STAGE_START: &str = "stage_start_step";
const META_TASK: &str = "task";
/// The policy `checkpoints/best.safetensors` holds (absent before the
/// first evaluation, and in checkpoints from before best policies).
const META_BEST_STEP: &str = "best_step";
const META_BEST_SUCCESS: &str = "best_success";
const META_BEST_MAX: &str = "best_max_success";

/// Which evaluated policy a run hands over: the latest whose top-N success
/// is within one standard error of the best evaluation seen (see
/// [`BestPolicy::consider`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BestPolicy {
    /// Env steps the handed-over policy was trained for.
    pub step: u64,
    /// Its top-N success on the yardstick's episodes.
    pub success: f64,
    /// The best top-N success any evaluation of the run has seen.
    pub max_success: f64,
}

/// The binomial standard error of a success share `p` measured on
/// `episodes` episodes (0 when there are none): how far one evaluation's
/// figure is known.
pub fn binomial_standard_error(p: f64, episodes: usize) -> f64 {
    if episodes == 0 {
        return 0.0;
    }
    (p * (1.0 - p) / episodes as f64).sqrt()
}

impl BestPolicy {
    /// The choice after the policy of `step` scored `success` over
    /// `episodes` top-N episodes, given the choice `best` so far (None
    /// before the first evaluation), and whether that policy is the one
    /// handed over now.
    ///
    /// SB3's EvalCallback keeps the single best evaluation. With ~50-100
    /// episodes an evaluation is known to 3-7 points, so that rule keeps a
    /// lucky early policy over a later one as good; and a later policy has
    /// had more training and a smaller learning rate. Here the later policy
    /// wins while it is within one standard error (binomial, at the best
    /// success seen; at least half an episode) of the best: a collapse late
    /// in training is still not handed over.
    pub fn consider(
        best: Option<BestPolicy>,
        step: u64,
        success: f64,
        episodes: usize,
    ) -> (BestPolicy, bool) {
        let max_success = best.map_or(success, |b| b.max_success.max(success));
        let n = episodes.max(1) as f64;
        let se = binomial_standard_error(max_success, episodes).max(0.5 / n);
        match best {
            Some(b) if success < max_success - se => (BestPolicy { max_success, ..b }, false),
            _ => (
                BestPolicy {
                    step,
                    success,
                    max_success,
                },
                true,
            ),
        }
    }
}

/// A run's bookkeeping at a checkpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct ResumeState {
    /// Env steps trained.
    pub step: u64,
    /// Updates done.
    pub update: u64,
    /// Curriculum stage.
    pub stage: usize,
    /// Segments per actuator of that stage.
    pub segments: usize,
    /// Step at which the stage began.
    pub stage_start_step: u64,
    /// Training wall time so far, resumes included, s.
    pub wall_s: f64,
    /// Wall time of the evaluations so far, s.
    pub eval_wall_s: f64,
    /// Diverged episodes so far.
    pub divergences: u64,
    /// The policy `checkpoints/best.safetensors` holds, if any yet.
    pub best: Option<BestPolicy>,
}

impl ResumeState {
    /// The checkpoint metadata that records this state (`task` names the
    /// run's task for readers of the file).
    pub fn to_meta(&self, task: &str) -> CheckpointMeta {
        let mut meta = CheckpointMeta {
            step: self.step,
            update: self.update,
            stage: self.stage,
            segments: self.segments,
            ..Default::default()
        };
        let extra = &mut meta.extra;
        extra.insert(META_WALL.into(), self.wall_s.to_string());
        extra.insert(META_EVAL_WALL.into(), self.eval_wall_s.to_string());
        extra.insert(META_DIVERGENCES.into(), self.divergences.to_string());
        extra.insert(META_STAGE_START.into(), self.stage_start_step.to_string());
        extra.insert(META_TASK.into(), task.into());
        if let Some(b) = &self.best {
            extra.insert(META_BEST_STEP.into(), b.step.to_string());
            extra.insert(META_BEST_SUCCESS.into(), b.success.to_string());
            extra.insert(META_BEST_MAX.into(), b.max_success.to_string());
        }
        meta
    }

    /// Reads the state back from `meta`; the message names the field that
    /// is missing or malformed.
    pub fn from_meta(meta: &CheckpointMeta) -> std::result::Result<ResumeState, String> {
        fn field<T: std::str::FromStr>(meta: &CheckpointMeta, key: &str) -> Result<T, String> {
            let text = meta
                .extra
                .get(key)
                .ok_or_else(|| format!("extra.{key} is missing"))?;
            text.parse()
                .map_err(|_| format!("extra.{key} = {text:?} is not a valid value"))
        }
        let wall_s: f64 = field(meta, META_WALL)?;
        let eval_wall_s: f64 = field(meta, META_EVAL_WALL)?;
        for (key, x) in [(META_WALL, wall_s), (META_EVAL_WALL, eval_wall_s)] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(format!("extra.{key} = {x} is not a duration"));
            }
        }
        let best = if meta.extra.contains_key(META_BEST_STEP) {
            let b = BestPolicy {
                step: field(meta, META_BEST_STEP)?,
                success: field(meta, META_BEST_SUCCESS)?,
                max_success: field(meta, META_BEST_MAX)?,
            };
            if !(0.0..=1.0).contains(&b.success) || !(0.0..=1.0).contains(&b.max_success) {
                return Err(format!(
                    "extra.{META_BEST_SUCCESS} / {META_BEST_MAX} = {} / {} are not success rates",
                    b.success, b.max_success
                ));
            }
            Some(b)
        } else {
            None
        };
        Ok(ResumeState {
            best,
            step: meta.step,
            update: meta.update,
            stage: meta.stage,
            segments: meta.segments,
            stage_start_step: field(meta, META_STAGE_START)?,
            wall_s,
            eval_wall_s,
            divergences: field(meta, META_DIVERGENCES)?,
        })
    }
}

/// The learner and state of one checkpoint file, or why it is unreadable.
fn load_one(
    path: &Path,
    ppo: &PpoConfig,
    obs_dim: usize,
    act_dim: usize,
) -> std::result::Result<(Learner, ResumeState), PpoError> {
    let (learner, meta) = Learner::load(path, ppo, obs_dim, act_dim)?;
    let state = ResumeState::from_meta(&meta).map_err(|message| PpoError::Checkpoint {
        path: path.to_path_buf(),
        message,
    })?;
    Ok((learner, state))
}

/// The run's newest checkpoint that loads, with its state and path. A
/// damaged newer one (a disk filled up, a copy cut short, a field missing or
/// malformed) is skipped, saying so on stderr, rather than ending the run:
/// the older one is a sound state.
pub fn load_newest_readable(
    run: &RunDir,
    ppo: &PpoConfig,
    obs_dim: usize,
    act_dim: usize,
) -> Result<(Learner, ResumeState, PathBuf)> {
    let mut skipped = 0;
    for path in run.checkpoints()?.into_iter().rev() {
        match load_one(&path, ppo, obs_dim, act_dim) {
            Ok((learner, state)) => {
                if skipped > 0 {
                    eprintln!("resuming from {} instead", path.display());
                }
                return Ok((learner, state, path));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_later_policy_within_one_standard_error_is_handed_over() {
        let (b, taken) = BestPolicy::consider(None, 100, 0.80, 100);
        assert!(taken && b.step == 100);
        // 0.90 is new best; 0.88 is within sqrt(0.09 / 100) = 0.03 of it.
        let (b, _) = BestPolicy::consider(Some(b), 200, 0.90, 100);
        let (b, taken) = BestPolicy::consider(Some(b), 300, 0.88, 100);
        assert!(taken);
        assert_eq!((b.step, b.success, b.max_success), (300, 0.88, 0.90));
        // A collapse is not: the 0.88 policy stays, a new best is noted.
        let (c, taken) = BestPolicy::consider(Some(b), 400, 0.70, 100);
        assert!(!taken);
        assert_eq!(c, b);
        let (d, taken) = BestPolicy::consider(Some(b), 500, 0.97, 100);
        assert!(taken && d.max_success == 0.97);
    }

    #[test]
    fn the_best_policy_is_read_back_from_the_checkpoint() {
        let state = ResumeState {
            step: 10,
            update: 2,
            stage: 0,
            segments: 5,
            stage_start_step: 0,
            wall_s: 1.5,
            eval_wall_s: 0.5,
            divergences: 0,
            best: Some(BestPolicy {
                step: 8,
                success: 0.5,
                max_success: 0.625,
            }),
        };
        assert_eq!(
            ResumeState::from_meta(&state.to_meta("block_push")),
            Ok(state.clone())
        );
        let none = ResumeState {
            best: None,
            ..state
        };
        assert_eq!(
            ResumeState::from_meta(&none.to_meta("block_push")),
            Ok(none.clone())
        );
        // Checkpoints of runs with overlap (gone since issue 29) may say a
        // rollout was in flight: it never was in the file, so they read as
        // any other.
        let mut meta = none.to_meta("block_push");
        meta.extra
            .insert("rollout_in_flight".into(), "discarded".into());
        assert_eq!(ResumeState::from_meta(&meta), Ok(none));
    }
}
