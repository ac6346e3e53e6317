//! How the arm touches the object it moves (pushing's block, the hand's
//! cube): a trace of the arm-object contact through
//! an episode (how many contact points, how deep, how hard, where on the
//! block), recorded at every physics step and summed per action step, and
//! the comparison of such traces across N.
//!
//! Random or scripted motion passes every kinematic check across N (the
//! arm's backbone and a scripted push's block agree within 1-2.6 mm), yet
//! pushing policies do not transfer: what a policy does with the block is
//! the test. So the traces here come from a trained policy's own episodes:
//! played closed loop at the top N, its actions replayed open loop at each
//! coarser N (same start, same actions: where does the physics part?), and
//! the policy played closed loop at each N (what it makes of the coarser
//! arm).

use crate::env::{Env, EnvModel};
use crate::error::{Error, Result};
use crate::mujoco::{Contact, Data, GeomId};
use crate::task::TaskKind;
use nalgebra as na;
use serde::Serialize;
use std::sync::Arc;

/// What the arm-block contact did during one action step (its physics
/// steps), and where the block and the arm ended it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ContactStep {
    /// Largest number of arm-block contact points at any physics step.
    pub contacts: usize,
    /// Arm geoms (segments) touching the block, most at any physics step.
    pub segments_touching: usize,
    /// Normal force of all arm-block contacts, mean over the physics steps, N.
    pub normal_n: f64,
    /// Friction force of all arm-block contacts (the sum of each contact's
    /// tangential magnitude), mean over the physics steps, N.
    pub friction_n: f64,
    /// Deepest penetration of an arm geom into the block at any physics
    /// step, m (0 without contact).
    pub penetration_m: f64,
    /// The force-weighted contact point in the block's frame at the last
    /// physics step with contact, m (None without contact).
    pub point_block_m: Option<[f64; 3]>,
    /// Block centre after the step, plane coordinates (lateral, along), m.
    pub block_m: [f64; 2],
    /// Angle between the block's vertical axis and the world's, rad.
    pub block_tilt_rad: f64,
    /// Task distance after the step (block to target), cm.
    pub distance_cm: f64,
}

impl ContactStep {
    /// Whether the arm touched the block during the step.
    pub fn touching(&self) -> bool {
        self.contacts > 0
    }
}

/// One episode's trace: its actions and what each step did.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EpisodeTrace {
    /// Segments per actuator of the arm that played it.
    pub segments: usize,
    /// The actions played (policy output, or the replayed sequence).
    pub actions: Vec<Vec<f32>>,
    /// One entry per action step.
    pub steps: Vec<ContactStep>,
    /// The backbone points after every step, m: the planar arm's 20 in
    /// plane coordinates (z = 0), the hand's 10 per finger in the world's.
    #[serde(skip)]
    pub backbone_m: Vec<[f64; 3]>,
    /// Backbone points per step in `backbone_m`.
    #[serde(skip)]
    pub points_per_step: usize,
    /// Whether the episode ended in success.
    pub success: bool,
    /// Task distance at the episode's end, cm.
    pub final_distance_cm: f64,
}

impl EpisodeTrace {
    /// First action step with arm-block contact.
    pub fn onset_step(&self) -> Option<usize> {
        self.steps.iter().position(ContactStep::touching)
    }
}

/// Who chooses the actions of a traced episode.
pub enum Actor<'a> {
    /// A policy: observation in, action out.
    Policy(&'a mut dyn FnMut(&[f32]) -> Result<Vec<f32>>),
    /// A fixed sequence, one action per step (the episode ends with it or
    /// earlier, by the task's own end).
    Replay(&'a [Vec<f32>]),
}

/// The named things of a scene the trace reads: the object the arm moves
/// and the body it rests on (pushing's floor, the hand's palm and its ring:
/// the world's geoms), whose contacts with it are not the arm's.
struct BlockGeoms {
    block_geom: GeomId,
    block_body: crate::mujoco::BodyId,
    support_body: crate::mujoco::BodyId,
}

impl BlockGeoms {
    fn find(model: &EnvModel) -> Result<BlockGeoms> {
        let m = &model.model;
        let (object, support) = match model.task_kind() {
            TaskKind::InHandManipulation => ("cube", "palm"),
            _ => ("block", "floor"),
        };
        let block_geom = m.geom(object).map_err(|_| {
            Error::Usage(format!(
                "contact report: task {} has no block or cube to touch",
                model.task_kind().name()
            ))
        })?;
        Ok(BlockGeoms {
            block_geom,
            block_body: m.geom_body(block_geom),
            support_body: m.geom_body(m.geom(support)?),
        })
    }

    /// The arm-block contacts among `all`, with the block as second geom's
    /// sign convention (normal from arm to block).
    fn arm_block<'c>(
        &self,
        model: &'c crate::mujoco::Model,
        all: &'c [Contact],
    ) -> impl Iterator<Item = (Contact, GeomId)> + 'c {
        let (block, support) = (self.block_geom, self.support_body);
        let arm = move |g: GeomId| model.geom_body(g) != support;
        all.iter().filter_map(move |c| {
            let [g1, g2] = c.geoms;
            if g1 == block && arm(g2) {
                // Normal from block to arm: flip it (and the force stays a
                // magnitude along it).
                let mut c = *c;
                c.normal = c.normal.map(|x| -x);
                Some((c, g2))
            } else if g2 == block && arm(g1) {
                Some((*c, g1))
            } else {
                None
            }
        })
    }
}

/// Sums the physics steps of one action step.
#[derive(Default)]
struct StepAccumulator {
    physics_steps: usize,
    contacts: usize,
    segments: usize,
    normal_n: f64,
    friction_n: f64,
    penetration_m: f64,
    point_block_m: Option<[f64; 3]>,
}

impl StepAccumulator {
    fn watch(&mut self, geoms: &BlockGeoms, model: &crate::mujoco::Model, data: &Data) {
        self.physics_steps += 1;
        let contacts = data.contacts();
        let mut count = 0;
        let mut touching: Vec<GeomId> = Vec::new();
        let (mut normal, mut friction) = (0.0, 0.0);
        let mut weighted = na::Vector3::zeros();
        for (c, arm_geom) in geoms.arm_block(model, &contacts) {
            count += 1;
            if !touching.contains(&arm_geom) {
                touching.push(arm_geom);
            }
            let f = c.force_frame_n;
            normal += f[0];
            friction += f[1].hypot(f[2]);
            weighted += na::Vector3::from(c.pos_m) * f[0].max(0.0);
            self.penetration_m = self.penetration_m.max(-c.dist_m);
        }
        self.contacts = self.contacts.max(count);
        self.segments = self.segments.max(touching.len());
        self.normal_n += normal;
        self.friction_n += friction;
        if count > 0 && normal > 0.0 {
            let p = weighted / normal;
            let x = na::Vector3::from(data.body_xpos(geoms.block_body));
            let [w, i, j, k] = data.body_xquat(geoms.block_body);
            let q = na::UnitQuaternion::new_unchecked(na::Quaternion::new(w, i, j, k));
            let local = q.inverse_transform_vector(&(p - x));
            self.point_block_m = Some([local.x, local.y, local.z]);
        }
    }

    fn finish(self, model: &EnvModel, env: &Env, distance_cm: f64) -> ContactStep {
        let n = self.physics_steps.max(1) as f64;
        let (block_m, tilt) = block_pose(model, env.data());
        ContactStep {
            contacts: self.contacts,
            segments_touching: self.segments,
            normal_n: self.normal_n / n,
            friction_n: self.friction_n / n,
            penetration_m: self.penetration_m,
            point_block_m: self.point_block_m,
            block_m,
            block_tilt_rad: tilt,
            distance_cm,
        }
    }
}

/// The block's centre in plane coordinates (the hand's cube: world x, y)
/// and its tilt, from the state.
fn block_pose(model: &EnvModel, data: &Data) -> ([f64; 2], f64) {
    let m = &model.model;
    let hand = model.task_kind() == TaskKind::InHandManipulation;
    let Ok(joint) = m.joint(if hand { "cube" } else { "block" }) else {
        return ([f64::NAN; 2], f64::NAN);
    };
    let q = &data.qpos()[m.jnt_qposadr(joint)..m.jnt_qposadr(joint) + 7];
    let cos = 1.0 - 2.0 * (q[4] * q[4] + q[5] * q[5]);
    let centre = if hand {
        [q[0], q[1]]
    } else {
        model.task_kind().frame().to_plane([q[0], q[1], q[2]])
    };
    (centre, cos.clamp(-1.0, 1.0).acos())
}

/// Plays one episode on `model` from the reset of env stream `stream` of
/// `seed` (the same start at every N: the start draws do not depend on the
/// arm) and records its contact trace.
pub fn trace_episode(
    model: &Arc<EnvModel>,
    seed: u64,
    stream: u64,
    mut actor: Actor<'_>,
) -> Result<EpisodeTrace> {
    let geoms = BlockGeoms::find(model)?;
    let mut env = Env::new(model.clone(), seed, stream)?;
    let mut obs = vec![0.0f32; model.obs_dim()];
    env.reset(&mut obs)?;
    let mut trace = EpisodeTrace {
        segments: model.segments,
        actions: Vec::new(),
        steps: Vec::new(),
        backbone_m: Vec::new(),
        points_per_step: 0,
        success: false,
        final_distance_cm: f64::NAN,
    };
    let limit = model.config.env.episode_steps;
    for k in 0..limit {
        let action = match &mut actor {
            Actor::Policy(act) => act(&obs)?,
            Actor::Replay(seq) => match seq.get(k) {
                Some(a) => a.clone(),
                None => break,
            },
        };
        let mut acc = StepAccumulator::default();
        let info = env.step_held_watched(&action, &mut obs, |d| acc.watch(&geoms, &model.model, d));
        trace.steps.push(acc.finish(model, &env, info.distance_cm));
        let before = trace.backbone_m.len();
        if env.points_m().is_empty() {
            let plane = env.backbone_pos_m().iter().map(|p| [p[0], p[1], 0.0]);
            trace.backbone_m.extend(plane);
        } else {
            trace.backbone_m.extend_from_slice(env.points_m());
        }
        trace.points_per_step = trace.backbone_m.len() - before;
        trace.actions.push(action);
        trace.success = info.success;
        trace.final_distance_cm = info.distance_cm;
        if info.done() {
            break;
        }
    }
    Ok(trace)
}
