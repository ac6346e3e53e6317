//! The MJCF writer: a scene is the soft-arm chain plus what a task adds
//! (floor, target, block), written as readable, commented XML.

use super::{SceneObject, SceneSpec};
use crate::arm::chain::{write_actuation, write_chain, write_defaults};
use crate::arm::{pair_friction, ArmError, ContactSkin, Discretization};
use crate::task::block_push::BlockSpec;
use crate::task::planar_reach_obstacle::ObstacleSpec;
use crate::xml::{num, nums, XmlWriter};

/// Collision bit masks of a scene without a skin (MuJoCo's dynamic
/// collision: the segment capsules collide): the arm touches only the block
/// or the obstacle, the block touches the arm and the floor, the floor
/// touches only the block, the obstacle only the arm. A scene with a skin
/// lists its contacts as explicit pairs instead (see [`write_contact_pairs`]).
const ARM_CONTYPE: u32 = 2;
const BLOCK_CONTYPE: u32 = 1;
const BLOCK_CONAFFINITY: u32 = 3;
const FLOOR_CONTYPE: u32 = 1;
const OBSTACLE_CONAFFINITY: u32 = ARM_CONTYPE;

/// The bit masks the scene's objects are written with.
#[derive(Debug, Clone, Copy)]
struct CollisionMasks {
    /// (contype, conaffinity) of the floor, the block and the obstacle.
    floor: (u32, u32),
    block: (u32, u32),
    obstacle: (u32, u32),
}

impl CollisionMasks {
    /// Zero everywhere when the scene collides through explicit pairs only.
    fn of(pairs: bool) -> CollisionMasks {
        if pairs {
            CollisionMasks {
                floor: (0, 0),
                block: (0, 0),
                obstacle: (0, 0),
            }
        } else {
            CollisionMasks {
                floor: (FLOOR_CONTYPE, 0),
                block: (BLOCK_CONTYPE, BLOCK_CONAFFINITY),
                obstacle: (0, OBSTACLE_CONAFFINITY),
            }
        }
    }
}

/// Writes the scene as MJCF text.
pub fn write_scene(scene: &SceneSpec) -> Result<String, ArmError> {
    write_scene_part(scene, true)
}

/// The block's contact island (`mujoco::Model::set_contact_islands`): the
/// scene without the arm, the target and the actuators (the floor, the
/// block, their pair, the same options and defaults), solved alone while
/// the arm touches nothing: the block's resting contacts then need no
/// mass matrix of the arm. None for a scene without a block on a floor
/// or without explicit pairs.
pub fn write_block_island(scene: &SceneSpec) -> Result<Option<String>, ArmError> {
    let has = |f: fn(&SceneObject) -> bool| scene.objects.iter().any(f);
    let pairs = scene.skin.is_some() && !scene.physics.disable_contacts;
    if !pairs
        || !has(|o| matches!(o, SceneObject::Block(_)))
        || !has(|o| matches!(o, SceneObject::Floor { .. }))
    {
        return Ok(None);
    }
    write_scene_part(scene, false).map(Some)
}

/// Contacts a box on a plane makes at most (MuJoCo's box-plane collider).
const BOX_PLANE_CONTACTS: usize = 4;

/// The scene (`whole`), or its block island (see [`write_block_island`]).
fn write_scene_part(scene: &SceneSpec, whole: bool) -> Result<String, ArmError> {
    let disc = scene.arm.discretize(scene.segments)?;
    let mut w = XmlWriter::default();
    if whole {
        w.comment(&header_lines(scene, &disc));
        w.open("mujoco", &[("model", scene.name.clone())]);
    } else {
        w.comment(&[
            format!(
                "The contact island of {}: the floor and the block, solved alone while",
                scene.name
            ),
            "the arm touches nothing (generated, not a scene to edit).".into(),
        ]);
        w.open(
            "mujoco",
            &[("model", format!("{}_island_block", scene.name))],
        );
    }
    w.leaf(
        "compiler",
        &[
            ("angle", "radian".into()),
            ("inertiafromgeom", "false".into()),
        ],
    );
    let option = vec![
        ("timestep", num(scene.physics.timestep_s)),
        ("integrator", scene.physics.integrator.mjcf_name().into()),
        ("gravity", nums(&scene.gravity_m_s2)),
        ("solver", scene.physics.solver.mjcf_name().into()),
        ("iterations", scene.physics.solver_iterations.to_string()),
        ("tolerance", num(scene.physics.solver_tolerance)),
        ("jacobian", scene.physics.jacobian.mjcf_name().into()),
    ];
    // With a skin only the listed pairs collide (`write_contact_pairs`):
    // every geom's bit masks are zero, so MuJoCo's dynamic collision finds
    // nothing in any version. Not `collision="predefined"`: MuJoCo 3.0
    // removed that attribute and refuses the file; `mujoco::Model` skips
    // 2.2's broadphase itself when no geom can collide dynamically.
    let pairs = scene.skin.is_some() && !scene.physics.disable_contacts;
    let masks = CollisionMasks::of(pairs);
    if !whole {
        // Its contacts and their rows (the pair's condim 3: 2 (3 - 1) rows a
        // contact under pyramidal cones, 3 under elliptic): a small state,
        // where MuJoCo's default sizes one for any scene. The shim refuses
        // an island without room for its pairs' rows.
        let rows = BOX_PLANE_CONTACTS * 2 * (3 - 1);
        w.leaf(
            "size",
            &[
                ("njmax", rows.to_string()),
                ("nconmax", BOX_PLANE_CONTACTS.to_string()),
            ],
        );
    }
    w.open("option", &option);
    if scene.physics.disable_contacts {
        w.leaf("flag", &[("contact", "disable".into())]);
    }
    w.close();

    // With a skin, the skin collides and the capsules only show the arm;
    // without one, the capsules collide with the touched object's friction
    // (MuJoCo takes the larger of a pair's two).
    let capsule_contact = touched_friction(scene).filter(|_| scene.skin.is_none());
    write_defaults(
        &mut w,
        &scene.frame,
        &scene.arm,
        &disc,
        [
            scene.physics.hinge_damping(&disc),
            scene
                .physics
                .hinge_damping_about(&disc, crate::arm::Axis::Side),
        ],
        capsule_contact.map(|friction| (ARM_CONTYPE, friction)),
        |w| {
            if let Some(skin) = scene.skin.as_ref().filter(|_| pairs) {
                write_pair_default(w, skin);
            }
        },
    );

    w.open("worldbody", &[]);
    for object in &scene.objects {
        match object {
            SceneObject::Floor { friction } => write_floor(&mut w, *friction, masks),
            SceneObject::Target { plane_m } if whole => write_target(&mut w, scene, *plane_m),
            SceneObject::Block(block) => write_block(&mut w, scene, block, masks),
            SceneObject::Obstacle(obstacle) if whole => {
                write_obstacle(&mut w, scene, obstacle, masks)
            }
            SceneObject::Target { .. } | SceneObject::Obstacle(_) => {}
        }
    }
    if whole {
        write_chain(
            &mut w,
            &scene.frame,
            &scene.arm,
            &disc,
            scene.skin.as_ref(),
            "",
        );
    }
    w.close();
    if pairs {
        if let Some(skin) = &scene.skin {
            write_contact_pairs(&mut w, scene, skin, whole);
        }
    }

    if whole {
        write_actuation(&mut w, &[(&scene.arm, &disc, "")]);
    }
    Ok(w.finish())
}

/// The default class `skin` of the skin's contact pairs: their parameters.
fn write_pair_default(w: &mut XmlWriter, skin: &ContactSkin) {
    w.open("default", &[("class", "skin".into())]);
    w.leaf("pair", &skin.pair_attributes());
    w.close();
}

/// The scene's contacts as explicit pairs (every geom's bit masks are zero,
/// so nothing else collides): the block on the floor, then
/// every skin sphere with what the arm touches. In the order MuJoCo's
/// dynamic collision would find them, so the contact list is the same.
///
/// Why not dynamic collision with bit masks: MuJoCo 2.2's broadphase pairs
/// the world (the floor) with every body, and two arm bodies with several
/// geoms each (a capsule and its skin spheres) are never filtered by their
/// bit masks before the narrow phase, so it tried ~1000 geom pairs a step
/// to find the few real ones: 15 us of a 44 us physics step at pushing N=5,
/// 60 us at N=20 (`bench-env --profile`), more than all other collision
/// work. The pairs are tested by their bounding spheres first.
/// Without the arm (`with_skin` false) only the block's pair on the floor.
fn write_contact_pairs(w: &mut XmlWriter, scene: &SceneSpec, skin: &ContactSkin, with_skin: bool) {
    w.open("contact", &[]);
    let floor = scene.objects.iter().find_map(|o| match o {
        SceneObject::Floor { friction } => Some(*friction),
        _ => None,
    });
    for object in &scene.objects {
        if let (SceneObject::Block(block), Some(floor_friction)) = (object, floor) {
            // As MuJoCo mixes two geoms of equal priority: the larger
            // friction, default solref/solimp.
            w.leaf(
                "pair",
                &[
                    ("geom1", "block".into()),
                    ("geom2", "floor".into()),
                    ("condim", "3".into()),
                    (
                        "friction",
                        pair_friction(block.friction.max(floor_friction)),
                    ),
                ],
            );
        }
    }
    let touched = scene.objects.iter().find_map(|o| match o {
        SceneObject::Block(_) => Some("block"),
        SceneObject::Obstacle(_) => Some("obstacle"),
        _ => None,
    });
    if let Some(touched) = touched.filter(|_| with_skin) {
        for k in 0..skin.spheres {
            w.leaf(
                "pair",
                &[
                    ("class", "skin".into()),
                    ("geom1", format!("skin{k}")),
                    ("geom2", touched.into()),
                ],
            );
        }
    }
    w.close();
}

fn write_floor(w: &mut XmlWriter, friction: f64, masks: CollisionMasks) {
    w.leaf(
        "geom",
        &[
            ("name", "floor".into()),
            ("type", "plane".into()),
            ("size", "0.3 0.3 0.01".into()),
            ("contype", masks.floor.0.to_string()),
            ("conaffinity", masks.floor.1.to_string()),
            ("friction", format!("{} 0.005 0.0001", num(friction))),
            ("rgba", "0.8 0.8 0.8 1".into()),
        ],
    );
}

fn write_target(w: &mut XmlWriter, scene: &SceneSpec, plane_m: [f64; 2]) {
    w.open(
        "body",
        &[
            ("name", "target".into()),
            ("mocap", "true".into()),
            ("pos", nums(&scene.frame.to_world(plane_m))),
        ],
    );
    w.leaf(
        "site",
        &[
            ("name", "target".into()),
            ("size", "0.004".into()),
            ("rgba", "0.1 0.8 0.2 0.8".into()),
        ],
    );
    w.close();
}

fn header_lines(scene: &SceneSpec, disc: &Discretization) -> Vec<String> {
    let arm = &scene.arm;
    vec![
        format!("complexity-curriculum scene '{}': {}", scene.name, scene.description),
        "Generated by `complexity-curriculum mjcf`; edit the spec, not this file.".into(),
        format!(
            "Arm: {} m, {} actuators of {} m, radius {} m, mass {} kg, EI {} N m^2",
            num(arm.length_m),
            arm.actuators,
            num(arm.actuator_length_m()),
            num(arm.radius_m),
            num(arm.mass_kg),
            num(arm.bending_stiffness_n_m2)
        ),
        format!(
            "Discretization: N = {} segments per actuator, {} hinges at segment midpoints",
            disc.segments, disc.joints
        ),
        format!(
            "Per hinge: stiffness EI*N/L_act = {} N m/rad, damping = stiffness x {} s = {} N m s/rad",
            num(disc.joint_stiffness_n_m_per_rad),
            num(arm.damping_time_s),
            num(disc.joint_damping_n_m_s_per_rad)
        ),
        format!(
            "Per segment: length {} m, mass {} kg (half of each at the two arm ends)",
            num(disc.segment_length_m),
            num(disc.segment_mass_kg)
        ),
        format!(
            "Actuation: one motor per actuator on a fixed tendon (coefficient 1 on each of its N hinges); full torque {} N m bends a free actuator by {} rad",
            num(arm.max_torque_n_m()),
            num(arm.max_bend_rad)
        ),
    ]
    .into_iter()
    .chain(contact_line(scene))
    .chain([format!(
            "Physics: dt {} s, integrator {}, solver {}{}",
            num(scene.physics.timestep_s),
            scene.physics.integrator.mjcf_name(),
            scene.physics.solver.mjcf_name(),
            if scene.physics.spring_midpoint > 0.0 {
                format!(
                    "; hinge damping written as {} N m s/rad: + {} x dt x stiffness, the spring-midpoint correction of Euler's step (vanishes as dt -> 0)",
                    num(scene.physics.hinge_damping(disc)),
                    num(scene.physics.spring_midpoint)
                )
            } else {
                String::new()
            }
        )])
    .collect()
}

/// The sliding friction of what the arm touches (None when it touches
/// nothing).
fn touched_friction(scene: &SceneSpec) -> Option<f64> {
    scene.objects.iter().find_map(SceneObject::arm_friction)
}

/// The header's account of how the arm collides (none for a scene whose
/// arm touches nothing).
fn contact_line(scene: &SceneSpec) -> Option<String> {
    let touched = match scene.objects.iter().find(|o| o.arm_friction().is_some())? {
        SceneObject::Obstacle(_) => "obstacle",
        _ => "block",
    };
    Some(match &scene.skin {
        None => format!("Contact: the segment capsules collide, MuJoCo's default solref/solimp, friction {} (their contact points, and so a contact's stiffness, grow with N: the capsules overlap)", num(touched_friction(scene).unwrap_or(1.0))),
        Some(c) => format!(
            "Contact: a skin of {} spheres of the arm's radius at fixed arc positions (every {} m; geoms skin0..), which alone collide (the capsules only show the arm), so the arm's contact points and their softness are the same at every N; solref {} s, solimp {} {} (impedance at 0 and 1 mm), friction {}; the contacts are the explicit pairs under <contact> (each sphere with the {touched}), nothing else collides (every geom's contype and conaffinity are 0)",
            c.spheres,
            num(scene.arm.length_m / c.spheres as f64),
            num(c.timeconst_s),
            num(c.impedance[0]),
            num(c.impedance[1]),
            num(c.friction)
        ),
    })
}

fn write_block(w: &mut XmlWriter, scene: &SceneSpec, block: &BlockSpec, masks: CollisionMasks) {
    let half = 0.5 * block.edge_m;
    let mut pos = scene.frame.to_world(block.start_plane_m);
    pos[2] = half;
    let inertia = block.mass_kg * block.edge_m * block.edge_m / 6.0;
    w.open("body", &[("name", "block".into()), ("pos", nums(&pos))]);
    w.leaf("freejoint", &[("name", "block".into())]);
    w.leaf(
        "inertial",
        &[
            ("pos", "0 0 0".into()),
            ("mass", num(block.mass_kg)),
            ("diaginertia", nums(&[inertia, inertia, inertia])),
        ],
    );
    w.leaf(
        "geom",
        &[
            ("name", "block".into()),
            ("type", "box".into()),
            ("size", nums(&[half, half, half])),
            ("contype", masks.block.0.to_string()),
            ("conaffinity", masks.block.1.to_string()),
            ("friction", format!("{} 0.005 0.0001", num(block.friction))),
            ("rgba", "0.2 0.4 0.9 1".into()),
        ],
    );
    w.close();
}

/// The obstacle: static geoms of the world whose axis is the plane's normal
/// (`fromto` its two end centres). The arm touches a capsule: where the arm
/// can reach it (within the half-length of the plane, the arm's radius being
/// below it) a capsule is the cylinder, and MuJoCo 2.2 collides a sphere
/// with a capsule analytically, with a cylinder through its general convex
/// test. The cylinder beside it is what a viewer shows (it collides with
/// nothing).
fn write_obstacle(
    w: &mut XmlWriter,
    scene: &SceneSpec,
    obstacle: &ObstacleSpec,
    masks: CollisionMasks,
) {
    let centre = scene.frame.to_world(obstacle.centre_plane_m);
    let normal = scene.frame.hinge_axis();
    let end = |sign: f64| {
        std::array::from_fn::<f64, 3, _>(|i| centre[i] + sign * obstacle.half_length_m * normal[i])
    };
    let fromto = format!("{} {}", nums(&end(-1.0)), nums(&end(1.0)));
    w.leaf(
        "geom",
        &[
            ("name", "obstacle".into()),
            ("type", "capsule".into()),
            ("size", num(obstacle.radius_m)),
            ("fromto", fromto.clone()),
            ("contype", masks.obstacle.0.to_string()),
            ("conaffinity", masks.obstacle.1.to_string()),
            (
                "friction",
                format!("{} 0.005 0.0001", num(obstacle.friction)),
            ),
            ("group", "3".into()),
            ("rgba", "0.45 0.45 0.5 0.3".into()),
        ],
    );
    w.leaf(
        "geom",
        &[
            ("name", "obstacle_visual".into()),
            ("type", "cylinder".into()),
            ("size", num(obstacle.radius_m)),
            ("fromto", fromto),
            ("contype", "0".into()),
            ("conaffinity", "0".into()),
            ("rgba", "0.45 0.45 0.5 1".into()),
        ],
    );
}
