//! The `physics:`, `env:` and `train:` sections of a run configuration.

use crate::mujoco::Integrator;
use crate::mujoco::{Jacobian, Solver};
use crate::value_error::OutOfRange;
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
    /// at (1-c) q_k + c q_k+1 (see `scene::PhysicsOptions::spring_midpoint`). The
    /// `auto` physics table is measured with the default 0.3.
    pub spring_midpoint: f64,
    /// The constraint solver for the steps whose only contacts are resting
    /// ones on the floor (the arm touches nothing: the block's four corner
    /// contacts alone): `pgs` solves those in a few sweeps where Newton
    /// factorizes the whole nv x nv Hessian (16x cheaper at pushing N=20);
    /// null = `solver` always. Both solve to `solver_tolerance`. A run
    /// folder from before this field trained with `solver` always.
    pub resting_solver: Option<Solver>,
    /// Solve each step's contacts over the bodies they involve alone: the
    /// cube while it only rests on the palm's ring, the cube and the
    /// fingers touching it otherwise (a contact island of 6 + 2N dofs per
    /// finger), the other fingers' acceleration unconstrained; the same
    /// problem to `solver_tolerance` as the whole scene's solve, without
    /// its nv x nv Hessian (`mujoco::Model::set_contact_islands`; the field
    /// keeps its first name). On block_push, the block while the arm
    /// touches nothing (its resting contacts on the floor over its 6 dofs,
    /// the arm's acceleration from the articulated-body solve, without its
    /// mass matrix). in_hand_manipulation and block_push (with a skin) only;
    /// over `resting_solver` where both are set. A run folder from before
    /// this field trained with false.
    pub resting_island: bool,
    /// Fold the hinge damping into the mass matrix the constraint solver
    /// works with, also under contact (`mujoco::StepOptions::fold_contacts`):
    /// Euler's implicit damping applied to the soft-contact law too. false:
    /// mj_step's order, which solves the contacts for the undamped arm and
    /// damps afterwards. No effect on a scene without contacts (its step
    /// always folds: mj_step exactly there). A run folder from before this
    /// field trained with false.
    pub fold_damping: bool,
}

/// How the arm collides with what a scene gives it to touch (pushing's
/// block). A run folder written before this section trained with the
/// segment capsules (`skin_spheres: 0`); [`super::Config::load_run`] reads
/// it so.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Collision spheres of the arm's radius at this many evenly spaced,
    /// fixed arc positions (0..=400; 0 = the segment capsules collide). The
    /// same skin at every N keeps the number of contact points and the
    /// push's stiffness from growing with N (`fidelity --contact`).
    pub skin_spheres: usize,
    /// Time constant of the skin's contacts (MuJoCo `solref`), s; MuJoCo
    /// raises a value below twice the physics step to that.
    pub timeconst_s: f64,
    /// The skin contacts' impedance at zero and at 1 mm of penetration
    /// (MuJoCo `solimp` dmin, dmax; 0 < dmin <= dmax < 1): nearer 1 is
    /// harder (less penetration for the same force).
    pub impedance: [f64; 2],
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
    /// Standard deviation of the Gaussian noise added to each actuator's
    /// action every action step (then clipped to [-1, 1]), fraction of max
    /// torque (SoMoGym: 0.1 reaching around the obstacle, 0 elsewhere). Not
    /// during the settle.
    pub action_noise_std: f64,
}

/// How long to train and how the run folder is kept up to date.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Environment steps to train for, over all envs (`--steps`).
    pub total_steps: u64,
    /// Segments per actuator when training at one fidelity (`--segments`);
    /// used when the curriculum is off.
    pub segments: usize,
    /// Rollout workers (`--threads`): each steps its chunk of the envs
    /// with its own copy of the policy for the whole rollout; the update
    /// runs between rollouts. A run's results do not depend on it (each
    /// env samples from its own streams; the policy acts row by row),
    /// except in a mixed-fidelity stage, whose scenes are dealt to the
    /// workers' chunks.
    pub env_threads: usize,
    /// Seed of the policy init, action noise and episode sampling (`--seed`).
    pub seed: u64,
    /// Write a checkpoint every this many updates (and always at the end
    /// and on Ctrl-C).
    pub checkpoint_every_updates: u64,
    /// Checkpoints kept in the run folder (older ones are deleted).
    pub keep_checkpoints: usize,
    /// Redraw `plots/training.png` every this many updates.
    pub plot_every_updates: u64,
    /// Evaluate the deterministic policy at the top N (and at the current
    /// N) on the run's fixed evaluation episodes every this many env steps,
    /// and at the end; 0 = never. The yardstick shared by every arm of a
    /// comparison; its wall time is excluded from `wall_s`.
    #[serde(default)]
    pub eval_every_steps: u64,
    /// Episodes of each evaluation (count).
    #[serde(default = "default_eval_episodes")]
    pub eval_episodes: usize,
    /// Seed of the evaluation episodes: the same in every arm and at every
    /// evaluation, disjoint from the training episodes.
    #[serde(default = "default_eval_seed")]
    pub eval_seed: u64,
    /// The top N to evaluate at (segments per actuator); null = the
    /// curriculum's last stage, whether or not the curriculum is on.
    #[serde(default)]
    pub eval_segments: Option<usize>,
    /// Stop when learned (`--until`, as SB3's StopTrainingOnRewardThreshold):
    /// end the run once `until_evals` consecutive top-N evaluations scored at
    /// least this success fraction, in (0, 1]; null = train the whole budget.
    /// Needs `eval_every_steps > 0`.
    #[serde(default)]
    pub until_success: Option<f64>,
    /// Consecutive top-N evaluations at `until_success` or above that end
    /// the run (`--until-evals`, count >= 1): one lucky evaluation of 50
    /// episodes is known to only 3-7 points.
    #[serde(default = "default_until_evals")]
    pub until_evals: usize,
}

fn default_until_evals() -> usize {
    3
}

fn default_eval_episodes() -> usize {
    50
}

fn default_eval_seed() -> u64 {
    777_001
}

impl TrainConfig {
    /// Checks the evaluation fields and the stop rule, which decides at
    /// evaluations.
    pub fn validate_eval(&self) -> Result<(), OutOfRange> {
        if !(1..=100_000).contains(&self.eval_episodes) {
            return Err(OutOfRange::new(
                "train.eval_episodes",
                self.eval_episodes,
                "1..=100000",
            ));
        }
        if let Some(n) = self.eval_segments {
            if !(1..=crate::arm::MAX_SEGMENTS).contains(&n) {
                return Err(OutOfRange::new(
                    "train.eval_segments",
                    n,
                    format!("1..={} or null", crate::arm::MAX_SEGMENTS),
                ));
            }
        }
        if let Some(s) = self.until_success {
            if !(s > 0.0 && s <= 1.0) {
                return Err(OutOfRange::new(
                    "train.until_success",
                    s,
                    "a success fraction 0 < x <= 1 (0.9 = 90 %), or null",
                ));
            }
            if self.eval_every_steps == 0 {
                return Err(OutOfRange::new(
                    "train.eval_every_steps",
                    0,
                    "x >= 1 (train.until_success stops at evaluations)",
                ));
            }
        }
        if !(1..=10_000).contains(&self.until_evals) {
            return Err(OutOfRange::new(
                "train.until_evals",
                self.until_evals,
                "1..=10000",
            ));
        }
        Ok(())
    }
}
