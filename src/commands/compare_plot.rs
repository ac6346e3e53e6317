//! The comparison's figures, in the thesis's style: normalized return
//! against steps and against wall time with a 90% line, and segments
//! against steps.

use super::compare::Normalizer;
use crate::error::Result;
use crate::run::write_png;
use crate::run::MetricsRow;
use plotters::prelude::*;
use std::path::Path;

/// matplotlib's tab10, in the plan's group order (curriculum blue,
/// constant orange).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn colour(group: &str, groups: &[String]) -> RGBColor {
    let i = groups.iter().position(|g| g == group).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

/// A labelled, coloured polyline.
type Line = (String, RGBColor, Vec<(f64, f64)>);

/// One figure of several lines, with an optional horizontal reference line.
fn figure(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    reference: Option<f64>,
) -> Result<()> {
    let (mut x1, mut y0, mut y1) = (1.0f64, f64::MAX, f64::MIN);
    for (_, _, pts) in lines {
        for &(x, y) in pts {
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if let Some(r) = reference {
        y0 = y0.min(r);
        y1 = y1.max(r);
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
        if let Some(r) = reference {
            chart
                .draw_series(LineSeries::new(
                    vec![(0.0, r), (x1, r)],
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(|e| e.to_string())?
                .label("90% of max return")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.6)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// Draws the three comparison figures into `out`; `runs` are (group, seed,
/// metrics), coloured by the group's place in `groups`.
pub fn draw_compare(
    groups: &[String],
    runs: &[(String, u64, Vec<MetricsRow>)],
    smooth: &[Vec<(u64, f64, f64)>],
    norm: &Normalizer,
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
    figure(
        &out.join("return_vs_steps.png"),
        &format!("{task}: normalized return vs steps"),
        "env steps",
        "normalized return",
        &by_steps,
        Some(0.9),
    )?;
    figure(
        &out.join("return_vs_wall.png"),
        &format!("{task}: normalized return vs wall time"),
        "wall time (s)",
        "normalized return",
        &by_wall,
        Some(0.9),
    )?;
    figure(
        &out.join("segments_vs_steps.png"),
        &format!("{task}: segments per actuator vs steps"),
        "env steps",
        "segments N",
        &segments,
        None,
    )
}
