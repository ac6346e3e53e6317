//! What the environment hands the recorder each step: geometry and numbers.

/// The geometry of one simulation step, in world coordinates (metres).
///
/// Kept free of MuJoCo types so recording, reading back and rendering need
/// no simulator.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFrame {
    /// Simulation time within the episode, in seconds (starts near 0 each
    /// episode; the recorder offsets episodes so file time stays monotone).
    pub time_s: f64,
    /// World polyline of the arm centre line: base, every hinge, tip
    /// (4N+2 points for N segments per actuator).
    pub arm_points_m: Vec<[f64; 3]>,
    /// Radius of the arm's capsules.
    pub arm_radius_m: f64,
    /// Tip position (normally the last arm point).
    pub tip_m: [f64; 3],
    /// Target point of the task.
    pub target_m: [f64; 3],
    /// The pushed block (block_push only).
    pub block: Option<BlockPose>,
    /// The fixed obstacle (planar_reach_obstacle only).
    pub obstacle: Option<ObstaclePose>,
    /// Whether the scene has the floor plane z = 0 (block_push only).
    pub floor: bool,
}

/// The static cylinder of reaching around the obstacle, by its axis' two
/// end centres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstaclePose {
    /// Centre of one end face.
    pub from_m: [f64; 3],
    /// Centre of the other end face.
    pub to_m: [f64; 3],
    /// Radius.
    pub radius_m: f64,
}

/// Pose and size of the free cube of the pushing task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockPose {
    /// Centre of the cube.
    pub pos_m: [f64; 3],
    /// Orientation as a unit quaternion (w, x, y, z), MuJoCo's order.
    pub quat_wxyz: [f64; 4],
    /// Edge length.
    pub edge_m: f64,
}

/// The numbers of one step, for plotting next to the 3D view.
#[derive(Debug, Clone, PartialEq)]
pub struct StateRecord {
    /// Task name (`planar_reach`, `block_push`, `planar_reach_obstacle`).
    pub task: String,
    /// Segments per actuator (N).
    pub segments: usize,
    /// Episode index as counted by the caller.
    pub episode: usize,
    /// Step index within the episode.
    pub step: usize,
    /// Named observation fields in layout order; names must be unique.
    pub observation: Vec<(String, Vec<f64>)>,
    /// The policy's action.
    pub action: Vec<f64>,
    /// The command each actuator actually held, in [-1, 1]: the action
    /// clipped, plus the task's action noise (planar_reach_obstacle) and
    /// clipped again, so a noisy run can be told from its policy; equal to
    /// `action` without noise, zeros before an episode's first step.
    pub applied_action: Vec<f64>,
    /// The torques actually applied (after scaling and clipping), N·m.
    pub applied_torque_n_m: Vec<f64>,
    /// Reward of this step.
    pub reward: f64,
    /// Whether the task counts as solved at this step.
    pub success: bool,
}
