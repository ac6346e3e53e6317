//! The soft arm: its physical spec, the discretization at N segments per
//! actuator, the MJCF writer and the planar backbone kinematics.

mod backbone;
mod mjcf;
mod spec;
mod xml;

pub use backbone::{uniform_fractions, Backbone};
pub use mjcf::{write_scene, BlockSpec, Jacobian, PhysicsOptions, PlaneFrame, SceneSpec, Solver};
pub use spec::{ArmError, ArmSpec, Discretization, MAX_SEGMENTS};
pub use xml::num as xml_num;
