//! `compare`: the default curriculum against constant top-N training, same
//! seeds, side by side; time and steps to 90% of the best return, final
//! success at the top N, and a cross-fidelity matrix.

use crate::config::Config;
use crate::error::{Error, Result};
use crate::eval::{evaluate, load_policy};
use crate::fsutil;
use crate::run::{read_metrics, MetricsRow, RunDir};
use crate::train::{train, TrainOptions};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Segment counts of the cross-fidelity matrix.
pub const CROSS_SEGMENTS: [usize; 5] = [2, 5, 10, 15, 20];
/// Updates averaged when smoothing returns for the 90% test.
pub const SMOOTH_UPDATES: usize = 5;

/// One trained run of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct ArmResult {
    /// "curriculum" or "baseline".
    pub arm: String,
    /// Seed.
    pub seed: u64,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
    /// Wall time until the smoothed return first reached 90% of the best, s.
    pub wall_to_90_s: Option<f64>,
    /// Env steps until then.
    pub steps_to_90: Option<u64>,
    /// Deterministic success at the top N (0..1).
    pub final_success_top_n: f64,
    /// Mean return at the top N.
    pub final_return_top_n: f64,
    /// Success at each N of [`CROSS_SEGMENTS`].
    pub cross_success: Vec<f64>,
    /// The run folder.
    pub run: PathBuf,
}

/// Moving average of the mean returns (NaN rows skipped).
fn smoothed(rows: &[MetricsRow]) -> Vec<(u64, f64, f64)> {
    let mut out = Vec::new();
    for i in 0..rows.len() {
        let lo = i.saturating_sub(SMOOTH_UPDATES - 1);
        let xs: Vec<f64> = rows[lo..=i]
            .iter()
            .map(|r| r.mean_return)
            .filter(|x| x.is_finite())
            .collect();
        if !xs.is_empty() {
            out.push((
                rows[i].step,
                rows[i].wall_s,
                xs.iter().sum::<f64>() / xs.len() as f64,
            ));
        }
    }
    out
}

/// Normalizes returns to [0, 1]: 0 at the mean first smoothed return of all
/// runs, 1 at the best smoothed return any run reached.
#[derive(Debug, Clone, Copy)]
pub struct Normalizer {
    /// Return mapped to 0.
    pub start: f64,
    /// Return mapped to 1.
    pub best: f64,
}

impl Normalizer {
    fn of(runs: &[Vec<(u64, f64, f64)>]) -> Normalizer {
        let firsts: Vec<f64> = runs.iter().filter_map(|r| r.first().map(|p| p.2)).collect();
        let start = firsts.iter().sum::<f64>() / firsts.len().max(1) as f64;
        let best = runs.iter().flatten().map(|p| p.2).fold(f64::MIN, f64::max);
        Normalizer { start, best }
    }
    /// The normalized value of a return.
    pub fn apply(&self, r: f64) -> f64 {
        if (self.best - self.start).abs() < 1e-12 {
            0.0
        } else {
            (r - self.start) / (self.best - self.start)
        }
    }
}

fn mean_sd(xs: &[f64]) -> (f64, f64) {
    let n = xs.len().max(1) as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, v.sqrt())
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("not reached".into(), |v| format!("{v:.0}"))
}

/// The `compare` command: installs the Ctrl-C handler, runs the comparison
/// into `out` (default `runs/compare-<task>-<UTC timestamp>`) and returns
/// the table it wrote (`compare.md`) and the folder.
pub fn run_compare(
    base: &Config,
    seeds: u64,
    steps: u64,
    out: Option<&Path>,
    episodes: usize,
) -> Result<(String, PathBuf)> {
    let out = out.map_or_else(
        || {
            PathBuf::from("runs").join(format!(
                "compare-{}-{}",
                base.task.name(),
                super::timestamp::utc_timestamp()
            ))
        },
        Path::to_path_buf,
    );
    let interrupt = super::interrupt::interrupt_on_ctrl_c(
        "Ctrl-C: finishing the current update and stopping",
        None,
    );
    compare(base, seeds, steps, &out, episodes, interrupt)?;
    let md = out.join("compare.md");
    let table = std::fs::read_to_string(&md).map_err(|e| Error::io("read", md, e))?;
    Ok((table, out))
}

/// Runs the comparison into `out` and returns every run's result.
pub fn compare(
    base: &Config,
    seeds: u64,
    steps: u64,
    out: &Path,
    episodes: usize,
    interrupt: Arc<AtomicBool>,
) -> Result<Vec<ArmResult>> {
    let top_n = *base
        .curriculum
        .stages
        .last()
        .ok_or_else(|| Error::Usage("the curriculum has no stage".into()))?;
    fsutil::create_dir_all(out)?;
    let mut results = Vec::new();
    let mut all_rows: Vec<(String, u64, Vec<MetricsRow>)> = Vec::new();
    for seed in 0..seeds {
        for arm in ["curriculum", "baseline"] {
            let mut c = base.clone();
            c.train.seed = seed;
            c.train.total_steps = steps;
            c.curriculum.enabled = arm == "curriculum";
            c.train.segments = top_n;
            let dir = out.join(format!("{arm}-seed{seed}"));
            let run = RunDir::create(&dir)?;
            eprintln!(
                "compare: training {arm} seed {seed} ({steps} steps) into {}",
                dir.display()
            );
            let opts = TrainOptions {
                resume: false,
                progress: true,
                announce: false,
                interrupt: interrupt.clone(),
            };
            let summary = train(&c, &run, &opts)?;
            if summary.interrupted {
                return Err(Error::Interrupted(format!(
                    "compare stopped during {}",
                    dir.display()
                )));
            }
            let mut policy = load_policy(&dir, None)?;
            let eval_seed = 10_000 + seed;
            let top = evaluate(
                &c,
                &mut policy.learner,
                top_n,
                episodes,
                eval_seed,
                c.train.env_threads,
                true,
            )?;
            let mut cross = Vec::new();
            for &n in &CROSS_SEGMENTS {
                let r = evaluate(
                    &c,
                    &mut policy.learner,
                    n,
                    episodes.min(50),
                    eval_seed,
                    c.train.env_threads,
                    true,
                )?;
                cross.push(r.success_rate);
            }
            all_rows.push((arm.into(), seed, read_metrics(&run.metrics_path())?));
            results.push(ArmResult {
                arm: arm.into(),
                seed,
                wall_s: summary.wall_s,
                wall_to_90_s: None,
                steps_to_90: None,
                final_success_top_n: top.success_rate,
                final_return_top_n: top.mean_return,
                cross_success: cross,
                run: dir,
            });
        }
    }
    let smooth: Vec<_> = all_rows.iter().map(|(_, _, rows)| smoothed(rows)).collect();
    let norm = Normalizer::of(&smooth);
    for (res, s) in results.iter_mut().zip(&smooth) {
        if let Some(&(step, wall, _)) = s.iter().find(|p| norm.apply(p.2) >= 0.9) {
            res.wall_to_90_s = Some(wall);
            res.steps_to_90 = Some(step);
        }
    }
    write_tables(base, top_n, &results, &norm, out)?;
    super::compare_plot::draw_compare(&all_rows, &smooth, &norm, base.task.name(), out)?;
    Ok(results)
}

fn write_tables(
    base: &Config,
    top_n: usize,
    results: &[ArmResult],
    norm: &Normalizer,
    out: &Path,
) -> Result<()> {
    let mut csv = String::from(
        "arm,seed,wall_s,wall_to_90_s,steps_to_90,final_success_top_n,final_return_top_n",
    );
    for n in CROSS_SEGMENTS {
        csv.push_str(&format!(",success_n{n}"));
    }
    csv.push('\n');
    for r in results {
        csv.push_str(&format!(
            "{},{},{:.1},{},{},{:.3},{:.1}",
            r.arm,
            r.seed,
            r.wall_s,
            r.wall_to_90_s.map_or(String::new(), |v| format!("{v:.1}")),
            r.steps_to_90.map_or(String::new(), |v| v.to_string()),
            r.final_success_top_n,
            r.final_return_top_n
        ));
        for s in &r.cross_success {
            csv.push_str(&format!(",{s:.3}"));
        }
        csv.push('\n');
    }
    fsutil::write_atomic(&out.join("compare.csv"), csv.as_bytes())?;

    let mut md = format!(
        "# {}: curriculum {:?} vs constant N = {}\n\nReturn normalized from {:.1} (mean first smoothed return) to {:.1} (best smoothed return of any run); smoothing over {} updates.\n\n| arm | seed | wall (s) | wall to 90% (s) | steps to 90% | success at N={} | return at N={} |\n|---|---|---|---|---|---|---|\n",
        base.task, base.curriculum.stages, top_n, norm.start, norm.best, SMOOTH_UPDATES, top_n, top_n
    );
    for r in results {
        md.push_str(&format!(
            "| {} | {} | {:.0} | {} | {} | {:.0}% | {:.1} |\n",
            r.arm,
            r.seed,
            r.wall_s,
            fmt_opt(r.wall_to_90_s),
            r.steps_to_90
                .map_or("not reached".into(), |s| s.to_string()),
            100.0 * r.final_success_top_n,
            r.final_return_top_n
        ));
    }
    md.push_str("\n| arm | wall to 90% (s), mean ± sd | steps to 90% | success at top N, mean ± sd |\n|---|---|---|---|\n");
    let mut summary = Vec::new();
    for arm in ["curriculum", "baseline"] {
        let rs: Vec<&ArmResult> = results.iter().filter(|r| r.arm == arm).collect();
        let walls: Vec<f64> = rs.iter().filter_map(|r| r.wall_to_90_s).collect();
        let steps: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.steps_to_90.map(|s| s as f64))
            .collect();
        let succ: Vec<f64> = rs.iter().map(|r| r.final_success_top_n).collect();
        let (wm, ws) = mean_sd(&walls);
        let (sm, _) = mean_sd(&steps);
        let (cm, cs) = mean_sd(&succ);
        let reached = if walls.is_empty() {
            format!("not reached (0 of {})", rs.len())
        } else {
            format!(
                "{wm:.0} ± {ws:.0} ({} of {} reached)",
                walls.len(),
                rs.len()
            )
        };
        let steps_cell = if steps.is_empty() {
            "-".to_string()
        } else {
            format!("{sm:.0}")
        };
        md.push_str(&format!(
            "| {arm} | {reached} | {steps_cell} | {:.0}% ± {:.0} |\n",
            100.0 * cm,
            100.0 * cs
        ));
        summary.push((wm, walls.len() == rs.len(), cm));
    }
    if let [(cw, call, cs), (bw, ball, bs)] = summary[..] {
        if call && ball && bw > 0.0 {
            md.push_str(&format!(
                "\nWall time to 90%: curriculum / baseline = {:.2}. Final success at N={top_n}: curriculum {:.0}% vs baseline {:.0}% ({:+.0} points).\n",
                cw / bw,
                100.0 * cs,
                100.0 * bs,
                100.0 * (cs - bs)
            ));
        } else {
            md.push_str("\nNot every run reached 90% of the best return: no wall-time ratio.\n");
        }
    }
    md.push_str("\n## Cross-fidelity success (policy evaluated at N)\n\n| arm | seed |");
    for n in CROSS_SEGMENTS {
        md.push_str(&format!(" N={n} |"));
    }
    md.push_str("\n|---|---|");
    md.push_str(&"---|".repeat(CROSS_SEGMENTS.len()));
    md.push('\n');
    for r in results {
        md.push_str(&format!("| {} | {} |", r.arm, r.seed));
        for s in &r.cross_success {
            md.push_str(&format!(" {:.0}% |", 100.0 * s));
        }
        md.push('\n');
    }
    md.push_str(
        "\nFigures: `return_vs_steps.png`, `return_vs_wall.png`, `segments_vs_steps.png`.\n",
    );
    fsutil::write_atomic(&out.join("compare.md"), md.as_bytes())
}
