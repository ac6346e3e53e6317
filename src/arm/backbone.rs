//! Planar kinematics of the discretized arm: positions and velocities of
//! points at fixed arc-length fractions, the same points at every N.

use super::spec::Discretization;
use nalgebra::{Rotation2, Vector2};

/// Samples the arm's centre line at fixed fractions of its length.
///
/// The chain is a polyline: a half segment from the base to the first hinge,
/// full segments between hinges, a half segment to the tip. Plane coordinates
/// are (lateral, along) with the arm at rest along +along; a positive hinge
/// angle turns the arm from `along` toward `lateral`.
#[derive(Debug, Clone)]
pub struct Backbone {
    /// Length of each straight piece of the polyline, m (joints + 1 pieces).
    piece_length_m: Vec<f64>,
    /// For each sample: (piece index, distance along that piece in m).
    samples: Vec<(usize, f64)>,
    /// Scratch per piece: its unit direction and cumulative angular rate.
    scratch: Vec<(Vector2<f64>, f64)>,
}

impl Backbone {
    /// Prepares sampling at `fractions` (0..=1 of the arm length, ascending).
    pub fn new(disc: &Discretization, fractions: &[f64]) -> Backbone {
        let (piece_length_m, samples) = polyline(disc, fractions);
        Backbone {
            scratch: vec![(Vector2::y(), 0.0); piece_length_m.len()],
            piece_length_m,
            samples,
        }
    }

    /// Number of sampled points.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no point is sampled.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Evaluates sample positions (m) and velocities (m/s) in plane
    /// coordinates from hinge angles `q` (rad) and rates `qd` (rad/s).
    pub fn evaluate(&mut self, q: &[f64], qd: &[f64], pos: &mut [[f64; 2]], vel: &mut [[f64; 2]]) {
        // Cumulative angle (one sin_cos per piece) and rate of each piece,
        // then its start point is accumulated on the fly while walking the
        // samples in piece order.
        let (mut phi, mut omega) = (0.0f64, 0.0);
        for (k, slot) in self.scratch.iter_mut().enumerate() {
            if k > 0 {
                phi += q[k - 1];
                omega += qd[k - 1];
            }
            // Turning from `along` (+y) toward `lateral` (+x) is clockwise.
            *slot = (Rotation2::new(-phi) * Vector2::y(), omega);
        }
        // d(dir)/dt = omega * (dir turned a quarter clockwise).
        let quarter = |d: Vector2<f64>| Vector2::new(d.y, -d.x);
        let mut start = Vector2::zeros();
        let mut start_vel = Vector2::zeros();
        let mut piece = 0;
        for (i, &(p, offset)) in self.samples.iter().enumerate() {
            while piece < p {
                let (dir, omega_k) = self.scratch[piece];
                let len = self.piece_length_m[piece];
                start += dir * len;
                start_vel += quarter(dir) * len * omega_k;
                piece += 1;
            }
            let (dir, omega_p) = self.scratch[p];
            pos[i] = (start + dir * offset).into();
            vel[i] = (start_vel + quarter(dir) * offset * omega_p).into();
        }
    }
}

/// The chain's polyline (a half segment, full segments between the hinges,
/// a half segment to the tip: each piece's length, m) and where each of
/// `fractions` (0..=1 of the length, ascending) falls on it: (piece,
/// distance along it in m).
pub(super) fn polyline(disc: &Discretization, fractions: &[f64]) -> (Vec<f64>, Vec<(usize, f64)>) {
    debug_assert!(fractions.windows(2).all(|w| w[0] <= w[1]));
    let l = disc.segment_length_m;
    let mut piece_length_m = vec![l; disc.joints + 1];
    piece_length_m[0] = 0.5 * l;
    piece_length_m[disc.joints] = 0.5 * l;
    let total: f64 = piece_length_m.iter().sum();
    let samples = fractions
        .iter()
        .map(|&f| {
            let mut s = f.clamp(0.0, 1.0) * total;
            let mut piece = 0;
            while piece + 1 < piece_length_m.len() && s > piece_length_m[piece] {
                s -= piece_length_m[piece];
                piece += 1;
            }
            (piece, s.min(piece_length_m[piece]))
        })
        .collect();
    (piece_length_m, samples)
}

/// `count` fractions (i+1)/count: the last point is the tip, the first lies
/// one spacing from the base.
pub fn uniform_fractions(count: usize) -> Vec<f64> {
    (1..=count).map(|i| i as f64 / count as f64).collect()
}
