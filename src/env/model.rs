//! What all environments on one scene share: the compiled model, the task
//! bound to it, named indices and the settled rest state.

use crate::arm::chain::{motor_name, motors};
use crate::arm::{uniform_fractions, Axis, Backbone, Backbone3, Discretization};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::mujoco::{Data, Integrator, MjError, Model, SiteId, StepOptions};
use crate::scene::{island_xmls, scene_xml};
use crate::task::in_hand::FINGER_POINTS;
use crate::task::{Task, TaskKind, BACKBONE_POINTS};
use std::sync::Arc;

/// A snapshot of the state variables that define a simulation, enough to
/// restore it bit for bit (derived quantities are recomputed by forward).
#[derive(Debug, Clone, PartialEq)]
pub struct SavedState {
    /// Generalized positions.
    pub qpos: Vec<f64>,
    /// Generalized velocities.
    pub qvel: Vec<f64>,
    /// Actuator activations.
    pub act: Vec<f64>,
    /// Solver warm start.
    pub qacc_warmstart: Vec<f64>,
}

impl SavedState {
    /// Captures `data`'s state.
    pub fn capture(data: &Data) -> SavedState {
        SavedState {
            qpos: data.qpos().to_vec(),
            qvel: data.qvel().to_vec(),
            act: data.act().to_vec(),
            qacc_warmstart: data.qacc_warmstart().to_vec(),
        }
    }

    /// Writes the state back, with time 0, zero controls and cleared
    /// warning counters. Derived quantities (positions of bodies, contacts)
    /// are stale until `forward` or the next step.
    pub fn restore(&self, data: &mut Data) {
        data.qpos_mut().copy_from_slice(&self.qpos);
        data.qvel_mut().copy_from_slice(&self.qvel);
        data.act_mut().copy_from_slice(&self.act);
        data.qacc_warmstart_mut()
            .copy_from_slice(&self.qacc_warmstart);
        data.ctrl_mut().iter_mut().for_each(|c| *c = 0.0);
        data.set_time_s(0.0);
        data.clear_warnings();
    }
}

/// One scene, ready for many environments (shared through an `Arc`).
pub struct EnvModel {
    /// The run configuration the scene was built from.
    pub config: Config,
    /// Segments per actuator.
    pub segments: usize,
    /// The MJCF text the model was compiled from.
    pub xml: String,
    /// The compiled model.
    pub model: Arc<Model>,
    /// The task bound to this model.
    pub task: Box<dyn Task>,
    /// Discretization constants.
    pub disc: Discretization,
    /// Backbone sampler template of a planar arm (cloned per env for its
    /// scratch space).
    pub backbone: Backbone,
    /// The 3D samplers of arms that bend about two axes, one per arm (the
    /// hand's fingers, 10 points each); empty on the planar tasks.
    pub fingers: Vec<Backbone3>,
    /// First qpos index of the arms' hinges (they are contiguous: arm after
    /// arm, base to tip).
    pub arm_qpos: usize,
    /// First dof index of the arms' hinges.
    pub arm_dof: usize,
    /// Number of hinges of all arms.
    pub hinge_count: usize,
    /// Control index of each motor, in action order (`act0`..; the hand's
    /// `f<i>_act0`, `f<i>_act0_side`).
    pub ctrl_index: Vec<usize>,
    /// The (first) arm's `tip` site.
    pub tip_site: SiteId,
    /// Body ids of the arms' segment bodies, base to tip, arm after arm
    /// (for drawing).
    pub arm_bodies: Vec<crate::mujoco::BodyId>,
    /// The (first) arm's `base` body.
    pub base_body: crate::mujoco::BodyId,
    /// Full torque of each motor, N m (action order).
    pub max_torque_n_m: Vec<f64>,
    /// Physics steps per action.
    pub substeps: usize,
    /// Largest torque change per physics step of each motor, N m (the ramp).
    pub torque_step_n_m: Vec<f64>,
    /// The rest state after `settle_time_s` of zero action.
    pub settled: SavedState,
}

impl std::fmt::Debug for EnvModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EnvModel")
            .field("task", &self.config.task)
            .field("segments", &self.segments)
            .finish()
    }
}

/// The geoms the task's object rests on, which nothing else touches: the
/// floor (pushing), the palm's ring (the hand; consecutive geoms).
fn resting_geoms(model: &Model) -> Option<(crate::mujoco::GeomId, usize)> {
    if let Ok(floor) = model.geom("floor") {
        return Some((floor, 1));
    }
    let first = model.geom("palm_ring0").ok()?;
    let count = (0..)
        .take_while(|k| {
            model
                .geom(&format!("palm_ring{k}"))
                .is_ok_and(|g| g.index() == first.index() + k)
        })
        .count();
    Some((first, count))
}

impl EnvModel {
    /// Generates the task's scene at `segments`, compiles it and settles it.
    /// `config` must be valid ([`Config::validate`]; the loaders check it).
    pub fn build(config: &Config, segments: usize) -> Result<Arc<EnvModel>> {
        let xml = scene_xml(config, segments)?;
        Self::from_xml(config, segments, xml)
    }

    /// Compiles and settles given MJCF text of the task's scene at
    /// `segments` (its generated scene, edited: what a contact or solver
    /// experiment varies before it becomes a config field). The names the
    /// task and the arm use must be there.
    pub fn from_xml(config: &Config, segments: usize, xml: String) -> Result<Arc<EnvModel>> {
        let mut model = Model::from_xml(&xml)?;
        if model.integrator() == Integrator::Euler {
            let p = &config.physics;
            // The floor only the block rests on, the palm's ring only the
            // cube rests on: while every contact is on them, the arm touches
            // nothing.
            let resting = match p.resting_solver {
                Some(solver) => resting_geoms(&model).map(|(first, count)| (first, count, solver)),
                None => None,
            };
            model.set_step_options(StepOptions {
                resting,
                fold_contacts: p.fold_damping,
                factorized_mass: false,
            })?;
            if p.resting_island {
                let islands = island_xmls(config, segments)?.ok_or_else(|| {
                    Error::Mujoco(MjError::Invalid(format!(
                        "physics.resting_island: {} has no contact islands",
                        config.task
                    )))
                })?;
                let islands = islands
                    .iter()
                    .map(|xml| Model::from_xml(xml))
                    .collect::<std::result::Result<Vec<_>, _>>()?;
                model.set_contact_islands(islands)?;
            }
        }
        let model = Arc::new(model);
        let disc = config.arm.discretize(segments)?;
        let task = config.task.bind(&model, config.env.block_start_noise_m)?;

        let arms = config.task.arms();
        let mut hinge_qpos = Vec::with_capacity(disc.hinge_dofs() * arms.len());
        let mut hinge_dof = Vec::with_capacity(hinge_qpos.capacity());
        let mut arm_bodies = Vec::with_capacity(disc.joints * arms.len());
        for (_, prefix) in &arms {
            for j in 0..disc.joints {
                for &axis in disc.axes_at(j) {
                    let joint = model.joint(&format!("{prefix}{}", disc.hinge_name(j, axis)))?;
                    hinge_qpos.push(model.jnt_qposadr(joint));
                    hinge_dof.push(model.jnt_dofadr(joint));
                }
                arm_bodies
                    .push(model.body(&format!("{prefix}{}", disc.hinge_name(j, Axis::Bend)))?);
            }
        }
        let contiguous = |v: &[usize]| v.windows(2).all(|w| w[1] == w[0] + 1);
        if !contiguous(&hinge_qpos) || !contiguous(&hinge_dof) {
            return Err(Error::Mujoco(MjError::Invalid(
                "the arm's hinges are not contiguous in qpos".into(),
            )));
        }
        let mut ctrl_index = Vec::new();
        let mut max_torque_n_m = Vec::new();
        for (_, prefix) in &arms {
            for (a, axis, max) in motors(&config.arm) {
                ctrl_index.push(model.actuator(&motor_name(prefix, a, axis))?.index());
                max_torque_n_m.push(max);
            }
        }
        let dt = config.physics_for(segments).physics_dt_s;
        let fingers = if config.task.is_3d() {
            let fractions = uniform_fractions(FINGER_POINTS);
            arms.iter()
                .map(|(frame, _)| Backbone3::new(&config.arm, &disc, *frame, &fractions))
                .collect()
        } else {
            Vec::new()
        };
        let first_prefix = &arms[0].1;

        let mut data = Data::new(model.clone())?;
        data.forward()?;
        let settle_steps = (config.env.settle_time_s / dt).round() as usize;
        data.step_n(settle_steps)?;
        if data.warnings().diverged() {
            return Err(Error::Mujoco(MjError::Invalid(format!(
                "the rest state of {} at N={segments} diverged while settling",
                config.task
            ))));
        }
        let settled = SavedState::capture(&data);

        Ok(Arc::new(EnvModel {
            backbone: Backbone::new(&disc, &uniform_fractions(BACKBONE_POINTS)),
            fingers,
            arm_qpos: hinge_qpos[0],
            arm_dof: hinge_dof[0],
            hinge_count: hinge_qpos.len(),
            ctrl_index,
            tip_site: model.site(&format!("{first_prefix}tip"))?,
            base_body: model.body(&format!("{first_prefix}base"))?,
            arm_bodies,
            torque_step_n_m: max_torque_n_m
                .iter()
                .map(|max| config.env.torque_rate_per_s * max * dt)
                .collect(),
            max_torque_n_m,
            substeps: config.substeps(segments),
            settled,
            config: config.clone(),
            segments,
            xml,
            model,
            task,
            disc,
        }))
    }

    /// Which task.
    pub fn task_kind(&self) -> TaskKind {
        self.config.task
    }

    /// Observation length.
    pub fn obs_dim(&self) -> usize {
        self.task.layout().dim()
    }

    /// Action length (one per actuator).
    pub fn act_dim(&self) -> usize {
        self.ctrl_index.len()
    }
}
