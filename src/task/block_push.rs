//! Planar block pushing (SoMoGym's PlanarBlockPushEnv): push a 1 cm cube
//! on the floor to a fixed target.

use super::observation::{ObsField, ObsLayout, APPLIED_TORQUE, BACKBONE_POS, BACKBONE_VEL};
use super::planar_reach::{dist, ObsWriter};
use super::reward::{is_success, push_reward};
use super::{ArmState, Evaluation, Goal, Task, TaskKind};
use crate::arm::PlaneFrame;
use crate::mujoco::{Data, MjError, Model};
use nalgebra as na;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// SoMoGym's block start, plane coordinates, m.
pub const BLOCK_START_M: [f64; 2] = [0.03, 0.065];
/// SoMoGym's target, plane coordinates, m.
pub const TARGET_M: [f64; 2] = [0.05, 0.01];
/// The episode ends when the block leaves this radius around the base, m.
pub const BOUNDARY_RADIUS_M: f64 = 0.16;

/// Pushing: the arm lies 0.5 cm above the floor along world +y and bends in
/// the horizontal plane (plane coordinates are world x, y).
pub const PUSH_FRAME: PlaneFrame = PlaneFrame {
    origin_m: [0.0, 0.0, 0.005],
    lateral: [1.0, 0.0, 0.0],
    along: [0.0, 1.0, 0.0],
};

/// A free cube resting on the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSpec {
    /// Edge length, m.
    pub edge_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Sliding friction coefficient with the floor and the arm.
    pub friction: f64,
    /// Start position in plane coordinates, m.
    pub start_plane_m: [f64; 2],
}

/// The block of the pushing task: a 1 cm cube with friction 2 on the floor.
pub fn push_block(start_plane_m: [f64; 2]) -> BlockSpec {
    BlockSpec {
        edge_m: 0.01,
        mass_kg: 0.001,
        friction: 2.0,
        start_plane_m,
    }
}

/// The pushing observation (96 entries; SoMoGym's 95 with the block's
/// orientation as cos, sin instead of an angle).
pub static LAYOUT: ObsLayout = ObsLayout {
    fields: &[
        ObsField {
            name: "block_pos_m",
            len: 2,
            doc: "block centre, plane (lateral, along), m",
        },
        ObsField {
            name: "block_yaw_cos_sin",
            len: 2,
            doc: "cos and sin of the block's rotation about the floor normal",
        },
        ObsField {
            name: "block_to_target_m",
            len: 2,
            doc: "target minus block, m",
        },
        ObsField {
            name: "target_pos_m",
            len: 2,
            doc: "target, plane coordinates, m",
        },
        ObsField {
            name: "block_vel_m_s",
            len: 2,
            doc: "block velocity in the plane, m/s",
        },
        BACKBONE_POS,
        BACKBONE_VEL,
        ObsField {
            name: "tip_to_block_m",
            len: 2,
            doc: "block minus tip (the last backbone point), m",
        },
        APPLIED_TORQUE,
    ],
};

/// Pushing bound to a model.
#[derive(Debug, Clone)]
pub struct BlockPush {
    frame: PlaneFrame,
    target_mocap: usize,
    block_qpos: usize,
    block_dof: usize,
    start_noise_m: f64,
}

/// The block's pose and velocity in plane terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockState {
    /// Centre, plane coordinates, m.
    pub pos_m: [f64; 2],
    /// Rotation about the floor normal, rad.
    pub yaw_rad: f64,
    /// Velocity in the plane, m/s.
    pub vel_m_s: [f64; 2],
}

impl BlockPush {
    /// Finds the block's free joint and the mocap target in `model`.
    pub fn new(model: &Model, frame: PlaneFrame, start_noise_m: f64) -> Result<BlockPush, MjError> {
        let body = model.body("target")?;
        let target_mocap = model.body_mocapid(body).ok_or_else(|| MjError::NotFound {
            kind: "mocap body",
            name: "target".into(),
        })?;
        let joint = model.joint("block")?;
        Ok(BlockPush {
            frame,
            target_mocap,
            block_qpos: model.jnt_qposadr(joint),
            block_dof: model.jnt_dofadr(joint),
            start_noise_m,
        })
    }

    /// Reads the block's state from the simulation.
    pub fn block_state(&self, data: &Data) -> BlockState {
        let q = &data.qpos()[self.block_qpos..self.block_qpos + 7];
        let v = &data.qvel()[self.block_dof..self.block_dof + 3];
        BlockState {
            pos_m: self.frame.to_plane([q[0], q[1], q[2]]),
            yaw_rad: yaw_rad([q[3], q[4], q[5], q[6]]),
            vel_m_s: self.frame.vector_to_plane([v[0], v[1], v[2]]),
        }
    }
}

/// Rotation about world z (roll-pitch-yaw's yaw) of a MuJoCo `(w, x, y, z)`
/// quaternion, which MuJoCo keeps normalized.
fn yaw_rad(q_wxyz: [f64; 4]) -> f64 {
    let [w, x, y, z] = q_wxyz;
    na::UnitQuaternion::new_unchecked(na::Quaternion::new(w, x, y, z))
        .euler_angles()
        .2
}

impl Task for BlockPush {
    fn kind(&self) -> TaskKind {
        TaskKind::BlockPush
    }

    fn layout(&self) -> &'static ObsLayout {
        &LAYOUT
    }

    fn start_episode(&self, data: &mut Data, rng: &mut ChaCha8Rng) -> Goal {
        let mut start = BLOCK_START_M;
        if self.start_noise_m > 0.0 {
            for c in &mut start {
                *c += rng.gen_range(-self.start_noise_m..=self.start_noise_m);
            }
        }
        let w = self.frame.to_world(start);
        let q = &mut data.qpos_mut()[self.block_qpos..self.block_qpos + 2];
        q.copy_from_slice(&w[..2]);
        let t = self.frame.to_world(TARGET_M);
        data.mocap_pos_mut()[3 * self.target_mocap..3 * self.target_mocap + 3].copy_from_slice(&t);
        Goal {
            target_plane_m: TARGET_M,
            target_tip_angle_rad: None,
            turn: Default::default(),
        }
    }

    fn observe(&self, arm: &ArmState, data: &Data, goal: &Goal, out: &mut [f32]) {
        let b = self.block_state(data);
        let tip = arm.tip();
        let target = goal.target_plane_m;
        let mut o = ObsWriter::new(out);
        o.put2(b.pos_m);
        o.put2([b.yaw_rad.cos(), b.yaw_rad.sin()]);
        o.put2([target[0] - b.pos_m[0], target[1] - b.pos_m[1]]);
        o.put2(target);
        o.put2(b.vel_m_s);
        o.put_points(arm.backbone_pos_m);
        o.put_points(arm.backbone_vel_m_s);
        o.put2([b.pos_m[0] - tip[0], b.pos_m[1] - tip[1]]);
        o.put(arm.applied_torque_frac);
        o.done();
    }

    fn evaluate(&self, arm: &ArmState, data: &Data, goal: &Goal) -> Evaluation {
        let b = self.block_state(data);
        let d_cm = 100.0 * dist(b.pos_m, goal.target_plane_m);
        let m_cm = 100.0 * dist(arm.tip(), b.pos_m);
        Evaluation {
            reward: push_reward(m_cm, d_cm),
            distance_cm: d_cm,
            success: is_success(d_cm),
            terminated: dist(b.pos_m, [0.0, 0.0]) > BOUNDARY_RADIUS_M,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_is_the_rotation_about_the_floor_normal() {
        for yaw in [0.0, 0.3, -1.2, 3.0, -3.1] {
            let q = [(yaw / 2.0f64).cos(), 0.0, 0.0, (yaw / 2.0f64).sin()];
            assert!((yaw_rad(q) - yaw).abs() < 1e-12, "{yaw}");
        }
        // A tipped block: the same as the ZYX-Euler formula used before
        // (away from pitch +-90 degrees, where yaw is not defined).
        for q in [
            [0.9f64, 0.1, -0.2, 0.37],
            [0.5, 0.5, 0.5, 0.5],
            [0.1, 0.6, 0.3, -0.7],
        ] {
            let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            let [w, x, y, z] = q.map(|c| c / n);
            let want = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
            assert!((yaw_rad([w, x, y, z]) - want).abs() < 1e-12, "{q:?}");
        }
    }
}
