//! The hand's discrete outcome: where a random episode left the cube. The
//! fingers touch the cube in every random episode, and after the first
//! touch two steps' paths part chaotically, so the step judge compares the
//! arm only until the cube first moves. What it can still compare over the
//! whole episode is the cube's fate, a class a tiny change can flip only
//! near a class boundary: the judge reports the episodes whose fate
//! differs from the reference's beside the reference's own under a 1e-3
//! action perturbation (the floor), as around the obstacle.
//!
//! Unlike the obstacle's outcomes, the fate does not enter the verdict:
//! twelve episodes cannot tell a step from chaos at the `off` cliff (a
//! cube knocked to the palm's edge). Measured at N=10, seeds 0-11
//! (EXPERIMENTS.md, issue 33): 2 of 12 fates differ at 10/3 ms, 1 at
//! 2.5 ms, 0 at 1 ms, each a `moved -> off`. With the floor from eight
//! perturbations of every episode (`fidelity --floor-perturbations 8`) one
//! of the two is chaos (seed 4: two of the eight drop the cube too) and one
//! is the step's (seed 2: none does); on seeds 100-111 likewise one of two;
//! at N = 2 and 20 none is the step's. Over 96 episodes at N=10 the step
//! turns 10 fates, both ways (8 not the floor's), the floor 3; the fate
//! shares agree (off 30 against 33). Per-episode fates held to a 1e-3 floor
//! would need 1 ms (three times the cost): reported, not gated.

use crate::task::in_hand::{BOUNDARY_M, SUCCESS_YAW_DEG};
use serde::Serialize;

/// The cube moved less than this from its start, m, and turned less than
/// [`REST_YAW_DEG`]: it rests where it started (a finger may lean on it).
pub const REST_MOVE_M: f64 = 0.005;
/// A cube turned less than this, degrees, has not been turned.
pub const REST_YAW_DEG: f64 = 5.0;

/// Where the cube ended an episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CubeFate {
    /// Within [`REST_MOVE_M`] of its start, turned less than [`REST_YAW_DEG`].
    Rests,
    /// Moved or turned, by less than success's yaw either way, still above
    /// the palm.
    Moved,
    /// Turned at least success's 45 degrees counter-clockwise (the task's
    /// way), still above the palm.
    Turned,
    /// Turned at least 45 degrees clockwise, still above the palm.
    Reversed,
    /// Off the palm: below its top face, or past the task's boundary at
    /// some step (the episode would have ended).
    Off,
}

impl CubeFate {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            CubeFate::Rests => "rests",
            CubeFate::Moved => "moved",
            CubeFate::Turned => "turned",
            CubeFate::Reversed => "reversed",
            CubeFate::Off => "off",
        }
    }

    /// The fate of a cube path (its centre after every action step, world
    /// m, the first entry after the first step) with its unwrapped yaw at
    /// the end, rad, from a start at `start_m`, over a palm whose top face
    /// is at `palm_top_z_m`.
    pub fn of_path(
        start_m: [f64; 3],
        centres_m: &[[f64; 3]],
        final_yaw_rad: f64,
        palm_top_z_m: f64,
    ) -> CubeFate {
        let dist = |p: &[f64; 3]| {
            p.iter()
                .zip(&start_m)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let Some(last) = centres_m.last() else {
            return CubeFate::Rests;
        };
        if last[2] <= palm_top_z_m || centres_m.iter().any(|p| dist(p) >= BOUNDARY_M) {
            return CubeFate::Off;
        }
        let yaw_deg = final_yaw_rad.to_degrees();
        if yaw_deg >= SUCCESS_YAW_DEG {
            CubeFate::Turned
        } else if yaw_deg <= -SUCCESS_YAW_DEG {
            CubeFate::Reversed
        } else if yaw_deg.abs() >= REST_YAW_DEG || dist(last) >= REST_MOVE_M {
            CubeFate::Moved
        } else {
            CubeFate::Rests
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const START: [f64; 3] = [0.0, 0.0, 0.1];
    const PALM_TOP: f64 = 0.08;

    #[test]
    fn fates_follow_the_cube_and_its_yaw() {
        let at = |p: [f64; 3]| vec![START, p];
        let fate =
            |p, yaw_deg: f64| CubeFate::of_path(START, &at(p), yaw_deg.to_radians(), PALM_TOP);
        assert_eq!(fate([0.001, 0.0, 0.1], 2.0), CubeFate::Rests);
        assert_eq!(fate([0.006, 0.0, 0.1], 2.0), CubeFate::Moved);
        assert_eq!(fate([0.0, 0.0, 0.1], -6.0), CubeFate::Moved);
        assert_eq!(fate([0.0, 0.0, 0.1], 46.0), CubeFate::Turned);
        assert_eq!(fate([0.0, 0.0, 0.1], -46.0), CubeFate::Reversed);
        // Below the palm's top, turned or not.
        assert_eq!(fate([0.0, 0.0, 0.07], 90.0), CubeFate::Off);
        // Past the boundary at some step, even if it came back.
        let away = vec![START, [BOUNDARY_M, 0.0, 0.1], [0.0, 0.0, 0.1]];
        assert_eq!(
            CubeFate::of_path(START, &away, 0.0, PALM_TOP),
            CubeFate::Off
        );
        assert_eq!(
            CubeFate::of_path(START, &[], 0.0, PALM_TOP),
            CubeFate::Rests
        );
    }
}
