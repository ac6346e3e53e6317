//! A compiled MuJoCo model, immutable once built.

use super::ffi;
use super::mj_error::MjError;
use std::ffi::CString;
use std::ptr::NonNull;

macro_rules! typed_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub(crate) usize);

        impl $name {
            /// The index into MuJoCo's arrays for this kind of object.
            pub fn index(self) -> usize {
                self.0
            }
        }
    };
}

typed_id!(
    /// Index of a body.
    BodyId
);
typed_id!(
    /// Index of a site.
    SiteId
);
typed_id!(
    /// Index of a joint.
    JointId
);
typed_id!(
    /// Index of an actuator.
    ActuatorId
);
typed_id!(
    /// Index of a tendon.
    TendonId
);
typed_id!(
    /// Index of a geom.
    GeomId
);

/// A compiled model. Built from MJCF *text* through an in-memory VFS, so no
/// temporary file is written.
///
/// `Send + Sync`: after compilation nothing mutates the `mjModel`; MuJoCo's
/// stepping functions take it as `const`, so one model can be shared by the
/// `Data` of many threads (wrap it in an `Arc`).
pub struct Model {
    ptr: NonNull<ffi::mjModel>,
    /// How [`super::Data::step`] steps it.
    step: StepPlan,
}

/// How `Data::step` advances a model: MuJoCo's `mj_step`, or its Euler
/// step written out in the shim (`ccmj_euler_step`) with options.
#[derive(Debug)]
pub(super) enum StepPlan {
    /// `mj_step` itself.
    MjStep,
    /// The shim's Euler step.
    Written {
        /// Damping folded into the mass matrix (always where it is exact;
        /// under contact when asked).
        fold: bool,
        /// The solver twin and the resting geoms (first, count), when set.
        free: Option<(NonNull<ffi::mjModel>, GeomId, usize)>,
        /// Contact islands solved alone, when set.
        islands: Option<Islands>,
        /// Steps whose rows need no whole-scene mass matrix solve by the
        /// articulated-body recursion instead of building and factorizing
        /// it ([`StepOptions::factorized_mass`]).
        articulated: bool,
        /// Whether this is `mj_step` exactly (bit for bit).
        exact: bool,
    },
}

/// Contact islands: models of some of the scene's kinematic trees (the
/// cube; the cube and fingers touching it), each solved alone while every
/// contact is between its trees ([`Model::set_contact_islands`]).
#[derive(Debug)]
pub(super) struct Islands {
    /// The island models (the set points into them).
    pub(super) models: Vec<Model>,
    /// The shim's set: the maps into the scene and the choice per contact.
    pub(super) set: NonNull<ffi::ccmj_island_set>,
}

impl Drop for Islands {
    fn drop(&mut self) {
        // SAFETY: made by ccmj_island_set_make for these models alone, freed
        // once; it never frees the models, which drop after it.
        unsafe { ffi::ccmj_island_set_free(self.set.as_ptr()) }
    }
}

/// Options of the Euler step [`super::Data::step`] takes (see `shim.c`,
/// `ccmj_euler_step`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOptions {
    /// While every contact touches one of these geoms (the first and how
    /// many consecutive ones: a floor only a block rests on, the ring a cube
    /// rests on, while the arm touches nothing), solve the constraints with
    /// this solver instead of the model's.
    pub resting: Option<(GeomId, usize, super::Solver)>,
    /// Fold the joint damping into the mass matrix also where the scene has
    /// contacts (where it has none the step always folds: it is mj_step
    /// exactly there). The constraint solver then sees the arm as Euler
    /// moves it, M + h damping, under MuJoCo's own contact regularization
    /// (from the undamped mass at qpos0): Euler's implicit damping applied
    /// to the soft-contact law as well. mj_step's order solves the contacts
    /// for the undamped arm and damps the result afterwards, which at the
    /// arm's damping over its small inertias makes contacts chatter: on the
    /// obstacle at N=5 and 10/3 ms, 6.25 mm off the 0.1 ms path, folded
    /// 0.3 mm at 5 ms (`fidelity`); on pushing, a policy's push at N=10
    /// and 15 parts from N=20's 2-3 steps after contact, folded it does
    /// not (`fidelity --contact`, EXPERIMENTS.md). The same physics as
    /// h -> 0, but not mj_step bit for bit; one factorization fewer.
    pub fold_contacts: bool,
    /// Build and factorize the mass matrix on every step, as mj_step does,
    /// instead of solving steps whose constraint rows need no whole-scene M
    /// (no contact; or only an island's) by the articulated-body recursion
    /// (`articulated.c`, `ccmj_articulated_solve`). The recursion is the same
    /// solve to rounding in O(nv) where a serial chain's dense M costs
    /// O(nv^2) to build and O(nv^3) to factorize (at reaching N=20, 80
    /// hinges: two thirds of a step). Set, a folded step on a scene without
    /// contacts is mj_step bit for bit.
    pub factorized_mass: bool,
}

// SAFETY: see the type's documentation: the model (and its solver twin) is
// never mutated after construction and MuJoCo only reads it during
// simulation.
unsafe impl Send for Model {}
// SAFETY: as above; shared references only read.
unsafe impl Sync for Model {}

impl Drop for Model {
    fn drop(&mut self) {
        if let StepPlan::Written {
            free: Some((twin, _, _)),
            ..
        } = &self.step
        {
            // SAFETY: the twin was made by mj_copyModel for this model
            // alone and is freed exactly once, here.
            unsafe { ffi::mj_deleteModel(twin.as_ptr()) }
        }
        // SAFETY: we own the pointer, created by mj_loadXML, freed exactly once.
        unsafe { ffi::mj_deleteModel(self.ptr.as_ptr()) }
    }
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("nq", &self.nq())
            .field("nv", &self.nv())
            .field("nu", &self.nu())
            .field("nbody", &self.nbody())
            .finish()
    }
}

/// Builds a slice over a MuJoCo array field; empty when the count is zero.
pub(super) fn raw_slice<'a, T>(ptr: *const T, len: usize) -> &'a [T] {
    if ptr.is_null() || len == 0 {
        &[]
    } else {
        // SAFETY: MuJoCo allocates each array with exactly `len` entries,
        // living as long as the model or data that owns it.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// Sets the collision mode to predefined pairs only when no geom can collide
/// dynamically (every contype and conaffinity 0): the same contacts, without
/// MuJoCo 2.2's broadphase, which pairs every body with the world and tried
/// ~1000 geom pairs a step in pushing before filtering them. The scenes
/// cannot ask for it in MJCF: `collision="predefined"` is gone from MuJoCo
/// 3.0 on, which refuses the attribute.
fn skip_broadphase_without_dynamic_geoms(ptr: NonNull<ffi::mjModel>) {
    // SAFETY: a valid model that nothing else references yet; the geom
    // arrays hold ngeom entries.
    unsafe {
        let m = &mut *ptr.as_ptr();
        let n = usize::try_from(m.ngeom).unwrap_or(0);
        let contype = raw_slice(m.geom_contype, n);
        let conaffinity = raw_slice(m.geom_conaffinity, n);
        let none_dynamic = contype.iter().chain(conaffinity).all(|&bits| bits == 0);
        if none_dynamic && m.opt.collision == ffi::mjtCollision::mjCOL_ALL as i32 {
            m.opt.collision = ffi::mjtCollision::mjCOL_PAIR as i32;
        }
    }
}

impl Model {
    /// Collision mode as MuJoCo's `mjtCollision` (0 all, 1 predefined pairs
    /// only, 2 dynamic only).
    pub fn collision_mode(&self) -> i32 {
        self.raw().opt.collision
    }

    /// Compiles MJCF text. Errors carry MuJoCo's parser/compiler message.
    pub fn from_xml(xml: &str) -> Result<Model, MjError> {
        super::init();
        let len = i32::try_from(xml.len())
            .map_err(|_| MjError::Invalid("MJCF text larger than 2 GiB".into()))?;
        let mut err = vec![0 as std::os::raw::c_char; 1024];
        // SAFETY: xml is valid for `len` bytes (the shim copies exactly that
        // many and does not need a terminator); err has the length we pass.
        let ptr = unsafe {
            ffi::ccmj_load_xml(
                xml.as_ptr() as *const std::os::raw::c_char,
                len,
                err.as_mut_ptr(),
                err.len() as i32,
            )
        };
        match NonNull::new(ptr) {
            Some(ptr) => {
                skip_broadphase_without_dynamic_geoms(ptr);
                // SAFETY: a valid, fully compiled model.
                let folded = unsafe { ffi::ccmj_folded_euler_eligible(ptr.as_ptr()) } == 1;
                let step = if folded {
                    StepPlan::Written {
                        fold: true,
                        free: None,
                        islands: None,
                        articulated: true,
                        exact: false,
                    }
                } else {
                    StepPlan::MjStep
                };
                Ok(Model { ptr, step })
            }
            None => {
                // SAFETY: the shim always NUL-terminates err.
                let msg = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) }
                    .to_string_lossy()
                    .trim()
                    .to_string();
                Err(MjError::Compile(msg))
            }
        }
    }

    /// Whether a step folds the damping into the mass matrix (one
    /// factorization instead of mj_step's two, `shim.c`): on a scene that
    /// can create no constraint (collisions off, no limits, equalities,
    /// friction loss, activations or sensors) and integrates with Euler,
    /// where it is mj_step exactly, and under contact when
    /// [`StepOptions::fold_contacts`] asks.
    pub fn folded_euler(&self) -> bool {
        matches!(self.step, StepPlan::Written { fold: true, .. })
    }

    /// Whether [`super::Data::step`] is `mj_step` bit for bit (otherwise
    /// the same physics to rounding, or, folded under contact, as h -> 0).
    pub fn steps_exactly(&self) -> bool {
        match self.step {
            StepPlan::MjStep => true,
            StepPlan::Written { exact, .. } => exact,
        }
    }

    pub(super) fn step_plan(&self) -> &StepPlan {
        &self.step
    }

    /// Sets how [`super::Data::step`] steps this model. Fails (and changes
    /// nothing) unless the model integrates with Euler and has no
    /// activations, sensors or user callbacks: the written-out step leaves
    /// those out.
    pub fn set_step_options(&mut self, opts: StepOptions) -> Result<(), MjError> {
        let m = self.as_ptr();
        // SAFETY: a valid model, only read.
        let (eligible, folded, rows_from_contacts) = unsafe {
            (
                ffi::ccmj_euler_step_eligible(m) == 1,
                ffi::ccmj_folded_euler_eligible(m) == 1,
                ffi::ccmj_island_eligible(m) == 1,
            )
        };
        if !eligible && (opts.resting.is_some() || opts.fold_contacts) {
            return Err(MjError::Invalid(
                "step options need Euler without activations, sensors or callbacks".into(),
            ));
        }
        if let Some((geom, count, _)) = opts.resting {
            if count == 0 || geom.index() + count > self.ngeom() {
                return Err(MjError::Invalid(format!(
                    "resting geoms {}..{} of {} geoms",
                    geom.index(),
                    geom.index() + count,
                    self.ngeom()
                )));
            }
        }
        let free = match opts.resting {
            Some((geom, count, solver)) => {
                let mut out: *mut ffi::mjModel = std::ptr::null_mut();
                // SAFETY: valid model; out is written by the shim.
                let rc =
                    unsafe { ffi::ccmj_copy_model_with_solver(m, solver.mj_value(), &mut out) };
                let twin =
                    NonNull::new(out)
                        .filter(|_| rc == 0)
                        .ok_or_else(|| MjError::Runtime {
                            call: "mj_copyModel",
                            message: super::last_error_message(),
                        })?;
                Some((twin, geom, count))
            }
            None => None,
        };
        // Folding where nothing can touch is mj_step exactly; under contact
        // it is not.
        let fold = folded || opts.fold_contacts;
        // The recursion replaces the folded M's solve, and only where no
        // contact means no row.
        let articulated = fold && rows_from_contacts && !opts.factorized_mass;
        let exact = free.is_none() && fold == folded && !articulated;
        let new = if !fold && free.is_none() {
            StepPlan::MjStep
        } else {
            StepPlan::Written {
                fold,
                free,
                islands: None,
                articulated,
                exact,
            }
        };
        let old = std::mem::replace(&mut self.step, new);
        if let StepPlan::Written {
            free: Some((twin, _, _)),
            ..
        } = old
        {
            // SAFETY: the old twin belongs to this model alone; no Data can
            // be stepping it (we hold &mut self).
            unsafe { ffi::mj_deleteModel(twin.as_ptr()) }
        }
        Ok(())
    }

    /// Solves a step's contacts over one island's dofs alone whenever every
    /// contact is between that island's kinematic trees: each of `islands`
    /// is whole trees of this scene (the cube; the cube and the fingers
    /// touching it) as its own model, checked to match this one in
    /// everything the solve reads. The other trees' constraint-free
    /// acceleration and the island's constrained one are then the whole
    /// scene's solve (M is block diagonal over kinematic trees and every row
    /// is the island's), to the solver's tolerance, without factorizing the
    /// whole nv x nv Hessian. Call after [`Model::set_step_options`], which
    /// drops them.
    pub fn set_contact_islands(&mut self, islands: Vec<Model>) -> Result<(), MjError> {
        let count = i32::try_from(islands.len())
            .map_err(|_| MjError::Invalid("too many islands".into()))?;
        let mut ptrs: Vec<*mut ffi::mjModel> = islands.iter().map(|m| m.ptr.as_ptr()).collect();
        let mut err = vec![0 as std::os::raw::c_char; 512];
        let mut out: *mut ffi::ccmj_island_set = std::ptr::null_mut();
        // SAFETY: every model valid; the islands are ours alone (by value)
        // and only their meaninertia is written; err has the length we pass.
        let rc = unsafe {
            ffi::ccmj_island_set_make(
                self.as_ptr(),
                ptrs.as_mut_ptr(),
                count,
                &mut out,
                err.as_mut_ptr(),
                err.len() as i32,
            )
        };
        let set = match NonNull::new(out) {
            Some(set) if rc == 0 => set,
            _ => {
                // SAFETY: the shim NUL-terminates err.
                let msg = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) }.to_string_lossy();
                return Err(MjError::Invalid(format!("contact islands: {msg}")));
            }
        };
        let entry = Islands {
            models: islands,
            set,
        };
        match &mut self.step {
            StepPlan::Written {
                islands: slot,
                exact,
                ..
            } => {
                *slot = Some(entry);
                *exact = false;
            }
            StepPlan::MjStep => {
                self.step = StepPlan::Written {
                    fold: false,
                    free: None,
                    islands: Some(entry),
                    articulated: false,
                    exact: false,
                }
            }
        }
        Ok(())
    }

    /// How many contact islands a step may solve alone
    /// ([`Model::set_contact_islands`]; 0 without).
    pub fn contact_islands(&self) -> usize {
        match &self.step {
            StepPlan::Written {
                islands: Some(i), ..
            } => i.models.len(),
            _ => 0,
        }
    }

    pub(crate) fn raw(&self) -> &ffi::mjModel {
        // SAFETY: the pointer is valid for the lifetime of self.
        unsafe { self.ptr.as_ref() }
    }

    pub(crate) fn as_ptr(&self) -> *const ffi::mjModel {
        self.ptr.as_ptr()
    }

    /// Number of generalized coordinates.
    pub fn nq(&self) -> usize {
        self.raw().nq as usize
    }
    /// Number of degrees of freedom.
    pub fn nv(&self) -> usize {
        self.raw().nv as usize
    }
    /// Number of actuators (controls).
    pub fn nu(&self) -> usize {
        self.raw().nu as usize
    }
    /// Number of bodies, the world included.
    pub fn nbody(&self) -> usize {
        self.raw().nbody as usize
    }
    /// Number of joints.
    pub fn njnt(&self) -> usize {
        self.raw().njnt as usize
    }
    /// Number of geoms.
    pub fn ngeom(&self) -> usize {
        self.raw().ngeom as usize
    }
    /// Number of sites.
    pub fn nsite(&self) -> usize {
        self.raw().nsite as usize
    }
    /// Number of tendons.
    pub fn ntendon(&self) -> usize {
        self.raw().ntendon as usize
    }
    /// Number of mocap bodies.
    pub fn nmocap(&self) -> usize {
        self.raw().nmocap as usize
    }
    /// Number of actuator activations.
    pub fn na(&self) -> usize {
        self.raw().na as usize
    }
    /// Physics time step in seconds.
    pub fn timestep_s(&self) -> f64 {
        self.raw().opt.timestep
    }
    /// Gravity vector in m/s^2.
    pub fn gravity_m_s2(&self) -> [f64; 3] {
        self.raw().opt.gravity
    }
    /// The integrator the model steps with.
    pub fn integrator(&self) -> super::Integrator {
        match self.raw().opt.integrator {
            x if x == ffi::mjtIntegrator::mjINT_RK4 as i32 => super::Integrator::Rk4,
            x if x == ffi::mjtIntegrator::mjINT_IMPLICIT as i32 => super::Integrator::Implicit,
            _ => super::Integrator::Euler,
        }
    }

    /// Joint types (`mjtJoint` values), one per joint.
    pub fn jnt_type(&self) -> &[i32] {
        raw_slice(self.raw().jnt_type, self.njnt())
    }
    /// Whether a joint is a hinge.
    pub fn is_hinge(&self, joint: JointId) -> bool {
        self.jnt_type()[joint.0] == ffi::mjtJoint::mjJNT_HINGE as i32
    }
    /// First qpos index of a joint.
    pub fn jnt_qposadr(&self, joint: JointId) -> usize {
        raw_slice(self.raw().jnt_qposadr, self.njnt())[joint.0] as usize
    }
    /// First dof index of a joint.
    pub fn jnt_dofadr(&self, joint: JointId) -> usize {
        raw_slice(self.raw().jnt_dofadr, self.njnt())[joint.0] as usize
    }
    /// Joint spring stiffness (N m / rad for hinges).
    pub fn jnt_stiffness(&self, joint: JointId) -> f64 {
        raw_slice(self.raw().jnt_stiffness, self.njnt())[joint.0]
    }
    /// Damping of a dof (N m s / rad for hinges).
    pub fn dof_damping(&self, dof: usize) -> f64 {
        raw_slice(self.raw().dof_damping, self.nv())[dof]
    }
    /// Body masses in kg.
    pub fn body_mass(&self) -> &[f64] {
        raw_slice(self.raw().body_mass, self.nbody())
    }
    /// A body's mean inverse inertia at the reference pose (translation,
    /// 1/kg; rotation, 1/(kg m^2)): what MuJoCo 2.2 scales every contact's
    /// softness by (the regularizer of a contact is `(1-d)/d` times the sum
    /// of its two bodies' translational values), so a contact on a lighter
    /// body is softer in N/m at the same `solref`/`solimp`.
    pub fn body_invweight0(&self, body: BodyId) -> [f64; 2] {
        let all = raw_slice(self.raw().body_invweight0, 2 * self.nbody());
        [all[2 * body.0], all[2 * body.0 + 1]]
    }
    /// The predefined contact pairs (`<contact><pair>`): each pair's two
    /// geoms and its sliding friction (what the contact uses, whatever the
    /// geoms' own friction).
    pub fn contact_pairs(&self) -> Vec<([GeomId; 2], f64)> {
        let n = usize::try_from(self.raw().npair).unwrap_or(0);
        let g1 = raw_slice(self.raw().pair_geom1, n);
        let g2 = raw_slice(self.raw().pair_geom2, n);
        let friction = raw_slice(self.raw().pair_friction, 5 * n);
        (0..n)
            .map(|i| {
                (
                    [GeomId(g1[i] as usize), GeomId(g2[i] as usize)],
                    friction[5 * i],
                )
            })
            .collect()
    }
    /// Control range of an actuator, if limited.
    pub fn actuator_ctrlrange(&self, act: ActuatorId) -> Option<(f64, f64)> {
        let limited = raw_slice(self.raw().actuator_ctrllimited, self.nu())[act.0] != 0;
        let range = raw_slice(self.raw().actuator_ctrlrange, 2 * self.nu());
        limited.then(|| (range[2 * act.0], range[2 * act.0 + 1]))
    }
    /// Index of a mocap body among mocap bodies, if it is one.
    pub fn body_mocapid(&self, body: BodyId) -> Option<usize> {
        let id = raw_slice(self.raw().body_mocapid, self.nbody())[body.0];
        (id >= 0).then_some(id as usize)
    }

    fn name2id(&self, obj: ffi::mjtObj, kind: &'static str, name: &str) -> Result<usize, MjError> {
        let not_found = || MjError::NotFound {
            kind,
            name: name.to_string(),
        };
        let cname = CString::new(name).map_err(|_| not_found())?;
        // SAFETY: valid model pointer and NUL-terminated name; a pure lookup.
        let id = unsafe { ffi::mj_name2id(self.as_ptr(), obj as i32, cname.as_ptr()) };
        if id < 0 {
            Err(not_found())
        } else {
            Ok(id as usize)
        }
    }

    /// Looks up a body by name.
    pub fn body(&self, name: &str) -> Result<BodyId, MjError> {
        self.name2id(ffi::mjtObj::mjOBJ_BODY, "body", name)
            .map(BodyId)
    }
    /// Looks up a site by name.
    pub fn site(&self, name: &str) -> Result<SiteId, MjError> {
        self.name2id(ffi::mjtObj::mjOBJ_SITE, "site", name)
            .map(SiteId)
    }
    /// Looks up a joint by name.
    pub fn joint(&self, name: &str) -> Result<JointId, MjError> {
        self.name2id(ffi::mjtObj::mjOBJ_JOINT, "joint", name)
            .map(JointId)
    }
    /// Looks up an actuator by name.
    pub fn actuator(&self, name: &str) -> Result<ActuatorId, MjError> {
        self.name2id(ffi::mjtObj::mjOBJ_ACTUATOR, "actuator", name)
            .map(ActuatorId)
    }
    /// Looks up a tendon by name.
    pub fn tendon(&self, name: &str) -> Result<TendonId, MjError> {
        self.name2id(ffi::mjtObj::mjOBJ_TENDON, "tendon", name)
            .map(TendonId)
    }
    /// Looks up a geom by name.
    pub fn geom(&self, name: &str) -> Result<GeomId, MjError> {
        self.name2id(ffi::mjtObj::mjOBJ_GEOM, "geom", name)
            .map(GeomId)
    }
    /// The body a geom belongs to.
    pub fn geom_body(&self, geom: GeomId) -> BodyId {
        BodyId(raw_slice(self.raw().geom_bodyid, self.ngeom())[geom.0] as usize)
    }
    /// A geom's size parameters as MuJoCo stores them, m (a cylinder's:
    /// radius, half-length, unused).
    pub fn geom_size(&self, geom: GeomId) -> [f64; 3] {
        let all = raw_slice(self.raw().geom_size, 3 * self.ngeom());
        [all[3 * geom.0], all[3 * geom.0 + 1], all[3 * geom.0 + 2]]
    }
    /// A geom's friction coefficients (sliding, torsional, rolling).
    pub fn geom_friction(&self, geom: GeomId) -> [f64; 3] {
        let all = raw_slice(self.raw().geom_friction, 3 * self.ngeom());
        [all[3 * geom.0], all[3 * geom.0 + 1], all[3 * geom.0 + 2]]
    }
    /// All hinge joints, in model order.
    pub fn hinge_joints(&self) -> Vec<JointId> {
        (0..self.njnt())
            .map(JointId)
            .filter(|&j| self.is_hinge(j))
            .collect()
    }
}
