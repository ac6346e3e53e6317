//! The arm's MJCF: hinge and capsule defaults, the nested chain of
//! segment bodies, and one tendon-driven motor per actuator and axis.
//!
//! A planar arm has one hinge per segment boundary; an arm with a side axis
//! (a finger) has both axes' hinges there (or one of them, in turn), the
//! first axis's hinge lines `neutral_axis_offset_m` off the centre line. A
//! scene with several arms (the hand) writes each with its own name prefix.

use super::plane::PlaneFrame;
use super::skin::{write_skin_of_body, ContactSkin};
use super::spec::{ArmSpec, Axis, Discretization};
use crate::xml::{num, nums, XmlWriter};

/// The default class of the side axis's hinges of the arm named `prefix`.
pub fn side_class(prefix: &str) -> String {
    format!("{prefix}side")
}

/// The default class of every part of the arm named `prefix` (a scene with
/// several arms, whose hinge axes differ; the base body's `childclass`).
pub fn arm_class(prefix: &str) -> String {
    format!("{prefix}arm")
}

/// Writes `<default>`: every hinge about the plane's normal with the
/// segment's stiffness and `hinge_damping_n_m_s_per_rad[0]` (through the
/// neutral axis), the side axis's in class [`side_class`] with `[1]`, every
/// geom a capsule of the arm's radius colliding as `(contype, sliding
/// friction)` (None: with nothing; the scene passes None when a contact skin
/// collides instead); then `classes` writes the scene's own default classes
/// inside.
pub fn write_defaults(
    w: &mut XmlWriter,
    frame: &PlaneFrame,
    arm: &ArmSpec,
    disc: &Discretization,
    hinge_damping_n_m_s_per_rad: [f64; 2],
    contact: Option<(u32, f64)>,
    classes: impl FnOnce(&mut XmlWriter),
) {
    w.open("default", &[]);
    write_arm_defaults(
        w,
        frame,
        arm,
        disc,
        hinge_damping_n_m_s_per_rad,
        contact,
        "",
    );
    classes(w);
    w.close();
}

/// The leaves of an arm's defaults (see [`write_defaults`]), for the arm
/// named `prefix`; inside a `<default>` the caller opens (a scene with
/// several arms opens class [`arm_class`] for each).
pub fn write_arm_defaults(
    w: &mut XmlWriter,
    frame: &PlaneFrame,
    arm: &ArmSpec,
    disc: &Discretization,
    hinge_damping_n_m_s_per_rad: [f64; 2],
    contact: Option<(u32, f64)>,
    prefix: &str,
) {
    let mut joint = vec![
        ("type", "hinge".to_string()),
        ("axis", nums(&frame.hinge_axis())),
    ];
    if arm.neutral_axis_offset_m != 0.0 {
        joint.push((
            "pos",
            nums(&frame.lateral.map(|x| x * arm.neutral_axis_offset_m)),
        ));
    }
    joint.extend([
        ("stiffness", num(disc.joint_stiffness_n_m_per_rad)),
        ("damping", num(hinge_damping_n_m_s_per_rad[0])),
        ("springref", "0".into()),
    ]);
    w.leaf("joint", &joint);
    let mut geom = vec![
        ("type", "capsule".to_string()),
        ("size", num(arm.radius_m)),
        ("contype", contact.map_or(0, |c| c.0).to_string()),
        ("conaffinity", "0".into()),
    ];
    if let Some((_, friction)) = contact {
        geom.push(("friction", format!("{} 0.005 0.0001", num(friction))));
    }
    geom.push(("rgba", "0.85 0.55 0.2 1".into()));
    w.leaf("geom", &geom);
    if let Some((stiffness, _, _)) = disc.side {
        w.open("default", &[("class", side_class(prefix))]);
        w.leaf(
            "joint",
            &[
                ("axis", nums(&frame.lateral)),
                ("pos", "0 0 0".into()),
                ("stiffness", num(stiffness)),
                ("damping", num(hinge_damping_n_m_s_per_rad[1])),
            ],
        );
        w.close();
    }
}

/// Principal inertia of a solid cylinder (length `len`, radius `r`) about
/// the world axes, given its axis direction (a world axis).
fn cylinder_inertia(mass: f64, len: f64, r: f64, along: [f64; 3]) -> [f64; 3] {
    let axial = 0.5 * mass * r * r;
    let transverse = mass * (3.0 * r * r + len * len) / 12.0;
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = if along[i].abs() > 0.5 {
            axial
        } else {
            transverse
        };
    }
    out
}

/// Principal inertia of a solid box (`len` along `along`, `width` along
/// `across`, `thick` along the third world axis) about the world axes.
fn box_inertia(
    mass: f64,
    (len, width, thick): (f64, f64, f64),
    along: [f64; 3],
    across: [f64; 3],
) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        // The extent along world axis i, then the inertia about it.
        let extent = |axis: usize| {
            if along[axis].abs() > 0.5 {
                len
            } else if across[axis].abs() > 0.5 {
                width
            } else {
                thick
            }
        };
        let (a, b) = ((i + 1) % 3, (i + 2) % 3);
        *o = mass * (extent(a).powi(2) + extent(b).powi(2)) / 12.0;
    }
    out
}

/// The chain: a fixed base half segment, then one body per segment
/// boundary. Body k (k >= 1) starts at boundary k-1 and reaches the next (or
/// the tip for the last, a half segment), which carries the `tip` site (and
/// the fingertip sphere). With `skin`, each body also carries the skin's
/// spheres on its span. Every name starts with `prefix` (empty for a scene
/// with one arm).
pub fn write_chain(
    w: &mut XmlWriter,
    frame: &PlaneFrame,
    arm: &ArmSpec,
    disc: &Discretization,
    skin: Option<&ContactSkin>,
    prefix: &str,
) {
    let l = disc.segment_length_m;
    let r = arm.radius_m;
    let arc = skin.map_or(Vec::new(), |s| s.arc_m(arm.length_m));
    // A stadium's skin: a row of spheres at each end of the flat part.
    let rows: Vec<f64> = match arm.width_m {
        Some(width) if width > 2.0 * r => vec![-(0.5 * width - r), 0.5 * width - r],
        _ => vec![0.0],
    };
    let spheres = |w: &mut XmlWriter, body: usize, start_m: f64| {
        if skin.is_some() {
            let across = frame.hinge_axis();
            write_skin_of_body(
                w,
                (&arc, r),
                disc,
                (body, start_m, frame.along),
                (&rows, across),
                prefix,
            );
        }
    };
    let segment_geom = |len: f64| -> Vec<(&'static str, String)> {
        match arm.width_m {
            // A stadium: the box that shows it (the skin collides).
            Some(width) => {
                let half: [f64; 3] = std::array::from_fn(|i| {
                    0.5 * (frame.along[i].abs() * len
                        + frame.hinge_axis()[i].abs() * width
                        + frame.lateral[i].abs() * 2.0 * r)
                });
                vec![
                    ("type", "box".into()),
                    ("size", nums(&half)),
                    ("pos", nums(&frame.along_m(0.5 * len))),
                ]
            }
            None => vec![("fromto", format!("0 0 0 {}", nums(&frame.along_m(len))))],
        }
    };
    let inertia = |mass: f64, len: f64| match arm.width_m {
        Some(width) => box_inertia(mass, (len, width, 2.0 * r), frame.along, frame.hinge_axis()),
        None => cylinder_inertia(mass, len, r, frame.along),
    };
    let mut base = vec![
        ("name", format!("{prefix}base")),
        ("pos", nums(&frame.origin_m)),
    ];
    if !prefix.is_empty() {
        base.push(("childclass", arm_class(prefix)));
    }
    w.open("body", &base);
    let mut base_geom = vec![("name", format!("{prefix}base"))];
    base_geom.extend(segment_geom(0.5 * l));
    w.leaf("geom", &base_geom);
    spheres(w, 0, 0.0);
    for j in 0..disc.joints {
        let last = j + 1 == disc.joints;
        let len = if last { 0.5 * l } else { l };
        let mass = if last {
            0.5 * disc.segment_mass_kg
        } else {
            disc.segment_mass_kg
        };
        let offset = if j == 0 { 0.5 * l } else { l };
        let name = format!("{prefix}{}", disc.hinge_name(j, Axis::Bend));
        w.open(
            "body",
            &[
                ("name", name.clone()),
                ("pos", nums(&frame.along_m(offset))),
            ],
        );
        for &axis in disc.axes_at(j) {
            let hinge = format!("{prefix}{}", disc.hinge_name(j, axis));
            match axis {
                Axis::Bend => w.leaf("joint", &[("name", hinge)]),
                Axis::Side => w.leaf("joint", &[("name", hinge), ("class", side_class(prefix))]),
            }
        }
        w.leaf(
            "inertial",
            &[
                ("pos", nums(&frame.along_m(0.5 * len))),
                ("mass", num(mass)),
                ("diaginertia", nums(&inertia(mass, len))),
            ],
        );
        let mut geom = vec![("name", name)];
        geom.extend(segment_geom(len));
        w.leaf("geom", &geom);
        spheres(w, j + 1, (j as f64 + 0.5) * l);
        if last {
            w.leaf(
                "site",
                &[
                    ("name", format!("{prefix}tip")),
                    ("pos", nums(&frame.along_m(len))),
                    ("size", num(0.6 * r)),
                    ("rgba", "0.9 0.1 0.1 1".into()),
                ],
            );
            if let Some(tip) = &arm.tip {
                write_fingertip(w, frame, tip, len, prefix);
            }
        }
    }
    // The base and every segment body.
    for _ in 0..disc.joints + 1 {
        w.close();
    }
}

/// The fingertip sphere, a body of its own fixed to the last segment (its
/// mass and inertia apart from the segment's).
fn write_fingertip(
    w: &mut XmlWriter,
    frame: &PlaneFrame,
    tip: &super::spec::TipSpec,
    last_len_m: f64,
    prefix: &str,
) {
    let centre: [f64; 3] = std::array::from_fn(|i| {
        frame.along[i] * (last_len_m + tip.offset_m[1]) + frame.lateral[i] * tip.offset_m[0]
    });
    let inertia = 0.4 * tip.mass_kg * tip.radius_m * tip.radius_m;
    w.open(
        "body",
        &[
            ("name", format!("{prefix}fingertip")),
            ("pos", nums(&centre)),
        ],
    );
    w.leaf(
        "inertial",
        &[
            ("pos", "0 0 0".into()),
            ("mass", num(tip.mass_kg)),
            ("diaginertia", nums(&[inertia; 3])),
        ],
    );
    w.leaf(
        "geom",
        &[
            ("name", format!("{prefix}fingertip")),
            ("type", "sphere".into()),
            ("size", num(tip.radius_m)),
            ("rgba", "0.8 0.8 0.8 1".into()),
        ],
    );
    w.close();
}

/// One fixed tendon per actuator and axis over its hinges (coefficient 1),
/// and a motor on each, limited to that axis's full torque: `act<a>`, and
/// `act<a>_side` for the side axis, every name starting with the arm's
/// prefix; for each of `arms` (arm, discretization, prefix) in turn, the
/// motors of an arm's actuator side by side (bend, then side).
pub fn write_actuation(w: &mut XmlWriter, arms: &[(&ArmSpec, &Discretization, &str)]) {
    w.open("tendon", &[]);
    for &(arm, disc, prefix) in arms {
        for (a, axis, _) in motors(arm) {
            w.open("fixed", &[("name", motor_name(prefix, a, axis))]);
            for j in a * disc.segments..(a + 1) * disc.segments {
                if disc.axes_at(j).contains(&axis) {
                    w.leaf(
                        "joint",
                        &[
                            ("joint", format!("{prefix}{}", disc.hinge_name(j, axis))),
                            ("coef", "1".into()),
                        ],
                    );
                }
            }
            w.close();
        }
    }
    w.close();
    w.open("actuator", &[]);
    for &(arm, _, prefix) in arms {
        for (a, axis, max) in motors(arm) {
            let name = motor_name(prefix, a, axis);
            w.leaf(
                "motor",
                &[
                    ("name", name.clone()),
                    ("tendon", name),
                    ("gear", "1".into()),
                    ("ctrllimited", "true".into()),
                    ("ctrlrange", nums(&[-max, max])),
                ],
            );
        }
    }
    w.close();
}

/// The arm's motors in control order: (actuator, axis, full torque N m).
pub fn motors(arm: &ArmSpec) -> Vec<(usize, Axis, f64)> {
    (0..arm.actuators)
        .flat_map(|a| {
            std::iter::once((a, Axis::Bend, arm.max_torque_n_m()))
                .chain(arm.side_max_torque_n_m().map(|t| (a, Axis::Side, t)))
        })
        .collect()
}

/// The name of a motor and its tendon.
pub fn motor_name(prefix: &str, actuator: usize, axis: Axis) -> String {
    match axis {
        Axis::Bend => format!("{prefix}act{actuator}"),
        Axis::Side => format!("{prefix}act{actuator}_side"),
    }
}
