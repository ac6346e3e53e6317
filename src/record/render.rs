//! [`render_recording`]: one episode of a [`Recording`] as PNG frames and
//! a filmstrip, seen along the normal of the plane of motion (the hand of
//! in_hand_manipulation from above and from the side: [`super::hand_render`]).
//!
//! Image sizes are fixed so renders of different runs compare side by
//! side: frames are [`FRAME_SIZE_PX`] (640x640: a 34 px title over the
//! scene and, at its right, the action bars of [`ActionBars`]), the
//! filmstrip is [`FILMSTRIP_SIZE_PX`] (1280x1000: a 40 px title over a 4x3
//! grid of 320x320 panels, each with its own narrow bars). Each episode is drawn in one fixed window that holds
//! all of its motion, at equal scale on both axes, axes in cm. Text needs
//! fontconfig and a sans-serif font (fonts-dejavu-core).

use super::action_bars::{draw_action_bars, ActionBars, FRAME_BARS_PX};
use super::filmstrip::draw_filmstrip;
use super::hand_render::draw_hand_frame;
use super::view::{block_outline, fit_window, obstacle_outline, Plane, Window};
use super::{EpisodeRecording, RecordError, Recording, SceneFrame};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Size of every frame PNG, pixels (width, height).
pub const FRAME_SIZE_PX: (u32, u32) = (640, 640);
/// Height of a frame's title band, pixels.
pub const FRAME_TITLE_PX: u32 = 34;
/// Columns of the filmstrip grid.
pub const FILMSTRIP_COLUMNS: usize = 4;
/// Rows of the filmstrip grid (so at most 12 panels).
pub const FILMSTRIP_ROWS: usize = 3;
/// Side of one square filmstrip panel, pixels.
pub const FILMSTRIP_PANEL_PX: u32 = 320;
/// Height of the filmstrip's title band, pixels.
pub(crate) const FILMSTRIP_TITLE_PX: u32 = 40;
/// Size of the filmstrip PNG, pixels (width, height).
pub const FILMSTRIP_SIZE_PX: (u32, u32) = (
    FILMSTRIP_COLUMNS as u32 * FILMSTRIP_PANEL_PX,
    FILMSTRIP_ROWS as u32 * FILMSTRIP_PANEL_PX + FILMSTRIP_TITLE_PX,
);

/// Which episode to draw and how densely.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RenderOptions {
    /// Position of the episode in [`Recording::episodes`] (0 = first).
    pub episode: usize,
    /// Draw every k-th step (k >= 1); the last step is always drawn too.
    pub every: usize,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            episode: 0,
            every: 5,
        }
    }
}

/// What a render wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSummary {
    /// The episode's own index (as numbered in the file).
    pub episode: usize,
    /// Frame PNGs, in step order (`ep{episode:03}_frame{index:05}.png`).
    pub frames: Vec<PathBuf>,
    /// The filmstrip PNG (`ep{episode:03}_filmstrip.png`).
    pub filmstrip: PathBuf,
}

/// Draws frames and the filmstrip of one episode into `out_dir` (created
/// if missing; existing files of the same names are replaced).
pub fn render_recording(
    recording: &Recording,
    out_dir: &Path,
    opts: &RenderOptions,
) -> Result<RenderSummary, RecordError> {
    if opts.every == 0 {
        return Err(RecordError::InvalidRender(
            "`every` must be at least 1".into(),
        ));
    }
    let ep = recording.episodes.get(opts.episode).ok_or_else(|| {
        RecordError::InvalidRender(format!(
            "episode position {} requested, the recording has {} episodes",
            opts.episode,
            recording.episodes.len()
        ))
    })?;
    if ep.frames.is_empty() || ep.frames.len() != ep.states.len() {
        return Err(RecordError::InvalidRender(format!(
            "episode {} has {} frames and {} states",
            ep.episode,
            ep.frames.len(),
            ep.states.len()
        )));
    }
    std::fs::create_dir_all(out_dir).map_err(|source| RecordError::Io {
        action: "create folder",
        path: out_dir.to_path_buf(),
        source,
    })?;
    let plane = Plane::for_task(&recording.task, ep.frames[0].floor);
    let mut frames = Vec::new();
    for index in frame_indices(ep.frames.len(), opts.every) {
        let path = out_dir.join(format!("ep{:03}_frame{index:05}.png", ep.episode));
        draw_frame(recording, ep, plane, index, &path).map_err(|what| RecordError::Render {
            path: path.clone(),
            what,
        })?;
        frames.push(path);
    }
    let filmstrip = out_dir.join(format!("ep{:03}_filmstrip.png", ep.episode));
    draw_filmstrip(recording, ep, plane, &filmstrip).map_err(|what| RecordError::Render {
        path: filmstrip.clone(),
        what,
    })?;
    Ok(RenderSummary {
        episode: ep.episode,
        frames,
        filmstrip,
    })
}

/// Every `every`-th index of `n`, plus the last.
fn frame_indices(n: usize, every: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).step_by(every).collect();
    if n > 0 && v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

fn draw_frame(
    rec: &Recording,
    ep: &EpisodeRecording,
    plane: Plane,
    index: usize,
    path: &Path,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, FRAME_SIZE_PX).into_drawing_area();
    draw_frame_on(&root, rec, ep, plane, index, &[])?;
    root.present().map_err(text)
}

/// One frame of step `index` of the episode at position `episode`, drawn
/// as [`render_recording`] draws its frames but into memory: an RGB image
/// of [`FRAME_SIZE_PX`], row-major, 3 bytes a pixel. The window holds the
/// episode's frames and `also_fit` (fitted, not drawn), so a live view
/// whose episode is still growing can keep one scale throughout.
pub fn render_frame_rgb(
    recording: &Recording,
    episode: usize,
    index: usize,
    also_fit: &[SceneFrame],
) -> Result<Vec<u8>, RecordError> {
    let ep = recording.episodes.get(episode).ok_or_else(|| {
        RecordError::InvalidRender(format!(
            "episode position {episode} requested, the recording has {} episodes",
            recording.episodes.len()
        ))
    })?;
    if index >= ep.frames.len() || ep.frames.len() != ep.states.len() {
        return Err(RecordError::InvalidRender(format!(
            "step {index} requested of episode {} with {} frames and {} states",
            ep.episode,
            ep.frames.len(),
            ep.states.len()
        )));
    }
    let plane = Plane::for_task(&recording.task, ep.frames[0].floor);
    let (w, h) = FRAME_SIZE_PX;
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, FRAME_SIZE_PX).into_drawing_area();
        draw_frame_on(&root, recording, ep, plane, index, also_fit)
            .and_then(|()| root.present().map_err(text))
            .map_err(|what| RecordError::Render {
                path: PathBuf::from("<memory>"),
                what,
            })?;
    }
    Ok(rgb)
}

fn draw_frame_on(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    rec: &Recording,
    ep: &EpisodeRecording,
    plane: Plane,
    index: usize,
    also_fit: &[SceneFrame],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(text)?;
    let (frame, state) = (&ep.frames[index], &ep.states[index]);
    let solved = if state.success { "  (success)" } else { "" };
    let title = format!(
        "{}  N={}  episode {}  step {}  t = {:.2} s{solved}",
        rec.task, rec.segments, ep.episode, state.step, frame.time_s
    );
    let (title_band, below) = root.split_vertically(FRAME_TITLE_PX);
    title_band
        .titled(&title, ("sans-serif", 20).into_font().color(&BLACK))
        .map_err(text)?;
    let (width, _) = below.dim_in_pixel();
    let (area, strip) = below.split_horizontally(width.saturating_sub(FRAME_BARS_PX));
    let bars = ActionBars::frame(root.dim_in_pixel(), FRAME_TITLE_PX, state.action.len());
    draw_action_bars(&strip, &bars, state)?;
    if frame.hand.is_some() {
        return draw_hand_frame(&area, ep, index, also_fit);
    }
    let style = PanelStyle::FRAME;
    let window = fit_window(
        plane,
        ep.frames.iter().chain(also_fit),
        style.plot_px(area.dim_in_pixel()),
    );
    draw_panel(&area, plane, &window, ep, index, &style)
}

/// Sizes of one drawn scene (frame or filmstrip panel).
pub(crate) struct PanelStyle {
    pub margin: u32,
    pub x_label_px: u32,
    pub y_label_px: u32,
    pub label_font: u32,
    /// About how many tick labels per axis.
    pub ticks: usize,
    /// Axis titles shown (frames) or left out (small panels).
    pub axis_titles: bool,
}

impl PanelStyle {
    /// A full 640x640 frame.
    pub const FRAME: PanelStyle = PanelStyle {
        margin: 12,
        x_label_px: 45,
        y_label_px: 55,
        label_font: 14,
        ticks: 10,
        axis_titles: true,
    };
    /// A filmstrip panel.
    pub const PANEL: PanelStyle = PanelStyle {
        margin: 6,
        x_label_px: 22,
        y_label_px: 34,
        label_font: 11,
        ticks: 6,
        axis_titles: false,
    };

    /// Plot area left inside an area of `dim` pixels.
    pub fn plot_px(&self, dim: (u32, u32)) -> (u32, u32) {
        (
            dim.0.saturating_sub(2 * self.margin + self.y_label_px),
            dim.1.saturating_sub(2 * self.margin + self.x_label_px),
        )
    }
}

const ARM: RGBColor = RGBColor(255, 140, 26);
const TIP: RGBColor = RGBColor(230, 26, 26);
const TARGET: RGBColor = RGBColor(26, 170, 51);
const BLOCK: RGBColor = RGBColor(38, 89, 230);
const FLOOR: RGBColor = RGBColor(236, 236, 236);
const OBSTACLE: RGBColor = RGBColor(115, 115, 128);
const GRID: RGBColor = RGBColor(215, 215, 215);

/// Draws step `index` of `ep` into `area`: floor, axes, tip trail, target,
/// block or obstacle, arm (thick polyline with round joints), base and tip.
pub(crate) fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    plane: Plane,
    window: &Window,
    ep: &EpisodeRecording,
    index: usize,
    style: &PanelStyle,
) -> Result<(), String> {
    let frame = &ep.frames[index];
    let mut chart = ChartBuilder::on(area)
        .margin(style.margin)
        .x_label_area_size(style.x_label_px)
        .y_label_area_size(style.y_label_px)
        .build_cartesian_2d(window.x.clone(), window.y.clone())
        .map_err(text)?;
    let (plot_w, _) = chart.plotting_area().dim_in_pixel();
    if frame.floor {
        chart.plotting_area().fill(&FLOOR).map_err(text)?;
    }
    let (x_title, y_title) = plane.axis_titles();
    let mut mesh = chart.configure_mesh();
    let whole_cm = |v: &f64| format!("{v:.0}");
    mesh.label_style(("sans-serif", style.label_font))
        .x_labels(style.ticks)
        .y_labels(style.ticks)
        .x_label_formatter(&whole_cm)
        .y_label_formatter(&whole_cm)
        .light_line_style(TRANSPARENT)
        .bold_line_style(GRID);
    if style.axis_titles {
        mesh.x_desc(x_title).y_desc(y_title);
    }
    mesh.draw().map_err(text)?;

    let px_per_cm = 1.0 / window.cm_per_px(plot_w);
    let arm_px = ((2.0 * frame.arm_radius_m * 100.0 * px_per_cm).round() as u32).max(3);
    let trail: Vec<(f64, f64)> = ep.frames[..=index]
        .iter()
        .map(|f| plane.project(f.tip_m))
        .collect();
    chart
        .draw_series(LineSeries::new(trail, TIP.mix(0.3).stroke_width(2)))
        .map_err(text)?;

    let target = plane.project(frame.target_m);
    let target_px = ((0.75 * px_per_cm).round() as i32).max(5);
    chart
        .draw_series([
            Circle::new(target, target_px, TARGET.mix(0.55).filled()),
            Circle::new(target, target_px, TARGET.stroke_width(2)),
        ])
        .map_err(text)?;

    if let Some(b) = &frame.block {
        let outline = block_outline(plane, b);
        let mut closed = outline.clone();
        closed.extend(outline.first().copied());
        chart
            .draw_series([Polygon::new(outline, BLOCK.mix(0.85).filled())])
            .map_err(text)?;
        chart
            .draw_series(LineSeries::new(closed, BLOCK.stroke_width(1)))
            .map_err(text)?;
    }

    if let Some(o) = &frame.obstacle {
        chart
            .draw_series([Polygon::new(
                obstacle_outline(plane, o),
                OBSTACLE.mix(0.85).filled(),
            )])
            .map_err(text)?;
    }

    let arm: Vec<(f64, f64)> = frame
        .arm_points_m
        .iter()
        .map(|&p| plane.project(p))
        .collect();
    chart
        .draw_series(LineSeries::new(
            arm.iter().copied(),
            ARM.stroke_width(arm_px),
        ))
        .map_err(text)?;
    let joint_px = (arm_px / 2) as i32;
    chart
        .draw_series(arm.iter().map(|&p| Circle::new(p, joint_px, ARM.filled())))
        .map_err(text)?;
    if let Some(&base) = arm.first() {
        chart
            .draw_series([Circle::new(base, joint_px.max(3), BLACK.filled())])
            .map_err(text)?;
    }
    let tip_px = ((arm_px as f64 * 0.75).round() as i32).max(4);
    chart
        .draw_series([Circle::new(
            plane.project(frame.tip_m),
            tip_px,
            TIP.filled(),
        )])
        .map_err(text)?;
    Ok(())
}

/// Plotters' errors as text (their types are generic over the backend).
pub(crate) fn text<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

#[cfg(test)]
mod tests {
    use super::frame_indices;

    #[test]
    fn indices_every_k_and_last() {
        assert_eq!(frame_indices(10, 5), vec![0, 5, 9]);
        assert_eq!(frame_indices(11, 5), vec![0, 5, 10]);
        assert_eq!(frame_indices(1, 5), vec![0]);
        assert_eq!(frame_indices(3, 1), vec![0, 1, 2]);
    }
}
