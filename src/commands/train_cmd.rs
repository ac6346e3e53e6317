//! `train`: a fresh run from a task's defaults (and flags), or `--resume`
//! of a run folder; Ctrl-C finishes the update and checkpoints.

use super::interrupt::interrupt_on_ctrl_c;
use super::timestamp::utc_timestamp;
use super::{segments_arg, task_arg, Out};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::run::RunDir;
use crate::task::TaskKind;
use crate::train::{train, TrainOptions, TrainSummary};
use std::path::PathBuf;

/// `train`'s flags.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct TrainArgs {
    /// Task.
    #[arg(long, value_parser = task_arg(), required_unless_present = "resume")]
    pub task: Option<TaskKind>,
    /// Train at this constant N (segments per actuator) instead of the curriculum.
    #[arg(long, value_parser = segments_arg())]
    pub segments: Option<usize>,
    /// Environment steps to train for (overrides train.total_steps).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Seed (overrides train.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Config file merged over the task's defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run folder (default runs/<task>-<UTC timestamp>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Env worker threads (overrides train.env_threads).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub threads: Option<u64>,
    /// Stop when learned: end once the top-N evaluation has scored at least
    /// this success fraction, 0 < S <= 1 (0.9 = 90 %), at --until-evals
    /// evaluations in a row (overrides train.until_success).
    #[arg(long, value_name = "S", value_parser = until_arg, conflicts_with = "no_until")]
    pub until: Option<f64>,
    /// Consecutive evaluations at --until or above that end the run
    /// (overrides train.until_evals; default 3).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub until_evals: Option<u64>,
    /// Train the whole budget even if the config (or the resumed run's)
    /// sets train.until_success.
    #[arg(long)]
    pub no_until: bool,
    /// Continue the run in this folder from its last checkpoint.
    #[arg(long, conflicts_with_all = ["task", "config", "out", "segments", "seed"])]
    pub resume: Option<PathBuf>,
    /// Hide the progress bar (library callers; the CLI shows it on a terminal).
    #[arg(skip)]
    pub quiet: bool,
}

/// What `train` reports.
#[derive(Debug, Clone)]
pub struct TrainReport {
    /// The run folder.
    pub run: PathBuf,
    /// Steps, wall time, last metrics, whether Ctrl-C stopped it.
    pub summary: TrainSummary,
}

impl TrainReport {
    /// The result line (none before the first update).
    pub fn summary_line(&self) -> Option<String> {
        let s = &self.summary;
        s.last.as_ref().map(|last| {
            format!(
                "{} steps in {:.0} s ({} updates): last return {:.1}, success {:.0}%, final distance {:.2} cm; learner share of wall time {:.0}%; {}",
                s.steps,
                s.wall_s,
                s.updates,
                last.mean_return,
                100.0 * last.success_rate,
                last.mean_final_distance_cm,
                100.0 * s.learner_share,
                s.stopped.describe()
            )
        })
    }

    /// The error to end with when Ctrl-C stopped the run: how to continue.
    pub fn interrupted(&self) -> Option<Error> {
        self.summary.interrupted.then(|| {
            Error::Interrupted(format!(
                "checkpoint written; continue with: complexity-curriculum train --resume {}",
                self.run.display()
            ))
        })
    }
}

/// `--until`: a success fraction in (0, 1], named with its range when not.
fn until_arg(text: &str) -> std::result::Result<f64, String> {
    let allowed = "a success fraction 0 < S <= 1 (0.9 = 90 %)";
    let s: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number; {allowed}"))?;
    if s > 0.0 && s <= 1.0 {
        Ok(s)
    } else {
        Err(format!("{s} is out of range; {allowed}"))
    }
}

/// `--steps`, `--threads` and the stop rule's flags, which a resumed run
/// may change too.
fn apply_run_flags(config: &mut Config, args: &TrainArgs) {
    if let Some(s) = args.steps {
        config.train.total_steps = s;
    }
    if let Some(t) = args.threads {
        config.train.env_threads = t as usize;
    }
    if args.no_until {
        config.train.until_success = None;
    }
    if let Some(s) = args.until {
        config.train.until_success = Some(s);
    }
    if let Some(k) = args.until_evals {
        config.train.until_evals = k as usize;
    }
}

/// Resolves the config and run folder, installs the Ctrl-C handler and
/// trains (saying what and where on stderr).
pub fn run_train(args: &TrainArgs) -> Result<TrainReport> {
    let (mut config, run) = match &args.resume {
        Some(dir) => {
            let run = RunDir::open(dir)?;
            (Config::load_run_unvalidated(&run.config_path())?, run)
        }
        None => {
            let task = args
                .task
                .ok_or_else(|| Error::Usage("--task is required".into()))?;
            let mut config = match &args.config {
                Some(p) => Config::load_unvalidated(p, Some(task))?,
                None => Config::default_for(task),
            };
            if let Some(n) = args.segments {
                // A constant N replaces the curriculum.
                config.train.segments = n;
                config.curriculum.enabled = false;
            }
            if let Some(s) = args.seed {
                config.train.seed = s;
            }
            apply_run_flags(&mut config, args);
            // The one check of the config on this path (before anything is written).
            config.validate()?;
            if let Some(note) = crate::transfer::advice(&config) {
                eprintln!("{note}");
            }
            let out = args.out.clone().unwrap_or_else(|| {
                PathBuf::from("runs").join(format!("{}-{}", task.name(), utc_timestamp()))
            });
            (config, RunDir::create(&out)?)
        }
    };
    if args.resume.is_some() {
        apply_run_flags(&mut config, args);
        config.validate()?;
    }
    let interrupt = interrupt_on_ctrl_c(
        "Ctrl-C: finishing this update and writing a checkpoint (Ctrl-C again to stop now)",
        Some("second Ctrl-C: stopping now (the last checkpoint is intact)"),
    );
    let opts = TrainOptions {
        resume: args.resume.is_some(),
        progress: !args.quiet,
        announce: true,
        interrupt,
    };
    let summary = train(&config, &run, &opts)?;
    Ok(TrainReport {
        run: run.root().to_path_buf(),
        summary,
    })
}

/// Trains and prints the result line and the run folder (then the
/// interruption, as an error, when Ctrl-C stopped it).
pub fn run(args: &TrainArgs, out: Out) -> Result<()> {
    let report = run_train(args)?;
    if let Some(line) = report.summary_line() {
        out(&line);
    }
    out(&format!("run folder: {}", report.run.display()));
    match report.interrupted() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
