//! Every CLI command as a library function (main.rs only parses and prints).

pub mod bench_env;
pub mod bench_train;
pub mod cli;
pub mod compare;
mod compare_levels;
mod compare_plot;
mod compare_stages;
pub mod eval;
pub mod export;
pub mod fidelity;
pub mod interrupt;
pub mod mjcf;
pub mod reachable;
pub mod render;
pub mod sweep;
pub mod timestamp;
pub mod train;

use crate::config::Config;
use crate::error::Result;
use crate::task::TaskKind;
use std::path::Path;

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

/// A bar over `len` items named `what` ("episodes"), with rate and ETA, for
/// the commands that run long loops.
pub(crate) fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    let template = format!("{{bar:40}} {{pos}}/{{len}} {what}, {{per_sec}}, eta {{eta}}");
    bar.set_style(
        indicatif::ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}
