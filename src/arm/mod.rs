//! The soft arm: its physical spec, the discretization at N segments per
//! actuator, the plane it bends in, the chain's MJCF and the planar
//! backbone kinematics.

mod backbone;
pub mod chain;
mod plane;
mod skin;
mod spec;

pub use backbone::{uniform_fractions, Backbone};
pub use plane::PlaneFrame;
pub use skin::{body_at_arc, pair_friction, ContactSkin};
pub use spec::{
    ArmError, ArmSpec, Axis, Discretization, HingeLayout, SideAxis, TipSpec, MAX_SEGMENTS,
};
