//! The scene of a task at N: the arm, the task's objects and the physics
//! options, as a [`SceneSpec`] and as the MJCF text MuJoCo compiles. Below
//! `env` (which compiles it) and `commands` (which writes it to files).
//!
//! A task adds its objects here in [`task_scene`]: one match arm per task,
//! with the objects' sizes and places taken from the task's own module.

mod hand;
mod mjcf;
mod physics;

pub use hand::{skin_rows, write_hand_scene, HandScene};
pub use mjcf::write_scene;
pub use physics::PhysicsOptions;

use crate::arm::{ArmError, ArmSpec, ContactSkin, PlaneFrame};
use crate::config::Config;
use crate::task::block_push::{self, BlockSpec};
use crate::task::planar_reach_obstacle::{self, ObstacleSpec};
use crate::task::{planar_reach, TaskKind};
use crate::xml::num;

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.81;

/// The segment counts whose scenes are committed under `mjcf/`.
pub const COMMITTED_SEGMENTS: [usize; 8] = [1, 2, 4, 5, 8, 10, 15, 20];

/// What a task adds to the world besides the arm, written in order before
/// the arm's chain.
#[derive(Debug, Clone, PartialEq)]
pub enum SceneObject {
    /// A floor plane at world z = 0 (geom `floor`) with this sliding friction.
    Floor {
        /// Sliding friction coefficient.
        friction: f64,
    },
    /// A mocap body and site `target`, movable per episode through the data.
    Target {
        /// Where it starts, plane coordinates, m.
        plane_m: [f64; 2],
    },
    /// A free cube resting on the floor (body, joint and geom `block`).
    Block(BlockSpec),
    /// A static cylinder across the plane (geom `obstacle` of the world).
    Obstacle(ObstacleSpec),
}

impl SceneObject {
    /// The sliding friction of the arm's contact with it, when the arm
    /// touches it.
    pub fn arm_friction(&self) -> Option<f64> {
        match self {
            SceneObject::Block(b) => Some(b.friction),
            SceneObject::Obstacle(o) => Some(o.friction),
            SceneObject::Floor { .. } | SceneObject::Target { .. } => None,
        }
    }
}

/// Everything needed to write one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSpec {
    /// Model name (e.g. `planar_reach_n05`).
    pub name: String,
    /// One-line description for the header comment.
    pub description: String,
    /// The arm.
    pub arm: ArmSpec,
    /// Segments per actuator, N.
    pub segments: usize,
    /// Where the arm sits and bends.
    pub frame: PlaneFrame,
    /// Gravity vector, m/s^2.
    pub gravity_m_s2: [f64; 3],
    /// Solver settings.
    pub physics: PhysicsOptions,
    /// The task's objects, in the order they are written.
    pub objects: Vec<SceneObject>,
    /// How the arm touches them: a contact skin (when
    /// `contact.skin_spheres` is above 0), or None for the segment capsules
    /// (or when there is nothing to touch).
    pub skin: Option<ContactSkin>,
}

/// The in-hand scene of `config` (its `arm` is the finger) at `segments`
/// per finger.
pub fn hand_scene(config: &Config, segments: usize) -> Result<HandScene, ArmError> {
    config.arm.discretize(segments)?;
    let g = STANDARD_GRAVITY_M_S2 * config.env.gravity_factor;
    let cube = crate::task::in_hand_geometry::CUBE;
    Ok(HandScene {
        name: format!("{}_n{segments:02}", config.task.name()),
        finger: config.arm.clone(),
        segments,
        gravity_m_s2: [0.0, 0.0, -g],
        physics: PhysicsOptions::of(config, segments),
        skin: ContactSkin {
            spheres: config.contact.skin_spheres,
            timeconst_s: config.contact.timeconst_s,
            impedance: config.contact.impedance,
            friction: crate::task::in_hand_geometry::pybullet_friction(
                crate::task::in_hand_geometry::FINGER_FRICTION,
                cube.friction,
            ),
        },
        palm: crate::task::in_hand_geometry::PALM,
        cube,
    })
}

/// The scene of `config`'s task at `segments` per actuator (a planar task;
/// the hand's is [`hand_scene`]).
pub fn task_scene(config: &Config, segments: usize) -> Result<SceneSpec, ArmError> {
    config.arm.discretize(segments)?;
    let task = config.task;
    let g = STANDARD_GRAVITY_M_S2 * config.env.gravity_factor;
    let physics = PhysicsOptions::of(config, segments);
    let name = format!("{}_n{segments:02}", task.name());
    let (description, physics, objects) = match task {
        TaskKind::PlanarReach => (
            format!(
                "planar reaching; arm hangs along -z, gravity {} m/s^2 along it, mocap target",
                num(g)
            ),
            PhysicsOptions {
                disable_contacts: true,
                ..physics
            },
            vec![SceneObject::Target {
                plane_m: planar_reach::TARGET_AT_BUILD_M,
            }],
        ),
        TaskKind::BlockPush => {
            let block = block_push::push_block(block_push::BLOCK_START_M);
            (
                "planar block pushing; arm horizontal 0.5 cm above the floor, free 1 cm cube, mocap target".into(),
                physics,
                vec![
                    SceneObject::Floor {
                        friction: block.friction,
                    },
                    SceneObject::Target {
                        plane_m: block_push::TARGET_M,
                    },
                    SceneObject::Block(block),
                ],
            )
        }
        TaskKind::InHandManipulation => {
            return Err(ArmError::OutOfRange(crate::value_error::OutOfRange::new(
                "task",
                segments as f64,
                "a planar task (the hand's scene is scene::hand_scene)",
            )))
        }
        TaskKind::PlanarReachObstacle => (
            format!(
                "planar reaching around an obstacle; arm hangs along -z, gravity {} m/s^2 along it, static cylinder beside it, mocap target",
                num(g)
            ),
            physics,
            vec![
                SceneObject::Target {
                    plane_m: planar_reach::TARGET_AT_BUILD_M,
                },
                SceneObject::Obstacle(planar_reach_obstacle::somogym_obstacle()),
            ],
        ),
    };
    // The arm touches the block or the obstacle (with its friction);
    // nothing else.
    let touched_friction = objects.iter().find_map(SceneObject::arm_friction);
    let skin = touched_friction
        .filter(|_| config.contact.skin_spheres > 0)
        .map(|friction| ContactSkin {
            spheres: config.contact.skin_spheres,
            timeconst_s: config.contact.timeconst_s,
            impedance: config.contact.impedance,
            friction,
        });
    Ok(SceneSpec {
        name,
        description,
        arm: config.arm.clone(),
        segments,
        frame: task.frame(),
        gravity_m_s2: [0.0, 0.0, -g],
        physics,
        objects,
        skin,
    })
}

/// The MJCF text of a task at N under `config`.
pub fn scene_xml(config: &Config, segments: usize) -> crate::error::Result<String> {
    Ok(match config.task {
        TaskKind::InHandManipulation => write_hand_scene(&hand_scene(config, segments)?)?,
        _ => write_scene(&task_scene(config, segments)?)?,
    })
}

/// The MJCF of the contact islands `config`'s scene at `segments` solves
/// alone (`physics.resting_island`), or None where the task has none.
pub fn island_xmls(config: &Config, segments: usize) -> crate::error::Result<Option<Vec<String>>> {
    Ok(match config.task {
        TaskKind::InHandManipulation => {
            Some(hand::write_hand_islands(&hand_scene(config, segments)?)?)
        }
        TaskKind::BlockPush => {
            mjcf::write_block_island(&task_scene(config, segments)?)?.map(|xml| vec![xml])
        }
        _ => None,
    })
}

/// The file name of a task's scene at N: `planar_reach_n05.xml`.
pub fn scene_file_name(task: TaskKind, segments: usize) -> String {
    format!("{}_n{segments:02}.xml", task.name())
}
