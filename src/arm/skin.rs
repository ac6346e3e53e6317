//! The arm's contact skin: collision spheres of the arm's radius at fixed
//! arc positions, each carried by whichever segment body holds its arc
//! position. The segment capsules then only show the arm.
//!
//! Why: a capsule reaches one radius past each end of its segment, so at
//! high N every point of the arm's surface lies inside many overlapping
//! capsules (N=20: nine), each of which makes its own contact points with
//! the block; the same push then has more contact points, and MuJoCo's soft
//! contacts add up to a stiffer push, the higher N is (measured with
//! `fidelity --contact`: the first contact's force at N=5 was 0.66x N=20's).
//! The skin is the same at every N: the same spheres touch, so the contact
//! does not change with N beyond where the arm is.

use super::spec::Discretization;
use crate::xml::{num, nums, XmlWriter};

/// A skin of `spheres` collision spheres, evenly spaced along the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSkin {
    /// Number of spheres (their spacing is the arm's length over it).
    pub spheres: usize,
    /// Time constant of their contacts (MuJoCo `solref`), s.
    pub timeconst_s: f64,
    /// Impedance at zero and at 1 mm of penetration (MuJoCo `solimp` dmin,
    /// dmax).
    pub impedance: [f64; 2],
    /// Sliding friction of their contacts.
    pub friction: f64,
}

impl ContactSkin {
    /// The attributes of a contact of a skin sphere (an MJCF `<pair>`'s:
    /// the scene lists the skin's contacts as explicit pairs, so these, not
    /// the geoms', are the contact's parameters).
    pub fn pair_attributes(&self) -> Vec<(&'static str, String)> {
        vec![
            ("condim", "3".into()),
            ("friction", pair_friction(self.friction)),
            ("solref", format!("{} 1", num(self.timeconst_s))),
            (
                "solimp",
                format!(
                    "{} {} 0.001 0.5 2",
                    num(self.impedance[0]),
                    num(self.impedance[1])
                ),
            ),
        ]
    }

    /// Arc positions of the spheres from the base, m: the midpoints of
    /// `spheres` equal pieces of an arm of `length_m`.
    pub fn arc_m(&self, length_m: f64) -> Vec<f64> {
        (0..self.spheres)
            .map(|i| (i as f64 + 0.5) * length_m / self.spheres as f64)
            .collect()
    }
}

/// Which body of the chain carries the point at arc length `s_m`: 0 the base
/// (the first half segment), k >= 1 the body from hinge k-1 to hinge k (the
/// last one reaches the tip). A point at a hinge belongs to the inner body,
/// the one nearer the base: the skin's spheres sit exactly on hinges at some
/// N (all of them at N=20 with 80 spheres), and an assignment left to the
/// rounding of `s / l` put some on the inner body and some on the outer one,
/// which at the tip is the light half segment, so the tip's contact was
/// softer at N=20 than at every other N (`fidelity --contact`: a policy's
/// replayed episodes pushed the block to 0 % success at N=20, 55 % at N=15).
pub fn body_at_arc(s_m: f64, disc: &Discretization) -> usize {
    // Hinge j stands at (j + 1/2) l; body k spans [(k - 1/2) l, (k + 1/2) l].
    const AT_HINGE: f64 = 1e-9;
    let k = (s_m / disc.segment_length_m - 0.5 - AT_HINGE).ceil();
    (k.max(0.0) as usize).min(disc.joints)
}

/// An MJCF `<pair>`'s five friction coefficients for sliding friction
/// `sliding` (both tangent directions) and the geoms' default torsional and
/// rolling friction, as MuJoCo mixes a geom pair's.
pub fn pair_friction(sliding: f64) -> String {
    format!("{0} {0} 0.005 0.0001 0.0001", num(sliding))
}

/// Writes the spheres of `arc_m` that body `body` carries (see
/// [`body_at_arc`]); the body starts at arc length `start_m` and points
/// along `along` (a unit world axis). One sphere per arc position and row:
/// `rows` are offsets along `across` (one row `[0]` on a round arm; a
/// stadium's two ends on a finger), named `<prefix>skin<k>` in arc-major
/// order. Geometry only: what they touch, and how, are the scene's contact
/// pairs.
pub(super) fn write_skin_of_body(
    w: &mut XmlWriter,
    (arc_m, radius_m): (&[f64], f64),
    disc: &Discretization,
    (body, start_m, along): (usize, f64, [f64; 3]),
    (rows, across): (&[f64], [f64; 3]),
    prefix: &str,
) {
    for (k, &s) in arc_m.iter().enumerate() {
        if body_at_arc(s, disc) != body {
            continue;
        }
        for (row, &off) in rows.iter().enumerate() {
            let offset: [f64; 3] =
                std::array::from_fn(|i| along[i] * (s - start_m) + across[i] * off);
            w.leaf(
                "geom",
                &[
                    ("name", format!("{prefix}skin{}", k * rows.len() + row)),
                    ("type", "sphere".into()),
                    ("size", num(radius_m)),
                    ("pos", nums(&offset)),
                    ("group", "3".into()),
                    ("rgba", "0.85 0.55 0.2 0.3".into()),
                ],
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::ArmSpec;

    #[test]
    fn every_sphere_lies_on_exactly_one_body_within_its_span() {
        let arm = ArmSpec::default();
        for n in [1, 2, 5, 20, 23] {
            let disc = arm.discretize(n).unwrap();
            let skin = ContactSkin {
                spheres: 80,
                timeconst_s: 0.02,
                impedance: [0.9, 0.95],
                friction: 2.0,
            };
            let l = disc.segment_length_m;
            for s in skin.arc_m(arm.length_m) {
                let b = body_at_arc(s, &disc);
                // A sphere on a hinge goes to the inner body (N=20: all).
                let on_hinge = ((s / l - 0.5) - (s / l - 0.5).round()).abs() < 1e-6;
                if on_hinge && s / l > 0.5 {
                    assert_eq!(b as f64, (s / l - 0.5).round(), "N={n} s={s}");
                }
                // Body 0 spans [0, l/2], body k [(k - 1/2) l, (k + 1/2) l].
                let (lo, hi) = if b == 0 {
                    (0.0, 0.5 * l)
                } else {
                    (
                        (b as f64 - 0.5) * l,
                        ((b as f64 + 0.5) * l).min(arm.length_m),
                    )
                };
                assert!(s >= lo - 1e-12 && s <= hi + 1e-12, "N={n} s={s} body {b}");
            }
        }
    }
}
