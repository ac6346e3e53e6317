//! The names of MuJoCo 2.2's `<option>` choices the crate uses, with their
//! MJCF spellings: integrator, constraint solver, Jacobian storage.

use super::ffi;
use crate::value_error::UnknownName;
use serde::{Deserialize, Serialize};

/// Physics integrators MuJoCo 2.2 offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Semi-implicit Euler; joint damping is integrated implicitly.
    Euler,
    /// Fourth-order Runge-Kutta.
    Rk4,
    /// Implicit in velocity (damping and actuation derivatives).
    Implicit,
}

impl Integrator {
    /// The MJCF attribute value.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Integrator::Euler => "Euler",
            Integrator::Rk4 => "RK4",
            Integrator::Implicit => "implicit",
        }
    }

    /// The name in config files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
            Integrator::Rk4 => "rk4",
            Integrator::Implicit => "implicit",
        }
    }

    /// One line about the integrator (`--help` lists it beside the name).
    pub fn about(self) -> &'static str {
        match self {
            Integrator::Euler => "Semi-implicit Euler; joint damping is integrated implicitly",
            Integrator::Rk4 => "Fourth-order Runge-Kutta",
            Integrator::Implicit => "Implicit in velocity (damping and actuation derivatives)",
        }
    }

    /// All integrators.
    pub const ALL: [Integrator; 3] = [Integrator::Euler, Integrator::Rk4, Integrator::Implicit];
}

impl std::str::FromStr for Integrator {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::value_error::by_name("integrator", s, &Integrator::ALL, Integrator::name)
    }
}

/// Constraint solvers MuJoCo 2.2 offers (`<option solver>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Projected Gauss-Seidel on the dual: cheapest with few constraints
    /// (pushing: the block's 4 floor contacts and the arm's touches).
    Pgs,
    /// Conjugate gradient on the primal.
    Cg,
    /// Newton on the primal (MuJoCo's default): factorizes an nv x nv
    /// Hessian, a third O(nv^3) factorization per step on the arm's chain.
    Newton,
}

impl Solver {
    /// MuJoCo's `mjtSolver` value.
    pub(super) fn mj_value(self) -> i32 {
        match self {
            Solver::Pgs => ffi::mjtSolver::mjSOL_PGS as i32,
            Solver::Cg => ffi::mjtSolver::mjSOL_CG as i32,
            Solver::Newton => ffi::mjtSolver::mjSOL_NEWTON as i32,
        }
    }

    /// The MJCF attribute value.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Solver::Pgs => "PGS",
            Solver::Cg => "CG",
            Solver::Newton => "Newton",
        }
    }
}

/// How MuJoCo stores constraint Jacobians (`<option jacobian>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Jacobian {
    /// Dense rows.
    Dense,
    /// Sparse rows.
    Sparse,
    /// Dense below 60 dofs, sparse above (MuJoCo's default).
    Auto,
}

impl Jacobian {
    /// The MJCF attribute value.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Jacobian::Dense => "dense",
            Jacobian::Sparse => "sparse",
            Jacobian::Auto => "auto",
        }
    }
}
