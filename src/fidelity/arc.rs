//! A free arm's tip under a pure moment against the continuous arm's
//! closed-form arc (`crate::arm::arc`): the check that a discretization
//! converges, about either axis of a finger.

use crate::arm::arc::tip_under_moment_m;
use crate::arm::chain::motor_name;
use crate::arm::Axis;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::mujoco::{Data, MjError, Model};
use crate::scene::{hand_scene, task_scene, write_hand_scene, write_scene};
use crate::task::TaskKind;
use serde::Serialize;
use std::sync::Arc;

/// The simulated time the arm is given to come to rest, s (its damping time
/// is 0.04 s: 75 of them).
const SETTLE_S: f64 = 3.0;

/// One N's tip against the arc.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArcRow {
    /// Segments per actuator.
    pub segments: usize,
    /// The moment on the first actuator, N m.
    pub moment_n_m: f64,
    /// The tip site in MuJoCo at rest, world, m.
    pub tip_m: [f64; 3],
    /// The closed-form tip, world, m.
    pub analytic_m: [f64; 3],
    /// Their distance, mm.
    pub error_mm: f64,
    /// How far the tip moved from its straight rest, mm.
    pub deflection_mm: f64,
    /// Largest hinge rate when read, rad/s (how still it was).
    pub max_rate_rad_s: f64,
}

/// The task's (first) arm with gravity and contacts off and a moment of
/// `fraction` x the full torque on its first actuator about `axis`, settled
/// for 3 s at each of `segments`: its tip against the arc.
pub fn free_tip_under_moment(
    config: &Config,
    segments: &[usize],
    axis: Axis,
    fraction: f64,
) -> Result<Vec<ArcRow>> {
    if axis == Axis::Side && config.arm.side_axis.is_none() {
        return Err(Error::Usage(format!(
            "--axis side: the {} arm has no side axis (arm.side_axis)",
            config.task
        )));
    }
    if !(fraction.is_finite() && fraction.abs() <= 1.0) {
        return Err(Error::Usage(format!(
            "--fraction {fraction} is out of range: allowed -1..=1 (of the full torque)"
        )));
    }
    let (frame, prefix) = config.task.arms().remove(0);
    let max = match axis {
        Axis::Bend => config.arm.max_torque_n_m(),
        Axis::Side => config.arm.side_max_torque_n_m().unwrap_or(0.0),
    };
    let moment = fraction * max;
    let analytic = tip_under_moment_m(&config.arm, &frame, axis, moment);
    let rest = tip_under_moment_m(&config.arm, &frame, axis, 0.0);
    segments
        .iter()
        .map(|&n| {
            let xml = free_scene_xml(config, n)?;
            let model = Arc::new(Model::from_xml(&xml)?);
            let mut data = Data::new(model.clone())?;
            let motor = model.actuator(&motor_name(&prefix, 0, axis))?;
            data.ctrl_mut()[motor.index()] = moment;
            let steps = (SETTLE_S / model.timestep_s()).round() as usize;
            data.step_n(steps)?;
            data.forward()?;
            if data.warnings().diverged() {
                return Err(Error::Mujoco(MjError::Invalid(format!(
                    "the free arm diverged at N={n}"
                ))));
            }
            let tip = data.site_xpos(model.site(&format!("{prefix}tip"))?);
            let dist = |a: [f64; 3], b: [f64; 3]| {
                1000.0 * (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
            };
            Ok(ArcRow {
                segments: n,
                moment_n_m: moment,
                tip_m: tip,
                analytic_m: analytic,
                error_mm: dist(tip, analytic),
                deflection_mm: dist(tip, rest),
                max_rate_rad_s: data.qvel().iter().fold(0.0, |m: f64, v| m.max(v.abs())),
            })
        })
        .collect()
}

/// The task's scene at `n` with gravity and contacts off: only the arm's
/// springs and its motor act.
pub fn free_scene_xml(config: &Config, n: usize) -> Result<String> {
    Ok(match config.task {
        TaskKind::InHandManipulation => {
            let mut scene = hand_scene(config, n)?;
            scene.gravity_m_s2 = [0.0; 3];
            scene.physics.disable_contacts = true;
            write_hand_scene(&scene)?
        }
        _ => {
            let mut scene = task_scene(config, n)?;
            scene.gravity_m_s2 = [0.0; 3];
            scene.physics.disable_contacts = true;
            write_scene(&scene)?
        }
    })
}

/// The rows as a markdown table with each error's ratio to the previous
/// row's (4 for every doubling of N is 1/N^2).
pub fn arc_table(rows: &[ArcRow]) -> String {
    let mut s = String::from(
        "| N | tip error (mm) | ratio to the previous N | deflection (mm) |\n|---|---|---|---|\n",
    );
    for (k, r) in rows.iter().enumerate() {
        let ratio = match k {
            0 => String::new(),
            _ => format!("{:.2}", rows[k - 1].error_mm / r.error_mm),
        };
        s.push_str(&format!(
            "| {} | {:.4} | {} | {:.1} |\n",
            r.segments, r.error_mm, ratio, r.deflection_mm
        ));
    }
    s
}
