//! The soft arm: its physical spec (one bending axis per actuator, or two
//! for a finger), the discretization at N segments per actuator, the frame
//! it rests in, the chain's MJCF, the backbone kinematics (planar, and in 3D
//! for two axes) and the continuous arm's closed-form bend.

pub mod arc;
mod backbone;
mod backbone3;
pub mod chain;
mod plane;
mod skin;
mod spec;

pub use backbone::{uniform_fractions, Backbone};
pub use backbone3::Backbone3;
pub use plane::PlaneFrame;
pub use skin::{body_at_arc, pair_friction, ContactSkin};
pub use spec::{
    ArmError, ArmSpec, Axis, Discretization, HingeLayout, SideAxis, TipSpec, MAX_SEGMENTS,
};
