//! The episodes the step judge steps: seeded random actions and the
//! scripted pushes, run from the settled state, and what a run recorded
//! (backbone, block, tilt, the obstacle outcome), with the distance between
//! two such paths.

use super::outcome::{CubeFate, Outcome, Tracker};
use super::TOUCH_M;
use crate::env::{Env, EnvModel};
use crate::error::Result;
use crate::task::in_hand_geometry::PALM;
use crate::task::planar_reach_obstacle::OBSTACLE_CENTRE_M;
use crate::task::TaskKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// The random, rate-limited test episode: a new uniform command every
/// 0.1 s, applied through the task's torque ramp (`act_dim` per step; the
/// planar tasks' 4 draw as they always did).
pub(super) fn random_actions(seed: u64, steps: usize, act_dim: usize) -> Vec<Vec<f32>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut current = vec![0.0f32; act_dim];
    (0..steps)
        .map(|k| {
            if k % 10 == 0 {
                current
                    .iter_mut()
                    .for_each(|c| *c = rng.gen_range(-1.0..=1.0));
            }
            current.clone()
        })
        .collect()
}

/// The scripted pushes toward +lateral, the side the block (or the
/// obstacle) lies on: the
/// whole arm sweeping into it (contact with a curved arm) and the base
/// actuator alone (contact with a straight arm).
pub(super) const PUSHES: [[f32; 4]; 2] = [[1.0, 1.0, 0.6, 0.2], [1.0, 0.0, 0.0, 0.0]];

/// The hand's scripted grasps (per finger bend, side): all four fingers
/// closing on the cube, and closing while every side axis pushes the same
/// way round, which turns it.
pub(super) const GRASPS: [[f32; 8]; 2] = [
    [-0.6, 0.0, -0.6, 0.0, -0.6, 0.0, -0.6, 0.0],
    [-0.6, 0.8, -0.6, 0.8, -0.6, 0.8, -0.6, 0.8],
];

/// The scripted contact episodes of a task, one action held throughout:
/// the pushes (pushing, the obstacle) or the grasps (the hand).
pub(super) fn scripted(task: TaskKind) -> Vec<Vec<f32>> {
    match task {
        TaskKind::InHandManipulation => GRASPS.iter().map(|g| g.to_vec()).collect(),
        _ => PUSHES.iter().map(|p| p.to_vec()).collect(),
    }
}

/// What one episode recorded.
pub(super) struct Path {
    /// Every backbone point after every action step, m (planar points at
    /// z = 0 of their plane; the hand's 40 in world coordinates).
    pub(super) backbone: Vec<[f64; 3]>,
    /// The block's (plane, z = 0) or the cube's (world) centre, m.
    pub(super) block: Vec<[f64; 3]>,
    /// The block's tilt from upright (pushing), rad.
    pub(super) tilt_rad: Vec<f64>,
    /// The cube's unwrapped yaw (the hand), rad.
    pub(super) yaw_rad: Vec<f64>,
    /// Around the obstacle: the episode's outcome; on the hand, the
    /// cube's fate.
    pub(super) outcome: Option<Outcome>,
    pub(super) diverged: bool,
}

impl Path {
    /// The first action step after which the block (or cube) has moved
    /// from its start: where the arm touched it.
    pub(super) fn first_touch_step(&self) -> Option<usize> {
        let b0 = self.block.first()?;
        self.block.iter().position(|b| distance_m(b, b0) > TOUCH_M)
    }

    pub(super) fn block_moved(&self) -> bool {
        self.block
            .first()
            .is_some_and(|b0| self.block.iter().any(|b| distance_m(b, b0) > TOUCH_M))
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
    let layout = model.task.layout();
    let (block_range, block_joint) = match layout.range("block_pos_m") {
        Some(r) => (Some(r), Some("block")),
        None => (
            layout.range("cube_pos_m"),
            layout.range("cube_pos_m").map(|_| "cube"),
        ),
    };
    let yaw_range = layout.range("cube_yaw_unwrapped_rad");
    let block_qpos = match block_joint {
        Some(name) => Some(model.model.jnt_qposadr(model.model.joint(name)?)),
        None => None,
    };
    // A plane point lifted into 3D (its z stays 0), or a world point.
    let point = |obs: &[f32], r: &std::ops::Range<usize>| -> [f64; 3] {
        let z = if r.len() == 3 {
            f64::from(obs[r.start + 2])
        } else {
            0.0
        };
        [f64::from(obs[r.start]), f64::from(obs[r.start + 1]), z]
    };
    let mut path = Path {
        backbone: Vec::with_capacity(actions.len() * 20),
        block: Vec::new(),
        tilt_rad: Vec::new(),
        yaw_rad: Vec::new(),
        outcome: None,
        diverged: false,
    };
    let start = block_range.as_ref().map(|r| point(&obs, r));
    let mut terminated = false;
    for a in actions {
        let info = env.step_held_watched(a.as_ref(), &mut obs, |d| {
            if let Some(t) = tracker.as_mut() {
                t.watch(d);
            }
        });
        terminated |= info.terminated;
        if info.done() {
            env.reset(&mut obs)?;
        }
        path.diverged |= info.diverged;
        path.backbone
            .extend(env.backbone_pos_m().iter().map(|p| [p[0], p[1], 0.0]));
        path.backbone.extend_from_slice(env.points_m());
        if let Some(t) = tracker.as_mut() {
            t.end_step(env.backbone_pos_m());
        }
        if let Some(r) = &yaw_range {
            path.yaw_rad.push(f64::from(obs[r.start]));
        }
        if let (Some(r), Some(q)) = (&block_range, block_qpos) {
            let b = point(&obs, r);
            path.block.push(b);
            let quat = &env.data().qpos()[q + 3..q + 7];
            // Angle between the block's z axis and the world's.
            let cos = 1.0 - 2.0 * (quat[1] * quat[1] + quat[2] * quat[2]);
            path.tilt_rad.push(cos.clamp(-1.0, 1.0).acos());
            if stop_on_touch && start.is_some_and(|s| distance_m(&b, &s) > TOUCH_M) {
                break;
            }
        }
    }
    path.diverged |= env.divergences() > 0;
    path.outcome = tracker.map(|t| t.outcome().clone());
    if let (TaskKind::InHandManipulation, Some(start)) = (model.task_kind(), start) {
        let fate = if terminated {
            CubeFate::Off
        } else {
            let yaw = path.yaw_rad.last().copied().unwrap_or(0.0);
            CubeFate::of_path(start, &path.block, yaw, PALM.top_z_m())
        };
        path.outcome = Some(Outcome::Cube(fate));
    }
    Ok(path)
}

/// Distance of two points, m.
fn distance_m<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// RMS and max distance between two point sequences, mm.
pub(super) fn errors_mm<const D: usize>(a: &[[f64; D]], b: &[[f64; D]]) -> (f64, f64) {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(p, q)| distance_m(p, q) * 1e3)
        .collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    (rms, d.iter().cloned().fold(0.0, f64::max))
}
