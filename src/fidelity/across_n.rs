//! How far a coarse arm is from the top N: the same seeded episodes stepped
//! at every N with the config's own physics, the coarse arm's backbone (and,
//! pushing, the block) compared with the top N's. The cheapest N within a
//! tenth of the success radius is the one a "low" arm trains at: a policy
//! cannot tell two arms apart by less than that, so if training there does
//! as well when judged at the top N, the top N is not worth its cost.
//!
//! Unlike the step judge above (a setting against 0.1 ms at the same N),
//! both sides here run the physics training uses; the backbone is sampled at
//! the same 20 points along the arm whatever N is, so the paths compare
//! point by point.

use super::{errors_mm, run_path, with_physics, Reference};
use crate::config::Config;
use crate::env::EnvModel;
use crate::error::{Error, Result};
use crate::task::reward::SUCCESS_DISTANCE_CM;
use serde::Serialize;

/// Tolerance on the backbone's and the block's RMS distance from the top N,
/// mm: a tenth of the 1 cm success radius.
pub const ACROSS_N_MAX_RMS_MM: f64 = SUCCESS_DISTANCE_CM * MM_PER_CM / 10.0;
/// Tolerance on their largest distance, mm: a fifth of the success radius
/// (the pair the step judge uses for the block). RMS alone would pass N=2
/// for pushing (block 0.97 mm RMS but 2.6 mm at its worst vs N=10), whose
/// policies do not transfer.
pub const ACROSS_N_MAX_ERROR_MM: f64 = SUCCESS_DISTANCE_CM * MM_PER_CM / 5.0;

const MM_PER_CM: f64 = 10.0;

/// One N against the top N.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AcrossNRow {
    /// Task name.
    pub task: String,
    /// Segments per actuator of the coarse arm.
    pub segments: usize,
    /// The arm it is compared with.
    pub top_segments: usize,
    /// RMS distance of the 20 backbone points over all action steps, mm
    /// (worst seed).
    pub backbone_rms_mm: f64,
    /// Largest distance of a backbone point at any step, mm (worst seed).
    pub backbone_max_mm: f64,
    /// Pushing: RMS distance of the block centre until the top N's block
    /// tips, mm (worst push).
    pub block_rms_mm: Option<f64>,
    /// Pushing: largest block distance in that window, mm (worst push).
    pub block_max_mm: Option<f64>,
    /// Whether the RMS and largest distances are within
    /// [`ACROSS_N_MAX_RMS_MM`] and [`ACROSS_N_MAX_ERROR_MM`].
    pub within: bool,
}

/// The config as both sides run it: its own physics at each N, with no start
/// noise and no episode end (the same start, the whole action sequence).
fn as_trained(config: &Config, segments: usize) -> Config {
    let p = config.physics_for(segments);
    with_physics(config, p.physics_dt_s, p.integrator)
}

/// Every N in `candidates` (below `top`) against `top`, in the order given.
pub fn across_n(
    config: &Config,
    top: usize,
    candidates: &[usize],
    seeds: usize,
) -> Result<Vec<AcrossNRow>> {
    if let Some(&n) = candidates.iter().find(|&&n| n == 0 || n >= top) {
        return Err(Error::Usage(format!(
            "fidelity: a coarse N must lie in 1..{top} (below the top N), got {n}"
        )));
    }
    let top_scene = as_trained(config, top);
    top_scene.validate()?;
    // The top N's paths: random episodes (pushing: those that leave the
    // block alone) and the scripted pushes, as the step judge steps them.
    let top_model = EnvModel::build(&top_scene, top)?;
    let reference = Reference::stepped(config, &top_model, 0, seeds.max(1), None)?;
    let mut rows = Vec::with_capacity(candidates.len());
    for &n in candidates {
        let c = as_trained(config, n);
        c.validate()?;
        let model = EnvModel::build(&c, n)?;
        let (mut rms, mut max) = (0.0f64, 0.0f64);
        for ep in &reference.episodes {
            let path = run_path(&model, &ep.actions, false)?;
            let (r, m) = errors_mm(&path.backbone, &ep.backbone);
            rms = rms.max(r);
            max = max.max(m);
        }
        let (mut block_rms, mut block_max) = (None, None);
        for push in &reference.pushes {
            let path = run_path(&model, &push.actions, false)?;
            let w = push.window.min(path.block.len());
            let (r, m) = errors_mm(&path.block[..w], &push.block[..w]);
            block_rms = Some(block_rms.map_or(r, |x: f64| x.max(r)));
            block_max = Some(block_max.map_or(m, |x: f64| x.max(m)));
        }
        let within = rms <= ACROSS_N_MAX_RMS_MM
            && max <= ACROSS_N_MAX_ERROR_MM
            && block_rms.is_none_or(|b| b <= ACROSS_N_MAX_RMS_MM)
            && block_max.is_none_or(|b| b <= ACROSS_N_MAX_ERROR_MM);
        rows.push(AcrossNRow {
            task: config.task.name().into(),
            segments: n,
            top_segments: top,
            backbone_rms_mm: rms,
            backbone_max_mm: max,
            block_rms_mm: block_rms,
            block_max_mm: block_max,
            within,
        });
    }
    Ok(rows)
}

/// The cheapest N of `candidates` (ascending cost = ascending N) within a
/// tenth (RMS) and a fifth (largest) of the success radius of `top`; `top`
/// itself when none is.
pub fn cheapest_within(config: &Config, top: usize, candidates: &[usize]) -> Result<usize> {
    let mut sorted: Vec<usize> = candidates.iter().copied().filter(|&n| n < top).collect();
    sorted.sort_unstable();
    sorted.dedup();
    let rows = across_n(config, top, &sorted, super::DEFAULT_SEEDS)?;
    Ok(rows.iter().find(|r| r.within).map_or(top, |r| r.segments))
}
