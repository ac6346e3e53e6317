//! The contact report's figure: how far each coarser N's replay of the top
//! N's actions takes the block from the top N's path, step by step, and the
//! first episode's block paths and normal forces.

use super::ContactReport;
use crate::error::Result;
use crate::run::{palette, write_png};
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of the figure.
pub const CONTACT_PLOT_PX: (u32, u32) = (1500, 500);

type Curve = (usize, Vec<(f64, f64)>);

fn bounds(curves: &[Curve]) -> (f64, f64, f64, f64) {
    let pts = curves
        .iter()
        .flat_map(|(_, p)| p.iter())
        .filter(|p| p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if x0 > x1 {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        if (b - a).abs() < 1e-12 {
            (a - 0.5, b + 0.5)
        } else {
            (a, b)
        }
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    (x0, x1, y0, y1)
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (title, x_label, y_label): (&str, &str, &str),
    curves: &[Curve],
    (top, top_label): (usize, &str),
    equal_axes: bool,
) -> std::result::Result<(), String> {
    let (mut x0, mut x1, mut y0, mut y1) = bounds(curves);
    if equal_axes {
        // Plane paths: the same scale on both axes.
        let half = 0.5 * (x1 - x0).max(y1 - y0) * 1.1;
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1, y0, y1) = (cx - half, cx + half, cy - half, cy + half);
    }
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| e.to_string())?;
    for (n, pts) in curves {
        let colour = if *n == top { BLACK } else { palette(*n) };
        let label = if *n == top {
            format!("N = {n} ({top_label})")
        } else {
            format!("N = {n} (its actions replayed)")
        };
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied().filter(|p| p.1.is_finite()),
                colour.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws the report's figure into `path` (PNG, written through a rename).
pub fn draw_contact_report(report: &ContactReport, path: &Path) -> Result<()> {
    let top = report.top_segments;
    let parting: Vec<Curve> = std::iter::once(&report.floor)
        .chain(&report.rows)
        .map(|r| {
            let pts = r
                .block_distance_mm
                .iter()
                .enumerate()
                .map(|(k, &d)| ((k + 1) as f64, d));
            (r.segments, pts.collect())
        })
        .collect();
    let paths: Vec<Curve> = report
        .example
        .iter()
        .map(|t| {
            let pts = t
                .steps
                .iter()
                .map(|s| (s.block_m[0] * 1e3, s.block_m[1] * 1e3));
            (t.segments, pts.collect())
        })
        .collect();
    let forces: Vec<Curve> = report
        .example
        .iter()
        .map(|t| {
            let pts = t
                .steps
                .iter()
                .enumerate()
                .map(|(k, s)| ((k + 1) as f64, s.normal_n));
            (t.segments, pts.collect())
        })
        .collect();
    write_png(path, CONTACT_PLOT_PX, |root| {
        let areas = root.split_evenly((1, 3));
        panel(
            &areas[0],
            (
                &format!(
                    "block off the N={top} path (mean of {} episodes)",
                    report.episodes
                ),
                "action step",
                "distance (mm)",
            ),
            &parting,
            (top, "floor: its own actions + 1e-3 noise"),
            false,
        )?;
        panel(
            &areas[1],
            ("block path, episode 0", "lateral (mm)", "along (mm)"),
            &paths,
            (top, "top, the policy"),
            true,
        )?;
        panel(
            &areas[2],
            (
                "arm-block normal force, episode 0",
                "action step",
                "force (N)",
            ),
            &forces,
            (top, "top, the policy"),
            false,
        )
    })
}
