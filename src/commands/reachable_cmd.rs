//! `reachable`: the share of reaching targets some open-loop policy (a
//! constant action, or a two-phase one) brings the tip to (the search is
//! `crate::reachable`).

use super::{json_line, load_config, segments_arg, task_arg, Out};
use crate::error::Result;
use crate::reachable::{reachable_with, ReachableSpec, TwoPhaseSpec};
use crate::task::TaskKind;
use std::path::PathBuf;

/// `reachable`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct ReachableArgs {
    /// Task (planar_reach or planar_reach_obstacle).
    #[arg(long, value_parser = task_arg(), default_value = "planar_reach")]
    pub task: TaskKind,
    /// Segments per actuator.
    #[arg(long, default_value_t = 5, value_parser = segments_arg())]
    pub segments: usize,
    /// Constant actions per actuator on a grid over the reachable torques (2..=21).
    #[arg(long, default_value_t = 9)]
    pub grid: usize,
    /// Targets drawn from the task's distribution.
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub targets: u64,
    /// Seed of the targets and the noise draws.
    #[arg(long, default_value_t = 12345)]
    pub seed: u64,
    /// Also two-phase actions switching at these action steps
    /// (comma-separated, each 1..episode_steps): a first command held until
    /// the switch, another after.
    #[arg(long, value_delimiter = ',')]
    pub two_phase: Vec<usize>,
    /// Two-phase: grid points per actuator of the first command, over what
    /// the ramp reaches by the switch (2..=9).
    #[arg(long, default_value_t = 3)]
    pub first_grid: usize,
    /// Two-phase: grid points per actuator of the second command (2..=15).
    #[arg(long, default_value_t = 5)]
    pub then_grid: usize,
    /// Under the task's action noise: noise draws per candidate to choose
    /// it, and as many again to score it (0 = noise free only; 0..=1000).
    #[arg(long, default_value_t = 4)]
    pub draws: usize,
    /// Under the task's action noise: nearest noise-free candidates per
    /// target tried (1..=64).
    #[arg(long, default_value_t = 3)]
    pub candidates: usize,
    /// Config file merged over the task's defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// PNG of the targets, reachable or not, and the final tips.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// CSV of every target: lateral_cm, along_cm, constant and best success share.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Searches and prints the summary, the files written and the JSON report.
pub fn run(args: &ReachableArgs, out: Out) -> Result<()> {
    let config = load_config(args.task, args.config.as_deref())?;
    let spec = ReachableSpec {
        segments: args.segments,
        grid: args.grid,
        targets: args.targets as usize,
        seed: args.seed,
        two_phase: (!args.two_phase.is_empty()).then(|| TwoPhaseSpec {
            switch_steps: args.two_phase.clone(),
            first_grid: args.first_grid,
            then_grid: args.then_grid,
        }),
        draws: args.draws,
        candidates: args.candidates,
    };
    let (r, outcomes) = reachable_with(&config, &spec, args.plot.as_deref())?;
    out(&r.summary());
    if let Some(p) = &args.plot {
        out(&format!("wrote {}", p.display()));
    }
    if let Some(p) = &args.csv {
        let mut text = String::from("lateral_cm,along_cm,constant_success,best_success\n");
        for o in &outcomes {
            text += &format!(
                "{:.4},{:.4},{},{}\n",
                100.0 * o.target_m[0],
                100.0 * o.target_m[1],
                o.constant,
                o.best
            );
        }
        crate::fsutil::write_atomic(p, text.as_bytes())?;
        out(&format!("wrote {}", p.display()));
    }
    out(&json_line(&r)?);
    Ok(())
}
