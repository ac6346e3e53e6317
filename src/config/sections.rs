//! The `physics:` and `env:` sections of a run configuration.

use crate::arm::{Jacobian, Solver};
use crate::mujoco::Integrator;
use serde::{Deserialize, Serialize};

/// The word `auto` in a config file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AutoWord {
    /// Let the framework choose (per N).
    Auto,
}

/// A setting that is either `auto` (chosen per N from the measured table in
/// [`crate::physics_table::default_physics`]) or a fixed value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Auto<T> {
    /// `auto`.
    Auto(AutoWord),
    /// A fixed value.
    Fixed(T),
}

impl<T: Copy> Auto<T> {
    /// The fixed value, or `default` for `auto`.
    pub fn or(self, default: T) -> T {
        match self {
            Auto::Auto(_) => default,
            Auto::Fixed(v) => v,
        }
    }
}

/// Physics stepping of every scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Physics time step, s (must divide `env.action_time_s`), or `auto`: the
    /// largest faithful step measured for the task at each N.
    pub physics_dt_s: Auto<f64>,
    /// Integrator (euler, implicit, rk4) or `auto` (the measured choice).
    pub integrator: Auto<Integrator>,
    /// Constraint solver iterations per step.
    pub solver_iterations: usize,
    /// Constraint solver tolerance.
    pub solver_tolerance: f64,
    /// Constraint solver: newton (default: converged in a few iterations, so
    /// 1.6-2.2x PGS's speed while a pushing policy holds the arm on the
    /// block), pgs (the same path at 100 iterations, cheaper only when the
    /// arm touches nothing) or cg.
    pub solver: Solver,
    /// Constraint Jacobian storage: dense, sparse or auto (MuJoCo's default).
    pub jacobian: Jacobian,
    /// Spring-midpoint correction c of Euler's step, 0..=1: hinge damping is
    /// written as damping + c x dt x stiffness, so the explicit spring acts
    /// at (1-c) q_k + c q_k+1 (see [`PhysicsOptions::spring_midpoint`]). The
    /// `auto` physics table is measured with the default 0.3.
    pub spring_midpoint: f64,
}

/// How the environment turns actions into torques and episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvConfig {
    /// Time each action is held, s (SoMoGym: 0.01).
    pub action_time_s: f64,
    /// Action steps per episode (SoMoGym: 100).
    pub episode_steps: usize,
    /// Torque ramp: the applied torque moves toward the command by at most
    /// this fraction of the max torque per second (SoMoGym: 0.4 reaching,
    /// 0.8 pushing).
    pub torque_rate_per_s: f64,
    /// Zero-action settling before the first episode, s (SoMoGym: 0.5). Done
    /// once per model; every reset restores the settled state.
    pub settle_time_s: f64,
    /// Gravity as a fraction of 9.81 m/s^2 (SoMoGym reaching: 0.25).
    pub gravity_factor: f64,
    /// Pushing only: half-width of the uniform noise added to each plane
    /// coordinate of the block's start, m (0 = SoMoGym's fixed start).
    pub block_start_noise_m: f64,
}
