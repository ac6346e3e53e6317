//! SoMoGym's hand (InHandManipulation): four fingers on fixed bases around a
//! palm cylinder with a cube resting on it, in SI units (SoMo's world is 20x
//! larger: lengths / 20, torques and stiffnesses / 400, masses as they are).
//! From GrauleM/somogym `environments/InHandManipulation/InHandManipulation.py`
//! and its `definitions/` (IHM_finger.yaml, cube.urdf, palm.urdf).

use crate::arm::{ArmSpec, HingeLayout, PlaneFrame, SideAxis, TipSpec};
use nalgebra::{Rotation3, Vector3};

/// SoMo's world scale: its lengths are 20x SI metres.
pub const SOMO_SCALE: f64 = 20.0;

/// Number of fingers.
pub const FINGERS: usize = 4;

/// Where each finger's base box sits (its bottom centre), m: SoMoGym's
/// `start_positions` [0, -0.7, 0], [0.7, 0, 0], [0, 0.7, 0], [-0.7, 0, 0].
pub const FINGER_BASE_M: [[f64; 3]; FINGERS] = [
    [0.0, -0.035, 0.0],
    [0.035, 0.0, 0.0],
    [0.0, 0.035, 0.0],
    [-0.035, 0.0, 0.0],
];

/// Each finger's yaw about world z, degrees (SoMoGym's Euler [15, 0, yaw]).
pub const FINGER_YAW_DEG: [f64; FINGERS] = [0.0, 90.0, 180.0, 270.0];

/// Every finger's tilt about its base's x axis, degrees: outward, away from
/// the palm.
pub const FINGER_TILT_DEG: f64 = 15.0;

/// The base box (SoMo's base_definition 0.64 x 0.64 x 0.2): half extents, m.
/// The finger starts on its top face.
pub const BASE_HALF_M: [f64; 3] = [0.016, 0.016, 0.005];

/// The palm: a static cylinder (palm.urdf: radius 0.4, length 1.0, centre at
/// z = 1.25).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PalmSpec {
    /// Radius, m.
    pub radius_m: f64,
    /// Half its height, m.
    pub half_height_m: f64,
    /// Height of its centre, m.
    pub centre_z_m: f64,
    /// Its lateral friction (SoMoGym's `palm_friction`).
    pub friction: f64,
}

/// SoMoGym's palm.
pub const PALM: PalmSpec = PalmSpec {
    radius_m: 0.02,
    half_height_m: 0.025,
    centre_z_m: 0.0625,
    friction: 0.15,
};

impl PalmSpec {
    /// Height of its top face, m.
    pub fn top_z_m(&self) -> f64 {
        self.centre_z_m + self.half_height_m
    }
}

/// The cube (cube.urdf: edge 1, mass 0.01, inertia 0.5 about each axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubeSpec {
    /// Edge length, m.
    pub edge_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Moment of inertia about each principal axis, kg m^2: SoMoGym's 0.5 in
    /// its units (/ 400), 300x a solid cube's m a^2 / 6. Kept: SoMoGym's
    /// results are with it (its code marks the value as a to-do).
    pub inertia_kg_m2: f64,
    /// Its lateral friction (SoMoGym's `box_friction_range` [1.2, 1.2]).
    pub friction: f64,
    /// Start: resting on the palm's top face, centre at this height, m
    /// (SoMoGym's box_start_pos z = 2.25).
    pub start_z_m: f64,
}

/// SoMoGym's cube.
pub const CUBE: CubeSpec = CubeSpec {
    edge_m: 0.05,
    mass_kg: 0.01,
    inertia_kg_m2: 0.5 / (SOMO_SCALE * SOMO_SCALE),
    friction: 1.2,
    start_z_m: 0.1125,
};

/// The fingers' lateral friction (SoMoGym's `modify_physics`: 3).
pub const FINGER_FRICTION: f64 = 3.0;

/// SoMoGym's finger restitution (0.7); PyBullet multiplies a pair's two, and
/// the cube's and palm's are 0, so no contact of the task bounces.
pub const FINGER_RESTITUTION: f64 = 0.7;

/// PyBullet's friction of a contact: the product of the two bodies'
/// lateral frictions (MuJoCo would take the larger; the scene writes the
/// product on each pair).
pub fn pybullet_friction(a: f64, b: f64) -> f64 {
    a * b
}

/// The frame finger `i` rests and bends in: its root on the base box's top
/// face, `along` its axis (world z tilted 15 degrees outward, then yawed),
/// `lateral` away from the palm (SoMo's finger -y), so the first axis's
/// positive torque opens the finger and a negative one closes it on the cube.
pub fn finger_frame(i: usize) -> PlaneFrame {
    let rotation = Rotation3::from_axis_angle(&Vector3::z_axis(), FINGER_YAW_DEG[i].to_radians())
        * Rotation3::from_axis_angle(&Vector3::x_axis(), FINGER_TILT_DEG.to_radians());
    let along = rotation * Vector3::z();
    let lateral = rotation * -Vector3::y();
    let root = Vector3::from(FINGER_BASE_M[i]) + along * (2.0 * BASE_HALF_M[2]);
    PlaneFrame {
        origin_m: root.into(),
        lateral: lateral.into(),
        along: along.into(),
    }
}

/// SoMoGym's finger (IHM_finger.yaml) in SI units, as the embedded config
/// writes it: EI per axis is SoMo's joint stiffness at 5 joints per axis as
/// k L / (400 x 5), the full torque 65 / 400 N m on both axes.
pub fn somogym_finger() -> ArmSpec {
    ArmSpec {
        length_m: 0.1,
        actuators: 1,
        radius_m: 0.0085,
        mass_kg: 0.0294,
        bending_stiffness_n_m2: 0.00437143,
        damping_time_s: 0.04,
        max_bend_rad: 3.71732,
        side_axis: Some(SideAxis {
            bending_stiffness_n_m2: 0.0207429,
            max_bend_rad: 0.783401,
            layout: HingeLayout::Coincident,
        }),
        neutral_axis_offset_m: -0.006,
        width_m: Some(0.023),
        tip: Some(TipSpec {
            radius_m: 0.015,
            mass_kg: 0.015,
            offset_m: [-0.005, 0.005],
        }),
    }
}

/// The name prefix of finger `i`'s parts (`f0_`..`f3_`).
pub fn finger_prefix(i: usize) -> String {
    format!("f{i}_")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_finger_is_somogyms_in_si_units() {
        let f = somogym_finger();
        let scale2 = SOMO_SCALE * SOMO_SCALE;
        // SoMo's joint stiffness at 5 joints per axis, and its torque 65.
        let k = |ei: f64| ei * 5.0 / f.length_m * scale2;
        assert!((k(f.bending_stiffness_n_m2) - 87.4286).abs() < 1e-3);
        let side = f.side_axis.as_ref().unwrap();
        assert!((k(side.bending_stiffness_n_m2) - 414.857).abs() < 1e-3);
        assert!((f.max_torque_n_m() * scale2 - 65.0).abs() < 1e-3);
        assert!((f.side_max_torque_n_m().unwrap() * scale2 - 65.0).abs() < 1e-3);
        assert!((f.mass_kg - 10.0 * 0.00294).abs() < 1e-12);
    }

    #[test]
    fn fingers_tilt_outward_and_their_first_axis_is_the_base_x_axis() {
        for i in 0..FINGERS {
            let f = finger_frame(i);
            let base = Vector3::from(FINGER_BASE_M[i]);
            let along = Vector3::from(f.along);
            // Tilted 15 degrees from vertical, away from the palm's axis.
            assert!((along.z - FINGER_TILT_DEG.to_radians().cos()).abs() < 1e-12);
            assert!(along.xy().dot(&base.xy()) > 0.0, "finger {i} tilts outward");
            // `lateral` points away from the palm (outward, and down).
            assert!(Vector3::from(f.lateral).xy().dot(&base.xy()) > 0.0);
            assert!(f.lateral[2] < 0.0);
            // SoMo's joint type 1 turns about the base's x axis (yawed).
            let yaw = FINGER_YAW_DEG[i].to_radians();
            let x = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
            assert!(
                (Vector3::from(f.hinge_axis()) - x).norm() < 1e-12,
                "finger {i}"
            );
        }
    }
}
