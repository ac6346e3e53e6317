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
    /// The hand of in_hand_manipulation: fingers, bases, palm and cube.
    /// When set, the single-arm fields above describe nothing: the hand has
    /// no one arm and no target point, so `arm_points_m` is empty and
    /// `tip_m`, `target_m` are zeros (the recorder writes none of them).
    pub hand: Option<HandFrame>,
}

/// The hand's geometry in one step, world coordinates (m), read from
/// MuJoCo's body and geom poses.
#[derive(Debug, Clone, PartialEq)]
pub struct HandFrame {
    /// The fingers, 0..3 (`f0_`..`f3_`).
    pub fingers: Vec<FingerPose>,
    /// Width of the finger's stadium section (across the bend hinges), m.
    pub finger_width_m: f64,
    /// Thickness of the section (in the bending plane; twice the radius of
    /// its rounded sides), m.
    pub finger_thickness_m: f64,
    /// The fixed base box under each finger, in finger order.
    pub bases: Vec<BoxPose>,
    /// The palm cylinder.
    pub palm: CylinderPose,
    /// The cube.
    pub cube: BlockPose,
}

/// One finger: its rigid pieces between segment boundaries, and its
/// fingertip sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerPose {
    /// Pieces base to tip (N + 1 of them at N segments: half a segment at
    /// each end, the hinges at segment midpoints). A piece's `to_m` meets the
    /// next one's `from_m` only at rest: the hinges turn about lines off the
    /// centre line (the neutral axis), so a bent finger's centre line opens
    /// or overlaps by micrometres at each hinge, as the simulated one does.
    pub pieces: Vec<FingerPiece>,
    /// Centre of the fingertip sphere.
    pub fingertip_m: [f64; 3],
    /// Radius of the fingertip sphere.
    pub fingertip_radius_m: f64,
}

impl FingerPose {
    /// The centre line: every piece's start (its body's origin), then the
    /// last one's end (the finger's tip).
    pub fn centre_line_m(&self) -> Vec<[f64; 3]> {
        let mut line: Vec<[f64; 3]> = self.pieces.iter().map(|p| p.from_m).collect();
        line.extend(self.pieces.last().map(|p| p.to_m));
        line
    }
}

/// One rigid piece of a finger, on its centre line: its body's origin and
/// orientation, its rest length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerPiece {
    /// Start of the piece's centre line (the base end).
    pub from_m: [f64; 3],
    /// End of the piece's centre line.
    pub to_m: [f64; 3],
    /// Orientation of the section (w, x, y, z): local x across the width
    /// (the bend hinge axis), local z along the piece, from `from_m` to `to_m`.
    pub quat_wxyz: [f64; 4],
}

/// A box by centre, orientation and half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxPose {
    /// Centre.
    pub pos_m: [f64; 3],
    /// Orientation (w, x, y, z).
    pub quat_wxyz: [f64; 4],
    /// Half extents along the box's own axes.
    pub half_m: [f64; 3],
}

/// A cylinder by centre, orientation (local z its axis) and size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderPose {
    /// Centre.
    pub pos_m: [f64; 3],
    /// Orientation (w, x, y, z).
    pub quat_wxyz: [f64; 4],
    /// Radius.
    pub radius_m: f64,
    /// Half its height.
    pub half_height_m: f64,
}

/// The hand's numbers of one step on `/state` (in_hand_manipulation only).
#[derive(Debug, Clone, PartialEq)]
pub struct HandState {
    /// Cube centre, world, m (MuJoCo's body pose).
    pub cube_pos_m: [f64; 3],
    /// Cube orientation (w, x, y, z).
    pub cube_quat_wxyz: [f64; 4],
    /// The cube's turn about world z since the episode's start, unwrapped,
    /// rad (what the reward and success read).
    pub cube_yaw_unwrapped_rad: f64,
    /// Each finger's observed centre-line points (10 at arc fractions
    /// 1/10..1), world, m.
    pub finger_points_m: Vec<Vec<[f64; 3]>>,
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
    /// Task name (`planar_reach`, `block_push`, `planar_reach_obstacle`,
    /// `in_hand_manipulation`).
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
    /// The hand's cube pose and finger points (in_hand_manipulation only).
    pub hand: Option<HandState>,
}
