//! The scene each task simulates: the arm plus the task's extras.

use super::TaskKind;
use crate::arm::{ArmError, ArmSpec, BlockSpec, PhysicsOptions, PlaneFrame, SceneSpec};

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.81;

/// Reaching: the arm hangs along world -z, bending in the world y-z plane;
/// gravity points along its rest direction.
pub const REACH_FRAME: PlaneFrame = PlaneFrame {
    origin_m: [0.0, 0.0, 0.0],
    lateral: [0.0, 1.0, 0.0],
    along: [0.0, 0.0, -1.0],
};

/// Pushing: the arm lies 0.5 cm above the floor along world +y and bends in
/// the horizontal plane (plane coordinates are world x, y).
pub const PUSH_FRAME: PlaneFrame = PlaneFrame {
    origin_m: [0.0, 0.0, 0.005],
    lateral: [1.0, 0.0, 0.0],
    along: [0.0, 1.0, 0.0],
};

/// The block of the pushing task: a 1 cm cube with friction 2 on the floor.
pub fn push_block(start_plane_m: [f64; 2]) -> BlockSpec {
    BlockSpec {
        edge_m: 0.01,
        mass_kg: 0.001,
        friction: 2.0,
        start_plane_m,
    }
}

/// Physics settings and gravity scaling the scene needs from the config.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneParams {
    /// The arm.
    pub arm: ArmSpec,
    /// Solver and integrator.
    pub physics: PhysicsOptions,
    /// Fraction of standard gravity (SoMoGym reaching: 0.25).
    pub gravity_factor: f64,
}

/// Builds the scene of `task` at `segments` per actuator.
pub fn task_scene(task: TaskKind, segments: usize, p: &SceneParams) -> Result<SceneSpec, ArmError> {
    p.arm.discretize(segments)?;
    let g = STANDARD_GRAVITY_M_S2 * p.gravity_factor;
    let name = format!("{}_n{segments:02}", task.name());
    Ok(match task {
        TaskKind::PlanarReach => SceneSpec {
            name,
            description: format!(
                "planar reaching; arm hangs along -z, gravity {} m/s^2 along it, mocap target",
                crate::arm::xml_num(g)
            ),
            arm: p.arm.clone(),
            segments,
            frame: REACH_FRAME,
            gravity_m_s2: [0.0, 0.0, -g],
            physics: PhysicsOptions {
                disable_contacts: true,
                ..p.physics.clone()
            },
            floor: false,
            block: None,
            target_plane_m: Some([0.0, 0.07]),
        },
        TaskKind::BlockPush => SceneSpec {
            name,
            description: "planar block pushing; arm horizontal 0.5 cm above the floor, free 1 cm cube, mocap target".into(),
            arm: p.arm.clone(),
            segments,
            frame: PUSH_FRAME,
            gravity_m_s2: [0.0, 0.0, -g],
            physics: p.physics.clone(),
            floor: true,
            block: Some(push_block([0.03, 0.065])),
            target_plane_m: Some([0.05, 0.01]),
        },
    })
}
