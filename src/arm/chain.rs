//! The arm's MJCF: hinge and capsule defaults, the nested chain of
//! segment bodies, and one tendon-driven motor per actuator.

use super::plane::PlaneFrame;
use super::skin::{write_skin_of_body, ContactSkin};
use super::spec::{ArmSpec, Discretization};
use crate::xml::{num, nums, XmlWriter};

/// Writes `<default>`: every hinge about the plane's normal with the
/// segment's stiffness and `hinge_damping_n_m_s_per_rad`, every geom a
/// capsule of the arm's radius colliding as `(contype, sliding friction)`
/// (None: with nothing; the scene passes None when a contact skin collides
/// instead); then `classes` writes the scene's own default classes inside.
pub fn write_defaults(
    w: &mut XmlWriter,
    frame: &PlaneFrame,
    arm: &ArmSpec,
    disc: &Discretization,
    hinge_damping_n_m_s_per_rad: f64,
    contact: Option<(u32, f64)>,
    classes: impl FnOnce(&mut XmlWriter),
) {
    w.open("default", &[]);
    w.leaf(
        "joint",
        &[
            ("type", "hinge".into()),
            ("axis", nums(&frame.hinge_axis())),
            ("stiffness", num(disc.joint_stiffness_n_m_per_rad)),
            ("damping", num(hinge_damping_n_m_s_per_rad)),
            ("springref", "0".into()),
        ],
    );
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
    classes(w);
    w.close();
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

/// The chain: a fixed base half segment, then one body per hinge. Body k
/// (k >= 1) starts at hinge k-1 and reaches the next hinge (or the tip for the
/// last, a half segment), which carries the `tip` site. With `skin`, each
/// body also carries the skin's spheres on its span.
pub fn write_chain(
    w: &mut XmlWriter,
    frame: &PlaneFrame,
    arm: &ArmSpec,
    disc: &Discretization,
    skin: Option<&ContactSkin>,
) {
    let l = disc.segment_length_m;
    let r = arm.radius_m;
    let arc = skin.map_or(Vec::new(), |s| s.arc_m(arm.length_m));
    let spheres = |w: &mut XmlWriter, body: usize, start_m: f64| {
        if skin.is_some() {
            write_skin_of_body(w, (&arc, r), disc, (body, start_m, frame.along));
        }
    };
    w.open(
        "body",
        &[("name", "base".into()), ("pos", nums(&frame.origin_m))],
    );
    w.leaf(
        "geom",
        &[
            ("name", "base".into()),
            ("fromto", format!("0 0 0 {}", nums(&frame.along_m(0.5 * l)))),
        ],
    );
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
        let actuator = disc.actuator_of_joint(j);
        let within = j % disc.segments;
        let name = format!("a{actuator}s{within}");
        w.open(
            "body",
            &[
                ("name", name.clone()),
                ("pos", nums(&frame.along_m(offset))),
            ],
        );
        w.leaf("joint", &[("name", name.clone())]);
        w.leaf(
            "inertial",
            &[
                ("pos", nums(&frame.along_m(0.5 * len))),
                ("mass", num(mass)),
                (
                    "diaginertia",
                    nums(&cylinder_inertia(mass, len, r, frame.along)),
                ),
            ],
        );
        w.leaf(
            "geom",
            &[
                ("name", name),
                ("fromto", format!("0 0 0 {}", nums(&frame.along_m(len)))),
            ],
        );
        spheres(w, j + 1, (j as f64 + 0.5) * l);
        if last {
            w.leaf(
                "site",
                &[
                    ("name", "tip".into()),
                    ("pos", nums(&frame.along_m(len))),
                    ("size", num(0.6 * r)),
                    ("rgba", "0.9 0.1 0.1 1".into()),
                ],
            );
        }
    }
    // The base and every segment body.
    for _ in 0..disc.joints + 1 {
        w.close();
    }
}

/// One fixed tendon per actuator over its N hinges (coefficient 1), and a
/// motor on each, limited to the full torque.
pub fn write_actuation(w: &mut XmlWriter, arm: &ArmSpec, disc: &Discretization) {
    let max = arm.max_torque_n_m();
    w.open("tendon", &[]);
    for a in 0..arm.actuators {
        w.open("fixed", &[("name", format!("act{a}"))]);
        for s in 0..disc.segments {
            w.leaf(
                "joint",
                &[("joint", format!("a{a}s{s}")), ("coef", "1".into())],
            );
        }
        w.close();
    }
    w.close();
    w.open("actuator", &[]);
    for a in 0..arm.actuators {
        w.leaf(
            "motor",
            &[
                ("name", format!("act{a}")),
                ("tendon", format!("act{a}")),
                ("gear", "1".into()),
                ("ctrllimited", "true".into()),
                ("ctrlrange", nums(&[-max, max])),
            ],
        );
    }
    w.close();
}
