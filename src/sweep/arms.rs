//! The arms a comparison trains: each a named set of config overrides,
//! resolved against the sweep's config when a plan is written. Adding an arm
//! is one row of [`ARMS`].

use crate::config::Config;
use serde_yaml::Value;

/// One arm: a name and the config fields it sets (dotted paths).
#[derive(Debug, Clone, Copy)]
pub struct Arm {
    /// The name used in `--arms`, plan entries, run folders and tables.
    pub name: &'static str,
    /// One line for `--help` and error messages.
    pub about: &'static str,
    /// The overrides it applies on top of the sweep's config.
    pub overrides: fn(&Config) -> Vec<(&'static str, Value)>,
}

/// Every arm, in the order tables list them.
#[rustfmt::skip]
pub const ARMS: &[Arm] = &[
    Arm { name: "curriculum", about: "the config's fidelity curriculum", overrides: curriculum },
    Arm { name: "constant", about: "curriculum off, constant N at its top stage", overrides: constant },
];

/// The arm called `name`.
pub fn arm(name: &str) -> Option<&'static Arm> {
    ARMS.iter().find(|a| a.name == name)
}

/// The arms' names, comma-separated (for messages).
pub fn names() -> String {
    ARMS.iter().map(|a| a.name).collect::<Vec<_>>().join(", ")
}

/// The curriculum's top N (the fidelity every arm is judged at).
pub fn top_n(config: &Config) -> usize {
    config
        .curriculum
        .stages
        .last()
        .copied()
        .unwrap_or(config.train.segments)
}

fn curriculum(_: &Config) -> Vec<(&'static str, Value)> {
    vec![("curriculum.enabled", Value::Bool(true))]
}

fn constant(config: &Config) -> Vec<(&'static str, Value)> {
    vec![
        ("curriculum.enabled", Value::Bool(false)),
        ("train.segments", Value::from(top_n(config) as u64)),
    ]
}
