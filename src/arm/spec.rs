//! The soft arm's physical description and its discretization at N segments
//! per actuator.

use crate::value_error::OutOfRange;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Most segments per actuator a scene may have. Debian's MuJoCo 2.2 parses
/// MJCF with tinyxml2, which rejects element nesting deeper than about 100;
/// the arm is one nested body per segment (4N) plus the XML levels around it.
pub const MAX_SEGMENTS: usize = 23;

/// Errors in an arm description or a requested discretization.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ArmError {
    /// A parameter is out of its allowed range (the field as `arm.<name>`).
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// Too few or too many segments.
    #[error("segments = {0} is out of range: allowed 1..={MAX_SEGMENTS} (MuJoCo 2.2's XML parser nests at most ~100 elements and the arm is one nested body per segment)")]
    Segments(usize),
}

/// A planar soft arm of identical actuators in series, in SI units.
///
/// Defaults behave like SoMoGym's arm: full torque bends one actuator by
/// 2.86 rad. Unlike SoMo's undamped arm, joint damping is set so a step
/// response settles well within a 1 s episode (see `damping_time_s`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Total arm length, m (SoMoGym: 10 length units).
    pub length_m: f64,
    /// Number of actuators in series; each bends about one axis.
    pub actuators: usize,
    /// Cross-section radius, m (for geometry, contact and rotary inertia).
    pub radius_m: f64,
    /// Total arm mass, kg.
    pub mass_kg: f64,
    /// Bending stiffness EI of the continuous arm, N m^2.
    pub bending_stiffness_n_m2: f64,
    /// Joint damping divided by joint stiffness, s. The same at every N,
    /// which keeps Euler stable at any N while dt < 2x this. 0.04 s damps the
    /// first bending mode (~4 Hz) at a ratio of about 0.5: a step response
    /// settles in about 0.3 s.
    pub damping_time_s: f64,
    /// Bend of one actuator (rad) when it applies its full torque to a free
    /// arm. Sets max torque = max_bend_rad * EI / L_actuator.
    pub max_bend_rad: f64,
    /// A second bending axis per actuator (SoMo's non-planar actuator, the
    /// in-hand finger's side axis): None for an arm that bends in a plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side_axis: Option<SideAxis>,
    /// Where the first axis's hinge lines pass, m along `lateral` from the
    /// centre line (SoMo's `neutral_axis_offset`: a finger's inextensible
    /// layer bends, the centre line lengthens or shortens). 0 = on it.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub neutral_axis_offset_m: f64,
    /// Cross-section width along the first hinge axis, m, for a stadium
    /// section (2 x radius thick, this wide); None for a round one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// A rigid fingertip sphere on the arm's end; None for a bare tip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<TipSpec>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The second bending axis: `lateral` itself, so it bends the arm out of
/// the first axis's plane, with its own bending stiffness and torque.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideAxis {
    /// Bending stiffness EI about this axis, N m^2.
    pub bending_stiffness_n_m2: f64,
    /// Bend of one free actuator at full torque about this axis, rad.
    pub max_bend_rad: f64,
    /// Where its hinges sit.
    #[serde(default)]
    pub layout: HingeLayout,
}

/// How the two axes' hinges share the segment boundaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HingeLayout {
    /// Both axes at every boundary (a universal joint at each segment
    /// midpoint): each axis alone is the planar chain, converging as 1/N^2.
    #[default]
    Coincident,
    /// SoMo's: the boundaries take the axes in turn. Each axis's hinges sit a
    /// quarter of its spacing off its own midpoints, which converges as 1/N.
    Alternating,
}

/// The fingertip: a rigid sphere fixed to the arm's last segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipSpec {
    /// Sphere radius, m.
    pub radius_m: f64,
    /// Its mass, kg.
    pub mass_kg: f64,
    /// Its centre from the arm's end, m: (lateral, along) in the last
    /// segment's frame.
    pub offset_m: [f64; 2],
}

/// One hinge axis of an actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// The first: about `along x lateral` (the planar arm's only one).
    Bend,
    /// The second: about `lateral`.
    Side,
}

impl Default for ArmSpec {
    fn default() -> Self {
        ArmSpec {
            length_m: 0.1,
            actuators: 4,
            radius_m: 0.005,
            mass_kg: 0.01,
            bending_stiffness_n_m2: 5.0e-4,
            damping_time_s: 0.04,
            max_bend_rad: 2.86,
            side_axis: None,
            neutral_axis_offset_m: 0.0,
            width_m: None,
            tip: None,
        }
    }
}

/// The arm cut into `segments` rigid pieces per actuator, with the joint
/// constants that make the chain converge to the continuous beam.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretization {
    /// Segments per actuator, N.
    pub segments: usize,
    /// Number of hinge joints in the whole arm (actuators x N).
    pub joints: usize,
    /// Length of one segment, m (L_actuator / N).
    pub segment_length_m: f64,
    /// Hinge stiffness, N m / rad: EI * N / L_actuator.
    pub joint_stiffness_n_m_per_rad: f64,
    /// Hinge damping, N m s / rad: stiffness x damping_time_s.
    pub joint_damping_n_m_s_per_rad: f64,
    /// Mass of one full segment, kg.
    pub segment_mass_kg: f64,
    /// The side axis's hinges: (stiffness N m/rad, damping N m s/rad,
    /// layout); None for a planar arm.
    pub side: Option<(f64, f64, HingeLayout)>,
}

impl ArmSpec {
    /// Checks every field; the message names the field and its range.
    pub fn validate(&self) -> Result<(), ArmError> {
        let check = |field: &str, value: f64, ok: bool, allowed: &str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(ArmError::OutOfRange(OutOfRange::new(
                    format!("arm.{field}"),
                    value,
                    allowed,
                )))
            }
        };
        check(
            "length_m",
            self.length_m,
            self.length_m > 0.0 && self.length_m <= 10.0,
            "0 < length_m <= 10",
        )?;
        check(
            "actuators",
            self.actuators as f64,
            (1..=8).contains(&self.actuators),
            "1..=8",
        )?;
        check(
            "radius_m",
            self.radius_m,
            self.radius_m > 0.0 && self.radius_m < self.length_m,
            "0 < radius_m < length_m",
        )?;
        check("mass_kg", self.mass_kg, self.mass_kg > 0.0, "mass_kg > 0")?;
        check(
            "bending_stiffness_n_m2",
            self.bending_stiffness_n_m2,
            self.bending_stiffness_n_m2 > 0.0,
            "bending_stiffness_n_m2 > 0",
        )?;
        check(
            "damping_time_s",
            self.damping_time_s,
            self.damping_time_s >= 0.0 && self.damping_time_s <= 10.0,
            "0 <= damping_time_s <= 10",
        )?;
        check(
            "max_bend_rad",
            self.max_bend_rad,
            self.max_bend_rad > 0.0,
            "max_bend_rad > 0",
        )?;
        if let Some(side) = &self.side_axis {
            check(
                "side_axis.bending_stiffness_n_m2",
                side.bending_stiffness_n_m2,
                side.bending_stiffness_n_m2 > 0.0,
                "bending_stiffness_n_m2 > 0",
            )?;
            check(
                "side_axis.max_bend_rad",
                side.max_bend_rad,
                side.max_bend_rad > 0.0,
                "max_bend_rad > 0",
            )?;
        }
        let half_width = 0.5 * self.width_m.unwrap_or(2.0 * self.radius_m);
        check(
            "neutral_axis_offset_m",
            self.neutral_axis_offset_m,
            self.neutral_axis_offset_m.abs() < self.radius_m,
            "|neutral_axis_offset_m| < radius_m (inside the section)",
        )?;
        if let Some(width) = self.width_m {
            check(
                "width_m",
                width,
                width >= 2.0 * self.radius_m && width < self.length_m,
                "2 x radius_m <= width_m < length_m",
            )?;
        }
        if let Some(tip) = &self.tip {
            check(
                "tip.radius_m",
                tip.radius_m,
                tip.radius_m > 0.0 && tip.radius_m < self.length_m,
                "0 < radius_m < length_m",
            )?;
            check(
                "tip.mass_kg",
                tip.mass_kg,
                tip.mass_kg >= 0.0,
                "mass_kg >= 0",
            )?;
            for (k, &o) in tip.offset_m.iter().enumerate() {
                check(
                    &format!("tip.offset_m[{k}]"),
                    o,
                    o.abs() <= tip.radius_m + half_width,
                    "|offset| <= the tip's radius + half the section",
                )?;
            }
        }
        Ok(())
    }

    /// Length of one actuator, m.
    pub fn actuator_length_m(&self) -> f64 {
        self.length_m / self.actuators as f64
    }

    /// Mass of one actuator, kg.
    pub fn actuator_mass_kg(&self) -> f64 {
        self.mass_kg / self.actuators as f64
    }

    /// Full actuator torque, N m: the moment that bends a free actuator by
    /// `max_bend_rad`.
    pub fn max_torque_n_m(&self) -> f64 {
        self.max_bend_rad * self.bending_stiffness_n_m2 / self.actuator_length_m()
    }

    /// Full torque about the side axis, N m (None for a planar arm).
    pub fn side_max_torque_n_m(&self) -> Option<f64> {
        self.side_axis
            .as_ref()
            .map(|s| s.max_bend_rad * s.bending_stiffness_n_m2 / self.actuator_length_m())
    }

    /// The joint constants at `segments` per actuator. Each axis's hinge
    /// stiffness is EI x (its hinges per actuator) / L_actuator: springs in
    /// series, so a moment M bends an actuator by M L / EI at every N.
    pub fn discretize(&self, segments: usize) -> Result<Discretization, ArmError> {
        if segments == 0 || segments > MAX_SEGMENTS {
            return Err(ArmError::Segments(segments));
        }
        self.validate()?;
        let alternating = matches!(
            &self.side_axis,
            Some(SideAxis {
                layout: HingeLayout::Alternating,
                ..
            })
        );
        if alternating && segments < 2 {
            return Err(ArmError::Segments(segments));
        }
        let n = segments as f64;
        let l_act = self.actuator_length_m();
        // Alternating: boundaries 0, 2, 4.. bend, 1, 3.. side.
        let (bend_hinges, side_hinges) = if alternating {
            (segments.div_ceil(2) as f64, (segments / 2) as f64)
        } else {
            (n, n)
        };
        let stiffness = self.bending_stiffness_n_m2 * bend_hinges / l_act;
        let side = self.side_axis.as_ref().map(|s| {
            let k = s.bending_stiffness_n_m2 * side_hinges / l_act;
            (k, k * self.damping_time_s, s.layout)
        });
        Ok(Discretization {
            segments,
            joints: segments * self.actuators,
            segment_length_m: l_act / n,
            joint_stiffness_n_m_per_rad: stiffness,
            joint_damping_n_m_s_per_rad: stiffness * self.damping_time_s,
            segment_mass_kg: self.actuator_mass_kg() / n,
            side,
        })
    }
}

impl Discretization {
    /// Arc length (m, from the base) of each hinge: segment midpoints, so a
    /// half segment stands at each end of the arm. This placement converges
    /// to the continuous beam as 1/N^2 (joints at segment starts only as 1/N).
    pub fn joint_arc_m(&self) -> Vec<f64> {
        (0..self.joints)
            .map(|j| (j as f64 + 0.5) * self.segment_length_m)
            .collect()
    }

    /// Which actuator drives joint `j`.
    pub fn actuator_of_joint(&self, j: usize) -> usize {
        j / self.segments
    }

    /// The hinge axes at segment boundary `j` (`joints` boundaries), in
    /// their order in the body: the first axis only on a planar arm.
    pub fn axes_at(&self, j: usize) -> &'static [Axis] {
        match self.side {
            None => &[Axis::Bend],
            Some((_, _, HingeLayout::Coincident)) => &[Axis::Bend, Axis::Side],
            Some((_, _, HingeLayout::Alternating)) if (j % self.segments).is_multiple_of(2) => {
                &[Axis::Bend]
            }
            Some((_, _, HingeLayout::Alternating)) => &[Axis::Side],
        }
    }

    /// Number of hinge degrees of freedom (boundaries x their axes).
    pub fn hinge_dofs(&self) -> usize {
        (0..self.joints).map(|j| self.axes_at(j).len()).sum()
    }

    /// The name of the hinge about `axis` at boundary `j`: `a<actuator>s<k>`
    /// for the first axis (the planar arm's names), `..._side` for the second.
    pub fn hinge_name(&self, j: usize, axis: Axis) -> String {
        let base = format!("a{}s{}", self.actuator_of_joint(j), j % self.segments);
        match axis {
            Axis::Bend => base,
            Axis::Side => format!("{base}_side"),
        }
    }

    /// (stiffness N m/rad, damping N m s/rad) of a hinge about `axis`.
    pub fn hinge_constants(&self, axis: Axis) -> (f64, f64) {
        match (axis, self.side) {
            (Axis::Side, Some((k, c, _))) => (k, c),
            _ => (
                self.joint_stiffness_n_m_per_rad,
                self.joint_damping_n_m_s_per_rad,
            ),
        }
    }
}
