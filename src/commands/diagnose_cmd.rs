//! `diagnose`: why a run stalls, from its run folder (the analysis is
//! `crate::diagnose`): its learning signals over training and where its
//! policy fails, for one run or several side by side (a stalled and a good
//! one).

use super::{json_line, segments_arg, Out};
use crate::diagnose::{diagnose_run, draw_failures, draw_signals, markdown, DiagnoseOptions};
use crate::error::{Error, Result};
use crate::task::TaskKind;
use std::path::PathBuf;

/// `diagnose`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct DiagnoseArgs {
    /// Run folder; give it twice or more to set runs side by side.
    #[arg(long, required = true)]
    pub run: Vec<PathBuf>,
    /// Segments per actuator to evaluate the policies at (each run's top N
    /// when omitted).
    #[arg(long, value_parser = segments_arg())]
    pub segments: Option<usize>,
    /// Episodes to evaluate each policy on (the failure map's points).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub episodes: u64,
    /// Seed of the evaluation episodes.
    #[arg(long, default_value_t = 12345)]
    pub seed: u64,
    /// Checkpoint file name in each run's checkpoints/ (the newest when
    /// omitted; `best.safetensors` for the best the yardstick saw).
    #[arg(long)]
    pub checkpoint: Option<String>,
    /// Env worker threads.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub threads: u64,
    /// Where to write the figures: `<OUT>-signals.png` and
    /// `<OUT>-failures.png` (default: the first run's plots/diagnosis).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Diagnoses the runs, draws the two figures and prints the summary table,
/// the figures' paths and one JSON line per run.
pub fn run(args: &DiagnoseArgs, out: Out) -> Result<()> {
    let opts = DiagnoseOptions {
        segments: args.segments,
        episodes: args.episodes as usize,
        seed: args.seed,
        threads: args.threads as usize,
        checkpoint: args.checkpoint.clone(),
    };
    let bar = crate::progress::bar(args.run.len() as u64, "runs");
    let mut runs = Vec::with_capacity(args.run.len());
    for root in &args.run {
        runs.push(diagnose_run(root, &opts)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let task: TaskKind = runs[0]
        .task
        .parse()
        .map_err(|e| Error::Usage(format!("{e}")))?;
    if let Some(other) = runs.iter().find(|r| r.task != runs[0].task) {
        return Err(Error::Usage(format!(
            "diagnose sets runs of one task side by side: {} is {}, {} is {}",
            runs[0].run.display(),
            runs[0].task,
            other.run.display(),
            other.task
        )));
    }
    let prefix = match &args.out {
        Some(p) => p.clone(),
        None => args.run[0].join("plots").join("diagnosis"),
    };
    if let Some(dir) = prefix.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io("create", dir, e))?;
    }
    let with = |suffix: &str| {
        let mut name = prefix.file_name().unwrap_or_default().to_os_string();
        name.push(suffix);
        prefix.with_file_name(name)
    };
    let (signals, failures) = (with("-signals.png"), with("-failures.png"));
    draw_signals(&runs, &signals)?;
    draw_failures(&runs, task, &failures)?;
    let episodes = with("-episodes.csv");
    crate::fsutil::write_atomic(&episodes, episodes_csv(&runs, task).as_bytes())?;
    out(&markdown(&runs));
    out(&format!(
        "figures: {} (learning signals), {} (where the policy fails); every episode: {}",
        signals.display(),
        failures.display(),
        episodes.display()
    ));
    for r in &runs {
        out(&json_line(r)?);
    }
    Ok(())
}

/// Every evaluated episode of every run, one CSV row each: the run, where
/// it started (the failure map's point, cm), success and final distance.
fn episodes_csv(runs: &[crate::diagnose::RunDiagnosis], task: TaskKind) -> String {
    let mut text = String::from("run,start_lateral_cm,start_along_cm,success,final_distance_cm\n");
    for r in runs {
        for e in &r.episodes {
            let [x, y] = crate::diagnose::start_point(task, &e.start_obs).unwrap_or([f64::NAN; 2]);
            text += &format!(
                "{},{x:.4},{y:.4},{},{:.4}\n",
                r.run.display(),
                u8::from(e.success),
                e.final_distance_cm
            );
        }
    }
    text
}
