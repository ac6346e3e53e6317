//! Tasks: one file per task with its objects, observation, reward, success
//! and reset (the scene that holds the objects is `crate::scene`).
//!
//! A task never touches MJCF text or FFI at run time: it reads named things
//! through the safe wrapper and composes them, as dm_control's suite does.

pub mod block_push;
pub mod in_hand;
pub mod in_hand_geometry;
pub mod observation;
pub mod planar_reach;
pub mod planar_reach_obstacle;
pub mod reward;
pub mod target;

pub use block_push::{push_block, PUSH_FRAME};
pub use observation::{ObsField, ObsLayout, BACKBONE_POINTS};
pub use planar_reach::REACH_FRAME;

use crate::arm::PlaneFrame;
use crate::mujoco::{Data, MjError, Model};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The tasks the framework trains on, as in SoMoGym.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskKind {
    /// Move the tip to a target in the plane (gravity along the arm).
    PlanarReach,
    /// Push a block on a floor to a target.
    BlockPush,
    /// Reach around a fixed obstacle to a target beyond it, with a tip
    /// direction asked for.
    PlanarReachObstacle,
    /// Turn a cube on a palm with four soft fingers bending about two axes
    /// (SoMoGym's InHandManipulation, 3D).
    InHandManipulation,
}

impl TaskKind {
    /// The snake_case name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::PlanarReach => "planar_reach",
            TaskKind::BlockPush => "block_push",
            TaskKind::PlanarReachObstacle => "planar_reach_obstacle",
            TaskKind::InHandManipulation => "in_hand_manipulation",
        }
    }

    /// One line about the task (`--help` lists it beside the name).
    pub fn about(self) -> &'static str {
        match self {
            TaskKind::PlanarReach => {
                "Move the tip to a target in the plane (gravity along the arm)"
            }
            TaskKind::BlockPush => "Push a block on a floor to a target",
            TaskKind::PlanarReachObstacle => {
                "Reach around a fixed obstacle to a target beyond it (planar, gravity along the arm)"
            }
            TaskKind::InHandManipulation => {
                "Turn a cube 45 degrees on a palm with four soft fingers (3D, two bending axes each)"
            }
        }
    }

    /// Every task.
    pub const ALL: [TaskKind; 4] = [
        TaskKind::PlanarReach,
        TaskKind::BlockPush,
        TaskKind::PlanarReachObstacle,
        TaskKind::InHandManipulation,
    ];

    /// The tasks whose arm bends in a plane (one arm, a 2D backbone).
    pub const PLANAR: [TaskKind; 3] = [
        TaskKind::PlanarReach,
        TaskKind::BlockPush,
        TaskKind::PlanarReachObstacle,
    ];

    /// The frame the task's (first) arm rests and bends in.
    pub fn frame(self) -> PlaneFrame {
        match self {
            TaskKind::PlanarReach | TaskKind::PlanarReachObstacle => REACH_FRAME,
            TaskKind::BlockPush => PUSH_FRAME,
            TaskKind::InHandManipulation => in_hand_geometry::finger_frame(0),
        }
    }

    /// The frames of every arm of the task's scene and their name prefixes:
    /// one unnamed arm on the planar tasks, the four fingers of the hand.
    pub fn arms(self) -> Vec<(PlaneFrame, String)> {
        match self {
            TaskKind::InHandManipulation => (0..in_hand_geometry::FINGERS)
                .map(|i| {
                    (
                        in_hand_geometry::finger_frame(i),
                        in_hand_geometry::finger_prefix(i),
                    )
                })
                .collect(),
            _ => vec![(self.frame(), String::new())],
        }
    }

    /// Whether the task's arms bend out of a plane (their backbone is
    /// observed in 3D world coordinates).
    pub fn is_3d(self) -> bool {
        self == TaskKind::InHandManipulation
    }

    /// The task's observation layout.
    pub fn layout(self) -> &'static ObsLayout {
        match self {
            TaskKind::PlanarReach => &planar_reach::LAYOUT,
            TaskKind::BlockPush => &block_push::LAYOUT,
            TaskKind::PlanarReachObstacle => &planar_reach_obstacle::LAYOUT,
            TaskKind::InHandManipulation => &in_hand::LAYOUT,
        }
    }

    /// Binds the task to a compiled scene of it.
    pub fn bind(self, model: &Model, block_start_noise_m: f64) -> Result<Box<dyn Task>, MjError> {
        Ok(match self {
            TaskKind::PlanarReach => Box::new(planar_reach::PlanarReach::new(model, self.frame())?),
            TaskKind::BlockPush => Box::new(block_push::BlockPush::new(
                model,
                self.frame(),
                block_start_noise_m,
            )?),
            TaskKind::PlanarReachObstacle => Box::new(
                planar_reach_obstacle::PlanarReachObstacle::new(model, self.frame())?,
            ),
            TaskKind::InHandManipulation => Box::new(in_hand::InHand::new(model)?),
        })
    }
}

impl std::str::FromStr for TaskKind {
    type Err = crate::value_error::UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::value_error::by_name("task", s, &TaskKind::ALL, TaskKind::name)
    }
}

impl std::fmt::Display for TaskKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What the environment computed about the arm this step: in plane terms
/// on the planar tasks, in world coordinates for arms that bend in 3D.
#[derive(Debug, Clone, Copy)]
pub struct ArmState<'a> {
    /// The 20 backbone points (last = tip), m (planar tasks; empty in 3D).
    pub backbone_pos_m: &'a [[f64; 2]],
    /// Their velocities, m/s.
    pub backbone_vel_m_s: &'a [[f64; 2]],
    /// Every arm's backbone points in world coordinates, arm after arm
    /// (the hand: 10 per finger), m (3D tasks; empty on the planar ones).
    pub points_m: &'a [[f64; 3]],
    /// Their velocities, m/s.
    pub points_vel_m_s: &'a [[f64; 3]],
    /// Applied torque per actuator, fraction of the max torque.
    pub applied_torque_frac: &'a [f64],
    /// The tip's direction from +along: the sum of the hinge angles, rad
    /// (positive toward +lateral, as every hinge turns).
    pub tip_angle_rad: f64,
}

impl ArmState<'_> {
    /// The tip: the last backbone point.
    pub fn tip(&self) -> [f64; 2] {
        self.backbone_pos_m[self.backbone_pos_m.len() - 1]
    }
}

/// What an episode aims at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// Target, plane coordinates, m.
    pub target_plane_m: [f64; 2],
    /// The tip angle asked for (reaching around the obstacle: SoMoGym's
    /// convention, see `planar_reach_obstacle`), rad; None when the task
    /// asks for no direction.
    pub target_tip_angle_rad: Option<f64>,
    /// How far the held object has turned (the hand's cube; zero elsewhere).
    pub turn: Turn,
}

/// An object's turn about the vertical, counted across the +-pi seam step
/// by step ([`Task::track`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Turn {
    /// Its yaw at the last step, rad.
    pub yaw_last_rad: f64,
    /// Its turn since the episode's start, unwrapped, rad.
    pub yaw_unwrapped_rad: f64,
}

/// Reward and status of one action step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// SoMoGym's reward.
    pub reward: f64,
    /// The distance the success rule looks at (tip or block to target), cm.
    pub distance_cm: f64,
    /// Whether the success rule holds now.
    pub success: bool,
    /// The episode must end (block out of bounds).
    pub terminated: bool,
}

/// A task bound to one compiled scene; shared read-only by all envs.
pub trait Task: Send + Sync {
    /// Which task.
    fn kind(&self) -> TaskKind;
    /// Observation layout.
    fn layout(&self) -> &'static ObsLayout;
    /// Samples the episode's goal and start, writing them into `data`.
    fn start_episode(&self, data: &mut Data, rng: &mut ChaCha8Rng) -> Goal;
    /// Follows the episode after each action step, before `observe`: what
    /// the task accumulates from step to step (the hand's unwrapped yaw).
    fn track(&self, _data: &Data, _goal: &mut Goal) {}
    /// Writes the observation (`layout().dim()` entries).
    fn observe(&self, arm: &ArmState, data: &Data, goal: &Goal, out: &mut [f32]);
    /// Reward, distance, success and termination.
    fn evaluate(&self, arm: &ArmState, data: &Data, goal: &Goal) -> Evaluation;
}
