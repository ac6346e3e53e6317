//! One module per CLI command (`<command>_cmd.rs`): its
//! `#[derive(clap::Args)]` struct and the `run` function that takes it,
//! calls the library and hands its lines to `out` (main.rs prints them). No
//! analysis here: that lives in the library modules the commands call.
//!
//! Naming rule: a command's module is `<command>_cmd`, so no module here
//! shares a name with the library module it drives (`train_cmd` calls
//! `crate::train`).

pub mod arc_cmd;
pub mod bench_env_cmd;
pub mod bench_train_cmd;
pub mod bench_update_cmd;
pub mod compare_cmd;
pub mod diagnose_cmd;
pub mod eval_cmd;
pub mod export_cmd;
pub mod fidelity_cmd;
mod interrupt;
pub mod layout_cmd;
pub mod mjcf_cmd;
pub mod plot_cmd;
pub mod reachable_cmd;
pub mod render_cmd;
pub mod sweep_cmd;
mod timestamp;
pub mod train_cmd;

use crate::arm::MAX_SEGMENTS;
use crate::config::Config;
use crate::error::Result;
use crate::mujoco::Integrator;
use crate::task::TaskKind;
use clap::builder::{PossibleValue, PossibleValuesParser, RangedU64ValueParser, TypedValueParser};
use std::ffi::OsStr;
use std::path::Path;
use std::str::FromStr;

/// Where a command's result lines go: main.rs prints each to stdout (a
/// test may collect them).
pub type Out<'a> = &'a mut dyn FnMut(&str);

/// The task's defaults, merged with the file `path` when given (`--config`).
pub fn load_config(task: TaskKind, path: Option<&Path>) -> Result<Config> {
    Ok(match path {
        Some(p) => Config::load(p, Some(task))?,
        None => Config::default_for(task),
    })
}

/// One JSON line of a report (what the commands print last).
pub fn json_line<T: serde::Serialize>(report: &T) -> Result<String> {
    serde_json::to_string(report).map_err(|e| crate::Error::Usage(e.to_string()))
}

/// `--segments`: 1..=MAX_SEGMENTS, checked by clap with the range in the message.
pub fn segments_arg() -> RangedU64ValueParser<usize> {
    RangedU64ValueParser::<usize>::new().range(1..=MAX_SEGMENTS as u64)
}

/// `--seeds`: a count, a range or a list of seeds ([`crate::sweep::parse_seeds`]).
pub fn seeds_arg(text: &str) -> std::result::Result<crate::sweep::Seeds, String> {
    text.parse()
}

/// `--task`: a task by name (`TaskKind: FromStr`), its description beside
/// it in `--help`.
pub fn task_arg() -> NamedChoice<TaskKind> {
    NamedChoice(
        TaskKind::ALL
            .iter()
            .map(|t| (t.name(), t.about(), *t))
            .collect(),
    )
}

/// `--integrator`: an integrator by name (`Integrator: FromStr`).
pub fn integrator_arg() -> NamedChoice<Integrator> {
    NamedChoice(
        Integrator::ALL
            .iter()
            .map(|i| (i.name(), i.about(), *i))
            .collect(),
    )
}

/// A value parser over a library enum that parses with `FromStr`: clap
/// lists the names (with their one-line help) and refuses others, with the
/// same help and messages as `clap::ValueEnum` gives.
#[derive(Clone)]
pub struct NamedChoice<T>(Vec<(&'static str, &'static str, T)>);

impl<T: FromStr + Clone + Send + Sync + 'static> TypedValueParser for NamedChoice<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> std::result::Result<T, clap::Error> {
        let names = PossibleValuesParser::new(self.possible());
        let name = names.parse_ref(cmd, arg, value)?;
        name.parse::<T>()
            .map_err(|_| clap::Error::new(clap::error::ErrorKind::InvalidValue).with_cmd(cmd))
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(self.possible().into_iter()))
    }
}

impl<T> NamedChoice<T> {
    fn possible(&self) -> Vec<PossibleValue> {
        self.0
            .iter()
            .map(|(name, about, _)| PossibleValue::new(*name).help(*about))
            .collect()
    }
}
