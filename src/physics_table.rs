//! The measured physics step per task and N behind `physics_dt_s: auto`.
//! Its own module, below the config that resolves it; the measurement that
//! produced it (`fidelity --sweep`) lives above, in `fidelity`.

use crate::mujoco::Integrator;
use crate::task::TaskKind;
use serde::Serialize;

/// The physics step and integrator a scene at some N actually uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResolvedPhysics {
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
}

/// The measured default physics per task and N (`fidelity --sweep`, the
/// fastest faithful setting that also survived 1000 random episodes), for
/// the task's default spring-midpoint correction (0.3 on the planar tasks,
/// 0.2 on the hand).
///
/// Table entries are N = 1, 2, 5, 10, 15, 20 (23 is the largest N MuJoCo
/// 2.2 parses). Between entries the entry of the next larger N is used: the
/// arm's errors barely depend on N (its slow modes, which carry the error,
/// converge in N), and the larger N is the stiffer scene, so its step is safe
/// for the smaller one.
pub fn default_physics(task: TaskKind, segments: usize) -> ResolvedPhysics {
    let table: &[(usize, f64)] = match task {
        TaskKind::PlanarReach => &REACH_TABLE,
        TaskKind::BlockPush => &PUSH_TABLE,
        TaskKind::PlanarReachObstacle => &OBSTACLE_TABLE,
        TaskKind::InHandManipulation => &IN_HAND_TABLE,
    };
    let dt = table
        .iter()
        .find(|(n, _)| *n >= segments)
        .or(table.last())
        .map_or(0.001, |(_, dt)| *dt);
    ResolvedPhysics {
        physics_dt_s: dt,
        integrator: Integrator::Euler,
    }
}

/// The spring-midpoint corrections (`physics.spring_midpoint`) the task's
/// table was measured for: the default first. The hand's 10/3 ms was
/// certified at 0.3 (on seeds 0-2; its runs before issue 33's last stop
/// carry it) and at 0.2, the default since (also on seeds 100-102).
pub fn spring_midpoints_measured(task: TaskKind) -> &'static [f64] {
    match task {
        TaskKind::InHandManipulation => &[0.2, 0.3],
        TaskKind::PlanarReach | TaskKind::BlockPush | TaskKind::PlanarReachObstacle => &[0.3],
    }
}

/// Whether the table's steps were measured for this way of meeting the
/// contacts: the damping folded into the contact solve or not
/// (`physics.fold_damping`), and a skin no stiffer than `impedance`
/// (`contact.impedance`, dmin and dmax). Pushing's 10/3 ms was measured
/// both ways: folded with the skin up to [0.95, 0.99] (block 0.19-0.28 mm
/// RMS / 0.31-0.54 max at N = 2-20), and in mj_step's order up to
/// [0.9, 0.95] (0.14-0.16 / 0.26-0.31; stiffer fails there: 1.5-1.8 mm).
/// Reaching has no contacts, so either is the same step; the obstacle's
/// step was measured folded (`folded_default`).
pub fn contact_scheme_measured(
    task: TaskKind,
    fold_damping: bool,
    impedance: [f64; 2],
    folded_default: bool,
) -> bool {
    let within = |limit: [f64; 2]| impedance[0] <= limit[0] && impedance[1] <= limit[1];
    match task {
        TaskKind::PlanarReach => true,
        TaskKind::BlockPush => {
            if fold_damping {
                within([0.95, 0.99])
            } else {
                within([0.9, 0.95])
            }
        }
        TaskKind::PlanarReachObstacle | TaskKind::InHandManipulation => {
            fold_damping == folded_default
        }
    }
}

/// Reaching: (N, step in s), Euler everywhere. Worst-seed backbone error
/// at 5 ms (RMS / max, mm): N=2 0.065 / 0.311, N=5 0.066 / 0.313, N=10
/// 0.066 / 0.313, N=15 0.066 / 0.313, N=20 0.066 / 0.313; 10 ms fails
/// (0.60 mm max) at every N.
const REACH_TABLE: [(usize, f64); 6] = [
    (1, 0.005),
    (2, 0.005),
    (5, 0.005),
    (10, 0.005),
    (15, 0.005),
    (20, 0.005),
];
/// Pushing: (N, step in s), Euler everywhere: 10/3 ms (three steps per
/// action), with the damping folded into the contact solve and the skin at
/// [0.95, 0.99] (the defaults). Worst-seed errors (backbone RMS / max,
/// block RMS / max, mm; seeds 1, 2, 6, `fidelity --task block_push`):
/// N=1 0.070 / 0.300, 0.236 / 0.447; N=2 0.071 / 0.311, 0.304 / 0.564;
/// N=5 0.071 / 0.314, 0.295 / 0.554; N=10 0.072 / 0.314, 0.279 / 0.536;
/// N=15 0.072 / 0.314, 0.275 / 0.520; N=20 0.072 / 0.315, 0.270 / 0.517.
/// In mj_step's order with the [0.9, 0.95] skin (the table before): N=10
/// 0.072 / 0.314, 0.177 / 0.336; N=20 0.072 / 0.315, 0.370 / 1.066. 5 ms
/// passes on seeds 0-2 (backbone max 0.463 mm) but not on seeds 20-22
/// (0.519 mm at N=10): too close to the 0.5 mm tolerance to be a default.
const PUSH_TABLE: [(usize, f64); 6] = [
    (1, PUSH_DT_S),
    (2, PUSH_DT_S),
    (5, PUSH_DT_S),
    (10, PUSH_DT_S),
    (15, PUSH_DT_S),
    (20, PUSH_DT_S),
];
/// Three physics steps per 10 ms action.
const PUSH_DT_S: f64 = 0.01 / 3.0;
/// Reaching around the obstacle: (N, step in s), Euler everywhere, the
/// damping folded into the contact solve. The judge classifies each
/// episode's outcome against the obstacle (free, near side, round its far
/// side, under it; `fidelity::outcome`) and holds the bounds on the
/// episodes whose outcome agrees with the 0.1 ms reference's (14 episodes:
/// 12 random, none skipped, and the two sweeps into the obstacle). 10/3 ms
/// passes from N=4 on (backbone RMS / max 0.044 / 0.21-0.25 mm, no outcome
/// differing, floor 0 %) but not at N=1 and 2 (max 0.528 / 0.523 mm), where
/// 2.5 ms does (0.071 / 0.399 and 0.039 / 0.199 mm; 2 ms 0.055 / 0.311 and
/// 0.056 / 0.344). 5 ms passes the judge from N=3 on too (0.066 / 0.31-0.40
/// mm; issue 35) and is 1.3-2x faster, but the written scene under plain
/// mj_step (what a user loading the file runs) then diverges in 5-15 % of
/// 3 s runs of random unramped torques at N >= 4, against 0 % at N <= 5 at
/// 10/3 ms: not adopted (EXPERIMENTS.md). `fidelity --task
/// planar_reach_obstacle --segments N [--dt S]`.
const OBSTACLE_TABLE: [(usize, f64); 6] = [
    (1, 0.0025),
    (2, 0.0025),
    (5, PUSH_DT_S),
    (10, PUSH_DT_S),
    (15, PUSH_DT_S),
    (20, PUSH_DT_S),
];
/// In-hand manipulation: (N, step in s), Euler everywhere, the damping
/// folded into the contact solve, the spring-midpoint correction 0.2:
/// 10/3 ms, three steps per action (SoMoGym steps PyBullet at 0.4 ms, 25
/// per action). The fingers are judged on the random episodes until the
/// cube first moves (12-46 steps), the contact by the cube's centre and
/// yaw under the two scripted grasps (closing; closing and twisting, which
/// turns the cube ~75 degrees). Worst over them on seeds 0-2 (fingers RMS
/// / max mm, cube RMS / max mm, yaw RMS / max deg): N=1 0.063 / 0.317,
/// 0.405 / 0.475, 0.270 / 0.572; N=2 0.073 / 0.284, 0.017 / 0.043, 0.151 /
/// 0.255; N=5 0.074 / 0.275, 0.036 / 0.140, 0.115 / 0.184; N=10 0.080 /
/// 0.274, 0.038 / 0.149, 0.093 / 0.184; N=20 0.075 / 0.274, 0.038 / 0.148,
/// 0.092 / 0.184. The fingers' max on other seed sets: 20-22 at most
/// 0.268, 100-102 (42-46 free steps, the longest) 0.440, 200-202 to
/// 400-402 at most 0.278 mm, at every N. The planar tasks' correction 0.3
/// left seeds 100-102 at 0.53 mm (N=10); 0.15-0.25 at 5 ms leave them
/// at 0.60-0.72 mm at N >= 2, so 5 ms fails at every correction tried (the error
/// grows with an episode's free time). `fidelity --task
/// in_hand_manipulation --segments N --dt S [--seed K]`.
const IN_HAND_TABLE: [(usize, f64); 6] = [
    (1, PUSH_DT_S),
    (2, PUSH_DT_S),
    (5, PUSH_DT_S),
    (10, PUSH_DT_S),
    (15, PUSH_DT_S),
    (20, PUSH_DT_S),
];
