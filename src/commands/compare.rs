//! `compare`: the arms of a sweep side by side (by default the curriculum
//! against constant top-N training, same seeds); time and steps to 90% of
//! the best return, final success at the top N, and a cross-fidelity matrix.
//! Built from a sweep folder's finished runs (`compare --from DIR`);
//! `compare` itself is a plan run locally.

use super::sweep::{plan_sweep, run_local, LocalOptions};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::fsutil;
use crate::run::{read_metrics, MetricsRow};
use crate::sweep::arms::top_n;
use crate::sweep::plan::PlanRequest;
use crate::sweep::{run_state, Plan, RunState, PLAN_FILE};
use crate::task::TaskKind;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Segment counts of the cross-fidelity matrix.
pub const CROSS_SEGMENTS: [usize; 5] = [2, 5, 10, 15, 20];
/// Updates averaged when smoothing returns for the 90% test.
pub const SMOOTH_UPDATES: usize = 5;

/// One trained run of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct ArmResult {
    /// The arm, with its grid values if any ("curriculum", "constant").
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

/// What `compare` asks for: a plan of the default arms over seeds 0..seeds.
#[derive(Debug, Clone)]
pub struct CompareRequest {
    /// Seeds per arm.
    pub seeds: u64,
    /// Env steps per run.
    pub steps: u64,
    /// Evaluation episodes at the top N.
    pub episodes: usize,
    /// Runs trained at once.
    pub jobs: usize,
}

/// `compare`: a plan of the curriculum and constant arms (added to the
/// folder's plan when there is one, so more seeds later train only the new
/// ones), run on this machine with `sweep local`, then [`compare_from`].
/// `base` is the config file's content (empty for the task's defaults).
pub fn compare(
    task: TaskKind,
    base: serde_yaml::Mapping,
    request: &CompareRequest,
    out: &Path,
    local: &LocalOptions,
) -> Result<CompareReport> {
    let plan_request = PlanRequest {
        task,
        arms: ["curriculum", "constant"].map(String::from).to_vec(),
        seeds: request.seeds,
        steps: request.steps,
        eval_episodes: request.episodes,
        grid: Vec::new(),
        config: base,
    };
    plan_sweep(&plan_request, out)?;
    run_local(out, request.jobs, local)?;
    compare_from(out)
}

/// What [`compare_from`] built.
#[derive(Debug, Clone)]
pub struct CompareReport {
    /// Every finished run's result, in plan order.
    pub results: Vec<ArmResult>,
    /// Entries not finished yet (left out of the tables).
    pub unfinished: Vec<String>,
    /// `compare.md`.
    pub markdown: PathBuf,
}

/// Builds `compare.md`, `compare.csv` and the figures in the sweep folder
/// `dir` from its finished runs (training and evaluation are read from the
/// run folders, nothing is recomputed).
pub fn compare_from(dir: &Path) -> Result<CompareReport> {
    let plan = Plan::load(dir)?;
    let plan_path = dir.join(PLAN_FILE);
    let base = plan.shared_config(&plan_path)?;
    let top_n = top_n(&base);
    let mut results = Vec::new();
    let mut all_rows: Vec<(String, u64, Vec<MetricsRow>)> = Vec::new();
    let mut unfinished = Vec::new();
    for entry in &plan.entries {
        let root = plan.run_dir(dir, entry);
        let RunState::Finished(done) = run_state(&root)? else {
            unfinished.push(entry.describe());
            continue;
        };
        let rows = read_metrics(&root.join("metrics.csv"))?;
        all_rows.push((entry.group(), entry.seed, rows));
        results.push(ArmResult {
            arm: entry.group(),
            seed: entry.seed,
            wall_s: done.wall_s,
            wall_to_90_s: None,
            steps_to_90: None,
            final_success_top_n: done.eval.success_top_n,
            final_return_top_n: done.eval.return_top_n,
            cross_success: done.eval.cross_success.iter().map(|c| c.1).collect(),
            run: root,
        });
    }
    if results.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no finished run yet ({} entries; `sweep status {}` shows where they stand)",
            dir.display(),
            plan.entries.len(),
            dir.display()
        )));
    }
    let smooth: Vec<_> = all_rows.iter().map(|(_, _, rows)| smoothed(rows)).collect();
    let norm = Normalizer::of(&smooth);
    for (res, s) in results.iter_mut().zip(&smooth) {
        if let Some(&(step, wall, _)) = s.iter().find(|p| norm.apply(p.2) >= 0.9) {
            res.wall_to_90_s = Some(wall);
            res.steps_to_90 = Some(step);
        }
    }
    let groups = plan.groups();
    write_tables(&base, top_n, &groups, &results, &unfinished, &norm, dir)?;
    super::compare_plot::draw_compare(&groups, &all_rows, &smooth, &norm, base.task.name(), dir)?;
    Ok(CompareReport {
        results,
        unfinished,
        markdown: dir.join("compare.md"),
    })
}

fn write_tables(
    base: &Config,
    top_n: usize,
    groups: &[String],
    results: &[ArmResult],
    unfinished: &[String],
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
        "# {}: curriculum {:?}, constant N = {}\n\nReturn normalized from {:.1} (mean first smoothed return) to {:.1} (best smoothed return of any run); smoothing over {} updates.\n\n| arm | seed | wall (s) | wall to 90% (s) | steps to 90% | success at N={} | return at N={} |\n|---|---|---|---|---|---|---|\n",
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
    for arm in groups {
        let rs: Vec<&ArmResult> = results.iter().filter(|r| &r.arm == arm).collect();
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
        summary.push((arm.as_str(), (wm, walls.len() == rs.len(), cm)));
    }
    let find = |name: &str| summary.iter().find(|(g, _)| *g == name).map(|s| s.1);
    if let (Some((cw, call, cs)), Some((bw, ball, bs))) = (find("curriculum"), find("constant")) {
        if call && ball && bw > 0.0 {
            md.push_str(&format!(
                "\nWall time to 90%: curriculum / constant = {:.2}. Final success at N={top_n}: curriculum {:.0}% vs constant {:.0}% ({:+.0} points).\n",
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
    if !unfinished.is_empty() {
        md.push_str(&format!(
            "\nNot finished yet, left out: {}.\n",
            unfinished.join("; ")
        ));
    }
    fsutil::write_atomic(&out.join("compare.md"), md.as_bytes())
}
