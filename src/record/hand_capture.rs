//! The hand's geometry and numbers read from a running [`Env`]: what
//! [`scene_frame`](super::scene_frame) and
//! [`state_record`](super::state_record) record on in_hand_manipulation.
//! Every pose is MuJoCo's (body `xpos`/`xquat`, geom `xpos`/`xmat`), so
//! the recording shows the simulated hand, not a re-derived one.

use super::{BlockPose, BoxPose, CylinderPose, FingerPiece, FingerPose, HandFrame, HandState};
use crate::env::Env;
use crate::error::{Error, Result};
use crate::mujoco::{Data, MjError};
use crate::task::in_hand::FINGER_POINTS;
use crate::task::in_hand_geometry::{finger_frame, finger_prefix, FINGERS};
use nalgebra as na;

/// The hand as MuJoCo holds it now (the caller ran `sync_derived`).
pub(crate) fn hand_frame(env: &Env) -> Result<HandFrame> {
    let m = env.env_model();
    let (model, data) = (&m.model, env.data());
    let joints = m.disc.joints;
    if m.arm_bodies.len() != FINGERS * joints {
        return Err(Error::Mujoco(MjError::Invalid(format!(
            "the hand has {} segment bodies, expected {FINGERS} fingers x {joints}",
            m.arm_bodies.len()
        ))));
    }
    let mut fingers = Vec::with_capacity(FINGERS);
    let mut bases = Vec::with_capacity(FINGERS);
    for (i, segment_bodies) in m.arm_bodies.chunks(joints).enumerate() {
        let prefix = finger_prefix(i);
        let base = model.body(&format!("{prefix}base"))?;
        let rest = section_at_rest(i);
        let bodies: Vec<_> = std::iter::once(base)
            .chain(segment_bodies.iter().copied())
            .collect();
        // Piece k runs from its body's origin (on the centre line) along the
        // body's turned `along` for its rest length: half a segment at each
        // end, whole ones between the hinges.
        let mut arc_m = vec![0.0];
        arc_m.extend(m.disc.joint_arc_m());
        arc_m.push(m.config.arm.length_m);
        let pieces = bodies
            .iter()
            .zip(arc_m.windows(2))
            .map(|(&body, arc)| {
                let turned = quat_of(data.body_xquat(body)) * rest;
                let from = na::Vector3::from(data.body_xpos(body));
                let to = from + turned * na::Vector3::z() * (arc[1] - arc[0]);
                FingerPiece {
                    from_m: from.into(),
                    to_m: to.into(),
                    quat_wxyz: wxyz(&turned),
                }
            })
            .collect();
        let fingertip = model.geom(&format!("{prefix}fingertip"))?;
        fingers.push(FingerPose {
            pieces,
            fingertip_m: data.geom_xpos(fingertip),
            fingertip_radius_m: model.geom_size(fingertip)[0],
        });
        let base_box = model.geom(&format!("{prefix}base_box"))?;
        bases.push(BoxPose {
            pos_m: data.geom_xpos(base_box),
            quat_wxyz: geom_quat(data, base_box),
            half_m: model.geom_size(base_box),
        });
    }
    let palm = model.geom("palm")?;
    let [radius_m, half_height_m, _] = model.geom_size(palm);
    let cube_body = model.body("cube")?;
    let cube_geom = model.geom("cube")?;
    let arm = &m.config.arm;
    Ok(HandFrame {
        fingers,
        finger_thickness_m: 2.0 * arm.radius_m,
        finger_width_m: arm.width_m.unwrap_or(2.0 * arm.radius_m),
        bases,
        palm: CylinderPose {
            pos_m: data.geom_xpos(palm),
            quat_wxyz: geom_quat(data, palm),
            radius_m,
            half_height_m,
        },
        cube: BlockPose {
            pos_m: data.body_xpos(cube_body),
            quat_wxyz: data.body_xquat(cube_body),
            edge_m: 2.0 * model.geom_size(cube_geom)[0],
        },
    })
}

/// The hand's numbers now: the cube's body pose, its unwrapped turn and
/// the fingers' observed points (as of the last observation); `None` on a
/// scene without a body `cube` (every hand scene has one: the task binds
/// to it).
pub(crate) fn hand_state(env: &Env) -> Option<HandState> {
    let m = env.env_model();
    let cube = m.model.body("cube").ok()?;
    Some(HandState {
        cube_pos_m: env.data().body_xpos(cube),
        cube_quat_wxyz: env.data().body_xquat(cube),
        cube_yaw_unwrapped_rad: env.goal().turn.yaw_unwrapped_rad,
        finger_points_m: env
            .points_m()
            .chunks(FINGER_POINTS)
            .map(<[_]>::to_vec)
            .collect(),
    })
}

/// Finger `i`'s section frame at rest, world: x across the width (the bend
/// hinge axis), y toward the palm, z along the finger. The scene writes its
/// bodies unrotated, so a body's `xquat` times this is its piece's section.
fn section_at_rest(i: usize) -> na::UnitQuaternion<f64> {
    let f = finger_frame(i);
    let x = na::Vector3::from(f.hinge_axis());
    let y = -na::Vector3::from(f.lateral);
    let z = na::Vector3::from(f.along);
    let m = na::Matrix3::from_columns(&[x, y, z]);
    na::UnitQuaternion::from_matrix(&m)
}

fn quat_of(q: [f64; 4]) -> na::UnitQuaternion<f64> {
    na::UnitQuaternion::new_normalize(na::Quaternion::new(q[0], q[1], q[2], q[3]))
}

fn wxyz(q: &na::UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// A geom's world orientation as a quaternion (w, x, y, z).
fn geom_quat(data: &Data, geom: crate::mujoco::GeomId) -> [f64; 4] {
    let r = na::Matrix3::from_row_slice(&data.geom_xmat(geom));
    wxyz(&na::UnitQuaternion::from_matrix(&r))
}
