//! Kinematics of an arm that bends about two axes (a finger): world
//! positions and velocities of points at fixed arc-length fractions, the
//! same points at every N, from the hinge angles and rates alone.

use super::plane::PlaneFrame;
use super::spec::{ArmSpec, Axis, Discretization};
use nalgebra::{Rotation3, Unit, Vector3};

/// Samples a two-axis arm's centre line at fixed fractions of its length.
///
/// The chain is the planar one's polyline (a half segment, full segments
/// between the boundaries, a half segment to the tip); at each boundary the
/// hinges turn in the order MuJoCo applies a body's joints: a bend hinge
/// about `along x lateral` through the line `neutral_axis_offset_m` along
/// `lateral` from the centre line, a side hinge about `lateral` through it.
#[derive(Debug, Clone)]
pub struct Backbone3 {
    frame: PlaneFrame,
    offset_m: f64,
    /// Length of each straight piece, m (boundaries + 1 pieces).
    piece_length_m: Vec<f64>,
    /// The hinges at the end of each piece, in qpos order.
    hinges_after: Vec<&'static [Axis]>,
    /// For each sample: (piece index, distance along it in m).
    samples: Vec<(usize, f64)>,
}

/// A piece's start: position and velocity of its origin, its rotation from
/// rest and its angular velocity.
#[derive(Debug, Clone, Copy)]
struct PieceState {
    origin: Vector3<f64>,
    velocity: Vector3<f64>,
    rotation: Rotation3<f64>,
    angular: Vector3<f64>,
}

impl Backbone3 {
    /// Prepares sampling at `fractions` (0..=1 of the arm length, ascending)
    /// of `arm` at `disc`, resting in `frame`.
    pub fn new(
        arm: &ArmSpec,
        disc: &Discretization,
        frame: PlaneFrame,
        fractions: &[f64],
    ) -> Backbone3 {
        let (piece_length_m, samples) = super::backbone::polyline(disc, fractions);
        Backbone3 {
            frame,
            offset_m: arm.neutral_axis_offset_m,
            hinges_after: (0..disc.joints).map(|j| disc.axes_at(j)).collect(),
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

    /// Number of hinge angles [`Backbone3::evaluate`] reads.
    pub fn hinge_count(&self) -> usize {
        self.hinges_after.iter().map(|h| h.len()).sum()
    }

    /// Evaluates sample positions (m) and velocities (m/s) in world
    /// coordinates from the arm's hinge angles `q` (rad) and rates `qd`
    /// (rad/s), in qpos order.
    pub fn evaluate(&self, q: &[f64], qd: &[f64], pos: &mut [[f64; 3]], vel: &mut [[f64; 3]]) {
        let along = Vector3::from(self.frame.along);
        let lateral = Vector3::from(self.frame.lateral);
        let bend_axis = along.cross(&lateral);
        let mut piece = PieceState {
            origin: Vector3::from(self.frame.origin_m),
            velocity: Vector3::zeros(),
            rotation: Rotation3::identity(),
            angular: Vector3::zeros(),
        };
        let mut hinge = 0;
        let mut k = 0;
        for (i, &(p, offset)) in self.samples.iter().enumerate() {
            while k < p {
                // To the end of piece k, then through its boundary's hinges.
                let end = piece.origin + piece.rotation * along * self.piece_length_m[k];
                piece.velocity += piece.angular.cross(&(end - piece.origin));
                piece.origin = end;
                for &axis in self.hinges_after[k] {
                    // As MuJoCo: each joint's axis and anchor in the body
                    // frame as the joints before it left it.
                    let (u, anchor) = match axis {
                        Axis::Bend => (
                            piece.rotation * bend_axis,
                            piece.origin + piece.rotation * lateral * self.offset_m,
                        ),
                        Axis::Side => (piece.rotation * lateral, piece.origin),
                    };
                    let turn = Rotation3::from_axis_angle(&Unit::new_unchecked(u), q[hinge]);
                    let moved = anchor + turn * (piece.origin - anchor);
                    piece.velocity += piece.angular.cross(&(moved - piece.origin))
                        + u.cross(&(moved - anchor)) * qd[hinge];
                    piece.origin = moved;
                    piece.angular += u * qd[hinge];
                    piece.rotation = turn * piece.rotation;
                    hinge += 1;
                }
                k += 1;
            }
            let point = piece.origin + piece.rotation * along * offset;
            pos[i] = point.into();
            vel[i] = (piece.velocity + piece.angular.cross(&(point - piece.origin))).into();
        }
    }
}
