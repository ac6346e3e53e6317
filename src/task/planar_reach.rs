//! Planar reaching (SoMoGym's PlanarReachingEnv): bring the tip to a target
//! resampled every episode.

use super::observation::{ObsField, ObsLayout, APPLIED_TORQUE, BACKBONE_POS, BACKBONE_VEL};
use super::reward::{is_success, reach_reward};
use super::target::{put_reach_fields, TargetMocap};
use super::{ArmState, Evaluation, Goal, Task, TaskKind};
use crate::arm::PlaneFrame;
use crate::mujoco::{Data, MjError, Model};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Reaching: the arm hangs along world -z, bending in the world y-z plane;
/// gravity points along its rest direction.
pub const REACH_FRAME: PlaneFrame = PlaneFrame {
    origin_m: [0.0, 0.0, 0.0],
    lateral: [0.0, 1.0, 0.0],
    along: [0.0, 0.0, -1.0],
};

/// Where the scene puts the target before an episode samples one, plane
/// coordinates, m.
pub const TARGET_AT_BUILD_M: [f64; 2] = [0.0, 0.07];

/// The target's position, shared by both reaching tasks.
pub const TARGET_POS: ObsField = ObsField {
    name: "target_pos_m",
    len: 2,
    doc: "target, plane (lateral, along), m",
};
/// The tip-to-target vector, shared by both reaching tasks.
pub const TIP_TO_TARGET: ObsField = ObsField {
    name: "tip_to_target_m",
    len: 2,
    doc: "target minus tip (the last backbone point), m",
};

/// The reaching observation (88 entries).
pub static LAYOUT: ObsLayout = ObsLayout {
    fields: &[
        TARGET_POS,
        BACKBONE_POS,
        BACKBONE_VEL,
        TIP_TO_TARGET,
        APPLIED_TORQUE,
    ],
};

/// SoMoGym's target region (cm, plane coordinates lateral y, along z): inside
/// the ellipse y^2/7^2 + z^2/10^2 <= 1, outside y^2/3^2 + z^2/6^2 <= 1, z > 1.
pub fn in_target_region(y_cm: f64, z_cm: f64) -> bool {
    let outer = (y_cm / 7.0).powi(2) + (z_cm / 10.0).powi(2) <= 1.0;
    let inner = (y_cm / 3.0).powi(2) + (z_cm / 6.0).powi(2) <= 1.0;
    outer && !inner && z_cm > 1.0
}

/// Draws a target uniformly in SoMoGym's region (rejection sampling), m.
pub fn sample_target(rng: &mut ChaCha8Rng) -> [f64; 2] {
    loop {
        let y = rng.gen_range(-7.0..=7.0);
        let z = rng.gen_range(1.0..=10.0);
        if in_target_region(y, z) {
            return [y * 0.01, z * 0.01];
        }
    }
}

/// Reaching bound to a model.
#[derive(Debug, Clone)]
pub struct PlanarReach {
    target: TargetMocap,
}

impl PlanarReach {
    /// Finds the mocap target in `model`.
    pub fn new(model: &Model, frame: PlaneFrame) -> Result<PlanarReach, MjError> {
        Ok(PlanarReach {
            target: TargetMocap::find(model, frame)?,
        })
    }
}

impl Task for PlanarReach {
    fn kind(&self) -> TaskKind {
        TaskKind::PlanarReach
    }

    fn layout(&self) -> &'static ObsLayout {
        &LAYOUT
    }

    fn start_episode(&self, data: &mut Data, rng: &mut ChaCha8Rng) -> Goal {
        let target = sample_target(rng);
        self.target.place(data, target);
        Goal {
            target_plane_m: target,
            target_tip_angle_rad: None,
            turn: Default::default(),
        }
    }

    fn observe(&self, arm: &ArmState, _data: &Data, goal: &Goal, out: &mut [f32]) {
        let mut o = ObsWriter::new(out);
        put_reach_fields(&mut o, arm, goal);
        o.done();
    }

    fn evaluate(&self, arm: &ArmState, _data: &Data, goal: &Goal) -> Evaluation {
        let d_cm = 100.0 * dist(arm.tip(), goal.target_plane_m);
        Evaluation {
            reward: reach_reward(d_cm),
            distance_cm: d_cm,
            success: is_success(d_cm),
            terminated: false,
        }
    }
}

/// Euclidean distance of two plane points.
pub(crate) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Fills an observation slice field by field, checking the total length.
pub(crate) struct ObsWriter<'a> {
    out: &'a mut [f32],
    at: usize,
}

impl<'a> ObsWriter<'a> {
    pub(crate) fn new(out: &'a mut [f32]) -> Self {
        ObsWriter { out, at: 0 }
    }
    pub(crate) fn put2(&mut self, v: [f64; 2]) {
        self.out[self.at] = v[0] as f32;
        self.out[self.at + 1] = v[1] as f32;
        self.at += 2;
    }
    pub(crate) fn put(&mut self, v: &[f64]) {
        for (o, x) in self.out[self.at..self.at + v.len()].iter_mut().zip(v) {
            *o = *x as f32;
        }
        self.at += v.len();
    }
    pub(crate) fn put_points(&mut self, pts: &[[f64; 2]]) {
        for p in pts {
            self.put2(*p);
        }
    }
    pub(crate) fn done(self) {
        debug_assert_eq!(
            self.at,
            self.out.len(),
            "observation layout and writer disagree"
        );
    }
}
