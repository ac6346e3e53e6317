//! Every CLI command as a library function (main.rs only parses and prints).

pub mod bench_env;
pub mod compare;
mod compare_plot;
pub mod export;
pub mod fidelity;
pub mod mjcf;
pub mod reachable;
pub mod sweep;
pub mod timestamp;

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
