//! The in-hand scene as MJCF: four two-axis fingers (one finger spec,
//! instanced per base pose with the prefixes `f0_`..`f3_`, as MuJoCo
//! Menagerie's hands are), the palm, the cube, and their contacts as
//! explicit pairs, with a header that states every number.

use super::physics::PhysicsOptions;
use crate::arm::chain::{arm_class, write_actuation, write_arm_defaults, write_chain};
use crate::arm::{pair_friction, ArmError, ArmSpec, Axis, ContactSkin, Discretization, PlaneFrame};
use crate::task::in_hand_geometry::{
    self as hand, finger_frame, finger_prefix, pybullet_friction, CubeSpec, PalmSpec, FINGERS,
};
use crate::xml::{num, nums, XmlWriter};

/// Everything needed to write the in-hand scene.
#[derive(Debug, Clone, PartialEq)]
pub struct HandScene {
    /// Model name (`in_hand_manipulation_n05`).
    pub name: String,
    /// One finger (the config's `arm`: one actuator with a side axis).
    pub finger: ArmSpec,
    /// Segments per finger, N.
    pub segments: usize,
    /// Gravity, m/s^2.
    pub gravity_m_s2: [f64; 3],
    /// Solver settings.
    pub physics: PhysicsOptions,
    /// The fingers' skin (spheres per row along a finger, two rows).
    pub skin: ContactSkin,
    /// The palm.
    pub palm: PalmSpec,
    /// The cube.
    pub cube: CubeSpec,
}

/// Spheres on the palm's top face that the cube rests on: a ring at 2/3 of
/// the palm's radius, where a flat disc's torsional friction acts (a
/// uniformly pressed disc resists turning with mu N 2R/3), so the cube turns
/// against SoMoGym's resistance. MuJoCo 2.2 collides a box with a cylinder
/// at one point (its general convex test), on which a cube does not rest.
const PALM_RING_SPHERES: usize = 8;
/// Their radius, m (their tops are the palm's top face).
const PALM_RING_RADIUS_M: f64 = 0.004;

/// Writes the scene as MJCF text.
pub fn write_hand_scene(scene: &HandScene) -> Result<String, ArmError> {
    write_hand(scene, &(0..FINGERS).collect::<Vec<_>>(), true)
}

/// The hand's contact islands, each solved alone while every contact is
/// between its bodies (`mujoco::Model::set_contact_islands`): the cube with
/// the palm and its ring, and that with every set of one to three fingers
/// (the scene without the other fingers, the same options). Four fingers
/// are the whole scene.
pub fn write_hand_islands(scene: &HandScene) -> Result<Vec<String>, ArmError> {
    (0..(1usize << FINGERS) - 1)
        .map(|mask| {
            let fingers: Vec<usize> = (0..FINGERS).filter(|i| mask & (1 << i) != 0).collect();
            write_hand(scene, &fingers, false)
        })
        .collect()
}

/// The scene with `fingers` (indices 0-3): the whole scene, header and
/// motors included, or (`whole` false) a contact island of it.
fn write_hand(scene: &HandScene, fingers: &[usize], whole: bool) -> Result<String, ArmError> {
    let disc = scene.finger.discretize(scene.segments)?;
    if scene.finger.actuators != 1 || disc.side.is_none() {
        return Err(ArmError::OutOfRange(crate::value_error::OutOfRange::new(
            "arm.actuators",
            scene.finger.actuators as f64,
            "a finger is one actuator with a side_axis",
        )));
    }
    let frames: Vec<PlaneFrame> = fingers.iter().map(|&i| finger_frame(i)).collect();
    let prefixes: Vec<String> = fingers.iter().map(|&i| finger_prefix(i)).collect();
    let p = &scene.physics;
    let mut w = XmlWriter::default();
    let name = if whole {
        w.comment(&header_lines(scene, &disc));
        scene.name.clone()
    } else {
        let with: Vec<String> = fingers.iter().map(|i| format!("f{i}")).collect();
        w.comment(&[
            format!(
                "A contact island of {}: the palm, its ring, the cube and fingers [{}],",
                scene.name,
                with.join(", ")
            ),
            "solved alone while every contact is between them (generated, not a scene to edit)."
                .into(),
        ]);
        format!("{}_island_{}", scene.name, with.join(""))
    };
    w.open("mujoco", &[("model", name)]);
    w.leaf(
        "compiler",
        &[
            ("angle", "radian".into()),
            ("inertiafromgeom", "false".into()),
        ],
    );
    if !whole {
        // A contact per pair at most, 3 rows each under elliptic cones: a
        // small state (MuJoCo's default sizes it for any scene, ~5 MB; the
        // stack follows njmax).
        let pairs = PALM_RING_SPHERES
            + fingers.len()
                * (scene.skin.spheres * skin_rows(&scene.finger)
                    + usize::from(scene.finger.tip.is_some()));
        w.leaf(
            "size",
            &[
                ("njmax", (3 * pairs).to_string()),
                ("nconmax", pairs.to_string()),
            ],
        );
    }
    w.open(
        "option",
        &[
            ("timestep", num(p.timestep_s)),
            ("integrator", p.integrator.mjcf_name().into()),
            ("gravity", nums(&scene.gravity_m_s2)),
            ("solver", p.solver.mjcf_name().into()),
            ("iterations", p.solver_iterations.to_string()),
            ("tolerance", num(p.solver_tolerance)),
            // An island's Newton solve updates its factor row by row: dense
            // rows cost nv^2 each, where a finger's sparse ones cost its
            // chain (MuJoCo's "auto" picks dense below 60 dofs).
            (
                "jacobian",
                if whole {
                    p.jacobian.mjcf_name().into()
                } else {
                    "sparse".into()
                },
            ),
            ("cone", "elliptic".into()),
        ],
    );
    if p.disable_contacts {
        w.leaf("flag", &[("contact", "disable".into())]);
    }
    w.close();

    w.open("default", &[]);
    // Only the pairs below collide: every geom's bit masks are 0.
    w.leaf(
        "geom",
        &[("contype", "0".into()), ("conaffinity", "0".into())],
    );
    let damping = [
        p.hinge_damping_about(&disc, Axis::Bend),
        p.hinge_damping_about(&disc, Axis::Side),
    ];
    for (frame, prefix) in frames.iter().zip(&prefixes) {
        w.open("default", &[("class", arm_class(prefix))]);
        write_arm_defaults(&mut w, frame, &scene.finger, &disc, damping, None, prefix);
        w.close();
    }
    if !fingers.is_empty() {
        w.open("default", &[("class", "skin".into())]);
        w.leaf("pair", &scene.skin.pair_attributes());
        w.close();
    }
    w.close();

    w.open("worldbody", &[]);
    for (&i, frame) in fingers.iter().zip(&frames) {
        write_base_box(&mut w, i, frame);
    }
    write_palm(&mut w, &scene.palm);
    write_cube(&mut w, &scene.cube);
    for (frame, prefix) in frames.iter().zip(&prefixes) {
        write_chain(
            &mut w,
            frame,
            &scene.finger,
            &disc,
            Some(&scene.skin),
            prefix,
        );
    }
    w.close();

    if !p.disable_contacts {
        write_pairs(&mut w, scene, &prefixes);
    }
    if whole {
        let arms: Vec<(&ArmSpec, &Discretization, &str)> = prefixes
            .iter()
            .map(|prefix| (&scene.finger, &disc, prefix.as_str()))
            .collect();
        write_actuation(&mut w, &arms);
    }
    Ok(w.finish())
}

/// A finger's base box (a world geom: SoMoGym's bases are static), under
/// the finger's root, turned as the finger.
fn write_base_box(w: &mut XmlWriter, i: usize, frame: &PlaneFrame) {
    let centre: [f64; 3] =
        std::array::from_fn(|k| frame.origin_m[k] - frame.along[k] * hand::BASE_HALF_M[2]);
    let y = frame.lateral.map(|x| -x);
    w.leaf(
        "geom",
        &[
            ("name", format!("{}base_box", finger_prefix(i))),
            ("type", "box".into()),
            ("size", nums(&hand::BASE_HALF_M)),
            ("pos", nums(&centre)),
            (
                "xyaxes",
                format!("{} {}", nums(&frame.hinge_axis()), nums(&y)),
            ),
            ("rgba", "0.1 0.8 0.1 1".into()),
        ],
    );
}

fn write_palm(w: &mut XmlWriter, palm: &PalmSpec) {
    w.leaf(
        "geom",
        &[
            ("name", "palm".into()),
            ("type", "cylinder".into()),
            ("size", nums(&[palm.radius_m, palm.half_height_m])),
            ("pos", nums(&[0.0, 0.0, palm.centre_z_m])),
            ("rgba", "0.5 0.5 1 1".into()),
        ],
    );
    let ring_m = 2.0 / 3.0 * palm.radius_m;
    let z = palm.top_z_m() - PALM_RING_RADIUS_M;
    for k in 0..PALM_RING_SPHERES {
        let a = std::f64::consts::TAU * k as f64 / PALM_RING_SPHERES as f64;
        w.leaf(
            "geom",
            &[
                ("name", format!("palm_ring{k}")),
                ("type", "sphere".into()),
                ("size", num(PALM_RING_RADIUS_M)),
                ("pos", nums(&[ring_m * a.cos(), ring_m * a.sin(), z])),
                ("group", "3".into()),
                ("rgba", "0.5 0.5 1 0.3".into()),
            ],
        );
    }
}

fn write_cube(w: &mut XmlWriter, cube: &CubeSpec) {
    let half = 0.5 * cube.edge_m;
    w.open(
        "body",
        &[
            ("name", "cube".into()),
            ("pos", nums(&[0.0, 0.0, cube.start_z_m])),
        ],
    );
    w.leaf("freejoint", &[("name", "cube".into())]);
    w.leaf(
        "inertial",
        &[
            ("pos", "0 0 0".into()),
            ("mass", num(cube.mass_kg)),
            ("diaginertia", nums(&[cube.inertia_kg_m2; 3])),
        ],
    );
    w.leaf(
        "geom",
        &[
            ("name", "cube".into()),
            ("type", "box".into()),
            ("size", nums(&[half, half, half])),
            ("rgba", "0 0.8 0.3 1".into()),
        ],
    );
    w.close();
}

/// The cube on the palm's ring, then every skin sphere and fingertip of
/// each finger with the cube.
fn write_pairs(w: &mut XmlWriter, scene: &HandScene, prefixes: &[String]) {
    w.open("contact", &[]);
    let palm_friction = pybullet_friction(scene.cube.friction, scene.palm.friction);
    for k in 0..PALM_RING_SPHERES {
        w.leaf(
            "pair",
            &[
                ("geom1", "cube".into()),
                ("geom2", format!("palm_ring{k}")),
                ("condim", "3".into()),
                ("friction", pair_friction(palm_friction)),
            ],
        );
    }
    let rows = skin_rows(&scene.finger);
    for prefix in prefixes {
        for k in 0..scene.skin.spheres * rows {
            w.leaf(
                "pair",
                &[
                    ("class", "skin".into()),
                    ("geom1", format!("{prefix}skin{k}")),
                    ("geom2", "cube".into()),
                ],
            );
        }
        if scene.finger.tip.is_some() {
            w.leaf(
                "pair",
                &[
                    ("class", "skin".into()),
                    ("geom1", format!("{prefix}fingertip")),
                    ("geom2", "cube".into()),
                ],
            );
        }
    }
    w.close();
}

/// Rows of skin spheres a finger carries (two on a stadium section).
pub fn skin_rows(finger: &ArmSpec) -> usize {
    match finger.width_m {
        Some(width) if width > 2.0 * finger.radius_m => 2,
        _ => 1,
    }
}

fn header_lines(scene: &HandScene, disc: &Discretization) -> Vec<String> {
    let f = &scene.finger;
    let side = f.side_axis.as_ref();
    let ei_side = side.map_or(0.0, |s| s.bending_stiffness_n_m2);
    let (k_side, c_side, layout) = disc.side.unwrap_or((0.0, 0.0, Default::default()));
    let scale2 = hand::SOMO_SCALE * hand::SOMO_SCALE;
    let per_axis_somo = 5.0;
    let cube = &scene.cube;
    let palm = &scene.palm;
    let mut lines = vec![
        format!(
            "complexity-curriculum scene '{}': SoMoGym's in-hand manipulation; four soft fingers bending about two axes turn a cube on a palm",
            scene.name
        ),
        "Generated by `complexity-curriculum mjcf`; edit the spec, not this file. SI units (SoMo's world is 20x: lengths / 20, torques and stiffnesses / 400, masses as they are).".into(),
        format!(
            "Finger: {} m long, stadium section {} m wide x {} m thick, mass {} kg; one actuator, two bending axes",
            num(f.length_m),
            num(f.width_m.unwrap_or(2.0 * f.radius_m)),
            num(2.0 * f.radius_m),
            num(f.mass_kg)
        ),
        format!(
            "EI per axis: bend (about the base's x, closing on the cube) {} N m^2, side {} N m^2: SoMo's joint stiffnesses 87.43 and 414.86 at 5 joints per axis, k L / (400 x 5); its calibration note derives them from the hardware's tip stiffnesses K_g 6.12 and K_s 29.05 N/m (a cantilever of those has EI = K L^3 / 3 = {} and {} N m^2: SoMo's finger is {}x stiffer under a pure moment)",
            num(f.bending_stiffness_n_m2),
            num(ei_side),
            num(6.12 * f.length_m.powi(3) / 3.0),
            num(29.05 * f.length_m.powi(3) / 3.0),
            num(f.bending_stiffness_n_m2 / (6.12 * f.length_m.powi(3) / 3.0))
        ),
        format!(
            "Neutral axis: the bend hinges turn about lines {} m along `lateral` from the centre line (SoMo's neutral_axis_offset 0.12, toward the palm); damping = stiffness x {} s on both axes (SoMo has none)",
            num(f.neutral_axis_offset_m),
            num(f.damping_time_s)
        ),
        format!(
            "Discretization: N = {} segments per finger, {} layout: {} bend and {} side hinges at segment midpoints",
            disc.segments,
            match layout {
                crate::arm::HingeLayout::Coincident => "coincident (both axes at every boundary)",
                crate::arm::HingeLayout::Alternating => "alternating (SoMo's: the boundaries take the axes in turn)",
            },
            (0..disc.joints).filter(|&j| disc.axes_at(j).contains(&Axis::Bend)).count(),
            (0..disc.joints).filter(|&j| disc.axes_at(j).contains(&Axis::Side)).count(),
        ),
        format!(
            "Per hinge: bend stiffness {} N m/rad, damping {} N m s/rad; side stiffness {} N m/rad, damping {} N m s/rad (EI x hinges per axis / L; SoMo at N=10: {} and {} in its units)",
            num(disc.joint_stiffness_n_m_per_rad),
            num(disc.joint_damping_n_m_s_per_rad),
            num(k_side),
            num(c_side),
            num(f.bending_stiffness_n_m2 * per_axis_somo / f.length_m * scale2),
            num(ei_side * per_axis_somo / f.length_m * scale2),
        ),
        format!(
            "Per segment: length {} m, mass {} kg (half of each at the two ends); physical box inertia (SoMo's link inertia 0.0152 is ~190x a solid link's)",
            num(disc.segment_length_m),
            num(disc.segment_mass_kg)
        ),
    ];
    if let Some(tip) = &f.tip {
        lines.push(format!(
            "Fingertip: sphere of radius {} m, mass {} kg, centre {} m along and {} m along `lateral` from the finger's end",
            num(tip.radius_m),
            num(tip.mass_kg),
            num(tip.offset_m[1]),
            num(tip.offset_m[0])
        ));
    }
    lines.extend([
        format!(
            "Actuation: 8 motors (per finger: bend `f<i>_act0`, side `f<i>_act0_side`) on fixed tendons (coefficient 1 on each hinge of the axis); full torque {} / {} N m (SoMoGym's torque_multiplier 65 / 400) bends a free finger by {} / {} rad",
            num(f.max_torque_n_m()),
            num(f.side_max_torque_n_m().unwrap_or(0.0)),
            num(f.max_bend_rad),
            num(side.map_or(0.0, |s| s.max_bend_rad))
        ),
        format!(
            "Hand: finger bases (box {} m) at (0, -0.035), (0.035, 0), (0, 0.035), (-0.035, 0) m, yawed 0/90/180/270 degrees, tilted {} degrees outward; palm cylinder radius {} m, top at {} m",
            nums(&hand::BASE_HALF_M.map(|h| 2.0 * h)),
            num(hand::FINGER_TILT_DEG),
            num(palm.radius_m),
            num(palm.top_z_m())
        ),
        format!(
            "Cube: edge {} m, mass {} kg, inertia {} kg m^2 about each axis (SoMoGym's 0.5 / 400, 300x a solid cube's), resting on the palm at z {} m",
            num(cube.edge_m),
            num(cube.mass_kg),
            num(cube.inertia_kg_m2),
            num(cube.start_z_m)
        ),
        format!(
            "Contact (pairs only, every geom's bit masks 0): each finger's skin of {} x {} spheres of radius {} m (two rows across the stadium, every {} m of arc; geoms f<i>_skin..) and its fingertip with the cube, friction {} (PyBullet multiplies a pair's frictions: finger 3 x cube 1.2), solref {} s, solimp {} {}; the cube on {} spheres of radius {} m at 2/3 of the palm's radius (a disc's torsional friction), friction {} (cube 1.2 x palm 0.15), MuJoCo's default softness; elliptic cones (PyBullet's cone friction); no restitution (PyBullet multiplies the fingers' 0.7 by the cube's 0); fingers do not touch the palm or each other",
            scene.skin.spheres,
            skin_rows(f),
            num(f.radius_m),
            num(f.length_m / scene.skin.spheres as f64),
            num(scene.skin.friction),
            num(scene.skin.timeconst_s),
            num(scene.skin.impedance[0]),
            num(scene.skin.impedance[1]),
            PALM_RING_SPHERES,
            num(PALM_RING_RADIUS_M),
            num(pybullet_friction(cube.friction, palm.friction))
        ),
        format!(
            "Physics: dt {} s, integrator {}, solver {}, gravity {} m/s^2{}",
            num(scene.physics.timestep_s),
            scene.physics.integrator.mjcf_name(),
            scene.physics.solver.mjcf_name(),
            nums(&scene.gravity_m_s2),
            if scene.physics.spring_midpoint > 0.0 {
                format!(
                    "; hinge damping written as {} / {} N m s/rad: + {} x dt x stiffness, the spring-midpoint correction of Euler's step",
                    num(scene.physics.hinge_damping_about(disc, Axis::Bend)),
                    num(scene.physics.hinge_damping_about(disc, Axis::Side)),
                    num(scene.physics.spring_midpoint)
                )
            } else {
                String::new()
            }
        ),
    ]);
    lines
}
