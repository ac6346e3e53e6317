//! The comparison of a sweep's arms (what `compare` writes): the arms side by side (by default the curriculum
//! against constant top-N training, same seeds), judged by the top-N
//! evaluation every run makes during training: wall time until it first
//! reaches 50/70/90 % of the constant arm's final success, final top-N
//! success with 95 % intervals, and a cross-fidelity matrix.
//! Built from a sweep folder's finished runs (`compare --from DIR`);
//! `compare` itself is a plan run locally.

mod figures;
mod levels;
pub mod robust;
mod stages;
mod tables;

pub use levels::{diff_ci95, eval_points, first_reaching, mean_ci95, EvalPoint, LEVELS};
pub use stages::{stage_table, stage_times, StageTime};

use crate::config::Config;
use crate::error::{Error, Result};
use crate::run::{read_metrics, MetricsRow};
use crate::sweep::{
    plan_sweep, run_local, run_state, LocalOptions, Plan, PlanRequest, RunState, PLAN_FILE,
};
use crate::task::TaskKind;
use serde::Serialize;
use std::path::{Path, PathBuf};
/// Updates averaged when smoothing returns for the return figures.
pub const SMOOTH_UPDATES: usize = 5;

/// One trained run of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct ArmResult {
    /// The arm, with its grid values if any ("curriculum", "constant").
    pub arm: String,
    /// Seed.
    pub seed: u64,
    /// Training wall time of the whole run, s (evaluations excluded, but
    /// for the gap rule, which decides on them).
    pub wall_s: f64,
    /// The arm's name alone (without grid values).
    pub arm_name: String,
    /// Wall time until the top-N evaluation first reached each of
    /// [`LEVELS`] x the constant arm's final mean success, s (the gap
    /// rule's own evaluations included, everyone else's excluded).
    pub wall_to_level_s: Vec<Option<f64>>,
    /// Env steps until then.
    pub steps_to_level: Vec<Option<u64>>,
    /// Deterministic success at the top N (0..1).
    pub final_success_top_n: f64,
    /// Mean return at the top N.
    pub final_return_top_n: f64,
    /// Episodes the final top-N figures were measured on (their binomial
    /// standard error is what a worst seed's shortfall is read against).
    pub final_episodes: usize,
    /// Success at each N of [`CROSS_SEGMENTS`].
    pub cross_success: Vec<f64>,
    /// Success at twice the top N (at most 20) over the top N's episodes:
    /// (N, success); None for a run finished before this check.
    pub twice_top_n: Option<(usize, f64)>,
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

/// Mean wall time to a level over some runs, where a run that never reached
/// it counts with its whole wall time (so the mean is then a lower bound).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Censored {
    /// Every run reached the level: mean and 95 % half-width.
    Exact(f64, f64),
    /// Some did not: a lower bound on the mean, runs that reached, runs.
    AtLeast(f64, usize, usize),
    /// No runs.
    Empty,
}

fn censored_wall(runs: &[&ArmResult], level: usize) -> Censored {
    if runs.is_empty() {
        return Censored::Empty;
    }
    let reached = runs
        .iter()
        .filter(|r| r.wall_to_level_s[level].is_some())
        .count();
    let ws: Vec<f64> = runs
        .iter()
        .map(|r| r.wall_to_level_s[level].unwrap_or(r.wall_s))
        .collect();
    let (m, h) = mean_ci95(&ws);
    if reached == runs.len() {
        Censored::Exact(m, h)
    } else {
        Censored::AtLeast(m, reached, runs.len())
    }
}

/// An arm's mean wall time to a level over the constant arm's: exact, or a
/// bound when either side has runs that never reached it.
fn ratio_text(arm: Censored, constant: Censored) -> String {
    match (arm, constant) {
        (Censored::Exact(a, _), Censored::Exact(c, _)) => format!("{:.2}x", a / c),
        (Censored::Exact(a, _), Censored::AtLeast(c, ..)) => format!("≤ {:.2}x", a / c),
        (Censored::AtLeast(a, ..), Censored::Exact(c, _)) => format!("≥ {:.2}x", a / c),
        _ => "-".into(),
    }
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("not reached".into(), |v| format!("{v:.0}"))
}

/// What `compare` asks for: a plan of the arms over the seeds.
#[derive(Debug, Clone)]
pub struct CompareRequest {
    /// Arms, in table order (`sweep::arms`).
    pub arms: Vec<String>,
    /// The seeds of every arm, in order.
    pub seeds: Vec<u64>,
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
        arms: request.arms.clone(),
        seeds: request.seeds.clone(),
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
    let top_n = base.top_segments();
    let mut results = Vec::new();
    let mut all_rows: Vec<(String, u64, Vec<MetricsRow>)> = Vec::new();
    let mut unfinished = Vec::new();
    let mut evals = Vec::new();
    for entry in &plan.entries {
        let root = plan.run_dir(dir, entry);
        let RunState::Finished(done) = run_state(&root)? else {
            unfinished.push(entry.describe());
            continue;
        };
        let rows = read_metrics(&root.join("metrics.csv"))?;
        let run_config = Config::load_run(&root.join("config.yaml"))?;
        let evals_count =
            run_config.curriculum.enabled && run_config.curriculum.rule.needs_evaluations();
        evals.push(eval_points(&rows, evals_count));
        // The gap rule's evaluations are its own cost (see eval_points).
        let own_eval_s = if evals_count {
            rows.last().map_or(0.0, |r| r.eval_wall_s)
        } else {
            0.0
        };
        all_rows.push((entry.group(), entry.seed, rows));
        results.push(ArmResult {
            arm: entry.group(),
            arm_name: entry.arm.clone(),
            seed: entry.seed,
            wall_s: done.wall_s + own_eval_s,
            wall_to_level_s: Vec::new(),
            steps_to_level: Vec::new(),
            final_success_top_n: done.eval.success_top_n,
            final_return_top_n: done.eval.return_top_n,
            final_episodes: done.eval.episodes,
            cross_success: done.eval.cross_success.iter().map(|c| c.1).collect(),
            twice_top_n: done.eval.twice_top_n,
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
    let reference = reference_success(&results);
    for (res, pts) in results.iter_mut().zip(&evals) {
        for level in LEVELS {
            let hit = reference.and_then(|r| first_reaching(pts, level * r));
            res.wall_to_level_s.push(hit.map(|p| p.wall_s));
            res.steps_to_level.push(hit.map(|p| p.step));
        }
    }
    let groups = plan.groups();
    let stages = stages::stage_table(&all_rows, &groups);
    tables::write_tables(
        &base,
        top_n,
        &groups,
        &results,
        &unfinished,
        reference,
        &stages,
        dir,
    )?;
    figures::draw_performance_profiles(&groups, &results, top_n, dir)?;
    figures::draw_compare(
        &groups,
        &all_rows,
        &smooth,
        &norm,
        &evals,
        reference,
        base.task.name(),
        dir,
    )?;
    Ok(CompareReport {
        results,
        unfinished,
        markdown: dir.join("compare.md"),
    })
}

/// The constant arm's final mean top-N success, which the levels are
/// fractions of (None without a finished constant run, or when it is 0).
fn reference_success(results: &[ArmResult]) -> Option<f64> {
    let xs: Vec<f64> = results
        .iter()
        .filter(|r| r.arm_name == "constant")
        .map(|r| r.final_success_top_n)
        .collect();
    let (m, _) = mean_ci95(&xs);
    (m.is_finite() && m > 0.0).then_some(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(arm: &str, wall_s: f64, to_level: Option<f64>) -> ArmResult {
        ArmResult {
            arm: arm.into(),
            arm_name: arm.into(),
            seed: 0,
            wall_s,
            wall_to_level_s: vec![to_level],
            steps_to_level: vec![None],
            final_success_top_n: 0.7,
            final_return_top_n: 0.0,
            final_episodes: 100,
            cross_success: Vec::new(),
            twice_top_n: None,
            run: PathBuf::new(),
        }
    }

    #[test]
    fn a_constant_arm_that_never_reaches_a_level_bounds_the_ratio() {
        let constant = [
            run("constant", 200.0, Some(100.0)),
            run("constant", 220.0, None),
        ];
        let fixed = [
            run("fixed", 100.0, Some(40.0)),
            run("fixed", 90.0, Some(20.0)),
        ];
        let c = censored_wall(&constant.iter().collect::<Vec<_>>(), 0);
        let f = censored_wall(&fixed.iter().collect::<Vec<_>>(), 0);
        // The unreached run counts with its whole wall time: a lower bound.
        assert_eq!(c, Censored::AtLeast(160.0, 1, 2));
        assert!(matches!(f, Censored::Exact(m, _) if (m - 30.0).abs() < 1e-12));
        assert_eq!(ratio_text(f, c), "≤ 0.19x");
        assert_eq!(ratio_text(c, f), "≥ 5.33x");
        assert_eq!(ratio_text(c, c), "-");
        assert_eq!(censored_wall(&[], 0), Censored::Empty);
    }
}
