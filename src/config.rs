//! Run configuration: serde structs, the embedded per-task defaults and
//! validation with messages that name the field and its allowed range.
//!
//! A user file is merged over the task's embedded defaults
//! (`configs/<task>.yaml`), so it needs only the fields it changes; unknown
//! keys are rejected.

use crate::arm::{ArmError, ArmSpec, Jacobian, PhysicsOptions, Solver};
use crate::mujoco::Integrator;
use crate::task::{SceneParams, TaskKind};
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// Embedded default configuration of planar reaching.
pub const PLANAR_REACH_YAML: &str = include_str!("../configs/planar_reach.yaml");
/// Embedded default configuration of block pushing.
pub const BLOCK_PUSH_YAML: &str = include_str!("../configs/block_push.yaml");

/// A configuration that cannot be used.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}: {source}")]
    Read {
        /// The path given.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The YAML is malformed, has an unknown key or a value of the wrong type.
    #[error("config {origin}: {message}")]
    Parse {
        /// File name or "embedded defaults".
        origin: String,
        /// serde_yaml's message (it names the key and the line).
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("config field {field} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// Dotted field path, e.g. `env.action_time_s`.
        field: String,
        /// The offending value.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// `physics_dt_s: auto` asked for a scene the measured table does not
    /// cover (its step would not be verified faithful).
    #[error("config field physics.physics_dt_s = auto is measured for {measured_for}, but {field} differs ({value}); give a step in seconds (`complexity-curriculum fidelity --task T --segments N --sweep --config FILE` finds the largest faithful one)")]
    AutoNotMeasured {
        /// The field that leaves the measured scene.
        field: String,
        /// Its value.
        value: String,
        /// What the table was measured for.
        measured_for: String,
    },
    /// The config's task differs from the one asked for.
    #[error("config is for task {found} but {wanted} was asked for")]
    TaskMismatch {
        /// Task in the file.
        found: TaskKind,
        /// Task asked for.
        wanted: TaskKind,
    },
}

impl From<ArmError> for ConfigError {
    fn from(e: ArmError) -> Self {
        match e {
            ArmError::OutOfRange {
                field,
                value,
                allowed,
            } => ConfigError::OutOfRange {
                field: format!("arm.{field}"),
                value: value.to_string(),
                allowed: allowed.into(),
            },
            ArmError::Segments(n) => ConfigError::OutOfRange {
                field: "segments".into(),
                value: n.to_string(),
                allowed: format!("1..={}", crate::arm::MAX_SEGMENTS),
            },
        }
    }
}

/// The word `auto` in a config file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AutoWord {
    /// Let the framework choose (per N).
    Auto,
}

/// A setting that is either `auto` (chosen per N from the measured table in
/// [`crate::fidelity::default_physics`]) or a fixed value.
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

/// The physics step and integrator a scene at some N actually uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResolvedPhysics {
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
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

/// A whole run configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Which task.
    pub task: TaskKind,
    /// The soft arm.
    pub arm: ArmSpec,
    /// Physics stepping.
    pub physics: PhysicsConfig,
    /// Environment.
    pub env: EnvConfig,
    /// PPO hyper-parameters.
    pub ppo: crate::ppo::PpoConfig,
    /// Training length, threads, seed and run-folder upkeep.
    pub train: crate::train::TrainConfig,
    /// The fidelity curriculum.
    pub curriculum: crate::curriculum::CurriculumConfig,
}

fn embedded_yaml(task: TaskKind) -> &'static str {
    match task {
        TaskKind::PlanarReach => PLANAR_REACH_YAML,
        TaskKind::BlockPush => BLOCK_PUSH_YAML,
    }
}

/// Recursively overlays `over` onto `base` (mappings merge, others replace).
fn merge(base: &mut serde_yaml::Value, over: serde_yaml::Value) {
    match (base, over) {
        (serde_yaml::Value::Mapping(b), serde_yaml::Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

fn parse_value(text: &str, origin: &str) -> Result<serde_yaml::Value, ConfigError> {
    serde_yaml::from_str(text).map_err(|e| ConfigError::Parse {
        origin: origin.into(),
        message: e.to_string(),
    })
}

fn check_dt(dt: f64, action_time_s: f64) -> Result<(), ConfigError> {
    if !(dt > 0.0 && dt <= action_time_s) {
        return Err(out_of_range(
            "physics.physics_dt_s",
            dt,
            format!("0 < x <= env.action_time_s ({action_time_s}), or auto"),
        ));
    }
    let ratio = action_time_s / dt;
    if (ratio - ratio.round()).abs() > 1e-6 * ratio {
        return Err(out_of_range(
            "physics.physics_dt_s",
            dt,
            format!("a divisor of env.action_time_s ({action_time_s}), or auto"),
        ));
    }
    Ok(())
}

fn out_of_range(field: &str, value: impl ToString, allowed: impl ToString) -> ConfigError {
    ConfigError::OutOfRange {
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// The embedded defaults of `task`, parsed once and not validated (the
/// validation itself compares against them).
fn embedded_unvalidated(task: TaskKind) -> &'static Config {
    static REACH: std::sync::OnceLock<Config> = std::sync::OnceLock::new();
    static PUSH: std::sync::OnceLock<Config> = std::sync::OnceLock::new();
    let cell = match task {
        TaskKind::PlanarReach => &REACH,
        TaskKind::BlockPush => &PUSH,
    };
    cell.get_or_init(|| {
        serde_yaml::from_str(embedded_yaml(task))
            .expect("embedded default configs parse (checked by tests)")
    })
}

impl Config {
    /// The task's embedded defaults.
    pub fn default_for(task: TaskKind) -> Config {
        Config::from_yaml_over_defaults(task, "{}", "embedded defaults")
            .expect("embedded default configs are valid (checked by tests)")
    }

    /// Parses `text` over the defaults of `task` and validates the result.
    pub fn from_yaml_over_defaults(
        task: TaskKind,
        text: &str,
        origin: &str,
    ) -> Result<Config, ConfigError> {
        let mut value = parse_value(embedded_yaml(task), "embedded defaults")?;
        let over = parse_value(text, origin)?;
        if let Some(found) = over.get("task") {
            let found: TaskKind =
                serde_yaml::from_value(found.clone()).map_err(|e| ConfigError::Parse {
                    origin: origin.into(),
                    message: format!("task: {e}"),
                })?;
            if found != task {
                return Err(ConfigError::TaskMismatch {
                    found,
                    wanted: task,
                });
            }
        }
        if !over.is_null() {
            merge(&mut value, over);
        }
        let config: Config = serde_yaml::from_value(value).map_err(|e| ConfigError::Parse {
            origin: origin.into(),
            message: e.to_string(),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Loads a config file for `task` (or the task the file names when
    /// `task` is None).
    pub fn load(path: &Path, task: Option<TaskKind>) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.display().to_string(),
            source,
        })?;
        let origin = path.display().to_string();
        let task = match task {
            Some(t) => t,
            None => {
                let v = parse_value(&text, &origin)?;
                match v.get("task") {
                    Some(t) => {
                        serde_yaml::from_value(t.clone()).map_err(|e| ConfigError::Parse {
                            origin: origin.clone(),
                            message: format!("task: {e}"),
                        })?
                    }
                    None => {
                        return Err(ConfigError::Parse {
                            origin,
                            message: "no `task` given (planar_reach or block_push)".into(),
                        })
                    }
                }
            }
        };
        Config::from_yaml_over_defaults(task, &text, &origin)
    }

    /// The resolved config as YAML (what a run folder records).
    pub fn to_yaml(&self) -> String {
        serde_yaml::to_string(self).expect("config serializes")
    }

    /// The auto step table (`fidelity::default_physics`) was measured on the
    /// default arm, the task's ramp and the default spring-midpoint
    /// correction; a faster ramp or another arm moves faster or rings
    /// higher, and the table's step could be unfaithful (measured: the
    /// relaxed ramp of 20/s needs 0.5 ms at N=5 where the default needs
    /// 5 ms). A slower ramp is covered: it only moves slower.
    fn check_auto_step_is_measured(&self) -> Result<(), ConfigError> {
        let defaults = embedded_unvalidated(self.task);
        let measured_for = format!(
            "the default arm, env.torque_rate_per_s <= {} and physics.spring_midpoint {}",
            defaults.env.torque_rate_per_s, defaults.physics.spring_midpoint
        );
        let differs = |field: &str, value: String| ConfigError::AutoNotMeasured {
            field: field.into(),
            value,
            measured_for: measured_for.clone(),
        };
        if self.env.torque_rate_per_s > defaults.env.torque_rate_per_s {
            return Err(differs(
                "env.torque_rate_per_s",
                self.env.torque_rate_per_s.to_string(),
            ));
        }
        if self.physics.spring_midpoint != defaults.physics.spring_midpoint {
            return Err(differs(
                "physics.spring_midpoint",
                self.physics.spring_midpoint.to_string(),
            ));
        }
        if self.arm != defaults.arm {
            // Name the first field that differs (the arm serializes as a map).
            let ours = serde_yaml::to_value(&self.arm).ok();
            let theirs = serde_yaml::to_value(&defaults.arm).ok();
            let field = match (ours.as_ref(), theirs.as_ref()) {
                (Some(serde_yaml::Value::Mapping(a)), Some(serde_yaml::Value::Mapping(b))) => {
                    a.iter().find(|(k, v)| b.get(k) != Some(v)).map(|(k, v)| {
                        let key = k.as_str().unwrap_or("?");
                        let value = serde_yaml::to_string(v).unwrap_or_default();
                        (format!("arm.{key}"), value.trim().to_string())
                    })
                }
                _ => None,
            };
            let (field, value) = field.unwrap_or_else(|| ("arm".into(), format!("{:?}", self.arm)));
            return Err(differs(&field, value));
        }
        Ok(())
    }

    /// Checks every range; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.arm.validate()?;
        let p = &self.physics;
        let e = &self.env;
        if !(e.action_time_s > 0.0 && e.action_time_s <= 1.0) {
            return Err(out_of_range(
                "env.action_time_s",
                e.action_time_s,
                "0 < x <= 1",
            ));
        }
        match p.physics_dt_s {
            Auto::Fixed(dt) => check_dt(dt, e.action_time_s)?,
            Auto::Auto(_) => self.check_auto_step_is_measured()?,
        }
        if !(1..=10_000).contains(&p.solver_iterations) {
            return Err(out_of_range(
                "physics.solver_iterations",
                p.solver_iterations,
                "1..=10000",
            ));
        }
        if !(p.solver_tolerance >= 0.0 && p.solver_tolerance < 1.0) {
            return Err(out_of_range(
                "physics.solver_tolerance",
                p.solver_tolerance,
                "0 <= x < 1",
            ));
        }
        if !(0.0..=1.0).contains(&p.spring_midpoint) {
            return Err(out_of_range(
                "physics.spring_midpoint",
                p.spring_midpoint,
                "0 <= x <= 1",
            ));
        }
        if !(1..=100_000).contains(&e.episode_steps) {
            return Err(out_of_range(
                "env.episode_steps",
                e.episode_steps,
                "1..=100000",
            ));
        }
        if !(e.torque_rate_per_s > 0.0 && e.torque_rate_per_s.is_finite()) {
            return Err(out_of_range(
                "env.torque_rate_per_s",
                e.torque_rate_per_s,
                "x > 0",
            ));
        }
        if !(e.settle_time_s >= 0.0 && e.settle_time_s <= 100.0) {
            return Err(out_of_range(
                "env.settle_time_s",
                e.settle_time_s,
                "0 <= x <= 100",
            ));
        }
        if !(e.gravity_factor >= 0.0 && e.gravity_factor <= 10.0) {
            return Err(out_of_range(
                "env.gravity_factor",
                e.gravity_factor,
                "0 <= x <= 10",
            ));
        }
        if !(e.block_start_noise_m >= 0.0 && e.block_start_noise_m <= 0.02) {
            return Err(out_of_range(
                "env.block_start_noise_m",
                e.block_start_noise_m,
                "0 <= x <= 0.02",
            ));
        }
        self.ppo.validate().map_err(|e| match e {
            crate::ppo::PpoError::OutOfRange {
                field,
                value,
                allowed,
            } => ConfigError::OutOfRange {
                field,
                value,
                allowed,
            },
            other => out_of_range("ppo", "?", other.to_string()),
        })?;
        self.curriculum
            .validate()
            .map_err(|(field, value, allowed)| ConfigError::OutOfRange {
                field,
                value,
                allowed,
            })?;
        let t = &self.train;
        if t.total_steps == 0 {
            return Err(out_of_range("train.total_steps", t.total_steps, "x >= 1"));
        }
        if !(1..=crate::arm::MAX_SEGMENTS).contains(&t.segments) {
            return Err(out_of_range(
                "train.segments",
                t.segments,
                format!("1..={}", crate::arm::MAX_SEGMENTS),
            ));
        }
        if !(1..=256).contains(&t.env_threads) {
            return Err(out_of_range("train.env_threads", t.env_threads, "1..=256"));
        }
        if t.checkpoint_every_updates == 0 {
            return Err(out_of_range("train.checkpoint_every_updates", 0, "x >= 1"));
        }
        if t.keep_checkpoints == 0 {
            return Err(out_of_range("train.keep_checkpoints", 0, "x >= 1"));
        }
        if t.plot_every_updates == 0 {
            return Err(out_of_range("train.plot_every_updates", 0, "x >= 1"));
        }
        t.validate_eval()
            .map_err(|(field, value, allowed)| out_of_range(&field, value, allowed))?;
        if self.curriculum.enabled
            && self.curriculum.rule == crate::curriculum::SwitchRule::Gap
            && t.eval_every_steps == 0
        {
            return Err(out_of_range(
                "train.eval_every_steps",
                0,
                "x >= 1 (curriculum.rule gap decides at evaluations)",
            ));
        }
        Ok(())
    }

    /// The physics step and integrator at `segments`: fixed values as
    /// given, `auto` from the measured table. An automatic step that does not
    /// divide the action time falls back to the largest divisor below it.
    pub fn physics_for(&self, segments: usize) -> ResolvedPhysics {
        let auto = crate::fidelity::default_physics(self.task, segments);
        let mut dt = self.physics.physics_dt_s.or(auto.physics_dt_s);
        if matches!(self.physics.physics_dt_s, Auto::Auto(_)) {
            let ratio = (self.env.action_time_s / dt - 1e-9).ceil().max(1.0);
            dt = self.env.action_time_s / ratio;
        }
        ResolvedPhysics {
            physics_dt_s: dt,
            integrator: self.physics.integrator.or(auto.integrator),
        }
    }

    /// Physics steps per action at `segments`.
    pub fn substeps(&self, segments: usize) -> usize {
        (self.env.action_time_s / self.physics_for(segments).physics_dt_s).round() as usize
    }

    /// What the scene writer needs at `segments`.
    pub fn scene_params(&self, segments: usize) -> SceneParams {
        let physics = self.physics_for(segments);
        SceneParams {
            arm: self.arm.clone(),
            physics: PhysicsOptions {
                timestep_s: physics.physics_dt_s,
                integrator: physics.integrator,
                disable_contacts: false,
                solver_iterations: self.physics.solver_iterations,
                solver_tolerance: self.physics.solver_tolerance,
                solver: self.physics.solver,
                jacobian: self.physics.jacobian,
                spring_midpoint: self.physics.spring_midpoint,
            },
            gravity_factor: self.env.gravity_factor,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_defaults_are_valid_and_match_the_arm_defaults() {
        for task in TaskKind::ALL {
            let c = Config::default_for(task);
            assert_eq!(c.task, task);
            assert_eq!(c.arm, ArmSpec::default());
            // The resolved YAML reads back to the same config.
            let back = Config::from_yaml_over_defaults(task, &c.to_yaml(), "round trip").unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn partial_files_override_only_their_fields() {
        let c = Config::from_yaml_over_defaults(
            TaskKind::BlockPush,
            "env:\n  torque_rate_per_s: 0.5\n",
            "t",
        )
        .unwrap();
        assert_eq!(c.env.torque_rate_per_s, 0.5);
        assert_eq!(c.env.action_time_s, 0.01);
    }

    #[test]
    fn auto_step_refuses_a_scene_it_was_not_measured_for() {
        let fast = "env:\n  torque_rate_per_s: 20\n";
        let e = Config::from_yaml_over_defaults(TaskKind::PlanarReach, fast, "t").unwrap_err();
        assert!(matches!(e, ConfigError::AutoNotMeasured { .. }), "{e}");
        assert!(e.to_string().contains("env.torque_rate_per_s"), "{e}");
        // A given step is the user's choice; a slower ramp is covered.
        let fixed = "env:\n  torque_rate_per_s: 20\nphysics:\n  physics_dt_s: 0.0005\n";
        Config::from_yaml_over_defaults(TaskKind::PlanarReach, fixed, "t").unwrap();
        let slow = "env:\n  torque_rate_per_s: 0.1\n";
        Config::from_yaml_over_defaults(TaskKind::PlanarReach, slow, "t").unwrap();
        let arm = "arm:\n  damping_time_s: 0.01\n";
        let e = Config::from_yaml_over_defaults(TaskKind::BlockPush, arm, "t").unwrap_err();
        assert!(
            e.to_string().contains("arm.damping_time_s differs (0.01)"),
            "{e}"
        );
    }

    #[test]
    fn out_of_range_and_unknown_fields_name_the_field() {
        let e =
            Config::from_yaml_over_defaults(TaskKind::PlanarReach, "arm:\n  mass_kg: -1\n", "t")
                .unwrap_err();
        assert!(e.to_string().contains("arm.mass_kg"), "{e}");
        let e =
            Config::from_yaml_over_defaults(TaskKind::PlanarReach, "bogus: 1\n", "t").unwrap_err();
        assert!(e.to_string().contains("bogus"), "{e}");
        let e = Config::from_yaml_over_defaults(TaskKind::PlanarReach, "task: block_push\n", "t")
            .unwrap_err();
        assert!(matches!(e, ConfigError::TaskMismatch { .. }));
    }
}
