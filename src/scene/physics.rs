//! The physics options a scene is written with: MuJoCo's `<option>` and the
//! one step-size correction written into the hinges' damping.

use crate::arm::{Axis, Discretization};
use crate::config::Config;
use crate::mujoco::{Integrator, Jacobian, Solver};

/// Solver and integration settings written into `<option>` (and the one
/// step-size correction written into the hinges' damping).
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsOptions {
    /// Physics time step, s.
    pub timestep_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Disable collision detection altogether (for scenes without contacts).
    pub disable_contacts: bool,
    /// Constraint solver iterations (MuJoCo's default 100).
    pub solver_iterations: usize,
    /// Constraint solver tolerance (MuJoCo's default 1e-8).
    pub solver_tolerance: f64,
    /// Constraint solver (MuJoCo's default Newton).
    pub solver: Solver,
    /// Constraint Jacobian storage (MuJoCo's default auto).
    pub jacobian: Jacobian,
    /// Spring-midpoint correction `c` (0 = none): every hinge's damping is
    /// raised by `c x timestep x stiffness`. MuJoCo's Euler integrates joint
    /// damping implicitly but the spring explicitly; the extra damping makes
    /// it see the spring force at `q + c dt qvel'`, i.e. at `(1-c) q_k + c
    /// q_k+1`. c = 1/2 is the trapezoidal rule, second order for the arm's
    /// overdamped relaxation (every mode's slow eigenvalue is -1/damping
    /// time), but it slows the lightly damped first bending mode (4% low in
    /// frequency at 5 ms); c = 0 leaves that mode 6% underdamped. The default
    /// 0.3 balances the two (measured: the smallest worst-seed error of both
    /// tasks at 5 ms). The correction vanishes as dt -> 0: the reference
    /// (0.1 ms, c = 0) is the same physics.
    pub spring_midpoint: f64,
}

impl Default for PhysicsOptions {
    fn default() -> Self {
        PhysicsOptions {
            timestep_s: 0.001,
            integrator: Integrator::Euler,
            disable_contacts: false,
            solver_iterations: 100,
            solver_tolerance: 1e-8,
            solver: Solver::Newton,
            jacobian: Jacobian::Auto,
            spring_midpoint: 0.0,
        }
    }
}

impl PhysicsOptions {
    /// The options `config` resolves to at `segments` (step and integrator
    /// from [`Config::physics_for`]; contacts on, the task may turn them off).
    pub fn of(config: &Config, segments: usize) -> PhysicsOptions {
        let resolved = config.physics_for(segments);
        let p = &config.physics;
        PhysicsOptions {
            timestep_s: resolved.physics_dt_s,
            integrator: resolved.integrator,
            disable_contacts: false,
            solver_iterations: p.solver_iterations,
            solver_tolerance: p.solver_tolerance,
            solver: p.solver,
            jacobian: p.jacobian,
            spring_midpoint: p.spring_midpoint,
        }
    }

    /// The hinge damping the scene writes: the physical damping plus the
    /// spring-midpoint correction.
    pub fn hinge_damping(&self, disc: &Discretization) -> f64 {
        self.hinge_damping_about(disc, Axis::Bend)
    }

    /// The hinge damping the scene writes for the hinges about `axis`.
    pub fn hinge_damping_about(&self, disc: &Discretization, axis: Axis) -> f64 {
        let (stiffness, damping) = disc.hinge_constants(axis);
        damping + self.spring_midpoint * self.timestep_s * stiffness
    }
}
