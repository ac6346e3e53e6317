//! The comparison's figures: the top-N evaluation's success against wall
//! time with the levels (the yardstick), normalized return against steps
//! and wall time, segments against steps, and each arm's mean top-N success
//! against wall time with its bootstrap band.

use super::levels::{EvalPoint, LEVELS};
use super::robust::{bootstrap_interval, mean};
use super::Normalizer;
use crate::error::Result;
use crate::run::MetricsRow;
use crate::run::{draw_legend, write_png, TAB10};
use plotters::prelude::*;
use std::path::Path;

/// The group's colour: tab10 in the plan's group order.
fn colour(group: &str, groups: &[String]) -> RGBColor {
    let i = groups.iter().position(|g| g == group).unwrap_or(0);
    TAB10[i % TAB10.len()]
}

/// A labelled, coloured polyline.
type Line = (String, RGBColor, Vec<(f64, f64)>);

/// A shaded band: its colour and (x, low, high) points.
type Shade = (RGBColor, Vec<(f64, f64, f64)>);

/// One figure of several lines over optional shaded bands, with optional
/// horizontal reference lines.
fn figure(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    bands: &[Shade],
    references: &[(f64, String)],
) -> Result<()> {
    let (mut x1, mut y0, mut y1) = (1.0f64, f64::MAX, f64::MIN);
    let band_points = bands
        .iter()
        .flat_map(|(_, b)| b.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]));
    for (x, y) in lines
        .iter()
        .flat_map(|l| l.2.iter().copied())
        .chain(band_points)
    {
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    for (r, _) in references {
        y0 = y0.min(*r);
        y1 = y1.max(*r);
    }
    if y0 > y1 {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = 0.05 * (y1 - y0).max(1e-9);
    write_png(path, (900, 600), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..x1, (y0 - pad)..(y1 + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(|e| e.to_string())?;
        for (c, b) in bands {
            let outline: Vec<(f64, f64)> = b
                .iter()
                .map(|p| (p.0, p.2))
                .chain(b.iter().rev().map(|p| (p.0, p.1)))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(outline, c.mix(0.2).filled())))
                .map_err(|e| e.to_string())?;
        }
        let mut labelled = std::collections::BTreeSet::new();
        for (label, c, pts) in lines {
            let c = *c;
            let s = chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
                .map_err(|e| e.to_string())?;
            if labelled.insert(label.clone()) {
                s.label(label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            }
        }
        for (k, (r, label)) in references.iter().enumerate() {
            let shade = BLACK.mix(0.3 + 0.2 * k as f64);
            chart
                .draw_series(LineSeries::new(
                    vec![(0.0, *r), (x1, *r)],
                    shade.stroke_width(1),
                ))
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], shade));
        }
        draw_legend(&mut chart)?;
        Ok(())
    })
}

/// Draws the comparison figures into `out`; `runs` are (group, seed,
/// metrics) with their top-N evaluations `evals`, coloured by the group's
/// place in `groups`; `reference` is the constant arm's final success.
#[allow(clippy::too_many_arguments)]
pub fn draw_compare(
    groups: &[String],
    runs: &[(String, u64, Vec<MetricsRow>)],
    smooth: &[Vec<(u64, f64, f64)>],
    norm: &Normalizer,
    evals: &[Vec<EvalPoint>],
    reference: Option<f64>,
    task: &str,
    out: &Path,
) -> Result<()> {
    let label = |arm: &str| arm.to_string();
    let by_steps: Vec<_> = runs
        .iter()
        .zip(smooth)
        .map(|((arm, _, _), s)| {
            (
                label(arm),
                colour(arm, groups),
                s.iter().map(|p| (p.0 as f64, norm.apply(p.2))).collect(),
            )
        })
        .collect();
    let by_wall: Vec<_> = runs
        .iter()
        .zip(smooth)
        .map(|((arm, _, _), s)| {
            (
                label(arm),
                colour(arm, groups),
                s.iter().map(|p| (p.1, norm.apply(p.2))).collect(),
            )
        })
        .collect();
    let segments: Vec<_> = runs
        .iter()
        .map(|(arm, _, rows)| {
            (
                label(arm),
                colour(arm, groups),
                rows.iter()
                    .map(|r| (r.step as f64, r.segments as f64))
                    .collect(),
            )
        })
        .collect();
    let top: Vec<_> = runs
        .iter()
        .zip(evals)
        .map(|((arm, _, _), pts)| {
            (
                label(arm),
                colour(arm, groups),
                pts.iter().map(|p| (p.wall_s, p.success)).collect(),
            )
        })
        .collect();
    let levels: Vec<(f64, String)> = reference.map_or(Vec::new(), |r| {
        LEVELS
            .iter()
            .map(|l| (l * r, format!("{:.0}% of constant's final", 100.0 * l)))
            .collect()
    });
    figure(
        &out.join("top_success_vs_wall.png"),
        &format!("{task}: success at the top N vs training wall time"),
        "wall time (s)",
        "top-N success",
        &top,
        &[],
        &levels,
    )?;
    let bands: Vec<Band> = groups
        .iter()
        .filter_map(|g| {
            let curves: Vec<&[EvalPoint]> = runs
                .iter()
                .zip(evals)
                .filter(|((arm, _, _), pts)| arm == g && !pts.is_empty())
                .map(|(_, pts)| pts.as_slice())
                .collect();
            mean_band(&curves).map(|b| {
                (
                    match curves.len() {
                        1 => format!("{g} (1 seed)"),
                        n => format!("{g} ({n} seeds)"),
                    },
                    colour(g, groups),
                    b,
                )
            })
        })
        .collect();
    let means: Vec<Line> = bands
        .iter()
        .map(|(label, c, b)| (label.clone(), *c, b.iter().map(|p| (p.0, p.1)).collect()))
        .collect();
    let shades: Vec<Shade> = bands
        .iter()
        .map(|(_, c, b)| (*c, b.iter().map(|p| (p.0, p.2, p.3)).collect()))
        .collect();
    figure(
        &out.join("top_success_mean_vs_wall.png"),
        &format!("{task}: mean success at the top N vs wall time, 95 % bootstrap band"),
        "wall time (s)",
        "top-N success, mean over seeds",
        &means,
        &shades,
        &levels,
    )?;
    figure(
        &out.join("return_vs_steps.png"),
        &format!("{task}: normalized return vs steps"),
        "env steps",
        "normalized return",
        &by_steps,
        &[],
        &[],
    )?;
    figure(
        &out.join("return_vs_wall.png"),
        &format!("{task}: normalized return vs wall time"),
        "wall time (s)",
        "normalized return",
        &by_wall,
        &[],
        &[],
    )?;
    figure(
        &out.join("segments_vs_steps.png"),
        &format!("{task}: segments per actuator vs steps"),
        "env steps",
        "segments N",
        &segments,
        &[],
        &[],
    )
}

/// Points of a band: (wall s, mean, low, high).
type BandPoints = Vec<(f64, f64, f64, f64)>;
/// A labelled, coloured band.
type Band = (String, RGBColor, BandPoints);

/// Points on the common wall-time grid of a band figure.
const BAND_GRID: usize = 120;

/// The mean over runs of the top-N success against wall time, each run
/// holding its latest evaluation (0 before its first), on a grid up to the
/// shortest run's last evaluation (beyond it the mean would mix finished and
/// unfinished runs), with the 95 % percentile-bootstrap interval of the mean
/// over seeds. `None` without evaluated runs.
pub fn mean_band(curves: &[&[EvalPoint]]) -> Option<BandPoints> {
    let end = curves
        .iter()
        .filter_map(|c| c.last().map(|p| p.wall_s))
        .fold(f64::INFINITY, f64::min);
    if curves.is_empty() || !end.is_finite() || end <= 0.0 {
        return None;
    }
    let at = |c: &[EvalPoint], t: f64| {
        c.iter()
            .take_while(|p| p.wall_s <= t)
            .last()
            .map_or(0.0, |p| p.success)
    };
    Some(
        (0..=BAND_GRID)
            .map(|i| {
                let t = end * i as f64 / BAND_GRID as f64;
                let values: Vec<f64> = curves.iter().map(|c| at(c, t)).collect();
                let (lo, hi) = bootstrap_interval(&values, mean, 0.95);
                (t, mean(&values), lo, hi)
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(points: &[(f64, f64)]) -> Vec<EvalPoint> {
        points
            .iter()
            .enumerate()
            .map(|(i, &(wall_s, success))| EvalPoint {
                step: i as u64,
                wall_s,
                success,
            })
            .collect()
    }

    #[test]
    fn the_band_holds_each_runs_latest_evaluation_and_ends_with_the_shortest_run() {
        let a = curve(&[(10.0, 0.2), (20.0, 0.6), (40.0, 0.8)]);
        let b = curve(&[(10.0, 0.4), (30.0, 1.0)]);
        let band = mean_band(&[&a, &b]).unwrap();
        let last = band.last().unwrap();
        assert_eq!(last.0, 30.0, "ends at the shorter run's last evaluation");
        assert!(
            (last.1 - 0.8).abs() < 1e-12,
            "mean of 0.6 and 1.0: {last:?}"
        );
        assert!(last.2 >= 0.6 - 1e-12 && last.3 <= 1.0 + 1e-12 && last.2 < last.3);
        assert_eq!(band[0].1, 0.0, "nothing evaluated at wall 0");
        // t = 15 s: a holds 0.2, b holds 0.4.
        let mid = band.iter().find(|p| p.0 >= 15.0 && p.0 < 20.0).unwrap();
        assert!((mid.1 - 0.3).abs() < 1e-12, "{mid:?}");
        assert!(mean_band(&[]).is_none());
    }
}

/// `(τ, share of scores >= τ)` for τ = 0, 0.01, ..., 1: a performance
/// profile's points (rliable's run-score distribution).
pub fn profile_points(scores: &[f64]) -> Vec<(f64, f64)> {
    let n = scores.len().max(1) as f64;
    (0..=100)
        .map(|k| {
            let tau = k as f64 / 100.0;
            // A success rate of k episodes in n: compare with a little slack
            // so that 0.9 counts as at least 90 %.
            let above = scores.iter().filter(|&&s| s >= tau - 1e-9).count();
            (tau, above as f64 / n)
        })
        .collect()
}

/// Draws `performance_profile.png`: per arm, the share of its runs whose
/// final success is at least each level, at the top N and (lighter) at
/// twice the top N (Agarwal et al. 2021: the whole distribution over
/// seeds, where a mean hides the run that fails).
pub fn draw_performance_profiles(
    groups: &[String],
    results: &[super::ArmResult],
    top_n: usize,
    out: &Path,
) -> Result<()> {
    let twice = crate::sweep::twice_top_segments(top_n);
    let lighter = |c: RGBColor| {
        let half = |x: u8| x + (255 - x) / 2;
        RGBColor(half(c.0), half(c.1), half(c.2))
    };
    let mut lines: Vec<Line> = Vec::new();
    for g in groups {
        let rs: Vec<&super::ArmResult> = results.iter().filter(|r| &r.arm == g).collect();
        let top: Vec<f64> = rs.iter().map(|r| r.final_success_top_n).collect();
        lines.push((
            format!("{g} at N={top_n} ({} runs)", top.len()),
            colour(g, groups),
            profile_points(&top),
        ));
        let far: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.twice_top_n.map(|t| t.1))
            .collect();
        if !far.is_empty() && twice != top_n {
            lines.push((
                format!("{g} at N={twice} ({} runs)", far.len()),
                lighter(colour(g, groups)),
                profile_points(&far),
            ));
        }
    }
    figure(
        &out.join("performance_profile.png"),
        "performance profile: share of runs with final success >= level",
        "success level",
        "share of runs",
        &lines,
        &[],
        &[],
    )
}

#[cfg(test)]
mod profile_tests {
    use super::profile_points;

    #[test]
    fn the_profile_counts_the_runs_at_or_above_each_level() {
        let p = profile_points(&[0.5, 0.9, 0.95]);
        assert_eq!(p.len(), 101);
        assert_eq!(p[0], (0.0, 1.0));
        assert!((p[90].1 - 2.0 / 3.0).abs() < 1e-12, "0.9 counts at 90 %");
        assert!((p[91].1 - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(p[100].1, 0.0);
    }
}
