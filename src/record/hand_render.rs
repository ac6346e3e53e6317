//! The hand drawn from two views side by side: from above (world x-y) and
//! from the side (world x-z, seen from -y), each with the fingers' centre
//! lines (as thick as the finger's section), their fingertips, the base
//! boxes, the palm and the cube's projected outline (so its turn shows from
//! above). Both views share one scale and hold the whole episode. Parts are
//! drawn far to near (painter's order along the view's direction).
//!
//! A frame keeps [`FRAME_SIZE_PX`](super::FRAME_SIZE_PX) and its action bars
//! (8 of them); the top view takes the left [`HAND_VIEW_SPLIT_PX`] pixels.
//! The filmstrip keeps its size with a [`HAND_FILMSTRIP_COLUMNS`] x
//! [`HAND_FILMSTRIP_ROWS`] grid of wide panels, each holding both views.

use super::action_bars::FRAME_BARS_PX;
use super::hand_scene::unit_quat;
use super::render::{text, FRAME_SIZE_PX};
use super::view::{bounds_scale, box_outline, obstacle_outline, window_at, Plane, Window};
use super::{EpisodeRecording, HandFrame, ObstaclePose, Recording, SceneFrame};
use nalgebra as na;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Image column where a frame's side view starts (the top view is left of
/// it, the action bars right of both).
pub const HAND_VIEW_SPLIT_PX: u32 = (FRAME_SIZE_PX.0 - FRAME_BARS_PX) / 2;
/// Columns of the hand's filmstrip grid.
pub const HAND_FILMSTRIP_COLUMNS: usize = 2;
/// Rows of the hand's filmstrip grid (so at most 6 panels).
pub const HAND_FILMSTRIP_ROWS: usize = 3;

const FINGER: RGBColor = RGBColor(255, 140, 26);
const FINGERTIP: RGBColor = RGBColor(200, 200, 200);
const OUTLINE: RGBColor = RGBColor(80, 80, 80);
const BASE: RGBColor = RGBColor(60, 170, 80);
const PALM: RGBColor = RGBColor(175, 175, 200);
/// The cube's fill (opaque, so a reader of the PNG finds it exactly).
pub(crate) const CUBE: RGBColor = RGBColor(38, 89, 230);
const CUBE_EDGE: RGBColor = RGBColor(10, 30, 110);
const GRID: RGBColor = RGBColor(215, 215, 215);

/// The two views, left to right.
const VIEWS: [(Plane, &str); 2] = [
    (Plane::Xy, "from above (x-y)"),
    (Plane::Xz, "from the side (x-z, from -y)"),
];

/// Sizes of one view.
struct ViewStyle {
    margin: u32,
    x_label_px: u32,
    y_label_px: u32,
    label_font: u32,
    ticks: usize,
    captions: bool,
}

const FRAME_STYLE: ViewStyle = ViewStyle {
    margin: 6,
    x_label_px: 36,
    y_label_px: 38,
    label_font: 12,
    ticks: 8,
    captions: true,
};
const PANEL_STYLE: ViewStyle = ViewStyle {
    margin: 4,
    x_label_px: 20,
    y_label_px: 28,
    label_font: 10,
    ticks: 6,
    captions: false,
};
/// Height of a frame view's caption, pixels.
const CAPTION_PX: u32 = 22;

impl ViewStyle {
    fn plot_px(&self, dim: (u32, u32)) -> (u32, u32) {
        let caption = if self.captions { CAPTION_PX } else { 0 };
        (
            dim.0.saturating_sub(2 * self.margin + self.y_label_px),
            dim.1
                .saturating_sub(2 * self.margin + self.x_label_px + caption),
        )
    }
}

/// The two views' windows for plots of `plot_px` each: one scale (the
/// larger view's need) over every hand of `frames`.
fn fit_views<'a>(
    frames: impl IntoIterator<Item = &'a SceneFrame> + Clone,
    plot_px: (u32, u32),
) -> [Window; 2] {
    let fits = VIEWS.map(|(plane, _)| {
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for hand in frames.clone().into_iter().filter_map(|f| f.hand.as_ref()) {
            for (u, v) in extent_points(plane, hand) {
                lo = (lo.0.min(u), lo.1.min(v));
                hi = (hi.0.max(u), hi.1.max(v));
            }
        }
        bounds_scale(lo, hi, plot_px)
    });
    let scale = fits[0].1.max(fits[1].1);
    fits.map(|(centre, _)| window_at(centre, scale, plot_px))
}

/// Every projected point the view must hold (cm).
fn extent_points(plane: Plane, hand: &HandFrame) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    let half_cm = 100.0 * hand.finger_width_m / 2.0;
    for f in &hand.fingers {
        for p in f.centre_line_m() {
            let (u, v) = plane.project(p);
            pts.extend([(u - half_cm, v - half_cm), (u + half_cm, v + half_cm)]);
        }
        let (u, v) = plane.project(f.fingertip_m);
        let r = 100.0 * f.fingertip_radius_m;
        pts.extend([(u - r, v - r), (u + r, v + r)]);
    }
    for b in &hand.bases {
        pts.extend(box_outline(plane, b.pos_m, b.quat_wxyz, b.half_m));
    }
    pts.extend(obstacle_outline(plane, &palm_axis(hand)));
    let c = &hand.cube;
    pts.extend(box_outline(
        plane,
        c.pos_m,
        c.quat_wxyz,
        [c.edge_m / 2.0; 3],
    ));
    pts
}

/// The palm as a cylinder by its axis' end centres.
fn palm_axis(hand: &HandFrame) -> ObstaclePose {
    let p = &hand.palm;
    let centre = na::Vector3::from(p.pos_m);
    let half = unit_quat(p.quat_wxyz) * na::Vector3::z() * p.half_height_m;
    ObstaclePose {
        from_m: (centre - half).into(),
        to_m: (centre + half).into(),
        radius_m: p.radius_m,
    }
}

/// How near a world point is to the viewer of `plane` (larger: nearer).
fn nearness(plane: Plane, p: [f64; 3]) -> f64 {
    match plane {
        Plane::Xz => -p[1],
        Plane::Xy | Plane::Yz => p[2],
    }
}

/// Draws both views of `hand` side by side into `area`, in `windows`.
fn draw_views(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    windows: &[Window; 2],
    hand: &HandFrame,
    style: &ViewStyle,
) -> Result<(), String> {
    let halves = area.split_evenly((1, 2));
    for ((half, window), (plane, caption)) in halves.iter().zip(windows).zip(VIEWS) {
        let view = if style.captions {
            half.titled(caption, ("sans-serif", 15).into_font().color(&BLACK))
                .map_err(text)?
        } else {
            half.clone()
        };
        draw_view(&view, plane, window, hand, style)?;
    }
    Ok(())
}

/// One part to draw, in painter's order.
enum Part {
    Base(usize),
    Palm,
    Cube,
    Piece(usize, usize),
    Fingertip(usize),
}

fn draw_view(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    plane: Plane,
    window: &Window,
    hand: &HandFrame,
    style: &ViewStyle,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin(style.margin)
        .x_label_area_size(style.x_label_px)
        .y_label_area_size(style.y_label_px)
        .build_cartesian_2d(window.x.clone(), window.y.clone())
        .map_err(text)?;
    let (plot_w, _) = chart.plotting_area().dim_in_pixel();
    let (x_title, y_title) = plane.axis_titles();
    let whole_cm = |v: &f64| format!("{v:.0}");
    let mut mesh = chart.configure_mesh();
    mesh.label_style(("sans-serif", style.label_font))
        .x_labels(style.ticks)
        .y_labels(style.ticks)
        .x_label_formatter(&whole_cm)
        .y_label_formatter(&whole_cm)
        .light_line_style(TRANSPARENT)
        .bold_line_style(GRID);
    if style.captions {
        mesh.x_desc(x_title).y_desc(y_title);
    }
    mesh.draw().map_err(text)?;
    let px_per_cm = 1.0 / window.cm_per_px(plot_w);
    let px = |m: f64| 100.0 * m * px_per_cm;

    let mut parts: Vec<(f64, Part)> = Vec::new();
    for (i, b) in hand.bases.iter().enumerate() {
        parts.push((nearness(plane, b.pos_m), Part::Base(i)));
    }
    let palm = palm_axis(hand);
    let palm_near = nearness(plane, palm.from_m).max(nearness(plane, palm.to_m));
    parts.push((palm_near, Part::Palm));
    parts.push((nearness(plane, hand.cube.pos_m), Part::Cube));
    for (i, f) in hand.fingers.iter().enumerate() {
        for (k, p) in f.pieces.iter().enumerate() {
            let mid: [f64; 3] = std::array::from_fn(|j| (p.from_m[j] + p.to_m[j]) / 2.0);
            parts.push((nearness(plane, mid), Part::Piece(i, k)));
        }
        parts.push((nearness(plane, f.fingertip_m), Part::Fingertip(i)));
    }
    parts.sort_by(|a, b| a.0.total_cmp(&b.0));

    let thick_px = (px(hand.finger_thickness_m).round() as u32).max(3);
    for (_, part) in &parts {
        match *part {
            Part::Base(i) => {
                let b = &hand.bases[i];
                let outline = box_outline(plane, b.pos_m, b.quat_wxyz, b.half_m);
                chart
                    .draw_series([Polygon::new(outline, BASE.filled())])
                    .map_err(text)?;
            }
            Part::Palm => {
                chart
                    .draw_series([Polygon::new(obstacle_outline(plane, &palm), PALM.filled())])
                    .map_err(text)?;
            }
            Part::Cube => {
                let c = &hand.cube;
                let outline = box_outline(plane, c.pos_m, c.quat_wxyz, [c.edge_m / 2.0; 3]);
                let mut closed = outline.clone();
                closed.extend(outline.first().copied());
                chart
                    .draw_series([Polygon::new(outline, CUBE.filled())])
                    .map_err(text)?;
                chart
                    .draw_series(LineSeries::new(closed, CUBE_EDGE.stroke_width(2)))
                    .map_err(text)?;
            }
            Part::Piece(i, k) => {
                let p = &hand.fingers[i].pieces[k];
                let ends = [plane.project(p.from_m), plane.project(p.to_m)];
                chart
                    .draw_series(LineSeries::new(ends, FINGER.stroke_width(thick_px)))
                    .map_err(text)?;
                let r = (thick_px / 2) as i32;
                chart
                    .draw_series(ends.map(|e| Circle::new(e, r, FINGER.filled())))
                    .map_err(text)?;
                // The centre line itself, so bends read at any thickness.
                chart
                    .draw_series(LineSeries::new(ends, OUTLINE.stroke_width(1)))
                    .map_err(text)?;
            }
            Part::Fingertip(i) => {
                let f = &hand.fingers[i];
                let c = plane.project(f.fingertip_m);
                let r = (px(f.fingertip_radius_m).round() as i32).max(3);
                chart
                    .draw_series([
                        Circle::new(c, r, FINGERTIP.filled()),
                        Circle::new(c, r, OUTLINE.stroke_width(1)),
                    ])
                    .map_err(text)?;
            }
        }
    }
    Ok(())
}

/// Draws step `index`'s two views into `area` (a frame's scene area, left
/// of its bars), in windows fitted to the episode and `also_fit`: square
/// plots at the top (the views' width sets the scale), the step's cube
/// numbers under them.
pub(crate) fn draw_hand_frame(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    ep: &EpisodeRecording,
    index: usize,
    also_fit: &[SceneFrame],
) -> Result<(), String> {
    let hand = ep.frames[index]
        .hand
        .as_ref()
        .ok_or("step has no hand to draw")?;
    let (w, h) = area.dim_in_pixel();
    let s = &FRAME_STYLE;
    let plot_side = (w / 2).saturating_sub(2 * s.margin + s.y_label_px);
    let views_h = (plot_side + 2 * s.margin + s.x_label_px + CAPTION_PX).min(h);
    let (views, below) = area.split_vertically(views_h);
    let windows = fit_views(
        ep.frames.iter().chain(also_fit),
        s.plot_px((w / 2, views_h)),
    );
    draw_views(&views, &windows, hand, s)?;
    let font = ("sans-serif", 15).into_font().color(&BLACK);
    let state = &ep.states[index];
    let mut lines = vec![format!("reward {:.2}", state.reward)];
    if let Some(hs) = &state.hand {
        let p = hs.cube_pos_m.map(|v| 100.0 * v);
        lines.insert(
            0,
            format!(
                "cube turned {:.1} deg about z (unwrapped; success at 45)",
                hs.cube_yaw_unwrapped_rad.to_degrees()
            ),
        );
        lines.insert(
            1,
            format!("cube at ({:.1}, {:.1}, {:.1}) cm", p[0], p[1], p[2]),
        );
    }
    for (k, line) in lines.iter().enumerate() {
        below
            .draw_text(line, &font, (16, 16 + 24 * k as i32))
            .map_err(text)?;
    }
    Ok(())
}

/// The hand's filmstrip of `ep` to `path` ([`FILMSTRIP_SIZE_PX`]).
pub(crate) fn draw_hand_filmstrip(
    rec: &Recording,
    ep: &EpisodeRecording,
    path: &Path,
) -> Result<(), String> {
    let layout = super::filmstrip::Layout {
        grid: (HAND_FILMSTRIP_ROWS, HAND_FILMSTRIP_COLUMNS),
        title_note: "; left from above, right from the side",
        title_font_px: 20,
        legend_from_right_px: 100,
    };
    let mut windows = None;
    super::filmstrip::draw_panels(rec, ep, path, &layout, |area, index| {
        let hand = ep.frames[index]
            .hand
            .as_ref()
            .ok_or("step has no hand to draw")?;
        // Every panel has the same size, so one pair of windows fits all.
        let windows = windows.get_or_insert_with(|| {
            let (w, h) = area.dim_in_pixel();
            fit_views(&ep.frames, PANEL_STYLE.plot_px((w / 2, h)))
        });
        draw_views(area, windows, hand, &PANEL_STYLE)
    })
}
