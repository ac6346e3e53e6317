//! The episodes the step judge steps: seeded random actions and the
//! scripted pushes, run from the settled state, and what a run recorded
//! (backbone, block, tilt, the obstacle outcome), with the distance between
//! two such paths.

use super::outcome::{Outcome, Tracker};
use super::TOUCH_M;
use crate::env::{Env, EnvModel};
use crate::error::Result;
use crate::task::planar_reach_obstacle::OBSTACLE_CENTRE_M;
use crate::task::TaskKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// The random, rate-limited test episode: a new uniform command every
/// 0.1 s, applied through the task's torque ramp.
pub(super) fn random_actions(seed: u64, steps: usize) -> Vec<[f32; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut current = [0.0f32; 4];
    (0..steps)
        .map(|k| {
            if k % 10 == 0 {
                current = std::array::from_fn(|_| rng.gen_range(-1.0..=1.0));
            }
            current
        })
        .collect()
}

/// The scripted pushes toward +lateral, the side the block (or the
/// obstacle) lies on: the
/// whole arm sweeping into it (contact with a curved arm) and the base
/// actuator alone (contact with a straight arm).
pub(super) const PUSHES: [[f32; 4]; 2] = [[1.0, 1.0, 0.6, 0.2], [1.0, 0.0, 0.0, 0.0]];

/// What one episode recorded.
pub(super) struct Path {
    pub(super) backbone: Vec<[f64; 2]>,
    pub(super) block: Vec<[f64; 2]>,
    pub(super) tilt_rad: Vec<f64>,
    /// Around the obstacle: the episode's outcome.
    pub(super) outcome: Option<Outcome>,
    pub(super) diverged: bool,
}

impl Path {
    pub(super) fn block_moved(&self) -> bool {
        self.block.first().is_some_and(|b0| {
            self.block
                .iter()
                .any(|b| (b[0] - b0[0]).hypot(b[1] - b0[1]) > TOUCH_M)
        })
    }
}

/// Runs `actions` from the settled state. With `stop_on_touch`, stops as
/// soon as the block has moved (the episode will be skipped anyway).
pub(super) fn run_path<A: AsRef<[f32]>>(
    model: &Arc<EnvModel>,
    actions: &[A],
    stop_on_touch: bool,
) -> Result<Path> {
    let mut env = Env::new(model.clone(), 0, 0)?;
    let mut obs = vec![0.0f32; model.obs_dim()];
    env.reset(&mut obs)?;
    let mut tracker = match model.task_kind() {
        TaskKind::PlanarReachObstacle => Some(Tracker::new(
            model.model.geom("obstacle")?,
            OBSTACLE_CENTRE_M,
        )),
        _ => None,
    };
    let block_range = model.task.layout().range("block_pos_m");
    let block_qpos = match block_range {
        Some(_) => Some(model.model.jnt_qposadr(model.model.joint("block")?)),
        None => None,
    };
    let mut path = Path {
        backbone: Vec::with_capacity(actions.len() * 20),
        block: Vec::new(),
        tilt_rad: Vec::new(),
        outcome: None,
        diverged: false,
    };
    let start = block_range
        .as_ref()
        .map(|r| [f64::from(obs[r.start]), f64::from(obs[r.start + 1])]);
    for a in actions {
        let info = env.step_held_watched(a.as_ref(), &mut obs, |d| {
            if let Some(t) = tracker.as_mut() {
                t.watch(d);
            }
        });
        if info.done() {
            env.reset(&mut obs)?;
        }
        path.diverged |= info.diverged;
        path.backbone.extend_from_slice(env.backbone_pos_m());
        if let Some(t) = tracker.as_mut() {
            t.end_step(env.backbone_pos_m());
        }
        if let (Some(r), Some(q)) = (&block_range, block_qpos) {
            let b = [f64::from(obs[r.start]), f64::from(obs[r.start + 1])];
            path.block.push(b);
            let quat = &env.data().qpos()[q + 3..q + 7];
            // Angle between the block's z axis and the world's.
            let cos = 1.0 - 2.0 * (quat[1] * quat[1] + quat[2] * quat[2]);
            path.tilt_rad.push(cos.clamp(-1.0, 1.0).acos());
            if stop_on_touch && start.is_some_and(|s| (b[0] - s[0]).hypot(b[1] - s[1]) > TOUCH_M) {
                break;
            }
        }
    }
    path.diverged |= env.divergences() > 0;
    path.outcome = tracker.map(|t| t.outcome().clone());
    Ok(path)
}

/// RMS and max distance between two point sequences, mm.
pub(super) fn errors_mm(a: &[[f64; 2]], b: &[[f64; 2]]) -> (f64, f64) {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]) * 1e3)
        .collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    (rms, d.iter().cloned().fold(0.0, f64::max))
}
