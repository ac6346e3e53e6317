//! In-hand manipulation (SoMoGym's InHandManipulation with its
//! `benchmark_run_config.yaml`): four fingers turn a cube about the vertical
//! on a palm. What differs from SoMoGym, and why:
//! - SoMoGym's step reads the cube's unwrapped yaw (observation and reward)
//!   and its done check from the state *before* the step's physics (it
//!   updates them after computing both): here every term follows the state
//!   the step ends in.
//! - Success is the unwrapped yaw >= 45 degrees with the cube's centre above
//!   the palm's top face; SoMoGym's `check_success` tests the wrapped Euler
//!   yaw (so 200 degrees fails there) and z > 0 (11 cm below the palm's top).
//! - Lengths are metres, not SoMo's units (x20); the reward's position term
//!   is SoMoGym's -10 per unit, i.e. -200 per metre.

use super::in_hand_geometry::{CUBE, FINGERS, PALM, SOMO_SCALE};
use super::observation::{ObsField, ObsLayout};
use super::planar_reach::ObsWriter;
use super::{ArmState, Evaluation, Goal, Task, TaskKind};
use crate::mujoco::{Data, MjError, Model};
use rand_chacha::ChaCha8Rng;

/// Backbone points observed per finger, at arc fractions 1/10..1 (SoMoGym's
/// `positions: 10`, `velocities: 10`; the last is the finger's end).
pub const FINGER_POINTS: usize = 10;

/// SoMoGym's reward weight on the unwrapped yaw, per radian.
pub const YAW_REWARD_PER_RAD: f64 = 100.0;
/// SoMoGym's reward weight on the cube's L1 displacement from its start,
/// per SoMo length unit (5 cm).
pub const POSITION_REWARD_PER_UNIT: f64 = -10.0;
/// SoMoGym's `failure_penalty`, subtracted on the step that ends an episode
/// by the cube leaving its bounds.
pub const FAILURE_PENALTY: f64 = 100.0;
/// The episode ends when the cube is this far from its start, m (5 units).
pub const BOUNDARY_M: f64 = 5.0 / SOMO_SCALE;
/// The yaw that counts as success, degrees.
pub const SUCCESS_YAW_DEG: f64 = 45.0;

/// The in-hand observation (258 entries, SoMoGym's benchmark flags in its
/// order, lengths in metres).
pub static LAYOUT: ObsLayout = ObsLayout {
    fields: &[
        ObsField {
            name: "cube_pos_m",
            len: 3,
            doc: "cube centre, world, m",
        },
        ObsField {
            name: "cube_euler_rad",
            len: 3,
            doc: "cube orientation as PyBullet's Euler angles (roll, pitch, yaw), rad",
        },
        ObsField {
            name: "cube_vel_m_s",
            len: 3,
            doc: "cube centre's linear velocity, world, m/s",
        },
        ObsField {
            name: "finger_pos_m",
            len: 3 * FINGER_POINTS * FINGERS,
            doc: "10 centre-line points per finger at arc fractions 1/10..1 (last = the finger's end), fingers 0..3, world, m",
        },
        ObsField {
            name: "finger_vel_m_s",
            len: 3 * FINGER_POINTS * FINGERS,
            doc: "velocities of the same 40 points, world, m/s",
        },
        ObsField {
            name: "applied_torque_frac",
            len: 2 * FINGERS,
            doc: "torque each motor applies now (after the ramp; per finger bend, side), fraction of max torque",
        },
        ObsField {
            name: "cube_yaw_unwrapped_rad",
            len: 1,
            doc: "the cube's turn about world z since the episode's start, unwrapped, rad",
        },
    ],
};

/// The yaw PyBullet's `getEulerFromQuaternion` reports for a MuJoCo
/// quaternion (w, x, y, z), and its roll and pitch: (roll, pitch, yaw), rad.
pub fn pybullet_euler_rad(q: [f64; 4]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
    let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    [roll, pitch, yaw]
}

/// `last` advanced by the wrapped change to `now` (both in (-pi, pi]): the
/// turn counted across the +-pi seam, as SoMoGym's unwrapping does.
pub fn unwrap_step_rad(last: f64, now: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let delta = now - last;
    if delta > PI {
        delta - TAU
    } else if delta < -PI {
        delta + TAU
    } else {
        delta
    }
}

/// SoMoGym's reward for a cube turned `yaw_unwrapped_rad` and displaced
/// `offset_m` from its start (plus the failure penalty when `failed`).
pub fn in_hand_reward(yaw_unwrapped_rad: f64, offset_m: [f64; 3], failed: bool) -> f64 {
    let l1_units: f64 = offset_m.iter().map(|d| d.abs() * SOMO_SCALE).sum();
    let mut reward = YAW_REWARD_PER_RAD * yaw_unwrapped_rad + POSITION_REWARD_PER_UNIT * l1_units;
    if failed {
        reward -= FAILURE_PENALTY;
    }
    reward
}

/// In-hand manipulation bound to a model.
#[derive(Debug, Clone)]
pub struct InHand {
    cube_qpos: usize,
    cube_dof: usize,
}

impl InHand {
    /// Finds the cube in `model`.
    pub fn new(model: &Model) -> Result<InHand, MjError> {
        let joint = model.joint("cube")?;
        Ok(InHand {
            cube_qpos: model.jnt_qposadr(joint),
            cube_dof: model.jnt_dofadr(joint),
        })
    }

    fn cube_pos(&self, data: &Data) -> [f64; 3] {
        let q = data.qpos();
        [
            q[self.cube_qpos],
            q[self.cube_qpos + 1],
            q[self.cube_qpos + 2],
        ]
    }

    fn cube_quat(&self, data: &Data) -> [f64; 4] {
        let q = &data.qpos()[self.cube_qpos + 3..self.cube_qpos + 7];
        [q[0], q[1], q[2], q[3]]
    }
}

/// SoMoGym's start: the cube's nominal resting place, which its position
/// term measures from.
pub const CUBE_START_M: [f64; 3] = [0.0, 0.0, CUBE.start_z_m];

impl Task for InHand {
    fn kind(&self) -> TaskKind {
        TaskKind::InHandManipulation
    }

    fn layout(&self) -> &'static ObsLayout {
        &LAYOUT
    }

    fn start_episode(&self, data: &mut Data, _rng: &mut ChaCha8Rng) -> Goal {
        let yaw = pybullet_euler_rad(self.cube_quat(data))[2];
        Goal {
            target_plane_m: [0.0, 0.0],
            target_tip_angle_rad: None,
            turn: super::Turn {
                yaw_last_rad: yaw,
                yaw_unwrapped_rad: 0.0,
            },
        }
    }

    fn track(&self, data: &Data, goal: &mut Goal) {
        let yaw = pybullet_euler_rad(self.cube_quat(data))[2];
        goal.turn.yaw_unwrapped_rad += unwrap_step_rad(goal.turn.yaw_last_rad, yaw);
        goal.turn.yaw_last_rad = yaw;
    }

    fn observe(&self, arm: &ArmState, data: &Data, goal: &Goal, out: &mut [f32]) {
        let mut o = ObsWriter::new(out);
        o.put(&self.cube_pos(data));
        o.put(&pybullet_euler_rad(self.cube_quat(data)));
        o.put(&data.qvel()[self.cube_dof..self.cube_dof + 3]);
        for p in arm.points_m {
            o.put(p);
        }
        for v in arm.points_vel_m_s {
            o.put(v);
        }
        o.put(arm.applied_torque_frac);
        o.put(&[goal.turn.yaw_unwrapped_rad]);
        o.done();
    }

    fn evaluate(&self, _arm: &ArmState, data: &Data, goal: &Goal) -> Evaluation {
        let pos = self.cube_pos(data);
        let offset: [f64; 3] = std::array::from_fn(|i| pos[i] - CUBE_START_M[i]);
        let distance_m = offset.iter().map(|d| d * d).sum::<f64>().sqrt();
        let terminated = distance_m >= BOUNDARY_M;
        let yaw = goal.turn.yaw_unwrapped_rad;
        Evaluation {
            reward: in_hand_reward(yaw, offset, terminated),
            distance_cm: 100.0 * distance_m,
            success: yaw.to_degrees() >= SUCCESS_YAW_DEG && pos[2] > PALM.top_z_m(),
            terminated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_yaw_unwraps_across_the_seam_both_ways() {
        let (a, b) = (179f64.to_radians(), -179f64.to_radians());
        assert!((unwrap_step_rad(a, b) - 2f64.to_radians()).abs() < 1e-12);
        assert!((unwrap_step_rad(b, a) + 2f64.to_radians()).abs() < 1e-12);
        assert!((unwrap_step_rad(0.1, 0.3) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn euler_angles_follow_pybullet_for_a_pure_yaw_and_roll() {
        let half = 0.3f64;
        let yaw_only = [half.cos(), 0.0, 0.0, half.sin()];
        let e = pybullet_euler_rad(yaw_only);
        assert!(e[0].abs() < 1e-12 && e[1].abs() < 1e-12 && (e[2] - 0.6).abs() < 1e-12);
        let roll_only = [half.cos(), half.sin(), 0.0, 0.0];
        let e = pybullet_euler_rad(roll_only);
        assert!((e[0] - 0.6).abs() < 1e-12 && e[2].abs() < 1e-12);
    }

    #[test]
    fn the_reward_is_somogyms_in_its_units() {
        // A turn of 0.5 rad, 1 cm off in x and 0.5 cm in z: 50 - 10 x 0.3
        // units; out of bounds costs 100 more.
        let r = in_hand_reward(0.5, [0.01, 0.0, -0.005], false);
        assert!((r - (50.0 - 3.0)).abs() < 1e-9, "{r}");
        let r = in_hand_reward(0.0, [0.0; 3], true);
        assert!((r + 100.0).abs() < 1e-12);
    }
}
