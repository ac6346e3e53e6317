//! One [`SceneFrame`] as a Foxglove `SceneUpdate`, and back.
//!
//! Foxglove has no capsule primitive, so the arm (entity `arm`) is drawn as
//! a chain of capsules: one cylinder per polyline segment (4N+1 for 4N+2
//! points) plus one sphere of the same diameter at every polyline point
//! (base, hinges, tip: 4N+2), which rounds the joints. The spheres' centres
//! are the polyline points exactly, which is how the reader recovers them.
//! Other entities: `tip` (red sphere), `target` (green, translucent
//! sphere), for pushing `block` (blue cube with its pose) and `floor`
//! (light grey slab whose top face is z = 0), and for reaching around the
//! obstacle `obstacle` (grey cylinder along its axis). The hand of
//! in_hand_manipulation has none of these but its own entities
//! ([`super::hand_scene`]: per finger its pieces, fingertip and base box,
//! then palm and cube). All live in frame `world`,
//! have lifetime 0 and `frame_locked` false, and are replaced each step by
//! id.

use super::foxglove::{
    Color, CubePrimitive, CylinderPrimitive, Duration, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3,
};
use super::hand_scene::{check_hand, decode_hand, hand_entities};
use super::{BlockPose, ObstaclePose, RecordError, SceneFrame};
use nalgebra as na;

/// Topic of the 3D scene.
pub const SCENE_TOPIC: &str = "/scene";
/// Frame id of every entity: the world frame itself (no transforms needed).
pub const WORLD_FRAME: &str = "world";
/// Entity id of the arm.
pub const ARM_ENTITY: &str = "arm";
/// Entity id of the tip marker.
pub const TIP_ENTITY: &str = "tip";
/// Entity id of the target marker.
pub const TARGET_ENTITY: &str = "target";
/// Entity id of the pushed block.
pub const BLOCK_ENTITY: &str = "block";
/// Entity id of the floor.
pub const FLOOR_ENTITY: &str = "floor";
/// Entity id of the fixed obstacle.
pub const OBSTACLE_ENTITY: &str = "obstacle";

const ARM_COLOR: Color = rgba(1.0, 0.55, 0.1, 1.0);
const TIP_COLOR: Color = rgba(0.9, 0.1, 0.1, 1.0);
const TARGET_COLOR: Color = rgba(0.1, 0.75, 0.2, 0.8);
const BLOCK_COLOR: Color = rgba(0.15, 0.35, 0.9, 1.0);
const FLOOR_COLOR: Color = rgba(0.85, 0.85, 0.85, 1.0);
const OBSTACLE_COLOR: Color = rgba(0.45, 0.45, 0.5, 1.0);

/// Tip marker diameter as a multiple of the arm radius (just wider than
/// the arm, so it shows without hiding the last segment).
const TIP_DIAMETER_PER_RADIUS: f64 = 2.6;
/// Target marker diameter.
const TARGET_DIAMETER_M: f64 = 0.015;
/// Floor slab thickness; its top face is the floor plane z = 0.
const FLOOR_THICKNESS_M: f64 = 0.001;
/// Smallest floor side; it grows to 4 arm lengths for long arms.
const FLOOR_MIN_SIDE_M: f64 = 1.0;

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// Rejects frames that cannot be drawn or would not survive JSON (NaN).
pub(crate) fn check_frame(frame: &SceneFrame) -> Result<(), RecordError> {
    let bad = |what: &str| Err(RecordError::InvalidStep(what.to_string()));
    if !frame.time_s.is_finite() || frame.time_s < 0.0 {
        return bad(&format!(
            "time {} s is not a finite time >= 0",
            frame.time_s
        ));
    }
    if let Some(hand) = &frame.hand {
        return check_hand(hand).map_err(RecordError::InvalidStep);
    }
    if frame.arm_points_m.len() < 2 {
        return bad("the arm polyline needs at least 2 points");
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !frame.arm_points_m.iter().all(|p| finite(p)) {
        return bad("an arm point is not finite");
    }
    if !(frame.arm_radius_m.is_finite() && frame.arm_radius_m > 0.0) {
        return bad("the arm radius must be finite and > 0");
    }
    if !finite(&frame.tip_m) || !finite(&frame.target_m) {
        return bad("tip or target is not finite");
    }
    if let Some(b) = &frame.block {
        let norm = b.quat_wxyz.iter().map(|q| q * q).sum::<f64>().sqrt();
        if !(finite(&b.pos_m) && norm.is_finite() && norm > 0.0) {
            return bad("block pose is not finite");
        }
        if !(b.edge_m.is_finite() && b.edge_m > 0.0) {
            return bad("block edge must be finite and > 0");
        }
    }
    if let Some(o) = &frame.obstacle {
        if !(finite(&o.from_m) && finite(&o.to_m)) {
            return bad("obstacle axis is not finite");
        }
        if !(o.radius_m.is_finite() && o.radius_m > 0.0) {
            return bad("obstacle radius must be finite and > 0");
        }
    }
    Ok(())
}

/// The `SceneUpdate` of one frame, stamped `stamp` (file time).
pub(crate) fn scene_update(frame: &SceneFrame, stamp: Timestamp) -> SceneUpdate {
    let entity = |id: &str| SceneEntity {
        timestamp: stamp,
        frame_id: WORLD_FRAME.to_string(),
        id: id.to_string(),
        lifetime: Duration::default(),
        frame_locked: false,
        metadata: Vec::new(),
        arrows: Vec::new(),
        cubes: Vec::new(),
        spheres: Vec::new(),
        cylinders: Vec::new(),
        lines: Vec::new(),
        triangles: Vec::new(),
        texts: Vec::new(),
        models: Vec::new(),
    };
    if let Some(hand) = &frame.hand {
        return SceneUpdate {
            deletions: Vec::new(),
            entities: hand_entities(hand, entity),
        };
    }
    let d = 2.0 * frame.arm_radius_m;

    let mut arm = entity(ARM_ENTITY);
    arm.cylinders = frame
        .arm_points_m
        .windows(2)
        .map(|w| segment_cylinder(w[0], w[1], d))
        .collect();
    arm.spheres = frame
        .arm_points_m
        .iter()
        .map(|&p| sphere(p, d, ARM_COLOR))
        .collect();

    let mut tip = entity(TIP_ENTITY);
    tip.spheres = vec![sphere(
        frame.tip_m,
        TIP_DIAMETER_PER_RADIUS * frame.arm_radius_m,
        TIP_COLOR,
    )];
    let mut target = entity(TARGET_ENTITY);
    target.spheres = vec![sphere(frame.target_m, TARGET_DIAMETER_M, TARGET_COLOR)];

    let mut entities = vec![arm, tip, target];
    if let Some(b) = &frame.block {
        let mut block = entity(BLOCK_ENTITY);
        block.cubes = vec![block_cube(b)];
        entities.push(block);
    }
    if let Some(o) = &frame.obstacle {
        let mut obstacle = entity(OBSTACLE_ENTITY);
        let mut cylinder = segment_cylinder(o.from_m, o.to_m, 2.0 * o.radius_m);
        cylinder.color = OBSTACLE_COLOR;
        obstacle.cylinders = vec![cylinder];
        entities.push(obstacle);
    }
    if frame.floor {
        let mut floor = entity(FLOOR_ENTITY);
        floor.cubes = vec![floor_cube(frame)];
        entities.push(floor);
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// Decodes a `SceneUpdate` we wrote back into a frame (time left at 0; the
/// reader takes it from `/state`).
pub(crate) fn decode_scene(update: &SceneUpdate) -> Result<SceneFrame, String> {
    if let Some(hand) = decode_hand(&update.entities)? {
        return Ok(SceneFrame {
            time_s: 0.0,
            arm_points_m: Vec::new(),
            arm_radius_m: hand.finger_thickness_m / 2.0,
            tip_m: [0.0; 3],
            target_m: [0.0; 3],
            block: None,
            obstacle: None,
            floor: false,
            hand: Some(hand),
        });
    }
    let find = |id: &str| update.entities.iter().find(|e| e.id == id);
    let arm = find(ARM_ENTITY).ok_or("no `arm` entity")?;
    if arm.spheres.len() < 2 {
        return Err(format!(
            "`arm` has {} spheres, needs at least 2",
            arm.spheres.len()
        ));
    }
    let arm_points_m = arm
        .spheres
        .iter()
        .map(|s| s.pose.position.to_array())
        .collect();
    let arm_radius_m = arm.spheres[0].size.x / 2.0;
    let point_of = |id: &str| -> Result<[f64; 3], String> {
        let e = find(id).ok_or_else(|| format!("no `{id}` entity"))?;
        let s = e
            .spheres
            .first()
            .ok_or_else(|| format!("`{id}` has no sphere"))?;
        Ok(s.pose.position.to_array())
    };
    let block = match find(BLOCK_ENTITY) {
        None => None,
        Some(e) => {
            let c = e.cubes.first().ok_or("`block` has no cube")?;
            let q = c.pose.orientation;
            Some(BlockPose {
                pos_m: c.pose.position.to_array(),
                quat_wxyz: [q.w, q.x, q.y, q.z],
                edge_m: c.size.x,
            })
        }
    };
    let obstacle = match find(OBSTACLE_ENTITY) {
        None => None,
        Some(e) => {
            let c = e.cylinders.first().ok_or("`obstacle` has no cylinder")?;
            let q = c.pose.orientation;
            let rot = na::UnitQuaternion::try_new(na::Quaternion::new(q.w, q.x, q.y, q.z), 0.0)
                .ok_or("`obstacle` has a zero orientation")?;
            let centre = na::Vector3::from(c.pose.position.to_array());
            let half = rot * na::Vector3::z() * (c.size.z / 2.0);
            Some(ObstaclePose {
                from_m: (centre - half).into(),
                to_m: (centre + half).into(),
                radius_m: c.size.x / 2.0,
            })
        }
    };
    Ok(SceneFrame {
        time_s: 0.0,
        arm_points_m,
        arm_radius_m,
        tip_m: point_of(TIP_ENTITY)?,
        target_m: point_of(TARGET_ENTITY)?,
        block,
        obstacle,
        floor: find(FLOOR_ENTITY).is_some(),
        hand: None,
    })
}

fn sphere(p: [f64; 3], diameter: f64, color: Color) -> SpherePrimitive {
    SpherePrimitive {
        pose: Pose {
            position: Vector3::from_array(p),
            orientation: Quaternion::IDENTITY,
        },
        size: Vector3 {
            x: diameter,
            y: diameter,
            z: diameter,
        },
        color,
    }
}

/// A cylinder of diameter `d` from `a` to `b` (local z along `b - a`).
fn segment_cylinder(a: [f64; 3], b: [f64; 3], d: f64) -> CylinderPrimitive {
    let (a, b) = (na::Vector3::from(a), na::Vector3::from(b));
    let v = b - a;
    CylinderPrimitive {
        pose: Pose {
            position: Vector3::from_array(((a + b) / 2.0).into()),
            orientation: quaternion(&z_to(&v)),
        },
        size: Vector3 {
            x: d,
            y: d,
            z: v.norm(),
        },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: ARM_COLOR,
    }
}

/// The shortest rotation taking +z onto `v` (identity for a zero `v`).
pub(crate) fn z_to(v: &na::Vector3<f64>) -> na::UnitQuaternion<f64> {
    na::UnitQuaternion::rotation_between(&na::Vector3::z(), v).unwrap_or_else(|| {
        // v along -z (a hanging arm): no unique shortest rotation; a half
        // turn about x, written exactly (w = 0, not cos(pi/2)).
        na::UnitQuaternion::new_unchecked(na::Quaternion::new(0.0, 1.0, 0.0, 0.0))
    })
}

/// Foxglove's (x, y, z, w) of a nalgebra unit quaternion.
fn quaternion(q: &na::UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn block_cube(b: &BlockPose) -> CubePrimitive {
    let [w, x, y, z] = b.quat_wxyz;
    CubePrimitive {
        pose: Pose {
            position: Vector3::from_array(b.pos_m),
            orientation: Quaternion { x, y, z, w },
        },
        size: Vector3 {
            x: b.edge_m,
            y: b.edge_m,
            z: b.edge_m,
        },
        color: BLOCK_COLOR,
    }
}

/// A slab under the arm's base, large enough for the arm's reach.
fn floor_cube(frame: &SceneFrame) -> CubePrimitive {
    let length: f64 = frame
        .arm_points_m
        .windows(2)
        .map(|w| (na::Vector3::from(w[1]) - na::Vector3::from(w[0])).norm())
        .sum();
    let side = FLOOR_MIN_SIDE_M.max(4.0 * length);
    let base = frame.arm_points_m[0];
    CubePrimitive {
        pose: Pose {
            position: Vector3 {
                x: base[0],
                y: base[1],
                z: -FLOOR_THICKNESS_M / 2.0,
            },
            orientation: Quaternion::IDENTITY,
        },
        size: Vector3 {
            x: side,
            y: side,
            z: FLOOR_THICKNESS_M,
        },
        color: FLOOR_COLOR,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The formula `z_to` had before nalgebra: q = (1 + z.u, z x u)
    /// normalised, for a unit `u`.
    fn half_angle_z_to(u: [f64; 3]) -> [f64; 4] {
        let w = 1.0 + u[2];
        if w < 1e-12 {
            return [0.0, 1.0, 0.0, 0.0];
        }
        let (x, y) = (-u[1], u[0]);
        let n = (w * w + x * x + y * y).sqrt();
        [w / n, x / n, y / n, 0.0]
    }

    fn check(v: na::Vector3<f64>) {
        let q = z_to(&v);
        let u = v.normalize();
        let r = q * na::Vector3::z();
        assert!((r - u).norm() < 1e-9, "{v:?} -> {r:?}");
        if 1.0 + u.z < 1e-6 {
            // The old formula snapped to a half turn below 1e-12; this
            // one stays exact, so only the mapping above is compared.
            return;
        }
        let want = half_angle_z_to(u.into());
        let got = [q.w, q.i, q.j, q.k];
        for k in 0..4 {
            assert!(
                (got[k] - want[k]).abs() < 1e-9,
                "{v:?}: {got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn z_to_maps_z_onto_direction_as_the_half_angle_formula() {
        for u in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [0.0, 0.0, -0.25],
            [0.0, 1.0, 0.0],
            [0.6, 0.0, -0.8],
            [0.0, -0.6, -0.8],
            // Nearly antiparallel: a hanging arm bent by 1 urad.
            [0.0, 1e-6, -1.0],
        ] {
            check(na::Vector3::from(u));
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..1000 {
            let v = na::Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            if v.norm() > 1e-3 {
                check(v);
            }
        }
        // The exact half turn for the antiparallel case, as before.
        let q = z_to(&na::Vector3::new(0.0, 0.0, -2.0));
        assert_eq!([q.w, q.i, q.j, q.k], [0.0, 1.0, 0.0, 0.0]);
        assert_eq!(z_to(&na::Vector3::zeros()), na::UnitQuaternion::identity());
    }

    #[test]
    fn a_zero_length_segment_is_an_upright_cylinder_of_length_zero() {
        let c = segment_cylinder([0.1, 0.2, 0.3], [0.1, 0.2, 0.3], 0.01);
        assert_eq!(c.size.z, 0.0);
        assert_eq!(c.pose.orientation.w, 1.0);
        assert_eq!(c.pose.position.to_array(), [0.1, 0.2, 0.3]);
    }
}
