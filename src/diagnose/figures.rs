//! The diagnosis figures: the learning signals of one or more runs against
//! env steps, and the failure map (every evaluated episode's start,
//! coloured by its outcome), one panel per run.

use super::{log_std_of_entropy, start_point, RunDiagnosis};
use crate::error::Result;
use crate::run::{axis_label, trailing_mean, write_png, MetricsRow, TAB10};
use crate::task::TaskKind;
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of the signals figure (4 x 2 panels).
pub const SIGNALS_PX: (u32, u32) = (1800, 900);

type Line = (String, RGBColor, Vec<(f64, f64)>);

/// `c` halfway to white (a run's second line in the same panel).
fn lighter(c: RGBColor) -> RGBColor {
    let half = |x: u8| x + (255 - x) / 2;
    RGBColor(half(c.0), half(c.1), half(c.2))
}

/// Short label of a run: its folder's name.
fn label(r: &RunDiagnosis) -> String {
    r.run.file_name().map_or_else(
        || r.run.display().to_string(),
        |n| n.to_string_lossy().into(),
    )
}

fn series(r: &RunDiagnosis, y: impl Fn(&MetricsRow) -> f64) -> Vec<(f64, f64)> {
    r.rows
        .iter()
        .map(|row| (row.step as f64, y(row)))
        .filter(|p| p.1.is_finite())
        .collect()
}

fn chart_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    lines: &[Line],
    smooth: bool,
    switches: &[(f64, RGBColor)],
) -> std::result::Result<(), String> {
    let pts = lines.iter().flat_map(|(_, _, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if (x1 - x0).abs() < 1e-12 {
        x1 = x0 + 1.0;
    }
    if (y1 - y0).abs() < 1e-12 {
        (y0, y1) = (y0 - 0.5, y1 + 0.5);
    }
    let pad = 0.05 * (y1 - y0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("env steps")
        .x_label_formatter(&|x| axis_label(*x))
        .draw()
        .map_err(|e| e.to_string())?;
    for &(x, colour) in switches {
        chart
            .draw_series(LineSeries::new(
                [(x, y0 - pad), (x, y1 + pad)],
                colour.mix(0.5),
            ))
            .map_err(|e| e.to_string())?;
    }
    for (name, colour, pts) in lines {
        let colour = *colour;
        let window = if smooth { (pts.len() / 40).max(1) } else { 1 };
        if window > 1 {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), colour.mix(0.2)))
                .map_err(|e| e.to_string())?;
        }
        chart
            .draw_series(LineSeries::new(
                trailing_mean(pts, window),
                colour.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    crate::run::draw_legend(&mut chart)
}

/// Draws the learning signals of `runs` (one colour each; thin vertical
/// lines at their stage switches) into `path`.
pub fn draw_signals(runs: &[RunDiagnosis], path: &Path) -> Result<()> {
    let colour = |i: usize| TAB10[i % TAB10.len()];
    let per_run = |f: &dyn Fn(&RunDiagnosis) -> Vec<(f64, f64)>, suffix: &str| -> Vec<Line> {
        runs.iter()
            .enumerate()
            .map(|(i, r)| (format!("{}{suffix}", label(r)), colour(i), f(r)))
            .collect()
    };
    let switches: Vec<(f64, RGBColor)> = runs
        .iter()
        .enumerate()
        .flat_map(|(i, r)| {
            r.rows
                .windows(2)
                .filter(|w| w[0].stage != w[1].stage)
                .map(move |w| (w[0].step as f64, colour(i)))
                .collect::<Vec<_>>()
        })
        .collect();
    let mut evals = per_run(&|r| series(r, |x| x.eval_top_success), " top N");
    evals.extend(
        per_run(&|r| series(r, |x| x.eval_current_success), " N trained on")
            .into_iter()
            .map(|(n, c, p)| (n, lighter(c), p)),
    );
    let panels: [(&str, Vec<Line>, bool); 8] = [
        ("evaluation success (deterministic)", evals, false),
        (
            "training success (sampled actions)",
            per_run(&|r| series(r, |x| x.success_rate), ""),
            true,
        ),
        (
            "policy log-std (mean over actuators)",
            per_run(
                &|r| series(r, |x| log_std_of_entropy(x.entropy, r.act_dim)),
                "",
            ),
            true,
        ),
        (
            "approx KL (nats)",
            per_run(&|r| series(r, |x| x.approx_kl), ""),
            true,
        ),
        (
            "clip fraction",
            per_run(&|r| series(r, |x| x.clip_frac), ""),
            true,
        ),
        (
            "explained variance",
            per_run(&|r| series(r, |x| x.explained_variance), ""),
            true,
        ),
        (
            "value loss",
            per_run(&|r| series(r, |x| x.value_loss), ""),
            true,
        ),
        (
            "learning rate",
            per_run(&|r| series(r, |x| x.learning_rate), ""),
            false,
        ),
    ];
    write_png(path, SIGNALS_PX, |root| {
        let areas = root.split_evenly((2, 4));
        for (area, (title, lines, smooth)) in areas.iter().zip(&panels) {
            chart_panel(area, title, lines, *smooth, &switches)?;
        }
        Ok(())
    })
}

/// Draws every evaluated episode's start (reaching: the target; pushing:
/// the block), green when it succeeded and red when it failed, one panel
/// per run, into `path`.
pub fn draw_failures(runs: &[RunDiagnosis], task: TaskKind, path: &Path) -> Result<()> {
    let (what, w) = match task {
        TaskKind::BlockPush => ("block start", 600),
        _ => ("target", 600),
    };
    let size = ((w * runs.len().max(1)) as u32, 620);
    write_png(path, size, |root| {
        let areas = root.split_evenly((1, runs.len().max(1)));
        for (area, r) in areas.iter().zip(runs) {
            let pts: Vec<([f64; 2], bool)> = r
                .episodes
                .iter()
                .filter_map(|e| start_point(task, &e.start_obs).map(|p| (p, e.success)))
                .collect();
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for (p, _) in &pts {
                (x0, x1, y0, y1) = (x0.min(p[0]), x1.max(p[0]), y0.min(p[1]), y1.max(p[1]));
            }
            if x0 > x1 {
                (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
            }
            // The same scale on both axes, a margin around the points.
            let half = 0.55 * (x1 - x0).max(y1 - y0).max(0.1);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!(
                        "{}: {:.0} % of {} at N={}",
                        label(r),
                        100.0 * r.success,
                        r.episodes.len(),
                        r.segments
                    ),
                    ("sans-serif", 18),
                )
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(format!("{what}: lateral (cm)"))
                .y_desc(format!("{what}: along (cm)"))
                .draw()
                .map_err(|e| e.to_string())?;
            let green = RGBColor(44, 160, 44);
            let red = RGBColor(214, 39, 40);
            for (ok, colour, name) in [(true, green, "success"), (false, red, "failure")] {
                chart
                    .draw_series(
                        pts.iter()
                            .filter(|(_, s)| *s == ok)
                            .map(|(p, _)| Circle::new((p[0], p[1]), 3, colour.filled())),
                    )
                    .map_err(|e| e.to_string())?
                    .label(name)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
            }
            crate::run::draw_legend(&mut chart)?;
        }
        Ok(())
    })
}
