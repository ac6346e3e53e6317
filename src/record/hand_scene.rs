//! The hand of a [`HandFrame`] as Foxglove `SceneUpdate` entities, and
//! back.
//!
//! Per finger `i`: entity `f<i>_finger` draws each rigid piece as a
//! stadium prism of the finger's section (a box of width minus thickness
//! by thickness, plus a cylinder of the thickness's diameter along each of
//! its two long edges; the box comes first, so the reader recovers the
//! piece from it: centre, orientation, length along local z, section
//! width = x + y); `f<i>_fingertip` is its fingertip sphere and
//! `f<i>_base_box` its fixed base box. Then `palm` (cylinder) and `cube`
//! (box with its pose). Colours are the MJCF's. All in frame `world`.

use super::foxglove::{
    Color, CubePrimitive, CylinderPrimitive, Pose, Quaternion, SceneEntity, SpherePrimitive,
    Vector3,
};
use super::{BlockPose, BoxPose, CylinderPose, FingerPiece, FingerPose, HandFrame};
use nalgebra as na;

/// Entity id of the palm cylinder.
pub const PALM_ENTITY: &str = "palm";
/// Entity id of the cube.
pub const CUBE_ENTITY: &str = "cube";

/// Entity id of finger `i`'s pieces (`f<i>_finger`).
pub fn finger_entity(i: usize) -> String {
    format!("f{i}_finger")
}
/// Entity id of finger `i`'s fingertip sphere (`f<i>_fingertip`).
pub fn fingertip_entity(i: usize) -> String {
    format!("f{i}_fingertip")
}
/// Entity id of finger `i`'s base box (`f<i>_base_box`).
pub fn base_entity(i: usize) -> String {
    format!("f{i}_base_box")
}

const FINGER_COLOR: Color = rgba(0.85, 0.55, 0.2, 1.0);
const FINGERTIP_COLOR: Color = rgba(0.8, 0.8, 0.8, 1.0);
const BASE_COLOR: Color = rgba(0.1, 0.8, 0.1, 1.0);
const PALM_COLOR: Color = rgba(0.5, 0.5, 1.0, 1.0);
const CUBE_COLOR: Color = rgba(0.0, 0.8, 0.3, 1.0);

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// Rejects a hand that cannot be drawn (non-finite, empty, bad sizes).
pub(crate) fn check_hand(hand: &HandFrame) -> Result<(), String> {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let positive = |x: f64| x.is_finite() && x > 0.0;
    let unit = |q: &[f64; 4]| {
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        n.is_finite() && n > 0.0
    };
    if hand.fingers.is_empty() || hand.fingers.len() != hand.bases.len() {
        return Err(format!(
            "the hand needs as many base boxes as fingers (>= 1), has {} and {}",
            hand.bases.len(),
            hand.fingers.len()
        ));
    }
    if !(positive(hand.finger_thickness_m) && hand.finger_width_m >= hand.finger_thickness_m) {
        return Err("finger section needs thickness > 0 and width >= thickness".into());
    }
    for (i, f) in hand.fingers.iter().enumerate() {
        if f.pieces.is_empty() {
            return Err(format!("finger {i} has no pieces"));
        }
        let ok = f
            .pieces
            .iter()
            .all(|p| finite(&p.from_m) && finite(&p.to_m) && unit(&p.quat_wxyz));
        if !(ok && finite(&f.fingertip_m) && positive(f.fingertip_radius_m)) {
            return Err(format!("finger {i}'s pose is not finite"));
        }
    }
    for (i, b) in hand.bases.iter().enumerate() {
        if !(finite(&b.pos_m) && unit(&b.quat_wxyz) && b.half_m.iter().all(|&h| positive(h))) {
            return Err(format!("base box {i} is not a finite box"));
        }
    }
    let p = &hand.palm;
    let palm_ok = finite(&p.pos_m) && unit(&p.quat_wxyz) && positive(p.radius_m);
    if !(palm_ok && positive(p.half_height_m)) {
        return Err("the palm is not a finite cylinder".into());
    }
    let c = &hand.cube;
    if !(finite(&c.pos_m) && unit(&c.quat_wxyz) && positive(c.edge_m)) {
        return Err("the cube pose is not finite".into());
    }
    Ok(())
}

/// The hand's entities, made by `entity` (which stamps and names them).
pub(crate) fn hand_entities(
    hand: &HandFrame,
    entity: impl Fn(&str) -> SceneEntity,
) -> Vec<SceneEntity> {
    let mut out = Vec::with_capacity(3 * hand.fingers.len() + 2);
    for (i, f) in hand.fingers.iter().enumerate() {
        let mut finger = entity(&finger_entity(i));
        for p in &f.pieces {
            let (core, edges) = stadium(p, hand.finger_width_m, hand.finger_thickness_m);
            finger.cubes.push(core);
            finger.cylinders.extend(edges);
        }
        let mut tip = entity(&fingertip_entity(i));
        let d = 2.0 * f.fingertip_radius_m;
        tip.spheres = vec![SpherePrimitive {
            pose: pose(f.fingertip_m, [1.0, 0.0, 0.0, 0.0]),
            size: Vector3 { x: d, y: d, z: d },
            color: FINGERTIP_COLOR,
        }];
        out.extend([finger, tip]);
    }
    for (i, b) in hand.bases.iter().enumerate() {
        let mut base = entity(&base_entity(i));
        base.cubes = vec![CubePrimitive {
            pose: pose(b.pos_m, b.quat_wxyz),
            size: Vector3::from_array(b.half_m.map(|h| 2.0 * h)),
            color: BASE_COLOR,
        }];
        out.push(base);
    }
    let mut palm = entity(PALM_ENTITY);
    let d = 2.0 * hand.palm.radius_m;
    palm.cylinders = vec![CylinderPrimitive {
        pose: pose(hand.palm.pos_m, hand.palm.quat_wxyz),
        size: Vector3 {
            x: d,
            y: d,
            z: 2.0 * hand.palm.half_height_m,
        },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: PALM_COLOR,
    }];
    let mut cube = entity(CUBE_ENTITY);
    let e = hand.cube.edge_m;
    cube.cubes = vec![CubePrimitive {
        pose: pose(hand.cube.pos_m, hand.cube.quat_wxyz),
        size: Vector3 { x: e, y: e, z: e },
        color: CUBE_COLOR,
    }];
    out.extend([palm, cube]);
    out
}

/// A piece as a stadium prism: the core box and its two rounded edges.
fn stadium(p: &FingerPiece, width: f64, thickness: f64) -> (CubePrimitive, [CylinderPrimitive; 2]) {
    let (a, b) = (na::Vector3::from(p.from_m), na::Vector3::from(p.to_m));
    let centre = (a + b) / 2.0;
    let length = (b - a).norm();
    let rot = unit_quat(p.quat_wxyz);
    let core_width = width - thickness;
    let core = CubePrimitive {
        pose: pose(centre.into(), p.quat_wxyz),
        size: Vector3 {
            x: core_width,
            y: thickness,
            z: length,
        },
        color: FINGER_COLOR,
    };
    let edge = |sign: f64| CylinderPrimitive {
        pose: pose(
            (centre + rot * na::Vector3::x() * (sign * core_width / 2.0)).into(),
            p.quat_wxyz,
        ),
        size: Vector3 {
            x: thickness,
            y: thickness,
            z: length,
        },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: FINGER_COLOR,
    };
    (core, [edge(-1.0), edge(1.0)])
}

/// Decodes the hand entities back (`None`: the scene has no hand).
pub(crate) fn decode_hand(entities: &[SceneEntity]) -> Result<Option<HandFrame>, String> {
    let find = |id: &str| entities.iter().find(|e| e.id == id);
    let Some(cube) = find(CUBE_ENTITY) else {
        return Ok(None);
    };
    let mut fingers = Vec::new();
    let mut bases = Vec::new();
    let (mut width, mut thickness) = (0.0, 0.0);
    while let Some(finger) = find(&finger_entity(fingers.len())) {
        let i = fingers.len();
        if finger.cubes.is_empty() {
            return Err(format!("`{}` has no pieces", finger.id));
        }
        let pieces = finger
            .cubes
            .iter()
            .map(|c| {
                let rot = unit_quat(wxyz(c.pose.orientation));
                let centre = na::Vector3::from(c.pose.position.to_array());
                let half = rot * na::Vector3::z() * (c.size.z / 2.0);
                FingerPiece {
                    from_m: (centre - half).into(),
                    to_m: (centre + half).into(),
                    quat_wxyz: wxyz(c.pose.orientation),
                }
            })
            .collect();
        (width, thickness) = (
            finger.cubes[0].size.x + finger.cubes[0].size.y,
            finger.cubes[0].size.y,
        );
        let tip_id = fingertip_entity(i);
        let tip = find(&tip_id)
            .and_then(|e| e.spheres.first())
            .ok_or_else(|| format!("no `{tip_id}` sphere"))?;
        fingers.push(FingerPose {
            pieces,
            fingertip_m: tip.pose.position.to_array(),
            fingertip_radius_m: tip.size.x / 2.0,
        });
        let base_id = base_entity(i);
        let base = find(&base_id)
            .and_then(|e| e.cubes.first())
            .ok_or_else(|| format!("no `{base_id}` box"))?;
        bases.push(BoxPose {
            pos_m: base.pose.position.to_array(),
            quat_wxyz: wxyz(base.pose.orientation),
            half_m: base.size.to_array().map(|s| s / 2.0),
        });
    }
    if fingers.is_empty() {
        return Err(format!("a `cube` but no `{}` entity", finger_entity(0)));
    }
    let palm = find(PALM_ENTITY)
        .and_then(|e| e.cylinders.first())
        .ok_or("no `palm` cylinder")?;
    let cube = cube.cubes.first().ok_or("`cube` has no box")?;
    Ok(Some(HandFrame {
        fingers,
        finger_width_m: width,
        finger_thickness_m: thickness,
        bases,
        palm: CylinderPose {
            pos_m: palm.pose.position.to_array(),
            quat_wxyz: wxyz(palm.pose.orientation),
            radius_m: palm.size.x / 2.0,
            half_height_m: palm.size.z / 2.0,
        },
        cube: BlockPose {
            pos_m: cube.pose.position.to_array(),
            quat_wxyz: wxyz(cube.pose.orientation),
            edge_m: cube.size.x,
        },
    }))
}

fn pose(p: [f64; 3], q: [f64; 4]) -> Pose {
    let [w, x, y, z] = q;
    Pose {
        position: Vector3::from_array(p),
        orientation: Quaternion { x, y, z, w },
    }
}

fn wxyz(q: Quaternion) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// The rotation of a (possibly unnormalized) quaternion; a zero one (never
/// written: the recorder checks) is the identity.
pub(crate) fn unit_quat(q: [f64; 4]) -> na::UnitQuaternion<f64> {
    na::UnitQuaternion::try_new(na::Quaternion::new(q[0], q[1], q[2], q[3]), 0.0)
        .unwrap_or_else(na::UnitQuaternion::identity)
}
