//! `fidelity`: one physics setting judged against the 0.1 ms reference, the
//! sweep over every step and integrator behind the default table, the
//! divergence check over many random episodes, every coarser N against the
//! top N, and (`--contact --run DIR`) a trained policy's contact with the
//! block across N.

use super::{integrator_arg, json_line as json, load_config, segments_arg, task_arg, Out};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::eval::load_policy;
use crate::fidelity::{self, AcrossNRow, FidelityReport, SweepRow, DEFAULT_SEEDS};
use crate::mujoco::Integrator;
use crate::progress;
use crate::run::RunDir;
use crate::task::TaskKind;
use std::path::{Path, PathBuf};

/// `fidelity`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct FidelityArgs {
    /// Task (with --contact: the run's).
    #[arg(long, value_parser = task_arg(), required_unless_present = "contact")]
    pub task: Option<TaskKind>,
    /// Segments per actuator (with --contact: the N the policy's reference
    /// episodes run at, the run's top N when omitted).
    #[arg(long, value_parser = segments_arg(), required_unless_present = "contact")]
    pub segments: Option<usize>,
    /// Physics step to judge, s (must divide the action time; the
    /// config's step at this N when omitted).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Integrator (the config's when omitted).
    #[arg(long, value_parser = integrator_arg())]
    pub integrator: Option<Integrator>,
    /// Seed of the random action sequence.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Perturbed runs of each classified episode for the floor (around the
    /// obstacle and on the hand): an episode is chaotic when any of them
    /// turns it another way; the report names the differing episodes none
    /// explains. Each costs a reference run of every episode (the hand at
    /// N=10: ~15 s).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=64), conflicts_with_all = ["sweep", "across_n", "divergence", "contact"])]
    pub floor_perturbations: u64,
    /// Judge every step dividing the action time with every integrator
    /// and benchmark the faithful ones (minutes at N=20).
    #[arg(long, conflicts_with_all = ["dt", "integrator"])]
    pub sweep: bool,
    /// Judge every N below --segments (the top N) against it, each at the
    /// config's own physics, and name the cheapest within a tenth of the
    /// success radius (the `low` arm of `compare`).
    #[arg(long, conflicts_with_all = ["dt", "integrator", "sweep"])]
    pub across_n: bool,
    /// Run this many random episodes at the config's setting and count
    /// divergences.
    #[arg(long, value_name = "EPISODES", conflicts_with_all = ["dt", "integrator"])]
    pub divergence: Option<usize>,
    /// Config file (task defaults otherwise; with --contact, merged over the
    /// run's config).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// A trained pushing (or hand) policy's contact with the block (the
    /// cube): its episodes at
    /// --segments against the same starts at every N of --at, open loop
    /// (its actions replayed) and closed loop (the policy acting there);
    /// tables, a JSON line and a figure (needs --run).
    #[arg(long, requires = "run", conflicts_with_all = ["dt", "integrator", "sweep", "across_n", "divergence"])]
    pub contact: bool,
    /// The run folder whose newest checkpoint --contact plays (its config's
    /// physics at every N).
    #[arg(long, requires = "contact")]
    pub run: Option<PathBuf>,
    /// With --contact: the N to compare with (default 2, 5, 10, 20 and the
    /// N the run trained at, without --segments).
    #[arg(long, value_delimiter = ',', value_parser = segments_arg(), requires = "contact")]
    pub at: Vec<usize>,
    /// With --contact: episodes per N.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u64).range(1..=10_000), requires = "contact")]
    pub episodes: u64,
    /// With --contact: the figure's file (default RUN/plots/contact-nNN.png).
    #[arg(long, requires = "contact")]
    pub plot: Option<PathBuf>,
}

/// Judges what the flags ask for and prints the tables and JSON lines.
pub fn run(args: &FidelityArgs, out: Out) -> Result<()> {
    if let Some(dir) = args.run.as_deref().filter(|_| args.contact) {
        return run_contact(args, dir, out);
    }
    let (Some(task), Some(segments)) = (args.task, args.segments) else {
        return Err(Error::Usage("--task and --segments are required".into()));
    };
    let classified = [TaskKind::PlanarReachObstacle, TaskKind::InHandManipulation];
    if args.floor_perturbations > 1 && !classified.contains(&task) {
        return Err(Error::Usage(format!(
            "--floor-perturbations applies to the tasks whose episodes have an outcome ({}), not {task}",
            classified.map(TaskKind::name).join(", ")
        )));
    }
    let config = load_config(task, args.config.as_deref())?;
    let mode = FidelityMode::from_flags(
        args.sweep,
        args.across_n,
        args.divergence,
        args.dt,
        args.integrator,
        args.seed,
        args.floor_perturbations as usize,
    )?;
    out(&run_fidelity(&config, segments, mode)?);
    Ok(())
}

/// `--contact --run DIR`: the contact report of the policy the run hands
/// over, under the run's config (with `--config` merged over it: a contact
/// or step experiment on the same policy).
fn run_contact(args: &FidelityArgs, dir: &Path, out: Out) -> Result<()> {
    let mut policy = load_policy(dir, None)?;
    let config = match &args.config {
        Some(p) => Config::load_over(&policy.config, p)?,
        None => policy.config.clone(),
    };
    if args.task.is_some_and(|t| t != config.task) {
        return Err(Error::Usage(format!(
            "--task: {} trained {}",
            dir.display(),
            config.task
        )));
    }
    let top = args.segments.unwrap_or_else(|| config.top_segments());
    let at: Vec<usize> = if args.at.is_empty() {
        let mut v = vec![2, 5, 10, 20, policy.meta.segments];
        v.sort_unstable();
        v.dedup();
        v.retain(|&n| n != top);
        v
    } else {
        args.at.clone()
    };
    let episodes = args.episodes as usize;
    let bar = progress::bar((episodes * (1 + at.len())) as u64, "episodes");
    let mut act = |obs: &[f32]| Ok(policy.learner.act(obs, true)?.actions);
    let report =
        fidelity::contact_report(&config, top, &at, episodes, args.seed, &mut act, || {
            bar.inc(1)
        })?;
    bar.finish_and_clear();
    let plot = args.plot.clone().unwrap_or_else(|| {
        // load_policy opened the folder: it is a run folder.
        RunDir::open(dir)
            .map(|r| r.plots_dir())
            .unwrap_or_else(|_| dir.join("plots"))
            .join(format!("contact-n{top:02}.png"))
    });
    fidelity::draw_contact_report(&report, &plot)?;
    out(report.markdown().trim_end());
    out(&format!("wrote {}", plot.display()));
    out(&json(&report)?);
    Ok(())
}

/// What the command does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FidelityMode {
    /// Judge one step (the config's at this N when `None`) and integrator.
    One {
        /// Physics step, s.
        dt_s: Option<f64>,
        /// Integrator (the config's when `None`).
        integrator: Option<Integrator>,
        /// First random-action seed.
        seed: u64,
        /// Perturbations per classified episode for the floor.
        floor_perturbations: usize,
    },
    /// Every step dividing the action time with every integrator.
    Sweep,
    /// Every coarser N against this one (the top N), each with the config's
    /// own physics, and the cheapest within a tenth of the success radius.
    AcrossN,
    /// The config's setting at this N over this many random episodes.
    Divergence {
        /// Episodes to run.
        episodes: usize,
        /// Seed of the episodes.
        seed: u64,
    },
}

impl FidelityMode {
    /// The mode the flags ask for: `--sweep`, `--divergence EPISODES`, or
    /// one setting (`--dt`, `--integrator`, `--floor-perturbations`).
    pub fn from_flags(
        sweep: bool,
        across_n: bool,
        divergence: Option<usize>,
        dt_s: Option<f64>,
        integrator: Option<Integrator>,
        seed: u64,
        floor_perturbations: usize,
    ) -> Result<FidelityMode> {
        match (sweep, across_n, divergence) {
            (true, true, _) | (true, _, Some(_)) | (_, true, Some(_)) => Err(Error::Usage(
                "--sweep, --across-n and --divergence are separate runs: give one".into(),
            )),
            (true, false, None) => Ok(FidelityMode::Sweep),
            (false, true, None) => Ok(FidelityMode::AcrossN),
            (false, false, Some(episodes)) => Ok(FidelityMode::Divergence { episodes, seed }),
            (false, false, None) => Ok(FidelityMode::One {
                dt_s,
                integrator,
                seed,
                floor_perturbations,
            }),
        }
    }
}

/// One readable line of a report.
pub fn summary_line(r: &FidelityReport) -> String {
    let block = r
        .block_rms_mm
        .map(|b| {
            format!(
                "; block RMS {b:.4} mm, max {:.4} mm, travel {:.1} mm",
                r.block_max_mm.unwrap_or(0.0),
                r.block_travel_mm.unwrap_or(0.0)
            )
        })
        .unwrap_or_default();
    let yaw = r
        .yaw_rms_deg
        .map(|y| {
            format!(
                "; cube yaw RMS {y:.3} deg, max {:.3} deg, turn {:.1} deg",
                r.yaw_max_deg.unwrap_or(0.0),
                r.yaw_travel_deg.unwrap_or(0.0)
            )
        })
        .unwrap_or_default();
    let outcome = r
        .outcome
        .as_ref()
        .map(|o| {
            format!(
                "; {} differ in {:.1} % of {} episodes (floor {:.1} %{}){}{}",
                if r.outcome_gates {
                    "outcomes"
                } else {
                    "cube fates"
                },
                100.0 * o.differs_share,
                o.episodes,
                100.0 * o.floor_share,
                if o.floor_perturbations > 1 {
                    format!(" over {} perturbations each", o.floor_perturbations)
                } else {
                    String::new()
                },
                if o.differing.is_empty() {
                    String::new()
                } else if o.floor_perturbations > 1 {
                    format!(
                        ", set apart: {}; not the floor's: {}",
                        o.differing.join(", "),
                        if o.unexplained.is_empty() {
                            "none".to_string()
                        } else {
                            o.unexplained.join(", ")
                        }
                    )
                } else {
                    format!(", set apart: {}", o.differing.join(", "))
                },
                if r.outcome_gates {
                    ""
                } else {
                    " (reported, not judged)"
                }
            )
        })
        .unwrap_or_default();
    format!(
        "{} N={} dt {} s {}: backbone RMS {:.4} mm, max {:.4} mm{block}{yaw}{outcome}{} -> {}",
        r.task,
        r.segments,
        r.physics_dt_s,
        r.integrator,
        r.backbone_rms_mm,
        r.backbone_max_mm,
        if r.diverged { ", diverged" } else { "" },
        if r.faithful {
            "faithful"
        } else {
            "NOT faithful"
        }
    )
}

fn sweep_table(rows: &[SweepRow]) -> String {
    let mut out = String::from(
        "| dt (ms) | integrator | backbone RMS / max (mm) | block RMS / max (mm) | outcomes differ / floor | faithful | env steps/s |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let f = &r.fidelity;
        let block = match (f.block_rms_mm, f.block_max_mm) {
            (Some(a), Some(b)) => format!("{a:.3} / {b:.3}"),
            _ => "-".into(),
        };
        let outcome = f.outcome.as_ref().map_or("-".into(), |o| {
            format!(
                "{:.0} % / {:.0} %",
                100.0 * o.differs_share,
                100.0 * o.floor_share
            )
        });
        out.push_str(&format!(
            "| {} | {} | {:.3} / {:.3} | {block} | {outcome} | {} | {} |\n",
            xml_ms(r.physics_dt_s),
            r.integrator.mjcf_name(),
            f.backbone_rms_mm,
            f.backbone_max_mm,
            if r.faithful { "yes" } else { "no" },
            r.env_steps_per_s.map_or("-".into(), |s| format!("{s:.0}")),
        ));
    }
    out
}

/// Runs the command and returns what it prints: readable lines, then JSON
/// lines (one per setting; the sweep ends with a `best` line).
pub fn run_fidelity(config: &Config, segments: usize, mode: FidelityMode) -> Result<String> {
    let physics = config.physics_for(segments);
    match mode {
        FidelityMode::One {
            dt_s,
            integrator,
            seed,
            floor_perturbations,
        } => {
            let r = fidelity::measure_with_floor(
                config,
                segments,
                dt_s.unwrap_or(physics.physics_dt_s),
                integrator.unwrap_or(physics.integrator),
                seed,
                floor_perturbations,
            )?;
            Ok(format!("{}\n{}", summary_line(&r), json(&r)?))
        }
        FidelityMode::Sweep => {
            let spinner = progress::spinner(format!(
                "sweeping {} N={segments} ({DEFAULT_SEEDS} seeds against 0.1 ms)",
                config.task
            ));
            let rows = fidelity::sweep(config, segments, DEFAULT_SEEDS)?;
            spinner.finish_and_clear();
            let mut out = sweep_table(&rows);
            for r in &rows {
                out.push_str(&json(r)?);
                out.push('\n');
            }
            let best = fidelity::fastest_faithful(&rows).map(|b| {
                serde_json::json!({
                    "best": true, "task": config.task.name(), "segments": segments,
                    "physics_dt_s": b.physics_dt_s, "integrator": b.integrator,
                    "env_steps_per_s": b.env_steps_per_s,
                })
            });
            out.push_str(&json(&best)?);
            Ok(out)
        }
        FidelityMode::AcrossN => {
            let candidates: Vec<usize> = (1..segments).collect();
            if candidates.is_empty() {
                return Err(Error::Usage(
                    "--across-n: --segments is the top N and must be at least 2".into(),
                ));
            }
            let spinner = progress::spinner(format!(
                "{} N=1..{} against N={segments}",
                config.task,
                segments - 1
            ));
            let rows = fidelity::across_n(config, segments, &candidates, DEFAULT_SEEDS)?;
            spinner.finish_and_clear();
            across_n_table(&rows, segments)
        }
        FidelityMode::Divergence { episodes, seed } => {
            if episodes == 0 {
                return Err(Error::Usage(
                    "--divergence: episodes must be at least 1".into(),
                ));
            }
            let bar = progress::bar(episodes as u64, "episodes");
            let r = fidelity::check_divergence(config, segments, episodes, seed, &bar)?;
            bar.finish_and_clear();
            Ok(format!(
                "{} N={} dt {} s {}: {} divergences in {} episodes ({} env steps)\n{}",
                r.task,
                r.segments,
                r.physics_dt_s,
                r.integrator,
                r.divergences,
                r.episodes,
                r.env_steps,
                json(&r)?
            ))
        }
    }
}

fn across_n_table(rows: &[AcrossNRow], top: usize) -> Result<String> {
    let mut out = format!(
        "| N | backbone RMS / max vs N={top} (mm) | block RMS / max (mm) | within {} / {} mm |\n\
         |---|---|---|---|\n",
        fidelity::ACROSS_N_MAX_RMS_MM,
        fidelity::ACROSS_N_MAX_ERROR_MM
    );
    for r in rows {
        let block = match (r.block_rms_mm, r.block_max_mm) {
            (Some(a), Some(b)) => format!("{a:.3} / {b:.3}"),
            _ => "-".into(),
        };
        out.push_str(&format!(
            "| {} | {:.3} / {:.3} | {block} | {} |\n",
            r.segments,
            r.backbone_rms_mm,
            r.backbone_max_mm,
            if r.within { "yes" } else { "no" }
        ));
    }
    for r in rows {
        out.push_str(&json(r)?);
        out.push('\n');
    }
    let cheapest = rows.iter().find(|r| r.within).map_or(top, |r| r.segments);
    out.push_str(&json(
        &serde_json::json!({"cheapest_within": cheapest, "top_segments": top}),
    )?);
    Ok(out)
}

/// A step in ms with at most three decimals (10/3 ms prints as 3.333).
fn xml_ms(dt_s: f64) -> String {
    let s = format!("{:.3}", dt_s * 1e3);
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
