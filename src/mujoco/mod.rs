//! Safe owning wrappers over MuJoCo 2.2 (Debian's `libmujoco-dev`).
//!
//! This module is the only place with `unsafe` in the crate. Every MuJoCo call
//! that can raise `mju_error` goes through the C shim (`shim.c`), which runs it
//! under `setjmp` with a handler that jumps back, so errors come back as
//! [`MjError`] instead of blocking on stdin (2.2's default) or returning into
//! corrupted state. Warnings are captured by a handler too, so no
//! `MUJOCO_LOG.TXT` is ever written.

mod data;
mod ffi;
mod mj_error;
mod model;
mod options;

pub use data::{Contact, Data, TimerStat, Warnings, TIMER_NAMES};
pub use mj_error::MjError;
pub use model::{ActuatorId, BodyId, GeomId, JointId, Model, SiteId, StepOptions, TendonId};
pub use options::{Integrator, Jacobian, Solver};

use std::sync::Once;

static INIT: Once = Once::new();

/// Installs the error and warning handlers (once per process).
pub(crate) fn init() {
    INIT.call_once(|| {
        // SAFETY: sets two global function pointers to C functions of the shim
        // that never unwind; done once, before any other MuJoCo call of ours.
        unsafe { ffi::ccmj_init() }
    });
}

/// Turns MuJoCo's own timers on or off, for every thread and every `Data`
/// (a global callback of the library). Each timed section then reads a
/// clock, which a profile wants and training does not: off by default.
pub fn set_timers(on: bool) {
    init();
    // SAFETY: sets MuJoCo's global time callback to a C function of the shim
    // that never unwinds (or clears it).
    unsafe { ffi::ccmj_set_timers(i32::from(on)) }
}

/// The version of the linked MuJoCo library, e.g. 222 for 2.2.2.
pub fn library_version() -> i32 {
    init();
    // SAFETY: a pure query without arguments.
    unsafe { ffi::mj_version() }
}

/// The version of the headers the bindings were generated from.
pub const HEADER_VERSION: u32 = ffi::mjVERSION_HEADER;

fn last_error_message() -> String {
    // SAFETY: the shim returns a pointer to a NUL-terminated thread-local buffer.
    let ptr = unsafe { ffi::ccmj_last_error() };
    if ptr.is_null() {
        return String::new();
    }
    // SAFETY: non-null, NUL-terminated, lives as long as the thread.
    unsafe { std::ffi::CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}
