//! `train`: the loop a run folder is trained by, with its progress bar,
//! stage switches, checkpoints, plots and Ctrl-C.

use super::{TrainOptions, TrainSummary, Trainer};
use crate::config::Config;
use crate::curriculum::StageProgress;
use crate::error::Result;
use crate::run::RunDir;
use indicatif::{ProgressBar, ProgressStyle};
use std::sync::atomic::Ordering;

/// Trains `config` into `run`. A fresh run writes `config.yaml`; a resumed
/// one reads its checkpoint and continues step count, metrics and schedule.
pub fn train(config: &Config, run: &RunDir, opts: &TrainOptions) -> Result<TrainSummary> {
    let mut t = Trainer::new(config, run, opts.resume)?;
    if opts.announce {
        let from = t.resumed_from().map_or(String::new(), |p| {
            format!(" (resuming from {}, step {})", p.display(), t.step())
        });
        eprintln!(
            "training {} for {} steps into {}{from}",
            config.task,
            config.train.total_steps,
            run.root().display()
        );
    }
    let bar = progress_bar(opts.progress, config.train.total_steps, t.step());
    if let Some(note) = t.take_resume_note() {
        bar.println(note);
    }
    let mut interrupted = false;
    while !t.finished() {
        let row = t.run_update()?;
        bar.set_position(row.step.min(config.train.total_steps));
        bar.set_message(format!(
            "N={} {:.0} steps/s  return {:.1}  success {:.0}%",
            row.segments,
            row.steps_per_s,
            row.mean_return,
            100.0 * row.success_rate
        ));
        let switch = t.schedule.observe(StageProgress {
            eval_top_success: row.eval_top_success,
            eval_top_return: row.eval_top_return,
            eval_current_success: row.eval_current_success,
            ..StageProgress::training(row.step, row.mean_return, row.success_rate)
        });
        interrupted = opts.interrupt.load(Ordering::SeqCst);
        let last = t.finished();
        let u = t.updates();
        if switch && !last {
            if t.rollout_in_flight() {
                bar.println(format!(
                    "step {}: the rollout collected during the last update (N = {}) is dropped at the switch",
                    row.step,
                    t.schedule().segments()
                ));
            }
            t.advance_stage()?;
            bar.println(format!(
                "step {}: stage {} -> N = {}",
                row.step,
                t.schedule().stage(),
                t.schedule().segments()
            ));
        }
        if last || interrupted || switch || u % config.train.checkpoint_every_updates == 0 {
            t.checkpoint()?;
        }
        if last || interrupted || switch || u % config.train.plot_every_updates == 0 {
            t.plot()?;
        }
        if interrupted {
            if t.rollout_in_flight() {
                bar.println(format!(
                    "stopping at update {u}: the rollout collected during it is not kept \
                     (--resume collects afresh)"
                ));
            }
            break;
        }
    }
    bar.finish_and_clear();
    let session_s = t.session.elapsed().as_secs_f64();
    Ok(TrainSummary {
        steps: t.step(),
        updates: t.updates(),
        wall_s: t.wall_s(),
        learner_share: if session_s > 0.0 {
            t.learner_s / session_s
        } else {
            0.0
        },
        last: t
            .history()
            .iter()
            .rev()
            .find(|r| r.episodes > 0)
            .or_else(|| t.history().last())
            .cloned(),
        interrupted,
    })
}

fn progress_bar(show: bool, total: u64, at: u64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:30}] {pos}/{len} steps (eta {eta}) {msg}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_position(at);
    bar
}
