//! The comparison's tables: `compare.csv` (one row per run) and
//! `compare.md` (runs, arms against the constant arm with intervals, the
//! cross-fidelity matrix and where the wall time went).

use super::levels::{diff_ci95, mean_ci95, LEVELS};
use super::robust::{bootstrap_difference, bootstrap_interval, iqm, quantile_of};
use super::{censored_wall, fmt_opt, ratio_text, ArmResult, Censored};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::fsutil;
use crate::run::binomial_standard_error;
use crate::sweep::CROSS_SEGMENTS;
use std::path::Path;

pub(super) fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.0}%", 100.0 * x)
    } else {
        "-".into()
    }
}

fn pm(mean: f64, half: f64, scale: f64, unit: &str) -> String {
    if !mean.is_finite() {
        return "-".into();
    }
    if half.is_finite() {
        format!("{:.0}{unit} ± {:.0}", scale * mean, scale * half)
    } else {
        format!("{:.0}{unit}", scale * mean)
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn write_tables(
    base: &Config,
    top_n: usize,
    groups: &[String],
    results: &[ArmResult],
    unfinished: &[String],
    reference: Option<f64>,
    stages: &str,
    out: &Path,
) -> Result<()> {
    fsutil::write_atomic(&out.join("compare.csv"), &compare_csv(results)?)?;

    let levels_txt = LEVELS
        .iter()
        .map(|l| format!("{:.0}%", 100.0 * l))
        .collect::<Vec<_>>()
        .join("/");
    let mut md = format!(
        "# {}: curriculum {:?}, judged at N = {top_n}\n\n",
        base.task, base.curriculum.stages
    );
    match reference {
        Some(r) => md.push_str(&format!(
            "Levels: {levels_txt} of the constant arm's final mean top-N success ({}), reached by the \
             top-N evaluation during training (fixed episodes, deterministic actions). Wall times are \
             training time; the evaluations are excluded, except for the gap rule, which decides on \
             them and pays for them. Intervals: 95 % over seeds (t). A run that never reached a level \
             counts with its whole wall time: the mean is then a lower bound (≥), and a ratio \
             against such a constant arm an upper bound (≤).\n\n",
            pct(r)
        )),
        None => md.push_str(
            "No finished constant arm with a success above 0: the levels are undefined, only final \
             success is compared.\n\n",
        ),
    }
    md.push_str("| arm | seed | wall (s) |");
    for l in LEVELS {
        md.push_str(&format!(" to {:.0}% (s) |", 100.0 * l));
    }
    md.push_str(&format!(" success at N={top_n} |\n|---|---|---|"));
    md.push_str(&"---|".repeat(LEVELS.len() + 1));
    md.push('\n');
    for r in results {
        md.push_str(&format!("| {} | {} | {:.0} |", r.arm, r.seed, r.wall_s));
        for w in &r.wall_to_level_s {
            let cell = if reference.is_some() {
                fmt_opt(*w)
            } else {
                "-".into()
            };
            md.push_str(&format!(" {cell} |"));
        }
        md.push_str(&format!(" {} |\n", pct(r.final_success_top_n)));
    }
    let constant_runs: Vec<&ArmResult> = results
        .iter()
        .filter(|r| r.arm_name == "constant")
        .collect();
    let constant_success: Vec<f64> = results
        .iter()
        .filter(|r| r.arm_name == "constant")
        .map(|r| r.final_success_top_n)
        .collect();
    md.push_str("\n| arm | runs |");
    for l in LEVELS {
        md.push_str(&format!(" wall to {:.0}% (s) | vs constant |", 100.0 * l));
    }
    md.push_str(" final success | vs constant (points) |\n|---|---|");
    md.push_str(&"---|---|".repeat(LEVELS.len()));
    md.push_str("---|---|\n");
    for arm in groups {
        let rs: Vec<&ArmResult> = results.iter().filter(|r| &r.arm == arm).collect();
        md.push_str(&format!("| {arm} | {} |", rs.len()));
        for k in 0..LEVELS.len() {
            let arm_wall = censored_wall(&rs, k);
            let constant_wall = censored_wall(&constant_runs, k);
            let wall = match arm_wall {
                _ if reference.is_none() => "-".into(),
                Censored::Exact(m, h) => pm(m, h, 1.0, ""),
                Censored::AtLeast(m, reached, n) => format!("≥ {m:.0} ({reached} of {n} reached)"),
                Censored::Empty => "-".into(),
            };
            md.push_str(&format!(
                " {wall} | {} |",
                ratio_text(arm_wall, constant_wall)
            ));
        }
        let succ: Vec<f64> = rs.iter().map(|r| r.final_success_top_n).collect();
        let (m, h) = mean_ci95(&succ);
        let (d, dh) = diff_ci95(&succ, &constant_success);
        let vs = if constant_success.is_empty() {
            "-".into()
        } else {
            pm(d, dh, 100.0, "")
        };
        md.push_str(&format!(" {} | {vs} |\n", pm(m, h, 100.0, "%")));
    }
    md.push_str(&robust_table(groups, results, &constant_runs));
    md.push_str(&every_seed_table(groups, results, top_n));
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
    md.push_str(stages);
    md.push_str(
        "\nFigures: `top_success_vs_wall.png` (the yardstick, one line per run), \
         `top_success_mean_vs_wall.png` (each arm's mean with its 95 % bootstrap band), \
         `performance_profile.png` (the share of runs at or above each final success, at the top N \
         and twice it), `return_vs_steps.png`, `return_vs_wall.png`, `segments_vs_steps.png`.\n",
    );
    if !unfinished.is_empty() {
        md.push_str(&format!(
            "\nNot finished yet, left out: {}.\n",
            unfinished.join("; ")
        ));
    }
    fsutil::write_atomic(&out.join("compare.md"), md.as_bytes())
}

/// `[lo, hi]` in percent, or "-".
fn pct_interval((lo, hi): (f64, f64)) -> String {
    if lo.is_finite() && hi.is_finite() {
        format!("[{:.0}, {:.0}]", 100.0 * lo, 100.0 * hi)
    } else {
        "-".into()
    }
}

/// The rliable-style table: per arm the interquartile mean of the final
/// top-N success and of the wall time to the highest level, each with its
/// 95 % stratified-bootstrap interval, and their differences (success) and
/// ratios (wall) against the constant arm. A run that never reached the
/// level counts with its whole wall time, marked `≥` as above.
fn robust_table(groups: &[String], results: &[ArmResult], constant: &[&ArmResult]) -> String {
    const LEVEL: f64 = 0.95;
    let k = LEVELS.len() - 1;
    let top_level = format!("{:.0}%", 100.0 * LEVELS[k]);
    let mut md = format!(
        "\n## Aggregates over seeds: interquartile mean, 95 % stratified bootstrap\n\n\
         The interquartile mean (IQM, the mean of the middle half of the runs) with percentile-bootstrap \
         intervals over seeds (Agarwal et al. 2021, rliable; {} resamples; each arm's seeds resampled \
         within the arm).\n\n\
         | arm | runs | final success, IQM [95 %] | vs constant, IQM difference (points) [95 %] | \
         wall to {top_level} (s), IQM [95 %] | vs constant (IQM ratio) |\n|---|---|---|---|---|---|\n",
        super::robust::BOOTSTRAP_REPS
    );
    let wall_to = |rs: &[&ArmResult]| -> (Vec<f64>, bool) {
        let censored = rs.iter().any(|r| r.wall_to_level_s[k].is_none());
        (
            rs.iter()
                .map(|r| r.wall_to_level_s[k].unwrap_or(r.wall_s))
                .collect(),
            censored,
        )
    };
    let c_succ: Vec<f64> = constant.iter().map(|r| r.final_success_top_n).collect();
    let (c_wall, c_cens) = wall_to(constant);
    for arm in groups {
        let rs: Vec<&ArmResult> = results.iter().filter(|r| &r.arm == arm).collect();
        let succ: Vec<f64> = rs.iter().map(|r| r.final_success_top_n).collect();
        let (wall, cens) = wall_to(&rs);
        let vs = if c_succ.is_empty() {
            "-".into()
        } else {
            let (lo, hi) = bootstrap_difference(&succ, &c_succ, iqm, LEVEL);
            format!(
                "{:+.0} [{:+.0}, {:+.0}]",
                100.0 * (iqm(&succ) - iqm(&c_succ)),
                100.0 * lo,
                100.0 * hi
            )
        };
        let (wlo, whi) = bootstrap_interval(&wall, iqm, LEVEL);
        let bound = if cens { "≥ " } else { "" };
        let ratio = match (c_wall.is_empty(), cens, c_cens) {
            (true, ..) => "-".into(),
            (false, false, false) => format!("{:.2}x", iqm(&wall) / iqm(&c_wall)),
            (false, false, true) => format!("≤ {:.2}x", iqm(&wall) / iqm(&c_wall)),
            (false, true, false) => format!("≥ {:.2}x", iqm(&wall) / iqm(&c_wall)),
            (false, true, true) => "-".into(),
        };
        md.push_str(&format!(
            "| {arm} | {} | {} {} | {vs} | {bound}{:.0} [{wlo:.0}, {whi:.0}] | {ratio} |\n",
            rs.len(),
            pct(iqm(&succ)),
            pct_interval(bootstrap_interval(&succ, iqm, LEVEL)),
            iqm(&wall),
        ));
    }
    md
}

/// The worst seed and the lower quartile of an arm's final success, at
/// the top N and at twice it, and its largest shortfall against the
/// constant arm on a shared seed: what one run gives a user, where the
/// aggregates above give what many runs give on average.
fn every_seed_table(groups: &[String], results: &[ArmResult], top_n: usize) -> String {
    let twice = crate::sweep::twice_top_segments(top_n);
    let mut md = format!(
        "\n## Every seed: the worst run, the lower quartile, the shortfall against constant\n\n\
         What one run gives a user. Worst: the lowest final success of the arm's runs (its seed); \
         lower quartile: the 25th percentile over seeds (linear interpolation); at N={twice}: the \
         final policy at twice the top N (at most 20), on as many episodes as at the top N. \
         Shortfall: the largest (constant - arm) final success at the top N over the seeds both \
         arms ran (positive: the arm is below constant on that seed). ± after a worst run: the \
         binomial standard error of its figure over its episodes, sqrt(p (1 - p) / episodes); each \
         seed is evaluated on its own episodes, so the draw of targets alone spreads the seeds by \
         about that much (`experiments/reliability/precise_eval.sh` re-evaluates every run on one \
         shared, larger set).\n\n\
         | arm | runs | worst at N={top_n} (seed) | lower quartile at N={top_n} | worst at N={twice} (seed) \
         | lower quartile at N={twice} | largest shortfall vs constant, points (seed) |\n\
         |---|---|---|---|---|---|---|\n"
    );
    let constant: Vec<&ArmResult> = results
        .iter()
        .filter(|r| r.arm_name == "constant")
        .collect();
    let worst = |rs: &[(u64, f64, usize)]| -> String {
        rs.iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("-".into(), |(seed, s, episodes)| {
                format!(
                    "{} ± {:.1} ({seed})",
                    pct(*s),
                    100.0 * binomial_standard_error(*s, *episodes)
                )
            })
    };
    for arm in groups {
        let rs: Vec<&ArmResult> = results.iter().filter(|r| &r.arm == arm).collect();
        let top: Vec<(u64, f64, usize)> = rs
            .iter()
            .map(|r| (r.seed, r.final_success_top_n, r.final_episodes))
            .collect();
        let far: Vec<(u64, f64, usize)> = rs
            .iter()
            .filter_map(|r| r.twice_top_n.map(|(_, s)| (r.seed, s, r.final_episodes)))
            .collect();
        let q = |v: &[(u64, f64, usize)]| {
            pct(quantile_of(
                &v.iter().map(|x| x.1).collect::<Vec<_>>(),
                0.25,
            ))
        };
        let shortfall = rs
            .iter()
            .filter(|r| r.arm_name != "constant")
            .filter_map(|r| {
                constant
                    .iter()
                    .find(|c| c.seed == r.seed)
                    .map(|c| (r.seed, c.final_success_top_n - r.final_success_top_n))
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("-".into(), |(seed, d)| {
                format!("{:+.0} ({seed})", 100.0 * d)
            });
        md.push_str(&format!(
            "| {arm} | {} | {} | {} | {} | {} | {shortfall} |\n",
            rs.len(),
            worst(&top),
            q(&top),
            worst(&far),
            q(&far),
        ));
    }
    md
}

/// `compare.csv`: a header and one row per run (empty where a level was
/// never reached).
fn compare_csv(results: &[ArmResult]) -> Result<Vec<u8>> {
    let mut header = vec!["arm".to_string(), "seed".into(), "wall_s".into()];
    for l in LEVELS {
        let p = (100.0 * l).round();
        header.push(format!("wall_to_{p}pct_s"));
        header.push(format!("steps_to_{p}pct"));
    }
    header.push("final_success_top_n".into());
    header.push("final_return_top_n".into());
    header.extend(CROSS_SEGMENTS.iter().map(|n| format!("success_n{n}")));
    header.push("twice_top_n".into());
    header.push("success_twice_top_n".into());
    header.push("final_episodes".into());
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let bad = |e: csv::Error| Error::Internal(format!("writing compare.csv: {e}"));
    w.write_record(&header).map_err(bad)?;
    for r in results {
        let mut row = vec![
            r.arm.clone(),
            r.seed.to_string(),
            format!("{:.1}", r.wall_s),
        ];
        for (wall, steps) in r.wall_to_level_s.iter().zip(&r.steps_to_level) {
            row.push(wall.map_or(String::new(), |v| format!("{v:.1}")));
            row.push(steps.map_or(String::new(), |v| v.to_string()));
        }
        row.push(format!("{:.3}", r.final_success_top_n));
        row.push(format!("{:.1}", r.final_return_top_n));
        row.extend(r.cross_success.iter().map(|s| format!("{s:.3}")));
        match r.twice_top_n {
            Some((n, s)) => row.extend([n.to_string(), format!("{s:.3}")]),
            None => row.extend([String::new(), String::new()]),
        }
        row.push(r.final_episodes.to_string());
        w.write_record(&row).map_err(bad)?;
    }
    w.into_inner()
        .map_err(|e| Error::Internal(format!("writing compare.csv: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn run(arm: &str, seed: u64, success: f64, episodes: usize) -> ArmResult {
        ArmResult {
            arm: arm.into(),
            arm_name: arm.into(),
            seed,
            wall_s: 1.0,
            wall_to_level_s: Vec::new(),
            steps_to_level: Vec::new(),
            final_success_top_n: success,
            final_return_top_n: 0.0,
            final_episodes: episodes,
            cross_success: Vec::new(),
            twice_top_n: Some((10, success)),
            run: PathBuf::new(),
        }
    }

    #[test]
    fn the_worst_seed_carries_its_standard_error() {
        // 40 % over 200 episodes: sqrt(0.4 * 0.6 / 200) = 3.46 points.
        let results = [
            run("curriculum", 7, 0.4, 200),
            run("curriculum", 8, 0.6, 200),
        ];
        let md = every_seed_table(&["curriculum".to_string()], &results, 5);
        assert!(md.contains("| curriculum | 2 | 40% ± 3.5 (7) |"), "{md}");
        assert!((binomial_standard_error(0.4, 2000) - 0.01095).abs() < 1e-5);
        assert_eq!(binomial_standard_error(0.4, 0), 0.0);
    }

    #[test]
    fn without_a_constant_arm_no_level_reads_as_not_reached() -> Result<()> {
        let dir = tempfile::tempdir().map_err(|e| Error::Internal(e.to_string()))?;
        let mut results = [
            run("curriculum", 1, 0.4, 200),
            run("curriculum", 2, 0.5, 200),
        ];
        for r in &mut results {
            r.wall_to_level_s = vec![None; LEVELS.len()];
            r.steps_to_level = vec![None; LEVELS.len()];
            r.cross_success = vec![r.final_success_top_n; CROSS_SEGMENTS.len()];
        }
        let base = Config::default_for(crate::task::TaskKind::PlanarReachObstacle);
        write_tables(
            &base,
            5,
            &["curriculum".to_string()],
            &results,
            &[],
            None,
            "",
            dir.path(),
        )?;
        let md = std::fs::read_to_string(dir.path().join("compare.md"))
            .map_err(|e| Error::Internal(e.to_string()))?;
        assert!(md.contains("the levels are undefined"), "{md}");
        assert!(
            !md.contains("not reached") && !md.contains("of 2 reached"),
            "{md}"
        );
        assert!(
            md.contains("| curriculum | 1 | 1 | - | - | - | 40% |"),
            "{md}"
        );
        Ok(())
    }
}
