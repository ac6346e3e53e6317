//! Synthetic rollouts for the recording tests: a bending arm, no MuJoCo.
#![allow(dead_code)]

use complexity_curriculum::record::{
    BlockPose, McapRecorder, ObstaclePose, RecordSummary, SceneFrame, StateRecord,
};
use std::path::Path;

/// Control step of the synthetic episodes, s.
pub const DT_S: f64 = 0.02;
/// Arm length, m (4 actuators of 10 cm).
pub const ARM_LENGTH_M: f64 = 0.4;
/// Arm radius, m.
pub const ARM_RADIUS_M: f64 = 0.005;

/// A planar polyline of 4N+2 points bending with time: in the task's plane
/// (reach: y-z hanging along -z; push: x-y along +y at z = 0.005).
pub fn arm_points(task: &str, n: usize, t: f64, episode: usize) -> Vec<[f64; 3]> {
    let count = 4 * n + 2;
    let seg = ARM_LENGTH_M / (count - 1) as f64;
    let bend = (0.8 + 0.3 * episode as f64) * (2.0 * t).sin() / (count - 1) as f64;
    let (mut u, mut v) = (0.0f64, 0.0f64);
    let mut angle = 0.0f64;
    let mut pts = Vec::with_capacity(count);
    for _ in 0..count {
        pts.push(match task {
            "block_push" => [u, v, 0.005],
            _ => [0.0, u, -v],
        });
        angle += bend;
        u += seg * angle.sin();
        v += seg * angle.cos();
    }
    pts
}

/// Frame of step `step` of `episode`.
pub fn frame(task: &str, n: usize, episode: usize, step: usize) -> SceneFrame {
    let t = step as f64 * DT_S;
    let arm_points_m = arm_points(task, n, 5.0 * t, episode);
    let tip_m = *arm_points_m.last().unwrap_or(&[0.0; 3]);
    let push = task == "block_push";
    let block = push.then(|| {
        let yaw = 0.3 + 0.5 * t;
        BlockPose {
            pos_m: [0.05 + 0.1 * t, 0.42, 0.005],
            quat_wxyz: [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()],
            edge_m: 0.01,
        }
    });
    SceneFrame {
        time_s: t,
        arm_points_m,
        arm_radius_m: ARM_RADIUS_M,
        tip_m,
        target_m: if push {
            [0.1, 0.45, 0.0]
        } else {
            [0.0, 0.15, -0.3]
        },
        block,
        obstacle: (task == "planar_reach_obstacle").then_some(ObstaclePose {
            from_m: [-0.015, 0.015, -0.06],
            to_m: [0.015, 0.015, -0.06],
            radius_m: 0.01,
        }),
        floor: push,
        hand: None,
    }
}

/// State of step `step` of `episode`.
pub fn state(task: &str, n: usize, episode: usize, step: usize) -> StateRecord {
    let f = frame(task, n, episode, step);
    let action: Vec<f64> = (0..4).map(|k| (0.1 * (step + k) as f64).sin()).collect();
    StateRecord {
        task: task.to_string(),
        segments: n,
        episode,
        step,
        observation: vec![
            ("tip_m".to_string(), f.tip_m.to_vec()),
            ("target_m".to_string(), f.target_m.to_vec()),
            ("actuator_angle_rad".to_string(), vec![0.1, -0.2, 0.3, 0.05]),
        ],
        applied_torque_n_m: action.iter().map(|a| 0.02 * a).collect(),
        applied_action: action.iter().map(|a| (a + 0.05).clamp(-1.0, 1.0)).collect(),
        action,
        reward: -0.1 * step as f64,
        success: step == 9,
        hand: None,
    }
}

/// Writes `episodes` episodes of `steps` steps to `path`.
pub fn write(path: &Path, task: &str, n: usize, episodes: usize, steps: usize) -> RecordSummary {
    let mut rec = McapRecorder::create(path, task, n).expect("create recorder");
    for ep in 0..episodes {
        for step in 0..steps {
            rec.write_step(&frame(task, n, ep, step), &state(task, n, ep, step))
                .expect("write step");
        }
        rec.end_episode();
    }
    rec.finish().expect("finish recording")
}
