//! The continuous arm's closed-form answer the discretized one converges to:
//! its tip under a constant moment on its first actuator about one axis.

use super::plane::PlaneFrame;
use super::spec::{ArmSpec, Axis};
use nalgebra::Vector3;

/// World position of the tip (the centre line's end) of `arm` resting in
/// `frame` when its first actuator carries a constant moment `moment_n_m`
/// about `axis` and nothing else acts (no gravity, no contact): that
/// actuator bends to a circular arc of curvature M / EI, the rest of the arm
/// continues straight along its end tangent. About the bend axis the arc is
/// the neutral axis's (`neutral_axis_offset_m` along `lateral`), and the
/// centre line ends that offset from it, across the end's section.
pub fn tip_under_moment_m(
    arm: &ArmSpec,
    frame: &PlaneFrame,
    axis: Axis,
    moment_n_m: f64,
) -> [f64; 3] {
    let along = Vector3::from(frame.along);
    let lateral = Vector3::from(frame.lateral);
    let bend_axis = along.cross(&lateral);
    let (stiffness, offset, toward) = match axis {
        // A positive bend turns `along` toward `lateral`.
        Axis::Bend => (
            arm.bending_stiffness_n_m2,
            arm.neutral_axis_offset_m,
            lateral,
        ),
        // A positive side turn (about `lateral`) turns `along` toward -bend axis.
        Axis::Side => (
            arm.side_axis
                .as_ref()
                .map_or(arm.bending_stiffness_n_m2, |s| s.bending_stiffness_n_m2),
            0.0,
            -bend_axis,
        ),
    };
    let l_act = arm.actuator_length_m();
    let kappa = moment_n_m / stiffness;
    let theta = kappa * l_act;
    let (along_part, toward_part) = if kappa.abs() < 1e-12 {
        (l_act, 0.0)
    } else {
        (theta.sin() / kappa, (1.0 - theta.cos()) / kappa)
    };
    let tangent = along * theta.cos() + toward * theta.sin();
    // The section's `lateral` after the bend (a side turn leaves it alone).
    let lateral_end = match axis {
        Axis::Bend => lateral * theta.cos() - along * theta.sin(),
        Axis::Side => lateral,
    };
    let neutral_start = Vector3::from(frame.origin_m) + lateral * offset;
    let neutral_end = neutral_start
        + along * along_part
        + toward * toward_part
        + tangent * (arm.length_m - l_act);
    (neutral_end - lateral_end * offset).into()
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRAME: PlaneFrame = PlaneFrame {
        origin_m: [0.0, 0.0, 0.0],
        lateral: [0.0, 1.0, 0.0],
        along: [0.0, 0.0, -1.0],
    };

    #[test]
    fn a_quarter_circle_ends_one_radius_over_and_an_inner_neutral_axis_lengthens_it() {
        let arm = ArmSpec {
            actuators: 1,
            ..ArmSpec::default()
        };
        // M L / EI = pi / 2: a quarter circle of radius 2 L / pi.
        let m = std::f64::consts::FRAC_PI_2 * arm.bending_stiffness_n_m2 / arm.length_m;
        let r = 2.0 * arm.length_m / std::f64::consts::PI;
        let tip = tip_under_moment_m(&arm, &FRAME, Axis::Bend, m);
        assert!(
            (tip[1] - r).abs() < 1e-12 && (tip[2] + r).abs() < 1e-12,
            "{tip:?}"
        );
        // The neutral axis 1 mm toward `lateral` (inside the bend): the
        // centre line lies outside it, on a radius 1 mm larger about a centre
        // 1 mm further over.
        let offset = ArmSpec {
            neutral_axis_offset_m: 0.001,
            ..arm.clone()
        };
        let tip = tip_under_moment_m(&offset, &FRAME, Axis::Bend, m);
        assert!((tip[1] - r - 0.001).abs() < 1e-12, "{tip:?}");
        assert!((tip[2] + r + 0.001).abs() < 1e-12, "{tip:?}");
    }
}
