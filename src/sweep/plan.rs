//! `plan.yaml`: every run of a sweep — its arm, seed, config overrides and
//! run folder — plus what all runs share (task, steps, config, evaluation).
//! Loading validates everything, naming the entry at fault, so a plan edited
//! by hand into something invalid is refused before anything runs.

use super::arms::{self, ARMS};
use super::grid::{self, GridAxis};
use super::SweepError;
use crate::config::Config;
use crate::fsutil;
use crate::task::TaskKind;
use serde::{Deserialize, Serialize};
use serde_yaml::{Mapping, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};

/// The plan's file name inside a sweep folder.
pub const PLAN_FILE: &str = "plan.yaml";
/// The plan format's version.
pub const PLAN_VERSION: u32 = 1;

/// A sweep's plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Format version ([`PLAN_VERSION`]).
    pub version: u32,
    /// The task of every run.
    pub task: TaskKind,
    /// Env steps of every run (`train.total_steps`).
    pub steps: u64,
    /// Evaluation episodes at the top N after training (the cross-fidelity
    /// matrix uses at most 50).
    pub eval_episodes: usize,
    /// Config fields shared by every run (a `--config` file's content),
    /// merged over the task's defaults.
    #[serde(default)]
    pub config: Mapping,
    /// The runs; entry `i` has index `i` (the SLURM array task id).
    pub entries: Vec<PlanEntry>,
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanEntry {
    /// Position in the plan (`sweep run --index`, `SLURM_ARRAY_TASK_ID`).
    pub index: usize,
    /// The arm (see [`ARMS`]).
    pub arm: String,
    /// `train.seed`.
    pub seed: u64,
    /// The arm's config overrides, resolved when the plan was written
    /// (dotted field: value).
    #[serde(default)]
    pub overrides: BTreeMap<String, Value>,
    /// The `--grid` values of this run (dotted field: value), applied after
    /// the arm's.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub grid: BTreeMap<String, Value>,
    /// The run folder, relative to the sweep folder.
    pub run: String,
}

impl PlanEntry {
    /// The arm and grid values: what the tables group seeds by.
    pub fn group(&self) -> String {
        let mut s = self.arm.clone();
        for (k, v) in &self.grid {
            s.push_str(&format!(" {k}={}", grid::value_label(v)));
        }
        s
    }

    /// "3 (constant, seed 1)": how messages name the entry.
    pub fn describe(&self) -> String {
        format!("{} ({}, seed {})", self.index, self.group(), self.seed)
    }
}

/// What `sweep plan` asks for.
#[derive(Debug, Clone)]
pub struct PlanRequest {
    /// Task.
    pub task: TaskKind,
    /// Arm names, in order.
    pub arms: Vec<String>,
    /// The seeds, in order (`parse_seeds`).
    pub seeds: Vec<u64>,
    /// Env steps per run.
    pub steps: u64,
    /// Evaluation episodes.
    pub eval_episodes: usize,
    /// Grid axes.
    pub grid: Vec<GridAxis>,
    /// Shared config fields (a config file's content; empty for defaults).
    pub config: Mapping,
}

fn label_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Plan {
    /// The plan `request` describes: seeds outermost, then grid values, then
    /// arms. Every entry's config is built and validated.
    pub fn build(request: &PlanRequest, path: &Path) -> crate::Result<Plan> {
        let usage = |m: String| crate::Error::Usage(m);
        let mut seen = BTreeSet::new();
        for a in &request.arms {
            if arms::arm(a).is_none() {
                return Err(usage(format!(
                    "--arms: unknown arm {a} (allowed: {})",
                    arms::names()
                )));
            }
            if !seen.insert(a) {
                return Err(usage(format!("--arms: {a} is given twice")));
            }
        }
        if request.arms.is_empty() || request.seeds.is_empty() {
            return Err(usage(
                "the plan would have no entry (give --arms and --seeds >= 1)".into(),
            ));
        }
        let mut fields = BTreeSet::new();
        for axis in &request.grid {
            if !fields.insert(&axis.field) {
                return Err(usage(format!(
                    "--grid {}: the field is given twice",
                    axis.field
                )));
            }
        }
        let mut plan = Plan {
            version: PLAN_VERSION,
            task: request.task,
            steps: request.steps,
            eval_episodes: request.eval_episodes,
            config: request.config.clone(),
            entries: Vec::new(),
        };
        let text = serde_yaml::to_string(&plan.config).unwrap_or_default();
        let shared = Config::from_yaml_over_defaults(plan.task, &text, "file given with --config")?;
        // Once per arm, not per seed: the `low` arm steps the arm at every N to find its N.
        let mut arm_overrides = Vec::with_capacity(request.arms.len());
        for name in &request.arms {
            let a = arms::arm(name).ok_or_else(|| usage(format!("--arms: unknown arm {name}")))?;
            let overrides: BTreeMap<String, Value> = (a.overrides)(&shared)?
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect();
            arm_overrides.push(overrides);
        }
        for &seed in &request.seeds {
            for combo in grid::combinations(&request.grid) {
                for (name, overrides) in request.arms.iter().zip(&arm_overrides) {
                    let overrides = overrides.clone();
                    let mut run = name.clone();
                    for (field, value) in &combo {
                        let last = field.rsplit('.').next().unwrap_or(field);
                        run.push_str(&format!(
                            "-{}-{}",
                            label_part(last),
                            label_part(&grid::value_label(value))
                        ));
                    }
                    run.push_str(&format!("-seed{seed}"));
                    plan.entries.push(PlanEntry {
                        index: plan.entries.len(),
                        arm: name.clone(),
                        seed,
                        overrides,
                        grid: combo.iter().cloned().collect(),
                        run,
                    });
                }
            }
        }
        plan.validate(path)?;
        Ok(plan)
    }

    /// The shared config: the task's defaults with `config` merged in.
    pub fn shared_config(&self, path: &Path) -> Result<Config, SweepError> {
        let text = serde_yaml::to_string(&self.config).unwrap_or_default();
        Config::from_yaml_over_defaults(self.task, &text, "the plan's config").map_err(|e| {
            SweepError::Plan {
                path: path.to_path_buf(),
                entry: None,
                message: e.to_string(),
            }
        })
    }

    /// The full config of `entry`: defaults, the plan's config, the arm's
    /// overrides, the grid values, then seed and steps.
    pub fn entry_config(&self, entry: &PlanEntry, path: &Path) -> Result<Config, SweepError> {
        let mut value = Value::Mapping(self.config.clone());
        for (k, v) in entry.overrides.iter().chain(&entry.grid) {
            grid::set_dotted(&mut value, k, v.clone());
        }
        grid::set_dotted(&mut value, "train.seed", Value::from(entry.seed));
        grid::set_dotted(&mut value, "train.total_steps", Value::from(self.steps));
        let text = serde_yaml::to_string(&value).unwrap_or_default();
        Config::from_yaml_over_defaults(self.task, &text, "its config").map_err(|e| {
            SweepError::Plan {
                path: path.to_path_buf(),
                entry: Some(entry.describe()),
                message: e.to_string(),
            }
        })
    }

    /// Checks the whole plan: version, at least one entry, indices in order,
    /// known arms, overridable fields, relative and distinct run folders,
    /// and every entry's config.
    pub fn validate(&self, path: &Path) -> Result<(), SweepError> {
        let fail = |entry: Option<&PlanEntry>, message: String| SweepError::Plan {
            path: path.to_path_buf(),
            entry: entry.map(|e| e.describe()),
            message,
        };
        if self.version != PLAN_VERSION {
            return Err(fail(
                None,
                format!(
                    "version {} is not supported (allowed: {PLAN_VERSION})",
                    self.version
                ),
            ));
        }
        if self.entries.is_empty() {
            return Err(fail(None, "the plan has no entries".into()));
        }
        if self.steps == 0 {
            return Err(fail(None, "steps = 0 is out of range: x >= 1".into()));
        }
        if !(1..=10_000).contains(&self.eval_episodes) {
            return Err(fail(
                None,
                format!(
                    "eval_episodes = {} is out of range: 1..=10000",
                    self.eval_episodes
                ),
            ));
        }
        self.shared_config(path)?;
        let mut runs = BTreeSet::new();
        for (i, e) in self.entries.iter().enumerate() {
            if e.index != i {
                return Err(fail(
                    Some(e),
                    format!("is at position {i}: indices must be 0, 1, 2, ... in order"),
                ));
            }
            if arms::arm(&e.arm).is_none() {
                return Err(fail(
                    Some(e),
                    format!("unknown arm {} (allowed: {})", e.arm, arms::names()),
                ));
            }
            for field in e.overrides.keys().chain(e.grid.keys()) {
                if matches!(field.as_str(), "train.seed" | "train.total_steps") {
                    return Err(fail(
                        Some(e),
                        format!("override {field}: set by the entry's seed and the plan's steps"),
                    ));
                }
                grid::check_field(self.task, field)
                    .map_err(|m| fail(Some(e), format!("override {m}")))?;
            }
            let rel = Path::new(&e.run);
            let plain =
                !e.run.is_empty() && rel.components().all(|c| matches!(c, Component::Normal(_)));
            if !plain {
                return Err(fail(Some(e), format!("run folder {:?} must be a relative path inside the sweep folder (no .., not absolute)", e.run)));
            }
            if !runs.insert(e.run.clone()) {
                return Err(fail(
                    Some(e),
                    format!("run folder {} is used by an earlier entry", e.run),
                ));
            }
            self.entry_config(e, path)?;
        }
        Ok(())
    }

    /// The content of a config file as the plan's shared config (checked
    /// when the plan is built).
    pub fn config_file(path: &Path) -> crate::Result<Mapping> {
        let text =
            std::fs::read_to_string(path).map_err(|source| crate::config::ConfigError::Read {
                path: path.display().to_string(),
                source,
            })?;
        match serde_yaml::from_str::<Value>(&text) {
            Ok(Value::Mapping(m)) => Ok(m),
            Ok(Value::Null) => Ok(Mapping::new()),
            Ok(_) => Err(crate::config::ConfigError::Parse {
                origin: path.display().to_string(),
                message: "expected a mapping of config sections".into(),
            }
            .into()),
            Err(e) => Err(crate::config::ConfigError::Parse {
                origin: path.display().to_string(),
                message: e.to_string(),
            }
            .into()),
        }
    }

    /// Loads and validates `DIR/plan.yaml`.
    pub fn load(dir: &Path) -> crate::Result<Plan> {
        let path = dir.join(PLAN_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                crate::Error::Usage(format!(
                    "{} is not a sweep folder (no {PLAN_FILE}; write one with `sweep plan`)",
                    dir.display()
                ))
            } else {
                crate::Error::io("read", &path, e)
            }
        })?;
        let plan: Plan = serde_yaml::from_str(&text).map_err(|e| SweepError::Plan {
            path: path.clone(),
            entry: None,
            message: e.to_string(),
        })?;
        plan.validate(&path)?;
        Ok(plan)
    }

    /// Writes the plan to `DIR/plan.yaml` atomically (creating DIR).
    pub fn save(&self, dir: &Path) -> crate::Result<PathBuf> {
        fsutil::create_dir_all(dir)?;
        let path = dir.join(PLAN_FILE);
        let mut text = String::from(
            "# A sweep plan (complexity-curriculum sweep plan). Entry i is run by\n\
             # `sweep run DIR --index i` (SLURM_ARRAY_TASK_ID under SLURM); its run\n\
             # folder is finished when it holds done.json.\n",
        );
        text.push_str(
            &serde_yaml::to_string(self).map_err(|e| crate::Error::Usage(e.to_string()))?,
        );
        fsutil::write_atomic(&path, text.as_bytes())?;
        Ok(path)
    }

    /// Adds the entries of `new` that this plan lacks (same run folder =
    /// same run), keeping every existing index. Refuses when the shared
    /// settings differ or a run folder would mean another run. Returns how
    /// many entries were added.
    pub fn extend(&mut self, new: Plan, path: &Path) -> Result<usize, SweepError> {
        let fail = |message: String| SweepError::Plan {
            path: path.to_path_buf(),
            entry: None,
            message,
        };
        let fixed = "a plan's task, steps, episodes and config are fixed: plan a new folder";
        if new.task != self.task {
            return Err(fail(format!(
                "is for task {}, not {} ({fixed})",
                self.task, new.task
            )));
        }
        if new.steps != self.steps {
            return Err(fail(format!(
                "has steps {}, not {} ({fixed})",
                self.steps, new.steps
            )));
        }
        if new.eval_episodes != self.eval_episodes {
            return Err(fail(format!(
                "has eval_episodes {}, not {} ({fixed})",
                self.eval_episodes, new.eval_episodes
            )));
        }
        if new.config != self.config {
            return Err(fail(format!(
                "has another config than the one given ({fixed})"
            )));
        }
        let mut added = 0;
        for mut e in new.entries {
            match self.entries.iter().find(|old| old.run == e.run) {
                Some(old)
                    if old.arm == e.arm
                        && old.seed == e.seed
                        && old.overrides == e.overrides
                        && old.grid == e.grid => {}
                Some(old) => {
                    return Err(SweepError::Plan {
                        path: path.to_path_buf(),
                        entry: Some(old.describe()),
                        message: format!("run folder {} would be reused by another run", old.run),
                    })
                }
                None => {
                    e.index = self.entries.len();
                    self.entries.push(e);
                    added += 1;
                }
            }
        }
        self.validate(path)?;
        Ok(added)
    }

    /// The sweep folder's run folder of `entry`.
    pub fn run_dir(&self, dir: &Path, entry: &PlanEntry) -> PathBuf {
        dir.join(&entry.run)
    }

    /// Arms in table order (as in [`ARMS`]), then any others.
    pub fn groups(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        let mut entries: Vec<&PlanEntry> = self.entries.iter().collect();
        entries.sort_by_key(|e| {
            ARMS.iter()
                .position(|a| a.name == e.arm)
                .unwrap_or(usize::MAX)
        });
        for e in entries {
            let g = e.group();
            if !out.contains(&g) {
                out.push(g);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(arms: &[&str], seeds: u64) -> PlanRequest {
        PlanRequest {
            task: TaskKind::PlanarReach,
            arms: arms.iter().map(|s| s.to_string()).collect(),
            seeds: (0..seeds).collect(),
            steps: 1000,
            eval_episodes: 10,
            grid: Vec::new(),
            config: Mapping::new(),
        }
    }

    #[test]
    fn a_plan_names_each_run_and_resolves_the_arms() {
        let p = Path::new("plan.yaml");
        let mut req = request(&["curriculum", "constant"], 2);
        req.grid = vec![GridAxis::parse(req.task, "ppo.learning_rate=3e-4,1e-3").unwrap()];
        let plan = Plan::build(&req, p).unwrap();
        assert_eq!(plan.entries.len(), 8);
        assert_eq!(plan.entries[1].run, "constant-learning_rate-0.0003-seed0");
        let c = plan.entry_config(&plan.entries[1], p).unwrap();
        assert!(!c.curriculum.enabled);
        assert_eq!(c.train.segments, 15);
        assert_eq!(c.ppo.learning_rate, 3e-4);
        assert_eq!((c.train.seed, c.train.total_steps), (0, 1000));
        // Round trip through YAML.
        let back: Plan = serde_yaml::from_str(&serde_yaml::to_string(&plan).unwrap()).unwrap();
        assert_eq!(back, plan);
    }

    #[test]
    fn more_seeds_later_add_only_the_new_entries() {
        let p = Path::new("plan.yaml");
        let mut plan = Plan::build(&request(&["curriculum", "constant"], 1), p).unwrap();
        let added = plan
            .extend(
                Plan::build(&request(&["curriculum", "constant"], 3), p).unwrap(),
                p,
            )
            .unwrap();
        assert_eq!((added, plan.entries.len()), (4, 6));
        assert_eq!(plan.entries[0].run, "curriculum-seed0");
        assert_eq!(plan.entries[5].run, "constant-seed2");
        let mut other = request(&["curriculum"], 1);
        other.steps = 2000;
        let e = plan.extend(Plan::build(&other, p).unwrap(), p).unwrap_err();
        assert!(e.to_string().contains("steps 1000, not 2000"), "{e}");
    }

    #[test]
    fn hand_edits_are_refused_naming_the_entry() {
        let p = Path::new("plan.yaml");
        let plan = Plan::build(&request(&["curriculum", "constant"], 1), p).unwrap();
        let mut bad = plan.clone();
        bad.entries[1].arm = "gapp".into();
        let e = bad.validate(p).unwrap_err().to_string();
        assert!(
            e.contains("entry 1 (gapp, seed 0)") && e.contains("unknown arm gapp"),
            "{e}"
        );
        let mut bad = plan.clone();
        bad.entries[0]
            .overrides
            .insert("ppo.learning_rate".into(), Value::from(-1.0));
        let e = bad.validate(p).unwrap_err().to_string();
        assert!(
            e.contains("entry 0") && e.contains("ppo.learning_rate"),
            "{e}"
        );
        let mut bad = plan.clone();
        bad.entries[1].run = "../elsewhere".into();
        assert!(bad.validate(p).unwrap_err().to_string().contains("entry 1"));
        let mut bad = plan;
        bad.entries.clear();
        assert!(bad
            .validate(p)
            .unwrap_err()
            .to_string()
            .contains("no entries"));
        assert!(Plan::build(&request(&["lowest"], 1), p)
            .unwrap_err()
            .to_string()
            .contains("unknown arm lowest"));
    }
}
