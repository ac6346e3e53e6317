//! Training curves as PNG (plotters): return and success against steps and
//! against wall time, coloured by the segments trained on.

use super::metrics::MetricsRow;
use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of `training.png`.
pub const PLOT_SIZE_PX: (u32, u32) = (1200, 800);

/// matplotlib's tab10, shared by the training and comparison figures.
pub(crate) const TAB10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// A colour per N, distinct for the committed segment counts (a curriculum's
/// stages never share one).
pub(crate) fn palette(segments: usize) -> RGBColor {
    const ORDER: [usize; 8] = [1, 2, 4, 5, 8, 10, 15, 20];
    let k = ORDER
        .iter()
        .position(|&n| n == segments)
        .unwrap_or(segments);
    TAB10[k % TAB10.len()]
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Usage(format!("cannot draw {}: {e}", path.display()))
}

type Series = Vec<(usize, Vec<(f64, f64)>)>;

/// A labelled line drawn over a panel's series in black with markers: the
/// top-N evaluation on the success panels.
type Overlay = Option<(String, Vec<(f64, f64)>)>;

/// One panel: title, x label, y label, series, fixed y range, overlay.
type PanelSpec<'a> = (
    &'a str,
    &'a str,
    &'a str,
    Series,
    Option<(f64, f64)>,
    Overlay,
);

/// Splits (x, y) points into runs of equal segment count.
fn runs(
    rows: &[MetricsRow],
    x: impl Fn(&MetricsRow) -> f64,
    y: impl Fn(&MetricsRow) -> f64,
) -> Series {
    let mut out: Series = Vec::new();
    for r in rows {
        let (px, py) = (x(r), y(r));
        if !py.is_finite() {
            continue;
        }
        match out.last_mut() {
            Some((n, pts)) if *n == r.segments => pts.push((px, py)),
            _ => {
                // Start the new run at the end of the previous so lines join.
                let mut pts = Vec::new();
                if let Some((_, prev)) = out.last() {
                    if let Some(&p) = prev.last() {
                        pts.push(p);
                    }
                }
                pts.push((px, py));
                out.push((r.segments, pts));
            }
        }
    }
    out
}

/// Tick label with as many digits as the tick spacing needs ("1.5k", "2M").
pub(crate) fn axis_label(x: f64) -> String {
    let (v, unit) = if x.abs() >= 1e6 {
        (x / 1e6, "M")
    } else if x.abs() >= 1e3 {
        (x / 1e3, "k")
    } else {
        (x, "")
    };
    let text = format!("{v:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text}{unit}")
}

/// Mean of each point's y with up to `window - 1` points before it.
pub(crate) fn trailing_mean(pts: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    let mut sum = 0.0;
    pts.iter()
        .enumerate()
        .map(|(i, &(x, y))| {
            sum += y;
            if i >= window {
                sum -= pts[i - window].1;
            }
            (x, sum / (i + 1).min(window) as f64)
        })
        .collect()
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &Series,
    y_range: Option<(f64, f64)>,
    overlay: &Overlay,
) -> std::result::Result<(), String> {
    let extra = overlay.iter().flat_map(|(_, p)| p.iter());
    let pts = series.iter().flat_map(|(_, p)| p.iter()).chain(extra);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if let Some((a, b)) = y_range {
        (y0, y1) = (a, b);
    }
    if (x1 - x0).abs() < 1e-12 {
        x1 = x0 + 1.0;
    }
    if (y1 - y0).abs() < 1e-12 {
        y1 = y0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|x| axis_label(*x))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut labelled = std::collections::BTreeSet::new();
    // Per-update values are noisy: a faint line of them under a bold
    // trailing mean over about a fortieth of the run.
    let total: usize = series.iter().map(|(_, p)| p.len()).sum();
    let window = (total / 40).max(1);
    for (n, pts) in series {
        let colour = palette(*n);
        if window > 1 {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), colour.mix(0.25)))
                .map_err(|e| e.to_string())?;
        }
        let s = chart
            .draw_series(LineSeries::new(
                trailing_mean(pts, window),
                colour.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?;
        if labelled.insert(*n) {
            s.label(format!("N = {n}")).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
    }
    if let Some((label, pts)) = overlay {
        if !pts.is_empty() {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(1)))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.filled()));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws a white PNG of `size` into `path` through a temporary file and a
/// rename, so a reader (or a crash) never leaves half a figure.
pub(crate) fn write_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> std::result::Result<(), String>,
) -> Result<()> {
    let tmp = path.with_extension("tmp.png");
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        draw(&root).map_err(|e| plot_err(path, e))?;
        root.present().map_err(|e| plot_err(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| Error::io("write", path, e))
}

/// Draws `training.png`: mean return and success rate against env steps
/// and against wall time. Written through a temporary file and a rename.
pub fn draw_training(rows: &[MetricsRow], title: &str, path: &Path) -> Result<()> {
    write_png(path, PLOT_SIZE_PX, |root| {
        let (top, body) = root.split_vertically(40);
        top.titled(title, ("sans-serif", 24))
            .map_err(|e| e.to_string())?;
        let areas = body.split_evenly((2, 2));
        let step = |r: &MetricsRow| r.step as f64;
        let wall = |r: &MetricsRow| r.wall_s;
        let ret = |r: &MetricsRow| r.mean_return;
        let succ = |r: &MetricsRow| r.success_rate;
        let evals = |x: &dyn Fn(&MetricsRow) -> f64| -> Overlay {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.eval_top_success.is_finite())
                .map(|r| (x(r), r.eval_top_success))
                .collect();
            (!pts.is_empty()).then(|| ("top-N evaluation".to_string(), pts))
        };
        let specs: [PanelSpec; 4] = [
            (
                "mean return vs steps",
                "env steps",
                "return",
                runs(rows, step, ret),
                None,
                None,
            ),
            (
                "success rate vs steps",
                "env steps",
                "success",
                runs(rows, step, succ),
                Some((0.0, 1.0)),
                evals(&step),
            ),
            (
                "mean return vs wall time",
                "wall time (s)",
                "return",
                runs(rows, wall, ret),
                None,
                None,
            ),
            (
                "success rate vs wall time",
                "wall time (s)",
                "success",
                runs(rows, wall, succ),
                Some((0.0, 1.0)),
                evals(&wall),
            ),
        ];
        for (area, (t, xl, yl, series, yr, overlay)) in areas.iter().zip(specs.iter()) {
            panel(area, t, xl, yl, series, *yr, overlay).map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// The series' legend in the lower right corner, on a light box (every
/// figure of the crate draws it so).
pub(crate) fn draw_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::{axis_label, trailing_mean};

    #[test]
    fn tick_labels_keep_the_digits_that_tell_ticks_apart() {
        assert_eq!(axis_label(1500.0), "1.5k");
        assert_eq!(axis_label(2000.0), "2k");
        assert_eq!(axis_label(2_500_000.0), "2.5M");
        assert_eq!(axis_label(250.0), "250");
        assert_eq!(axis_label(0.0), "0");
    }

    #[test]
    fn the_trailing_mean_averages_the_last_window_points() {
        let pts = [(0.0, 1.0), (1.0, 3.0), (2.0, 5.0), (3.0, 7.0)];
        let m = trailing_mean(&pts, 2);
        assert_eq!(m, vec![(0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (3.0, 6.0)]);
        assert_eq!(trailing_mean(&pts, 1), pts.to_vec());
    }
}
