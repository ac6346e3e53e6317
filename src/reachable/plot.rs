//! `reachable --plot`: the targets, green where an open-loop policy reaches
//! them, and the final tips it chose from.

use super::{ReachableReport, TargetOutcome};
use crate::error::Result;
use crate::run::{draw_legend, write_png};
use crate::task::planar_reach_obstacle::{somogym_obstacle, TARGET_ALONG_M, TARGET_LATERAL_M};
use crate::task::TaskKind;
use plotters::prelude::*;
use std::path::Path;

/// The final tips (grey: constant actions, light blue: two-phase ones) and
/// the targets, green where the policy chosen for them succeeded on every
/// scoring draw (noise free: reached), orange on some, red on none, in the
/// plane (cm); the obstacle and the target rectangle where the task has them.
pub(super) fn draw(
    path: &Path,
    report: &ReachableReport,
    constant_tips: &[[f64; 2]],
    two_phase_tips: &[[f64; 2]],
    outcomes: &[TargetOutcome],
) -> Result<()> {
    let obstacle = report.task == TaskKind::PlanarReachObstacle;
    let (xs, ys) = if obstacle {
        (-4.0..8.0, 0.0..11.0)
    } else {
        (-11.0..11.0, -1.0..11.0)
    };
    write_png(path, (800, 760), |root| {
        let class = if report.two_phase.is_some() {
            "a constant or two-phase action"
        } else {
            "a constant action"
        };
        let noise = if report.draws > 0 {
            format!(", action noise {}", report.action_noise_std)
        } else {
            String::new()
        };
        let title = format!(
            "{} N={}, ramp {}/s{noise}: {:.0}% reachable by {class}",
            report.task,
            report.segments,
            report.torque_rate_per_s,
            100.0 * report.ceiling
        );
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(xs.clone(), ys.clone())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("lateral (cm)")
            .y_desc("along the arm at rest (cm)")
            .draw()
            .map_err(|e| e.to_string())?;
        let cm = |p: &[f64; 2]| (100.0 * p[0], 100.0 * p[1]);
        let inside = |p: &(f64, f64)| xs.contains(&p.0) && ys.contains(&p.1);
        for (tips, colour, label) in [
            (
                two_phase_tips,
                RGBColor(170, 200, 235),
                "final tip of a two-phase action",
            ),
            (
                constant_tips,
                RGBColor(150, 150, 150),
                "final tip of a constant action",
            ),
        ] {
            if tips.is_empty() {
                continue;
            }
            chart
                .draw_series(
                    tips.iter()
                        .map(cm)
                        .filter(inside)
                        .map(|t| Circle::new(t, 1, colour.filled())),
                )
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
        }
        if obstacle {
            let o = somogym_obstacle();
            let c = cm(&o.centre_plane_m);
            let r = 100.0 * o.radius_m;
            let ring: Vec<(f64, f64)> = (0..=72)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / 72.0;
                    (c.0 + r * a.cos(), c.1 + r * a.sin())
                })
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    ring,
                    RGBColor(120, 60, 20).mix(0.5),
                )))
                .map_err(|e| e.to_string())?
                .label("obstacle")
                .legend(|(x, y)| {
                    Circle::new((x + 10, y), 5, RGBColor(120, 60, 20).mix(0.5).filled())
                });
            let (y0, y1) = (100.0 * TARGET_LATERAL_M[0], 100.0 * TARGET_LATERAL_M[1]);
            let (z0, z1) = (100.0 * TARGET_ALONG_M[0], 100.0 * TARGET_ALONG_M[1]);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(y0, z0), (y1, z0), (y1, z1), (y0, z1), (y0, z0)],
                    BLACK,
                )))
                .map_err(|e| e.to_string())?
                .label("target region")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
            let rest = RGBColor(60, 60, 200).stroke_width(3);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, 0.0), (0.0, 10.0)],
                    rest,
                )))
                .map_err(|e| e.to_string())?
                .label("arm at rest (its centre line)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], rest));
        }
        let some = if report.draws > 0 {
            "target reached on some draws"
        } else {
            ""
        };
        for (keep, colour, label) in [
            (
                Box::new(|s: f64| s >= 1.0) as Box<dyn Fn(f64) -> bool>,
                RGBColor(0, 150, 0),
                if report.draws > 0 {
                    "target reached on every draw"
                } else {
                    "target reachable"
                },
            ),
            (
                Box::new(|s: f64| s > 0.0 && s < 1.0),
                RGBColor(235, 140, 0),
                some,
            ),
            (
                Box::new(|s: f64| s <= 0.0),
                RGBColor(210, 0, 0),
                "target not reached",
            ),
        ] {
            if !outcomes.iter().any(|o| keep(o.best)) {
                continue;
            }
            chart
                .draw_series(
                    outcomes
                        .iter()
                        .filter(|o| keep(o.best))
                        .map(|o| Circle::new(cm(&o.target_m), 3, colour.filled())),
                )
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
        }
        draw_legend(&mut chart)?;
        Ok(())
    })
}
