//! Simulation state over a shared [`Model`].

use super::ffi;
use super::mj_error::MjError;
use super::model::{raw_slice, BodyId, GeomId, Model, SiteId, StepPlan};
use std::ptr::NonNull;
use std::sync::Arc;

/// Instability counters MuJoCo 2.2 keeps in `mjData.warning`. When one of the
/// `bad_*` counters rises, MuJoCo has already reset the data by itself.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Warnings {
    /// NaN, Inf or huge values in qpos.
    pub bad_qpos: i32,
    /// NaN, Inf or huge values in qvel.
    pub bad_qvel: i32,
    /// NaN, Inf or huge values in qacc.
    pub bad_qacc: i32,
    /// Bad values in ctrl.
    pub bad_ctrl: i32,
    /// Contact list overflow.
    pub contact_full: i32,
    /// Constraint list overflow.
    pub constraint_full: i32,
}

impl Warnings {
    /// Whether any counter signals a diverged (and silently reset) simulation.
    pub fn diverged(&self) -> bool {
        self.bad_qpos + self.bad_qvel + self.bad_qacc + self.bad_ctrl > 0
    }
}

/// MuJoCo 2.2's timed sections (`mjtTimer`), in its order: the step, its
/// `mj_forward` and `mj_inverse`, the forward pass's stages, and
/// `mj_fwdPosition`'s parts. A step's time outside `forward` is the
/// integrator's.
pub const TIMER_NAMES: [&str; 13] = [
    "step",
    "forward",
    "inverse",
    "position",
    "velocity",
    "actuation",
    "acceleration",
    "constraint solve",
    "kinematics",
    "inertia",
    "collision",
    "make constraints",
    "project constraints",
];

/// One MuJoCo timer: time spent in its section and how often it ran.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TimerStat {
    /// Total time, microseconds.
    pub duration_us: f64,
    /// Times the section ran.
    pub calls: u64,
}

/// One active contact of the last forward pass, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The two geoms in contact (MuJoCo's order: the normal points from the
    /// first to the second).
    pub geoms: [GeomId; 2],
    /// Signed distance between the surfaces, m (negative: penetration).
    pub dist_m: f64,
    /// Contact point (midway between the surfaces), m.
    pub pos_m: [f64; 3],
    /// Unit contact normal, from the first geom to the second.
    pub normal: [f64; 3],
    /// The force between the geoms in the contact frame (`mj_contactForce`),
    /// N: the normal component (>= 0, pushing them apart) and the two
    /// tangential (friction) components; torsional and rolling parts left out.
    pub force_frame_n: [f64; 3],
}

/// The mutable state of one simulation. Owns its `mjData` and keeps its
/// model alive through an `Arc`.
///
/// `Send` (it can move to a worker thread) but not `Sync`: stepping mutates
/// it, and the Rust borrow rules already forbid sharing it while doing so.
pub struct Data {
    ptr: NonNull<ffi::mjData>,
    model: Arc<Model>,
    /// Scratch states of the model's contact islands, one per island (no
    /// state of their own: every step that uses one fills it from `ptr`),
    /// null until a step first needs it, then made by the shim.
    islands: Vec<*mut ffi::mjData>,
}

// SAFETY: an mjData is plain memory owned by this value; MuJoCo keeps no
// thread affinity. The shim's error state is thread-local, so stepping on any
// thread is fine as long as one thread at a time does (guaranteed by &mut).
unsafe impl Send for Data {}

impl Drop for Data {
    fn drop(&mut self) {
        for island in self.islands.iter().filter(|d| !d.is_null()) {
            // SAFETY: ours, made by the shim's mj_makeData, freed once.
            unsafe { ffi::mj_deleteData(*island) }
        }
        // SAFETY: we own the pointer, created by mj_makeData, freed once.
        unsafe { ffi::mj_deleteData(self.ptr.as_ptr()) }
    }
}

impl std::fmt::Debug for Data {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Data")
            .field("time", &self.time_s())
            .finish()
    }
}

fn runtime_error(call: &'static str) -> MjError {
    MjError::Runtime {
        call,
        message: super::last_error_message(),
    }
}

impl Data {
    /// Allocates a fresh state for `model`, at the model's reference pose.
    pub fn new(model: Arc<Model>) -> Result<Data, MjError> {
        super::init();
        let mut out: *mut ffi::mjData = std::ptr::null_mut();
        // SAFETY: valid model pointer; out is written by the shim.
        let rc = unsafe { ffi::ccmj_make_data(model.as_ptr(), &mut out) };
        if rc != 0 {
            return Err(runtime_error("mj_makeData"));
        }
        let ptr = NonNull::new(out).ok_or_else(|| MjError::Runtime {
            call: "mj_makeData",
            message: "allocation failed".into(),
        })?;
        let islands = vec![std::ptr::null_mut(); model.contact_islands()];
        let data = Data {
            ptr,
            model,
            islands,
        };
        Ok(data)
    }

    /// The model this data simulates.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    fn raw(&self) -> &ffi::mjData {
        // SAFETY: valid for the lifetime of self.
        unsafe { self.ptr.as_ref() }
    }

    fn raw_mut(&mut self) -> &mut ffi::mjData {
        // SAFETY: valid, and &mut self guarantees exclusive access.
        unsafe { self.ptr.as_mut() }
    }

    /// Runs a guarded shim call; on a MuJoCo error the data is reset, since
    /// its contents are then undefined.
    fn guarded(
        &mut self,
        call: &'static str,
        f: impl FnOnce(*const ffi::mjModel, *mut ffi::mjData) -> i32,
    ) -> Result<(), MjError> {
        let m = self.model.as_ptr();
        let d = self.ptr.as_ptr();
        if f(m, d) == 0 {
            return Ok(());
        }
        let err = runtime_error(call);
        // SAFETY: valid pointers; reset restores a consistent state. Its own
        // failure (it allocates nothing) would leave the error we report.
        unsafe { ffi::ccmj_reset_data(m, d) };
        Err(err)
    }

    /// Advances the simulation by one time step.
    ///
    /// On a scene where [`Model::folded_euler`] holds this is the folded
    /// Euler step: one mass-matrix factorization instead of two, and none
    /// where no constraint row needs the scene's M (the articulated-body
    /// solve, [`super::StepOptions::factorized_mass`]); on a scene without
    /// constraints the same state as `mj_step` (tested to round-off);
    /// afterwards `qacc` is Euler's implicit acceleration (`qM` is stale
    /// after a step solved without it). With
    /// [`super::StepOptions::resting`] the constraint solver changes while
    /// only the resting contacts are active.
    pub fn step(&mut self) -> Result<(), MjError> {
        self.step_n(1)
    }

    /// Advances the simulation by `n` time steps in one guarded call (as
    /// [`Data::step`]).
    pub fn step_n(&mut self, n: usize) -> Result<(), MjError> {
        let n = i32::try_from(n).map_err(|_| MjError::Invalid("too many steps".into()))?;
        match self.model.step_plan() {
            StepPlan::MjStep => self.mj_step_n(n as usize),
            StepPlan::Written {
                fold,
                free,
                islands,
                articulated,
                ..
            } => {
                let (twin, resting, count) = match free {
                    Some((twin, geom, count)) => (
                        twin.as_ptr() as *const ffi::mjModel,
                        geom.0 as i32,
                        *count as i32,
                    ),
                    None => (std::ptr::null(), -1, 0),
                };
                let (set, scratch) = match islands {
                    Some(i) if self.islands.len() == i.models.len() => {
                        (i.set.as_ptr() as *const _, self.islands.as_mut_ptr())
                    }
                    _ => (std::ptr::null(), std::ptr::null_mut()),
                };
                let fold = i32::from(*fold);
                let articulated = i32::from(*articulated);
                // SAFETY: valid model, twin (same sizes: a copy), island set
                // (its models checked against this one; one scratch slot
                // per island, ours alone) and data pointers, exclusive
                // access to data;
                // the shim checked the model is eligible when the plan was
                // set.
                self.guarded("mj_step", |m, d| unsafe {
                    ffi::ccmj_euler_step_n(
                        m,
                        twin,
                        resting,
                        count,
                        set,
                        scratch,
                        fold,
                        articulated,
                        d,
                        n,
                    )
                })
            }
        }
    }

    /// Exactly MuJoCo's `mj_step`, `n` times (the reference the folded step
    /// is tested against).
    pub fn mj_step_n(&mut self, n: usize) -> Result<(), MjError> {
        let n = i32::try_from(n).map_err(|_| MjError::Invalid("too many steps".into()))?;
        // SAFETY: valid model and data pointers, exclusive access to data.
        self.guarded("mj_step", |m, d| unsafe { ffi::ccmj_step_n(m, d, n) })
    }

    /// Recomputes all derived quantities (positions, contacts, forces).
    pub fn forward(&mut self) -> Result<(), MjError> {
        // SAFETY: as in `step`.
        self.guarded("mj_forward", |m, d| unsafe { ffi::ccmj_forward(m, d) })
    }

    /// `mj_forward` for a reader (recording, tests): the derived quantities
    /// of the current state, leaving the next step's solver warm start as
    /// the last step left it. `mj_forward` saves its own solution there, and
    /// a step that then starts from it differs from one that did not read:
    /// after a resting PGS solve by 1e-4 in pushing's observations.
    pub fn forward_for_reading(&mut self) -> Result<(), MjError> {
        let warmstart = self.qacc_warmstart().to_vec();
        let result = self.forward();
        self.qacc_warmstart_mut().copy_from_slice(&warmstart);
        result
    }

    /// Resets to the model's reference pose, zero velocity and time 0.
    pub fn reset(&mut self) -> Result<(), MjError> {
        // SAFETY: as in `step`.
        self.guarded("mj_resetData", |m, d| unsafe { ffi::ccmj_reset_data(m, d) })
    }

    /// Simulation time in seconds.
    pub fn time_s(&self) -> f64 {
        self.raw().time
    }
    /// Sets the simulation time in seconds.
    pub fn set_time_s(&mut self, t: f64) {
        self.raw_mut().time = t;
    }

    /// Generalized positions.
    pub fn qpos(&self) -> &[f64] {
        raw_slice(self.raw().qpos, self.model.nq())
    }
    /// Generalized positions, writable.
    pub fn qpos_mut(&mut self) -> &mut [f64] {
        let n = self.model.nq();
        raw_slice_mut(self.raw_mut().qpos, n)
    }
    /// Generalized velocities.
    pub fn qvel(&self) -> &[f64] {
        raw_slice(self.raw().qvel, self.model.nv())
    }
    /// Generalized velocities, writable.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        let n = self.model.nv();
        raw_slice_mut(self.raw_mut().qvel, n)
    }
    /// Generalized accelerations of the last step.
    pub fn qacc(&self) -> &[f64] {
        raw_slice(self.raw().qacc, self.model.nv())
    }
    /// Solver warm start (accelerations of the previous step).
    pub fn qacc_warmstart(&self) -> &[f64] {
        raw_slice(self.raw().qacc_warmstart, self.model.nv())
    }
    /// Solver warm start, writable.
    pub fn qacc_warmstart_mut(&mut self) -> &mut [f64] {
        let n = self.model.nv();
        raw_slice_mut(self.raw_mut().qacc_warmstart, n)
    }
    /// Actuator activations (empty for plain motors).
    pub fn act(&self) -> &[f64] {
        raw_slice(self.raw().act, self.model.na())
    }
    /// Actuator activations, writable.
    pub fn act_mut(&mut self) -> &mut [f64] {
        let n = self.model.na();
        raw_slice_mut(self.raw_mut().act, n)
    }
    /// Controls.
    pub fn ctrl(&self) -> &[f64] {
        raw_slice(self.raw().ctrl, self.model.nu())
    }
    /// Controls, writable. Values outside a limited actuator's range are
    /// clamped by MuJoCo.
    pub fn ctrl_mut(&mut self) -> &mut [f64] {
        let n = self.model.nu();
        raw_slice_mut(self.raw_mut().ctrl, n)
    }
    /// Positions of mocap bodies, 3 per body.
    pub fn mocap_pos(&self) -> &[f64] {
        raw_slice(self.raw().mocap_pos, 3 * self.model.nmocap())
    }
    /// Positions of mocap bodies, writable.
    pub fn mocap_pos_mut(&mut self) -> &mut [f64] {
        let n = 3 * self.model.nmocap();
        raw_slice_mut(self.raw_mut().mocap_pos, n)
    }
    /// Orientations of mocap bodies (w, x, y, z), 4 per body.
    pub fn mocap_quat(&self) -> &[f64] {
        raw_slice(self.raw().mocap_quat, 4 * self.model.nmocap())
    }
    /// Orientations of mocap bodies, writable.
    pub fn mocap_quat_mut(&mut self) -> &mut [f64] {
        let n = 4 * self.model.nmocap();
        raw_slice_mut(self.raw_mut().mocap_quat, n)
    }

    /// World position of a body's frame (after `forward` or `step`).
    pub fn body_xpos(&self, body: BodyId) -> [f64; 3] {
        let all = raw_slice(self.raw().xpos, 3 * self.model.nbody());
        [all[3 * body.0], all[3 * body.0 + 1], all[3 * body.0 + 2]]
    }
    /// World orientation of a body's frame as a quaternion (w, x, y, z).
    pub fn body_xquat(&self, body: BodyId) -> [f64; 4] {
        let all = raw_slice(self.raw().xquat, 4 * self.model.nbody());
        let i = 4 * body.0;
        [all[i], all[i + 1], all[i + 2], all[i + 3]]
    }
    /// World position of a geom's centre (after `forward` or `step`).
    pub fn geom_xpos(&self, geom: GeomId) -> [f64; 3] {
        let all = raw_slice(self.raw().geom_xpos, 3 * self.model.ngeom());
        [all[3 * geom.0], all[3 * geom.0 + 1], all[3 * geom.0 + 2]]
    }
    /// World direction of a geom's local z axis (a cylinder's axis), after
    /// `forward` or `step`.
    pub fn geom_z_axis(&self, geom: GeomId) -> [f64; 3] {
        // xmat is the row-major rotation from local to world: local z is
        // its third column.
        let all = raw_slice(self.raw().geom_xmat, 9 * self.model.ngeom());
        let m = &all[9 * geom.0..9 * geom.0 + 9];
        [m[2], m[5], m[8]]
    }
    /// World orientation of a geom as its row-major rotation matrix (local
    /// to world), after `forward` or `step`: MuJoCo keeps no geom
    /// quaternion.
    pub fn geom_xmat(&self, geom: GeomId) -> [f64; 9] {
        let all = raw_slice(self.raw().geom_xmat, 9 * self.model.ngeom());
        std::array::from_fn(|k| all[9 * geom.0 + k])
    }
    /// World position of a site.
    pub fn site_xpos(&self, site: SiteId) -> [f64; 3] {
        let all = raw_slice(self.raw().site_xpos, 3 * self.model.nsite());
        [all[3 * site.0], all[3 * site.0 + 1], all[3 * site.0 + 2]]
    }
    /// Number of active contacts.
    pub fn ncon(&self) -> usize {
        self.raw().ncon as usize
    }

    /// The geom pairs of the active contacts, without their forces (what a
    /// per-step count needs, at no solve's cost).
    pub fn contact_geoms(&self) -> impl Iterator<Item = [GeomId; 2]> + '_ {
        raw_slice(self.raw().contact, self.ncon())
            .iter()
            .map(|c| [GeomId(c.geom1 as usize), GeomId(c.geom2 as usize)])
    }

    /// The active contacts of the last forward pass (`step` or `forward`),
    /// with their constraint forces (zero after a step solved on a contact
    /// island, whose rows live in the island's state: `forward` gives them).
    pub fn contacts(&self) -> Vec<Contact> {
        let raw = self.raw();
        let list = raw_slice(raw.contact, self.ncon());
        list.iter()
            .enumerate()
            .map(|(i, c)| {
                let mut f = [0.0f64; 6];
                // SAFETY: valid model and data; `i` < ncon; `f` holds the six
                // numbers mj_contactForce writes. It reads efc_force only.
                unsafe {
                    ffi::mj_contactForce(
                        self.model.as_ptr(),
                        self.ptr.as_ptr(),
                        i as i32,
                        f.as_mut_ptr(),
                    )
                };
                Contact {
                    geoms: [GeomId(c.geom1 as usize), GeomId(c.geom2 as usize)],
                    dist_m: c.dist,
                    pos_m: c.pos,
                    normal: [c.frame[0], c.frame[1], c.frame[2]],
                    force_frame_n: [f[0], f[1], f[2]],
                }
            })
            .collect()
    }

    /// Constraint rows of the last forward pass (contacts' friction
    /// pyramids, limits, ...): the size of the problem the solver solved.
    pub fn nefc(&self) -> usize {
        self.raw().nefc as usize
    }

    /// Iterations the constraint solver took in the last step.
    pub fn solver_iterations(&self) -> usize {
        self.raw().solver_iter as usize
    }

    /// What MuJoCo's own timers recorded since the last
    /// [`Data::clear_timers`] (only while [`super::set_timers`] is on), in
    /// the order of [`TIMER_NAMES`].
    pub fn timers(&self) -> [TimerStat; TIMER_NAMES.len()] {
        let t = &self.raw().timer;
        std::array::from_fn(|i| TimerStat {
            duration_us: t[i].duration,
            calls: t[i].number as u64,
        })
    }

    /// Zeroes MuJoCo's timers.
    pub fn clear_timers(&mut self) {
        for t in self.raw_mut().timer.iter_mut() {
            t.duration = 0.0;
            t.number = 0;
        }
    }

    /// MuJoCo's instability and overflow counters.
    pub fn warnings(&self) -> Warnings {
        let w = &self.raw().warning;
        let n = |k: ffi::mjtWarning| w[k as usize].number;
        Warnings {
            bad_qpos: n(ffi::mjtWarning::mjWARN_BADQPOS),
            bad_qvel: n(ffi::mjtWarning::mjWARN_BADQVEL),
            bad_qacc: n(ffi::mjtWarning::mjWARN_BADQACC),
            bad_ctrl: n(ffi::mjtWarning::mjWARN_BADCTRL),
            contact_full: n(ffi::mjtWarning::mjWARN_CONTACTFULL),
            constraint_full: n(ffi::mjtWarning::mjWARN_CNSTRFULL),
        }
    }

    /// Zeroes MuJoCo's warning counters.
    pub fn clear_warnings(&mut self) {
        for w in self.raw_mut().warning.iter_mut() {
            w.number = 0;
            w.lastinfo = 0;
        }
    }

    /// Warnings raised through MuJoCo's warning callback on this thread since
    /// the last call (count, last message). Without our handler MuJoCo would
    /// write them to `MUJOCO_LOG.TXT`.
    pub fn take_thread_warnings() -> (i32, String) {
        super::init();
        let mut buf = vec![0 as std::os::raw::c_char; 1024];
        // SAFETY: buf has the length we pass; the shim NUL-terminates.
        let n = unsafe { ffi::ccmj_take_warnings(buf.as_mut_ptr(), buf.len() as i32) };
        // SAFETY: NUL-terminated by the shim.
        let msg = unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }
            .to_string_lossy()
            .into_owned();
        (n, msg)
    }
}

fn raw_slice_mut<'a, T>(ptr: *mut T, len: usize) -> &'a mut [T] {
    if ptr.is_null() || len == 0 {
        &mut []
    } else {
        // SAFETY: MuJoCo allocates exactly `len` entries; callers hold &mut
        // of the owning Data, so the slice is exclusive.
        unsafe { std::slice::from_raw_parts_mut(ptr, len) }
    }
}
