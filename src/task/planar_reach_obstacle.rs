//! Planar reaching around an obstacle (SoMoGym's `PlanarReachingObstacle-v0`,
//! which is its PlanarReaching with `with_obstacle`): the reaching arm, a
//! fixed cylinder beside it that the arm must bend around, targets on the
//! obstacle's far side, and a target tip direction in the observation and
//! the reward.
//!
//! SoMoGym's benchmark config sets no `obstacle_start_func`, so its obstacle
//! sits at the same place in every episode; the unused
//! `obstacle_start_func_0` (lateral 1.3-1.5 cm, along 5-8 cm) is not
//! offered: its placements below 1.5 cm overlap the straight rest arm, so
//! each would need its own settled start.

use super::observation::{ObsField, ObsLayout, APPLIED_TORQUE, BACKBONE_POS, BACKBONE_VEL};
use super::planar_reach::{dist, ObsWriter, TARGET_POS, TIP_TO_TARGET};
use super::reward::{is_success, reach_obstacle_reward};
use super::target::{put_reach_fields, TargetMocap};
use super::{ArmState, Evaluation, Goal, Task, TaskKind};
use crate::arm::PlaneFrame;
use crate::mujoco::{Data, MjError, Model};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// The obstacle's centre, plane coordinates (lateral, along), m: SoMoGym's
/// `obstacle_pos` (y, z) = (1.5, 6.0) cm, mapped as reaching maps its
/// targets. 1.5 cm to the side of the rest arm, so the disk (radius 1 cm)
/// touches the straight arm (radius 0.5 cm).
pub const OBSTACLE_CENTRE_M: [f64; 2] = [0.015, 0.06];

/// SoMoGym's target rectangle, lateral (y), m: U[2.75, 4) cm.
pub const TARGET_LATERAL_M: [f64; 2] = [0.0275, 0.04];
/// SoMoGym's target rectangle, along (z), m: U[5, 8) cm.
pub const TARGET_ALONG_M: [f64; 2] = [0.05, 0.08];

/// A static cylinder whose axis is the plane's normal: a disk in the plane
/// that only the arm touches.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSpec {
    /// Centre, plane coordinates, m.
    pub centre_plane_m: [f64; 2],
    /// Radius (of the disk in the plane), m.
    pub radius_m: f64,
    /// Half its length along the plane normal, m.
    pub half_length_m: f64,
    /// Sliding friction of the arm's contact with it.
    pub friction: f64,
}

/// SoMoGym's `obstacle.urdf` at scale 1: a cylinder of radius 1 cm and
/// length 3 cm across the plane. Friction 0.25: PyBullet gives the arm and
/// the obstacle its URDF default 0.5 each and multiplies them (MuJoCo takes
/// the larger of the two, so the contact is given 0.25 outright).
pub fn somogym_obstacle() -> ObstacleSpec {
    ObstacleSpec {
        centre_plane_m: OBSTACLE_CENTRE_M,
        radius_m: 0.01,
        half_length_m: 0.015,
        friction: 0.25,
    }
}

/// The tip-direction field, SoMoGym's `tip_orientation_error`.
pub const TIP_ORIENTATION_ERROR: ObsField = ObsField {
    name: "tip_orientation_error_rad",
    len: 1,
    doc: "target tip angle minus the tip's, wrapped to [-pi, pi), rad; angles about the plane normal from +along, positive toward -lateral as SoMoGym's (the tip's is minus the sum of the hinge angles)",
};

/// The observation (89 entries): reaching's 88 and the tip orientation
/// error.
pub static LAYOUT: ObsLayout = ObsLayout {
    fields: &[
        TARGET_POS,
        BACKBONE_POS,
        BACKBONE_VEL,
        TIP_TO_TARGET,
        APPLIED_TORQUE,
        TIP_ORIENTATION_ERROR,
    ],
};

/// Draws SoMoGym's `target_start_random_pos_and_orX`: a target uniform in
/// the rectangle lateral [2.75, 4) x along [5, 8) cm (m), and a target tip
/// angle uniform in [-pi, pi) rad, independent of it, in that order.
pub fn sample_target(rng: &mut ChaCha8Rng) -> ([f64; 2], f64) {
    let y = rng.gen_range(TARGET_LATERAL_M[0]..TARGET_LATERAL_M[1]);
    let z = rng.gen_range(TARGET_ALONG_M[0]..TARGET_ALONG_M[1]);
    let angle = rng.gen_range(-PI..PI);
    ([y, z], angle)
}

/// An angle wrapped to [-pi, pi), rad. SoMoGym wraps the difference of two
/// angles in (-pi, pi] by one turn; for those this is the same but at the
/// two ends.
pub fn wrap_angle_rad(angle_rad: f64) -> f64 {
    (angle_rad + PI).rem_euclid(2.0 * PI) - PI
}

/// The tip's angle in SoMoGym's convention from the sum of our hinge
/// angles: SoMoGym turns its links about +x, which tilts a positive angle
/// toward -lateral, where our hinges turn a positive angle toward +lateral
/// (`arm::PlaneFrame`), so the same bend has the opposite sign.
pub fn somogym_tip_angle_rad(hinge_angle_sum_rad: f64) -> f64 {
    -hinge_angle_sum_rad
}

/// SoMoGym's tip orientation error: the target angle minus the tip's,
/// wrapped, rad.
pub fn orientation_error_rad(target_angle_rad: f64, hinge_angle_sum_rad: f64) -> f64 {
    // SoMoGym's tip angle comes wrapped from a quaternion; wrapping only
    // the difference is the same modulo a turn.
    wrap_angle_rad(target_angle_rad - somogym_tip_angle_rad(hinge_angle_sum_rad))
}

/// Reaching around the obstacle bound to a model.
#[derive(Debug, Clone)]
pub struct PlanarReachObstacle {
    target: TargetMocap,
}

impl PlanarReachObstacle {
    /// Finds the mocap target and checks the obstacle is in `model`.
    pub fn new(model: &Model, frame: PlaneFrame) -> Result<PlanarReachObstacle, MjError> {
        model.geom("obstacle")?;
        Ok(PlanarReachObstacle {
            target: TargetMocap::find(model, frame)?,
        })
    }

    fn error_rad(arm: &ArmState, goal: &Goal) -> f64 {
        orientation_error_rad(goal.target_tip_angle_rad.unwrap_or(0.0), arm.tip_angle_rad)
    }
}

impl Task for PlanarReachObstacle {
    fn kind(&self) -> TaskKind {
        TaskKind::PlanarReachObstacle
    }

    fn layout(&self) -> &'static ObsLayout {
        &LAYOUT
    }

    fn start_episode(&self, data: &mut Data, rng: &mut ChaCha8Rng) -> Goal {
        let (target, angle) = sample_target(rng);
        self.target.place(data, target);
        Goal {
            target_plane_m: target,
            target_tip_angle_rad: Some(angle),
            turn: Default::default(),
        }
    }

    fn observe(&self, arm: &ArmState, _data: &Data, goal: &Goal, out: &mut [f32]) {
        let mut o = ObsWriter::new(out);
        put_reach_fields(&mut o, arm, goal);
        o.put(&[Self::error_rad(arm, goal)]);
        o.done();
    }

    fn evaluate(&self, arm: &ArmState, _data: &Data, goal: &Goal) -> Evaluation {
        let d_cm = 100.0 * dist(arm.tip(), goal.target_plane_m);
        Evaluation {
            reward: reach_obstacle_reward(d_cm, Self::error_rad(arm, goal)),
            distance_cm: d_cm,
            success: is_success(d_cm),
            terminated: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_keeps_angles_in_one_turn_as_somogym_does() {
        // SoMoGym's branches on a difference in (-2 pi, 2 pi).
        let somogym = |e: f64| {
            if -PI < e && e < PI {
                e
            } else if e > PI {
                -(2.0 * PI - e)
            } else {
                2.0 * PI + e
            }
        };
        for e in [-6.0, -3.5, -1.0, 0.0, 0.3, 3.0, 3.2, 6.2] {
            assert!((wrap_angle_rad(e) - somogym(e)).abs() < 1e-12, "{e}");
        }
        assert_eq!(wrap_angle_rad(PI), -PI);
        assert!((wrap_angle_rad(7.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-9);
    }
}
