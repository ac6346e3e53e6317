//! Tasks: the scene each one simulates, its observation, reward and resets.

mod scene;

pub use scene::{
    push_block, task_scene, SceneParams, PUSH_FRAME, REACH_FRAME, STANDARD_GRAVITY_M_S2,
};

use serde::{Deserialize, Serialize};

/// The tasks the framework trains on, as in SoMoGym.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
#[value(rename_all = "snake_case")]
pub enum TaskKind {
    /// Move the tip to a target in the plane (gravity along the arm).
    PlanarReach,
    /// Push a block on a floor to a target.
    BlockPush,
}

impl TaskKind {
    /// The snake_case name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::PlanarReach => "planar_reach",
            TaskKind::BlockPush => "block_push",
        }
    }

    /// Both tasks.
    pub const ALL: [TaskKind; 2] = [TaskKind::PlanarReach, TaskKind::BlockPush];
}

impl std::fmt::Display for TaskKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
