//! The contact report: a trained policy's episodes at a reference N (the
//! top N) against the same starts at each other N, open loop (the top N's
//! actions replayed: where does the physics part?) and closed loop (the
//! policy acting on the other arm: what does it make of it?).

use super::contact::{trace_episode, Actor, ContactStep, EpisodeTrace};
use crate::config::Config;
use crate::env::EnvModel;
use crate::error::{Error, Result};
use serde::Serialize;
use std::sync::Arc;

/// The block has parted from the top N's path once it is this far off, m (a
/// tenth of the success radius).
pub const PARTED_M: f64 = 0.001;

/// The floor row's perturbation: each replayed action component plus this
/// times a standard normal draw (seeded), clipped to [-1, 1]. A difference
/// between N smaller than what this makes at the same N is chaos, not
/// fidelity.
pub const FLOOR_PERTURBATION: f64 = 1e-3;

/// Contact statistics of a set of episodes, over the action steps with
/// arm-block contact.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct ContactStats {
    /// Share of all action steps with contact.
    pub contact_share: f64,
    /// Mean first contact step (episodes without contact left out).
    pub onset_step: f64,
    /// Mean number of arm-block contact points.
    pub contacts: f64,
    /// Mean number of arm geoms (segments) touching the block.
    pub segments_touching: f64,
    /// Mean normal force, N.
    pub normal_n: f64,
    /// Mean friction force, N.
    pub friction_n: f64,
    /// Mean of each step's deepest penetration, mm.
    pub penetration_mm: f64,
    /// Deepest penetration of any step, mm.
    pub penetration_max_mm: f64,
    /// Success rate of the episodes.
    pub success: f64,
    /// Mean task distance at the end, cm.
    pub final_distance_cm: f64,
}

impl ContactStats {
    /// The statistics of `traces`.
    pub fn of(traces: &[EpisodeTrace]) -> ContactStats {
        let steps: Vec<&ContactStep> = traces.iter().flat_map(|t| &t.steps).collect();
        let touching: Vec<&&ContactStep> = steps.iter().filter(|s| s.touching()).collect();
        let mean = |f: &dyn Fn(&ContactStep) -> f64| {
            if touching.is_empty() {
                0.0
            } else {
                touching.iter().map(|s| f(s)).sum::<f64>() / touching.len() as f64
            }
        };
        let onsets: Vec<f64> = traces
            .iter()
            .filter_map(|t| t.onset_step().map(|k| k as f64))
            .collect();
        let e = traces.len().max(1) as f64;
        ContactStats {
            contact_share: touching.len() as f64 / steps.len().max(1) as f64,
            onset_step: if onsets.is_empty() {
                f64::NAN
            } else {
                onsets.iter().sum::<f64>() / onsets.len() as f64
            },
            contacts: mean(&|s| s.contacts as f64),
            segments_touching: mean(&|s| s.segments_touching as f64),
            normal_n: mean(&|s| s.normal_n),
            friction_n: mean(&|s| s.friction_n),
            penetration_mm: mean(&|s| s.penetration_m * 1e3),
            penetration_max_mm: touching
                .iter()
                .map(|s| s.penetration_m * 1e3)
                .fold(0.0, f64::max),
            success: traces.iter().filter(|t| t.success).count() as f64 / e,
            final_distance_cm: traces.iter().map(|t| t.final_distance_cm).sum::<f64>() / e,
        }
    }
}

/// One other N's episodes against the top N's.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ContactRow {
    /// Segments per actuator.
    pub segments: usize,
    /// The top N's actions replayed at this N.
    pub open_loop: ContactStats,
    /// The policy acting at this N from the same starts.
    pub closed_loop: ContactStats,
    /// Open loop: mean |first contact step - the top N's| (episodes where
    /// both touch).
    pub onset_shift_steps: f64,
    /// Open loop: mean distance between the first contact points on the
    /// block, at this N and at the top N, mm (in the block's frame).
    pub onset_point_mm: f64,
    /// Open loop: normal force during the first 5 contact steps, relative to
    /// the top N's (1 = the same).
    pub onset_force_ratio: f64,
    /// Open loop: the block path's RMS distance from the top N's, mm.
    pub block_rms_mm: f64,
    /// Open loop: its largest distance, mm.
    pub block_max_mm: f64,
    /// Open loop: mean step at which the block first parts from the top N's
    /// path by [`PARTED_M`] (the episode's length when it never does).
    pub parted_step: f64,
    /// Open loop: mean steps from the first contact to that parting.
    pub contact_to_parted_steps: f64,
    /// Open loop: the backbone's RMS distance from the top N's until the
    /// first contact, mm (the free arm: should be tiny).
    pub backbone_free_rms_mm: f64,
    /// Open loop: the block's distance from the top N's path after each
    /// step, mean over the episodes that last that long, mm (the figure).
    #[serde(skip)]
    pub block_distance_mm: Vec<f64>,
}

impl ContactRow {
    /// The row of `segments` from the top N's episodes (`reference`), their
    /// actions replayed at this N (`open`, episode for episode) and the
    /// policy's own episodes at this N (`closed`).
    pub fn new(
        segments: usize,
        reference: &[EpisodeTrace],
        open: &[EpisodeTrace],
        closed: &[EpisodeTrace],
    ) -> ContactRow {
        let pairs: Vec<Pair> = reference
            .iter()
            .zip(open)
            .map(|(t, l)| compare(t, l))
            .collect();
        let pick = |f: &dyn Fn(&Pair) -> Option<f64>| {
            mean(&pairs.iter().filter_map(f).collect::<Vec<f64>>())
        };
        let (f_low, f_top) = pairs
            .iter()
            .filter_map(|p| p.onset_force)
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        let steps: usize = pairs.iter().map(|p| p.steps).sum();
        let (bb_sq, bb_n) = pairs.iter().fold((0.0, 0usize), |(s, k), p| {
            (s + p.backbone_free.0, k + p.backbone_free.1)
        });
        let longest = pairs.iter().map(|p| p.steps).max().unwrap_or(0);
        let block_distance_mm = (0..longest)
            .map(|k| {
                mean(
                    &pairs
                        .iter()
                        .filter_map(|p| p.block_distance_mm.get(k).copied())
                        .collect::<Vec<f64>>(),
                )
            })
            .collect();
        ContactRow {
            segments,
            open_loop: ContactStats::of(open),
            closed_loop: ContactStats::of(closed),
            onset_shift_steps: pick(&|p| p.onset_shift),
            onset_point_mm: pick(&|p| p.onset_point_mm),
            onset_force_ratio: if f_top > 0.0 { f_low / f_top } else { f64::NAN },
            block_rms_mm: (pairs.iter().map(|p| p.block_sq_sum_mm2).sum::<f64>()
                / steps.max(1) as f64)
                .sqrt(),
            block_max_mm: pairs.iter().map(|p| p.block_max_mm).fold(0.0, f64::max),
            parted_step: pick(&|p| Some(p.parted as f64)),
            contact_to_parted_steps: pick(&|p| p.contact_to_parted),
            backbone_free_rms_mm: (bb_sq / bb_n.max(1) as f64).sqrt(),
            block_distance_mm,
        }
    }
}

/// What `fidelity --contact` reports.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ContactReport {
    /// Task name.
    pub task: String,
    /// The N the policy's reference episodes ran at.
    pub top_segments: usize,
    /// Episodes per N.
    pub episodes: usize,
    /// Seed of the episode starts.
    pub seed: u64,
    /// The top N's own episodes.
    pub top: ContactStats,
    /// The floor: the top N against itself, its actions replayed with
    /// [`FLOOR_PERTURBATION`] added (open loop; its closed loop is the top
    /// N's own). How far apart two runs of the same arm drift from a
    /// perturbation far below any N's difference: the chaos every other
    /// row's parting must be read against.
    pub floor: ContactRow,
    /// Every other N, in the order asked.
    pub rows: Vec<ContactRow>,
    /// The first episode at the top N (closed loop) and replayed at each
    /// other N, in the rows' order (the figure).
    #[serde(skip)]
    pub example: Vec<EpisodeTrace>,
}

fn dist_mm(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1]) * 1e3
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The open-loop comparison of one replay against its top-N episode.
struct Pair {
    onset_shift: Option<f64>,
    onset_point_mm: Option<f64>,
    onset_force: Option<(f64, f64)>,
    block_sq_sum_mm2: f64,
    block_max_mm: f64,
    block_distance_mm: Vec<f64>,
    steps: usize,
    parted: usize,
    contact_to_parted: Option<f64>,
    backbone_free: (f64, usize),
}

const ONSET_WINDOW: usize = 5;

fn onset_force(t: &EpisodeTrace, onset: usize) -> f64 {
    t.steps[onset..(onset + ONSET_WINDOW).min(t.steps.len())]
        .iter()
        .map(|s| s.normal_n)
        .sum()
}

fn compare(top: &EpisodeTrace, low: &EpisodeTrace) -> Pair {
    let w = top.steps.len().min(low.steps.len());
    let d: Vec<f64> = (0..w)
        .map(|k| dist_mm(top.steps[k].block_m, low.steps[k].block_m))
        .collect();
    let parted = d.iter().position(|&x| x > PARTED_M * 1e3).unwrap_or(w);
    let (on_t, on_l) = (top.onset_step(), low.onset_step());
    let point = |t: &EpisodeTrace, k: usize| t.steps[k].point_block_m;
    let onset_point_mm = match (on_t, on_l) {
        (Some(a), Some(b)) => match (point(top, a), point(low, b)) {
            (Some(p), Some(q)) => Some(
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                    * 1e3,
            ),
            _ => None,
        },
        _ => None,
    };
    // The free arm: backbone points up to the earlier first contact.
    let free = on_t.unwrap_or(w).min(on_l.unwrap_or(w)).min(w);
    let pts = top.points_per_step.min(low.points_per_step);
    let mut sq = 0.0;
    for k in 0..free {
        for p in 0..pts {
            let a = top.backbone_m[k * top.points_per_step + p];
            let b = low.backbone_m[k * low.points_per_step + p];
            let d2: f64 = a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum();
            sq += d2 * 1e6;
        }
    }
    Pair {
        onset_shift: match (on_t, on_l) {
            (Some(a), Some(b)) => Some((a as f64 - b as f64).abs()),
            _ => None,
        },
        onset_point_mm,
        onset_force: match (on_t, on_l) {
            (Some(a), Some(b)) => Some((onset_force(low, b), onset_force(top, a))),
            _ => None,
        },
        block_sq_sum_mm2: d.iter().map(|x| x * x).sum(),
        block_max_mm: d.iter().cloned().fold(0.0, f64::max),
        block_distance_mm: d,
        steps: w,
        parted,
        contact_to_parted: on_t.map(|a| parted as f64 - a as f64),
        backbone_free: (sq, free * pts),
    }
}

/// The report for `policy` (observations in, actions out), its reference
/// episodes at `top` and every N in `lower` (any other N, coarser or finer),
/// `episodes` starts from `seed`.
/// Each N is simulated with `config`'s physics at that N.
pub fn contact_report(
    config: &Config,
    top: usize,
    lower: &[usize],
    episodes: usize,
    seed: u64,
    policy: &mut dyn FnMut(&[f32]) -> Result<Vec<f32>>,
    mut progress: impl FnMut(),
) -> Result<ContactReport> {
    if episodes == 0 {
        return Err(Error::Usage(
            "fidelity --contact: --episodes must be at least 1".into(),
        ));
    }
    if let Some(&n) = lower.iter().find(|&&n| n == top) {
        return Err(Error::Usage(format!(
            "fidelity --contact: N={n} is the reference N (--segments); --at lists the others"
        )));
    }
    // After a contact-island step the contact forces live in the island's
    // own state (`Data::contacts` reports them as zero): the traces solve
    // every step over the whole scene, the same motion to the solver's
    // tolerance (tests/in_hand.rs).
    let mut whole = config.clone();
    whole.physics.resting_island = false;
    let config = &whole;
    let top_model = EnvModel::build(config, top)?;
    let reference: Vec<EpisodeTrace> = (0..episodes as u64)
        .map(|e| {
            let t = trace_episode(&top_model, seed, e, Actor::Policy(&mut *policy));
            progress();
            t
        })
        .collect::<Result<_>>()?;
    let floor = {
        let mut open = Vec::with_capacity(episodes);
        for (e, r) in reference.iter().enumerate() {
            let perturbed = perturbed_actions(&r.actions, seed ^ ((e as u64) << 20));
            open.push(trace_episode(
                &top_model,
                seed,
                e as u64,
                Actor::Replay(&perturbed),
            )?);
        }
        progress();
        ContactRow::new(top, &reference, &open, &reference)
    };
    let mut rows = Vec::with_capacity(lower.len());
    let mut example = vec![reference[0].clone()];
    for &n in lower {
        let model: Arc<EnvModel> = EnvModel::build(config, n)?;
        let mut open = Vec::with_capacity(episodes);
        let mut closed = Vec::with_capacity(episodes);
        for (e, reference) in reference.iter().enumerate() {
            open.push(trace_episode(
                &model,
                seed,
                e as u64,
                Actor::Replay(&reference.actions),
            )?);
            closed.push(trace_episode(
                &model,
                seed,
                e as u64,
                Actor::Policy(&mut *policy),
            )?);
            progress();
        }
        rows.push(ContactRow::new(n, &reference, &open, &closed));
        example.push(open.swap_remove(0));
    }
    Ok(ContactReport {
        task: config.task.name().into(),
        top_segments: top,
        episodes,
        seed,
        top: ContactStats::of(&reference),
        floor,
        rows,
        example,
    })
}

/// `actions` with [`FLOOR_PERTURBATION`] x N(0, 1) added to every
/// component (draws seeded by `seed`), clipped to the action range.
pub(super) fn perturbed_actions<A: AsRef<[f32]>>(actions: &[A], seed: u64) -> Vec<Vec<f32>> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    actions
        .iter()
        .map(|a| {
            a.as_ref()
                .iter()
                .map(|&x| {
                    let e: f64 = StandardNormal.sample(&mut rng);
                    (f64::from(x) + FLOOR_PERTURBATION * e).clamp(-1.0, 1.0) as f32
                })
                .collect()
        })
        .collect()
}

impl ContactReport {
    /// The report as markdown tables (what `fidelity --contact` prints).
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "Contact report: {} policy, {} episodes (seed {}) at N={} against each other N\n\n",
            self.task, self.episodes, self.seed, self.top_segments
        );
        s += "Closed loop (the policy acting at each N, the same starts):\n\n";
        s += "| N | success | final distance (cm) | contact share | onset step | contacts | segments | normal (N) | friction (N) | penetration mean / max (mm) |\n";
        s += "|---|---|---|---|---|---|---|---|---|---|\n";
        let line = |n: usize, c: &ContactStats| {
            format!(
                "| {n} | {:.0} % | {:.2} | {:.0} % | {:.1} | {:.1} | {:.1} | {:.4} | {:.4} | {:.2} / {:.2} |\n",
                100.0 * c.success,
                c.final_distance_cm,
                100.0 * c.contact_share,
                c.onset_step,
                c.contacts,
                c.segments_touching,
                c.normal_n,
                c.friction_n,
                c.penetration_mm,
                c.penetration_max_mm
            )
        };
        s += &line(self.top_segments, &self.top);
        for r in &self.rows {
            s += &line(r.segments, &r.closed_loop);
        }
        s += &format!(
            "\nOpen loop (the top N's actions replayed at each N; block parted = first step {} mm off the top N's path):\n\n",
            PARTED_M * 1e3
        );
        s += "| N | free-arm backbone RMS (mm) | onset shift (steps) | onset point (mm) | onset force vs top | block RMS / max (mm) | parted at step | contact to parting (steps) | success | contacts | normal (N) | penetration (mm) |\n";
        s += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        let floor_label = format!("{} + {:.0e} (floor)", self.top_segments, FLOOR_PERTURBATION);
        let rows = std::iter::once((floor_label, &self.floor))
            .chain(self.rows.iter().map(|r| (r.segments.to_string(), r)));
        for (label, r) in rows {
            let o = &r.open_loop;
            s += &format!(
                "| {} | {:.3} | {:.1} | {:.2} | {:.2} | {:.1} / {:.1} | {:.0} | {:.0} | {:.0} % | {:.1} | {:.4} | {:.2} |\n",
                label,
                r.backbone_free_rms_mm,
                r.onset_shift_steps,
                r.onset_point_mm,
                r.onset_force_ratio,
                r.block_rms_mm,
                r.block_max_mm,
                r.parted_step,
                r.contact_to_parted_steps,
                100.0 * o.success,
                o.contacts,
                o.normal_n,
                o.penetration_mm
            );
        }
        s
    }
}
