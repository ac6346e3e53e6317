//! The discrete outcome of an episode around the obstacle: whether the arm
//! pressed into it, and on which side of it. A backbone RMS mixes two kinds
//! of difference: the step's error along the same path, and a path that
//! went another way round the obstacle (a discrete event a tiny change can
//! flip). The step judge classifies every episode by its outcome, sets
//! apart the ones whose outcome differs from the reference's, and compares
//! the share of those with what the reference shows against itself under a
//! 1e-3 action perturbation (the floor), as pushing's judge sets apart a
//! block that tips.
//!
//! Defined from the trajectory, after each action step:
//! - **in contact**: some skin sphere sank at least [`TOUCH_DEPTH_M`] into
//!   the obstacle during the step's physics steps (the rest arm only lies
//!   against it: that is not contact);
//! - then its **side** ([`Side`]): at the centre-line point nearest the
//!   obstacle's centre (the polyline through the base and the 20 backbone
//!   points), the sign of the cross product of the arm's direction there
//!   (base to tip) with the way to the centre: the obstacle on the arm's
//!   +lateral side (where it is at rest) or on its -lateral side (the arm
//!   passes between it and its base, `under`); on the +lateral side, the
//!   tip's side of the ray from the base through the centre tells whether
//!   the arm still lies on the near side (`near`) or has gone round the far
//!   side (`round`: the tip is past it, as a reach to a target behind it
//!   needs).
//!
//! An episode's [`Outcome`] is the sequence of sides of its contact steps,
//! repeats merged (`near`, `near-round`), or `free` when it never pressed
//! into the obstacle. On the hand it is where the cube ended
//! ([`CubeFate`], `super::cube_fate`): the same judge then sets apart the
//! random episodes whose cube ends otherwise than the reference's.

pub use super::cube_fate::CubeFate;
use crate::mujoco::{Data, GeomId};
use serde::Serialize;
use std::collections::BTreeMap;

/// Depth a skin sphere must sink into the obstacle for contact, m: a
/// micrometre, below which the rest arm lies against it. Not deeper: the
/// arm pressed by random actions sinks only 0.05-0.2 mm, so a tenth of a
/// millimetre split pressed episodes by their depth (measured: 1 of 14
/// flipped at 10/3 ms on a backbone within 0.25 mm).
pub const TOUCH_DEPTH_M: f64 = 1e-6;

/// Where the obstacle lies relative to the arm in contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// On the arm's +lateral side, the tip not past it: the side it starts
    /// on.
    Near,
    /// On the arm's +lateral side, the tip past the ray from the base
    /// through its centre: the arm has gone round its far side.
    Round,
    /// On the arm's -lateral side: the arm passes between it and the base.
    Under,
}

impl Side {
    fn name(self) -> &'static str {
        match self {
            Side::Near => "near",
            Side::Round => "round",
            Side::Under => "under",
        }
    }
}

/// An episode's discrete outcome: around the obstacle, the sides of its
/// contact steps in order, repeats merged (empty when the arm never pressed
/// into it); on the hand, where the cube ended ([`CubeFate`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The sides, in order.
    Obstacle(Vec<Side>),
    /// The cube's fate at the episode's end.
    Cube(CubeFate),
}

impl Default for Outcome {
    fn default() -> Self {
        Outcome::Obstacle(Vec::new())
    }
}

impl Outcome {
    fn push(&mut self, side: Side) {
        if let Outcome::Obstacle(sides) = self {
            if sides.last() != Some(&side) {
                sides.push(side);
            }
        }
    }

    /// `free`, or the sides joined by `-` (`near-round`); the cube's fate.
    pub fn label(&self) -> String {
        match self {
            Outcome::Obstacle(sides) if sides.is_empty() => "free".into(),
            Outcome::Obstacle(sides) => {
                sides.iter().map(|s| s.name()).collect::<Vec<_>>().join("-")
            }
            Outcome::Cube(fate) => fate.name().into(),
        }
    }
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The side of the obstacle centred at `centre` (plane coordinates, m) for
/// the arm whose centre line runs from the base at the origin through
/// `backbone` (plane coordinates, base to tip).
pub fn side_of(backbone: &[[f64; 2]], centre: [f64; 2]) -> Side {
    let mut best = (f64::INFINITY, 0.0);
    let mut from = [0.0, 0.0];
    for &to in backbone {
        let t = [to[0] - from[0], to[1] - from[1]];
        let len2 = t[0] * t[0] + t[1] * t[1];
        let s = if len2 > 0.0 {
            (((centre[0] - from[0]) * t[0] + (centre[1] - from[1]) * t[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let to_centre = [
            centre[0] - from[0] - s * t[0],
            centre[1] - from[1] - s * t[1],
        ];
        let d = to_centre[0].hypot(to_centre[1]);
        if d < best.0 {
            best = (d, cross(t, to_centre));
        }
        from = to;
    }
    let tip = backbone.last().copied().unwrap_or([0.0, 0.0]);
    if best.1 > 0.0 {
        Side::Under
    } else if cross(centre, tip) < 0.0 {
        Side::Round
    } else {
        Side::Near
    }
}

/// Follows one episode's contact with the obstacle: [`Tracker::watch`]
/// after every physics step, [`Tracker::end_step`] after every action step.
#[derive(Debug, Clone)]
pub struct Tracker {
    obstacle: GeomId,
    centre: [f64; 2],
    deepest_m: f64,
    outcome: Outcome,
}

impl Tracker {
    /// A tracker for the obstacle geom `obstacle` centred at `centre`
    /// (plane coordinates, m).
    pub fn new(obstacle: GeomId, centre: [f64; 2]) -> Tracker {
        Tracker {
            obstacle,
            centre,
            deepest_m: 0.0,
            outcome: Outcome::default(),
        }
    }

    /// Notes the deepest penetration into the obstacle of this physics
    /// step.
    pub fn watch(&mut self, data: &Data) {
        for c in data.contacts() {
            if c.geoms.contains(&self.obstacle) {
                self.deepest_m = self.deepest_m.max(-c.dist_m);
            }
        }
    }

    /// Closes an action step whose arm ended at `backbone`.
    pub fn end_step(&mut self, backbone: &[[f64; 2]]) {
        if self.deepest_m >= TOUCH_DEPTH_M {
            self.outcome.push(side_of(backbone, self.centre));
        }
        self.deepest_m = 0.0;
    }

    /// The episode's outcome so far.
    pub fn outcome(&self) -> &Outcome {
        &self.outcome
    }
}

/// How the judged episodes' outcomes compare with the reference's.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct OutcomeReport {
    /// Episodes classified (random-action seeds and the scripted sweeps).
    pub episodes: usize,
    /// The reference's outcomes: how many episodes had each.
    pub reference: BTreeMap<String, usize>,
    /// Share of them whose outcome differs from the reference's.
    pub differs_share: f64,
    /// The floor: the share whose outcome the reference itself changes when
    /// its actions are perturbed by 1e-3 (`contact_report::FLOOR_PERTURBATION`).
    pub floor_share: f64,
    /// The episodes set apart (`seed 4`, `sweep 0`), with the reference's
    /// outcome and the candidate's (`seed 4: near -> near-round`).
    pub differing: Vec<String>,
    /// The episodes whose outcome the perturbation changed, likewise
    /// (the first perturbation that changed it).
    pub floor_differing: Vec<String>,
    /// Perturbations of each episode the floor ran (each its own draw).
    pub floor_perturbations: usize,
    /// The differing episodes the floor does not explain: the reference
    /// kept its outcome under every perturbation, so the candidate's change
    /// is the step's, not the episode's own chaos.
    pub unexplained: Vec<String>,
}

impl OutcomeReport {
    /// Whether the candidate's outcomes differ no more often than the
    /// reference's own under the perturbation.
    pub fn within_floor(&self) -> bool {
        self.differs_share <= self.floor_share
    }
}

/// How many of `outcomes` have each label.
pub fn counts(outcomes: &[Outcome]) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for o in outcomes {
        *m.entry(o.label()).or_insert(0) += 1;
    }
    m
}

/// `label: reference -> other` for every episode whose two outcomes
/// differ.
pub fn differences(labels: &[String], reference: &[Outcome], other: &[Outcome]) -> Vec<String> {
    labels
        .iter()
        .zip(reference.iter().zip(other))
        .filter(|(_, (a, b))| a != b)
        .map(|(l, (a, b))| format!("{l}: {} -> {}", a.label(), b.label()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const CENTRE: [f64; 2] = [0.015, 0.06];

    /// A centre line from the origin through `points` (cm), resampled at
    /// 20 evenly spaced points along it (m).
    fn line(points_cm: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let mut pts = vec![[0.0, 0.0]];
        pts.extend(points_cm.iter().map(|p| [p[0] / 100.0, p[1] / 100.0]));
        let lens: Vec<f64> = pts
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .collect();
        let total: f64 = lens.iter().sum();
        (1..=20)
            .map(|i| {
                let mut s = total * i as f64 / 20.0;
                for (k, &l) in lens.iter().enumerate() {
                    if s <= l || k == lens.len() - 1 {
                        let f = (s / l).min(1.0);
                        let (a, b) = (pts[k], pts[k + 1]);
                        return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
                    }
                    s -= l;
                }
                unreachable!()
            })
            .collect()
    }

    #[test]
    fn the_rest_arm_lies_on_the_near_side() {
        assert_eq!(side_of(&line(&[[0.0, 10.0]]), CENTRE), Side::Near);
        // Bent toward the obstacle and pressed on its near side.
        assert_eq!(
            side_of(&line(&[[0.4, 6.0], [1.2, 9.5]]), CENTRE),
            Side::Near
        );
    }

    #[test]
    fn an_arm_wrapped_over_its_far_side_has_gone_round() {
        // Up its -lateral side, over the top, the tip down behind it.
        let arm = line(&[[0.5, 6.0], [1.0, 7.5], [2.5, 7.6], [3.2, 6.5]]);
        assert_eq!(side_of(&arm, CENTRE), Side::Round);
    }

    #[test]
    fn an_arm_between_it_and_the_base_passes_under() {
        // Bent toward +lateral before reaching it: the obstacle lies on
        // the arm's -lateral side.
        let arm = line(&[[0.0, 3.0], [2.0, 4.5], [6.0, 4.8]]);
        assert_eq!(side_of(&arm, CENTRE), Side::Under);
    }

    #[test]
    fn outcomes_merge_repeats_and_name_themselves() {
        let mut o = Outcome::default();
        assert_eq!(o.label(), "free");
        for s in [Side::Near, Side::Near, Side::Round, Side::Round, Side::Near] {
            o.push(s);
        }
        assert_eq!(o.label(), "near-round-near");
        let labels = vec!["seed 0".to_string(), "seed 1".to_string()];
        let a = vec![Outcome::default(), o.clone()];
        let b = vec![Outcome::default(), Outcome::default()];
        assert_eq!(
            differences(&labels, &a, &b),
            vec!["seed 1: near-round-near -> free".to_string()]
        );
    }
}
