//! `arc`: a free arm's tip under a pure moment against the closed-form arc,
//! at several N (the analysis is `crate::fidelity::arc`).

use super::{json_line, load_config, Out};
use crate::arm::Axis;
use crate::error::{Error, Result};
use crate::fidelity::arc::{arc_table, free_tip_under_moment};
use crate::task::TaskKind;
use std::path::PathBuf;

/// Which axis carries the moment.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisArg {
    /// The first axis (the planar arm's only one; a finger's closing axis).
    Bend,
    /// A finger's side axis.
    Side,
}

/// `arc`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct ArcArgs {
    /// Task whose (first) arm is bent.
    #[arg(long)]
    pub task: TaskKind,
    /// Segments per actuator, comma-separated (each 1..=23).
    #[arg(long, value_delimiter = ',', default_value = "2,5,10,20")]
    pub segments: Vec<usize>,
    /// Axis of the moment.
    #[arg(long, value_enum, default_value_t = AxisArg::Bend)]
    pub axis: AxisArg,
    /// The moment, fraction of the axis's full torque (-1..=1).
    #[arg(long, default_value_t = 0.3, allow_negative_numbers = true)]
    pub fraction: f64,
    /// Config file (the task's defaults otherwise).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// Prints the table and one JSON line of the rows.
pub fn run(args: &ArcArgs, out: Out) -> Result<()> {
    let config = load_config(args.task, args.config.as_deref())?;
    if let Some(&n) = args
        .segments
        .iter()
        .find(|&&n| n == 0 || n > crate::arm::MAX_SEGMENTS)
    {
        return Err(Error::Usage(format!(
            "--segments {n} is out of range: allowed 1..={}",
            crate::arm::MAX_SEGMENTS
        )));
    }
    let axis = match args.axis {
        AxisArg::Bend => Axis::Bend,
        AxisArg::Side => Axis::Side,
    };
    let rows = free_tip_under_moment(&config, &args.segments, axis, args.fraction)?;
    out(&arc_table(&rows));
    out(&json_line(&rows)?);
    Ok(())
}
