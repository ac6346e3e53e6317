//! Run configuration: serde structs, the embedded per-task defaults and
//! validation with messages that name the field and its allowed range.
//!
//! A user file is merged over the task's embedded defaults
//! (`configs/<task>.yaml`), so it needs only the fields it changes; unknown
//! keys are rejected.
//!
//! Files: `config_error.rs` (what can be wrong), `sections.rs` (the
//! physics, env and train sections), `validate.rs` (the ranges),
//! `removed.rs` (keys that are gone: ignored with a note).

mod config_error;
mod removed;
mod sections;
mod validate;

pub use crate::physics_table::ResolvedPhysics;
pub use config_error::ConfigError;
pub use sections::{Auto, AutoWord, ContactConfig, EnvConfig, PhysicsConfig, TrainConfig};

use crate::arm::ArmSpec;
use crate::task::TaskKind;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Embedded default configuration of planar reaching.
pub const PLANAR_REACH_YAML: &str = include_str!("../../configs/planar_reach.yaml");
/// Embedded default configuration of block pushing.
pub const BLOCK_PUSH_YAML: &str = include_str!("../../configs/block_push.yaml");
/// Embedded default configuration of reaching around the obstacle.
pub const PLANAR_REACH_OBSTACLE_YAML: &str =
    include_str!("../../configs/planar_reach_obstacle.yaml");
/// Embedded default configuration of in-hand manipulation.
pub const IN_HAND_MANIPULATION_YAML: &str = include_str!("../../configs/in_hand_manipulation.yaml");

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
    /// How the arm collides.
    pub contact: ContactConfig,
    /// Environment.
    pub env: EnvConfig,
    /// PPO hyper-parameters.
    pub ppo: crate::ppo::PpoConfig,
    /// Training length, threads, seed and run-folder upkeep.
    pub train: TrainConfig,
    /// The fidelity curriculum.
    pub curriculum: crate::curriculum::CurriculumConfig,
}

fn embedded_yaml(task: TaskKind) -> &'static str {
    match task {
        TaskKind::PlanarReach => PLANAR_REACH_YAML,
        TaskKind::BlockPush => BLOCK_PUSH_YAML,
        TaskKind::PlanarReachObstacle => PLANAR_REACH_OBSTACLE_YAML,
        TaskKind::InHandManipulation => IN_HAND_MANIPULATION_YAML,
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

/// Sections added to the config after run folders were written with it, and
/// the value those runs were trained with (see [`Config::load_run`]).
const LEGACY_SECTIONS: [(&str, &str); 1] = [("contact", "{skin_spheres: 0, timeconst_s: 0.02}")];

/// Fields added to an existing section since, with the value a run folder
/// that lacks them trained with (section, field, value).
const LEGACY_FIELDS: [(&str, &str, &str); 3] = [
    ("physics", "resting_solver", "null"),
    ("physics", "resting_island", "false"),
    ("physics", "fold_damping", "false"),
];

/// Fills the sections a run folder's `config.yaml` predates with the values
/// that run was trained with.
fn fill_legacy_sections(over: &mut serde_yaml::Value) -> Result<(), ConfigError> {
    if let serde_yaml::Value::Mapping(m) = over {
        for (section, legacy) in LEGACY_SECTIONS {
            let key = serde_yaml::Value::from(section.to_string());
            if !m.contains_key(&key) {
                m.insert(key, parse_value(legacy, "a legacy section")?);
            }
        }
        for (section, field, legacy) in LEGACY_FIELDS {
            let key = serde_yaml::Value::from(section.to_string());
            if let Some(serde_yaml::Value::Mapping(fields)) = m.get_mut(&key) {
                let name = serde_yaml::Value::from(field.to_string());
                if !fields.contains_key(&name) {
                    fields.insert(name, parse_value(legacy, "a legacy field")?);
                }
            }
        }
    }
    Ok(())
}

fn read_value(path: &Path) -> Result<(serde_yaml::Value, String), ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.display().to_string(),
        source,
    })?;
    let origin = path.display().to_string();
    Ok((parse_value(&text, &origin)?, origin))
}

/// The task a file names (`task:`).
fn task_of(value: &serde_yaml::Value, origin: &str) -> Result<TaskKind, ConfigError> {
    match value.get("task") {
        Some(t) => serde_yaml::from_value(t.clone()).map_err(|e| ConfigError::Parse {
            origin: origin.into(),
            message: format!("task: {e}"),
        }),
        None => Err(ConfigError::Parse {
            origin: origin.into(),
            message: format!(
                "no `task` given ({})",
                TaskKind::ALL.map(TaskKind::name).join(", ")
            ),
        }),
    }
}

fn parse_value(text: &str, origin: &str) -> Result<serde_yaml::Value, ConfigError> {
    serde_yaml::from_str(text).map_err(|e| ConfigError::Parse {
        origin: origin.into(),
        message: e.to_string(),
    })
}

/// The embedded defaults of `task`, parsed once and not validated (the
/// validation itself compares against them).
fn embedded_unvalidated(task: TaskKind) -> &'static Config {
    static REACH: std::sync::OnceLock<Config> = std::sync::OnceLock::new();
    static PUSH: std::sync::OnceLock<Config> = std::sync::OnceLock::new();
    static OBSTACLE: std::sync::OnceLock<Config> = std::sync::OnceLock::new();
    static IN_HAND: std::sync::OnceLock<Config> = std::sync::OnceLock::new();
    let cell = match task {
        TaskKind::PlanarReach => &REACH,
        TaskKind::BlockPush => &PUSH,
        TaskKind::PlanarReachObstacle => &OBSTACLE,
        TaskKind::InHandManipulation => &IN_HAND,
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
        let config = Config::parse_over_defaults(task, text, origin)?;
        config.validate()?;
        Ok(config)
    }

    /// Parses `text` over the defaults of `task` without checking ranges
    /// (for a caller that changes fields and then validates once).
    fn parse_over_defaults(
        task: TaskKind,
        text: &str,
        origin: &str,
    ) -> Result<Config, ConfigError> {
        Config::parse_value_over_defaults(task, parse_value(text, origin)?, origin)
    }

    fn parse_value_over_defaults(
        task: TaskKind,
        mut over: serde_yaml::Value,
        origin: &str,
    ) -> Result<Config, ConfigError> {
        let mut value = parse_value(embedded_yaml(task), "embedded defaults")?;
        if over.get("task").is_some() {
            let found = task_of(&over, origin)?;
            if found != task {
                return Err(ConfigError::TaskMismatch {
                    found,
                    wanted: task,
                });
            }
        }
        removed::strip_with_notes(&mut over, origin)?;
        if !over.is_null() {
            merge(&mut value, over);
        }
        serde_yaml::from_value(value).map_err(|e| ConfigError::Parse {
            origin: origin.into(),
            message: e.to_string(),
        })
    }

    /// Loads a config file for `task` (or the task the file names when
    /// `task` is None) and validates it.
    pub fn load(path: &Path, task: Option<TaskKind>) -> Result<Config, ConfigError> {
        let config = Config::load_unvalidated(path, task)?;
        config.validate()?;
        Ok(config)
    }

    /// [`Config::load`] without checking ranges: for a command that changes
    /// fields (its flags) and then calls [`Config::validate`] once.
    pub fn load_unvalidated(path: &Path, task: Option<TaskKind>) -> Result<Config, ConfigError> {
        let (over, origin) = read_value(path)?;
        let task = match task {
            Some(t) => t,
            None => task_of(&over, &origin)?,
        };
        Config::parse_value_over_defaults(task, over, &origin)
    }

    /// Loads a run folder's `config.yaml` (the resolved config it was
    /// trained under) and validates it. A section added since that run was
    /// written is filled with the value the run trained with, not with
    /// today's default, so the run resumes and evaluates as it trained (a
    /// run from before `contact:` collides with the segment capsules).
    pub fn load_run(path: &Path) -> Result<Config, ConfigError> {
        let config = Config::load_run_unvalidated(path)?;
        config.validate()?;
        Ok(config)
    }

    /// [`Config::load_run`] without checking ranges.
    pub fn load_run_unvalidated(path: &Path) -> Result<Config, ConfigError> {
        let (mut over, origin) = read_value(path)?;
        fill_legacy_sections(&mut over)?;
        let task = task_of(&over, &origin)?;
        Config::parse_value_over_defaults(task, over, &origin)
    }

    /// `base` with the file `path` merged over it (the fields it gives
    /// replace `base`'s), validated: a run's config with an experiment's
    /// changes.
    pub fn load_over(base: &Config, path: &Path) -> Result<Config, ConfigError> {
        let (mut over, origin) = read_value(path)?;
        if over.get("task").is_some() && task_of(&over, &origin)? != base.task {
            return Err(ConfigError::TaskMismatch {
                found: task_of(&over, &origin)?,
                wanted: base.task,
            });
        }
        removed::strip_with_notes(&mut over, &origin)?;
        let mut value = serde_yaml::to_value(base).map_err(|e| ConfigError::Parse {
            origin: "the run's config".into(),
            message: e.to_string(),
        })?;
        if !over.is_null() {
            merge(&mut value, over);
        }
        let config: Config = serde_yaml::from_value(value).map_err(|e| ConfigError::Parse {
            origin,
            message: e.to_string(),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// The resolved config as YAML (what a run folder records).
    pub fn to_yaml(&self) -> String {
        serde_yaml::to_string(self).expect("config serializes")
    }
}

impl Config {
    /// The physics step and integrator at `segments`: fixed values as
    /// given, `auto` from the measured table. An automatic step that does not
    /// divide the action time falls back to the largest divisor below it.
    pub fn physics_for(&self, segments: usize) -> ResolvedPhysics {
        let auto = crate::physics_table::default_physics(self.task, segments);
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

    /// The top N (segments per actuator): where the yardstick evaluates and
    /// every arm of a comparison is judged: `train.eval_segments`, else the
    /// curriculum's last stage (whether or not the curriculum is on).
    pub fn top_segments(&self) -> usize {
        self.train
            .eval_segments
            .or(self.curriculum.stages.last().copied())
            .unwrap_or(self.train.segments)
    }

    /// Actions per step: one per motor of every arm (the planar arm's 4,
    /// the hand's 8).
    pub fn act_dim(&self) -> usize {
        self.task.arms().len() * crate::arm::chain::motors(&self.arm).len()
    }

    /// Physics steps per action at `segments`.
    pub fn substeps(&self, segments: usize) -> usize {
        (self.env.action_time_s / self.physics_for(segments).physics_dt_s).round() as usize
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
            let arm = match task {
                TaskKind::InHandManipulation => crate::task::in_hand_geometry::somogym_finger(),
                _ => ArmSpec::default(),
            };
            assert_eq!(c.arm, arm);
            // The resolved YAML reads back to the same config.
            let back = Config::from_yaml_over_defaults(task, &c.to_yaml(), "round trip").unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn an_arm_the_task_cannot_observe_is_refused_naming_the_field() {
        let side = "arm:\n  side_axis:\n    bending_stiffness_n_m2: 0.001\n    max_bend_rad: 1.0\nphysics:\n  physics_dt_s: 0.005\n";
        let e = Config::from_yaml_over_defaults(TaskKind::PlanarReach, side, "t").unwrap_err();
        assert!(e.to_string().contains("arm.side_axis"), "{e}");
        let e = Config::from_yaml_over_defaults(
            TaskKind::InHandManipulation,
            "arm:\n  side_axis: null\n",
            "t",
        )
        .unwrap_err();
        assert!(e.to_string().contains("arm.side_axis"), "{e}");
        let e = Config::from_yaml_over_defaults(
            TaskKind::InHandManipulation,
            "arm:\n  actuators: 2\n",
            "t",
        )
        .unwrap_err();
        assert!(e.to_string().contains("arm.actuators"), "{e}");
    }

    #[test]
    fn a_contact_island_where_the_scene_has_none_is_refused_naming_the_field() {
        for (task, yaml) in [
            (TaskKind::PlanarReach, "physics:\n  resting_island: true\n"),
            (TaskKind::BlockPush, "contact:\n  skin_spheres: 0\n"),
        ] {
            let e = Config::from_yaml_over_defaults(task, yaml, "t").unwrap_err();
            assert!(
                e.to_string().contains("physics.resting_island"),
                "{task}: {e}"
            );
        }
        let capsules = "contact:\n  skin_spheres: 0\nphysics:\n  resting_island: false\n";
        Config::from_yaml_over_defaults(TaskKind::BlockPush, capsules, "t").unwrap();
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
    fn the_hand_keeps_its_older_runs_spring_midpoint() {
        // Every task's default correction is the first its table was measured for.
        for task in TaskKind::ALL {
            let c = Config::from_yaml_over_defaults(task, "", "t").unwrap();
            let measured = crate::physics_table::spring_midpoints_measured(task);
            assert_eq!(c.physics.spring_midpoint, measured[0], "{task}");
        }
        // A hand run trained before 0.2 became the default still loads with its 0.3.
        let old = "physics:\n  spring_midpoint: 0.3\n";
        Config::from_yaml_over_defaults(TaskKind::InHandManipulation, old, "t").unwrap();
        let unmeasured = "physics:\n  spring_midpoint: 0.25\n";
        let e = Config::from_yaml_over_defaults(TaskKind::InHandManipulation, unmeasured, "t")
            .unwrap_err();
        assert!(
            e.to_string().contains("physics.spring_midpoint 0.2 or 0.3"),
            "{e}"
        );
        let e = Config::from_yaml_over_defaults(TaskKind::BlockPush, unmeasured, "t").unwrap_err();
        assert!(e.to_string().contains("differs (0.25)"), "{e}");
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
        // Pushing's table holds for the folded step up to its skin, and for
        // mj_step's order only up to the softer skin it was measured with.
        let push = TaskKind::BlockPush;
        let stiff = "contact:\n  impedance: [0.99, 0.995]\n";
        let e = Config::from_yaml_over_defaults(push, stiff, "t").unwrap_err();
        assert!(e.to_string().contains("contact.impedance differs"), "{e}");
        let soft = "contact:\n  impedance: [0.9, 0.95]\n";
        Config::from_yaml_over_defaults(push, soft, "t").unwrap();
        let unfolded = "physics:\n  fold_damping: false\n";
        let e = Config::from_yaml_over_defaults(push, unfolded, "t").unwrap_err();
        assert!(
            e.to_string().contains("physics.fold_damping differs"),
            "{e}"
        );
        let before = "physics:\n  fold_damping: false\ncontact:\n  impedance: [0.9, 0.95]\n";
        Config::from_yaml_over_defaults(push, before, "t").unwrap();
    }

    #[test]
    fn the_gone_rollout_keys_load_and_are_ignored() {
        let t = TaskKind::PlanarReach;
        for text in [
            "rollout:\n  mode: overlap\n  overlap_decoupled: false\n",
            "ppo:\n  rollout_workers: false\n  overlap: true\n  overlap_decoupled: true\n",
            "ppo:\n  overlap: true\nrollout:\n  mode: sync\n",
        ] {
            let c = Config::from_yaml_over_defaults(t, text, "t").unwrap();
            assert_eq!(c, Config::default_for(t), "{text}");
        }
        let e = Config::from_yaml_over_defaults(t, "rollout:\n  turbo: 1\n", "t").unwrap_err();
        assert!(e.to_string().contains("rollout.turbo"), "{e}");
        assert!(!Config::default_for(t).to_yaml().contains("rollout"));
    }

    #[test]
    fn a_run_folder_records_only_the_switch_rule_in_force() {
        let mut c = Config::default_for(TaskKind::PlanarReach);
        let yaml = c.to_yaml();
        assert!(
            yaml.contains("stage_fractions") && !yaml.contains("gap_tolerance"),
            "{yaml}"
        );
        // It reads back to the same config, and so does the rule switched
        // by name in a file (the settings come from the defaults).
        let back = Config::from_yaml_over_defaults(c.task, &yaml, "t").unwrap();
        assert_eq!(back, c);
        let gap = "curriculum:\n  rule: gap\ntrain:\n  eval_every_steps: 1000\n";
        c = Config::from_yaml_over_defaults(c.task, gap, "t").unwrap();
        assert!(matches!(
            c.curriculum.rule,
            crate::curriculum::SwitchRule::Gap(_)
        ));
        assert!(c.to_yaml().contains("gap_tolerance"));
        let e = Config::from_yaml_over_defaults(c.task, "curriculum:\n  rule: slow\n", "t")
            .unwrap_err();
        assert!(e.to_string().contains("slow"), "{e}");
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
