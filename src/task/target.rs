//! What both reaching tasks share: the mocap target placed per episode, and
//! the reaching observation's common fields (target, backbone, tip to
//! target, torques), written once.

use super::planar_reach::ObsWriter;
use super::{ArmState, Goal};
use crate::arm::PlaneFrame;
use crate::mujoco::{Data, MjError, Model};

/// The scene's mocap body `target`, found once.
#[derive(Debug, Clone, Copy)]
pub struct TargetMocap {
    frame: PlaneFrame,
    mocap: usize,
}

impl TargetMocap {
    /// Finds the mocap body `target` in `model`; its plane is `frame`.
    pub fn find(model: &Model, frame: PlaneFrame) -> Result<TargetMocap, MjError> {
        let body = model.body("target")?;
        let mocap = model.body_mocapid(body).ok_or_else(|| MjError::NotFound {
            kind: "mocap body",
            name: "target".into(),
        })?;
        Ok(TargetMocap { frame, mocap })
    }

    /// Moves the target to `target_plane_m` (plane coordinates, m).
    pub fn place(&self, data: &mut Data, target_plane_m: [f64; 2]) {
        let w = self.frame.to_world(target_plane_m);
        data.mocap_pos_mut()[3 * self.mocap..3 * self.mocap + 3].copy_from_slice(&w);
    }
}

/// Writes the reaching fields in their order: target, backbone positions
/// and velocities, tip to target, applied torques.
pub(crate) fn put_reach_fields(o: &mut ObsWriter, arm: &ArmState, goal: &Goal) {
    let tip = arm.tip();
    o.put2(goal.target_plane_m);
    o.put_points(arm.backbone_pos_m);
    o.put_points(arm.backbone_vel_m_s);
    o.put2([
        goal.target_plane_m[0] - tip[0],
        goal.target_plane_m[1] - tip[1],
    ]);
    o.put(arm.applied_torque_frac);
}
