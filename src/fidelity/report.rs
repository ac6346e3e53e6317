//! What the step judge reports of one setting (`fidelity`'s JSON line).

use super::outcome::OutcomeReport;
use serde::Serialize;

/// Errors of one setting against the reference.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FidelityReport {
    /// Task name.
    pub task: String,
    /// Segments per actuator.
    pub segments: usize,
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Integrator.
    pub integrator: String,
    /// The random-action seeds the arm was judged on (reaching around the
    /// obstacle: the first ones whose outcome agrees with the reference's,
    /// and the two scripted sweeps into it unless theirs differs).
    pub seeds: Vec<u64>,
    /// Pushing: seeds skipped because the reference arm moved the block.
    pub skipped_seeds: Vec<u64>,
    /// RMS distance of the 20 backbone points over all action steps, mm
    /// (worst seed).
    pub backbone_rms_mm: f64,
    /// Largest distance of any backbone point at any action step, mm (worst
    /// seed).
    pub backbone_max_mm: f64,
    /// Pushing: RMS distance of the block centre until it tips, mm (worst
    /// push).
    pub block_rms_mm: Option<f64>,
    /// Pushing: largest block error until it tips, mm (worst push).
    pub block_max_mm: Option<f64>,
    /// Pushing: the smallest distance the reference block travelled within
    /// the compared steps of a push, mm (the scale of the block errors).
    pub block_travel_mm: Option<f64>,
    /// The hand: RMS error of the cube's unwrapped yaw over the grasps'
    /// compared steps, degrees (worst grasp; the block fields hold the
    /// cube's centre).
    pub yaw_rms_deg: Option<f64>,
    /// The hand: largest error of the cube's yaw, degrees.
    pub yaw_max_deg: Option<f64>,
    /// The hand: the action steps of each judged random episode before its
    /// reference cube first moved (the fingers are judged on those).
    pub free_steps: Vec<usize>,
    /// The hand: the smallest turn the reference cube made within a
    /// grasp's compared steps, degrees (the scale of the yaw errors).
    pub yaw_travel_deg: Option<f64>,
    /// Reaching around the obstacle and the hand: how the episodes'
    /// discrete outcomes (the obstacle's sides, the cube's fate) compare
    /// with the reference's, and the reference's own floor. Around the
    /// obstacle the verdict holds them to the floor; on the hand they are
    /// reported beside it (`outcome_gates`).
    pub outcome: Option<OutcomeReport>,
    /// Whether `faithful` holds the outcomes to the floor (around the
    /// obstacle) or only reports them (the hand: see `fidelity::cube_fate`).
    pub outcome_gates: bool,
    /// The candidate diverged (MuJoCo reset the state) during an episode.
    pub diverged: bool,
    /// Whether all errors are within their tolerances, no more outcomes
    /// differ than the floor's, and nothing diverged.
    pub faithful: bool,
}
