//! The filmstrip: up to 12 evenly spaced steps of one episode in a 4x3
//! grid, all in the same window, so the motion reads at a glance.

use super::action_bars::{draw_action_bars, draw_legend, ActionBars, PANEL_BARS_PX};
use super::hand_render::draw_hand_filmstrip;
use super::render::{
    draw_panel, text, PanelStyle, FILMSTRIP_COLUMNS, FILMSTRIP_ROWS, FILMSTRIP_SIZE_PX,
    FILMSTRIP_TITLE_PX,
};
use super::view::{fit_window, Plane};
use super::{EpisodeRecording, Recording, StateRecord};
use plotters::prelude::*;
use std::path::Path;

/// Draws the filmstrip of `ep` to `path` ([`FILMSTRIP_SIZE_PX`]).
pub(crate) fn draw_filmstrip(
    rec: &Recording,
    ep: &EpisodeRecording,
    plane: Plane,
    path: &Path,
) -> Result<(), String> {
    if ep.frames.first().is_some_and(|f| f.hand.is_some()) {
        return draw_hand_filmstrip(rec, ep, path);
    }
    let layout = Layout {
        grid: (FILMSTRIP_ROWS, FILMSTRIP_COLUMNS),
        title_note: "",
        title_font_px: 22,
        legend_from_right_px: 120,
    };
    let style = PanelStyle::PANEL;
    let mut window = None;
    draw_panels(rec, ep, path, &layout, |area, index| {
        // Every panel has the same size, so one window fits them all.
        let window = window.get_or_insert_with(|| {
            fit_window(plane, &ep.frames, style.plot_px(area.dim_in_pixel()))
        });
        draw_panel(area, plane, window, ep, index, &style)
    })
}

/// How a filmstrip lays out its panels and title.
pub(crate) struct Layout {
    /// (rows, columns) of panels.
    pub(crate) grid: (usize, usize),
    /// Appended to the title (what the panels show).
    pub(crate) title_note: &'static str,
    /// The title's font size, px.
    pub(crate) title_font_px: u32,
    /// Where the bars' legend starts, px from the title band's right edge.
    pub(crate) legend_from_right_px: i32,
}

/// The filmstrip's frame, shared by every task: the title band with the
/// bars' legend, then evenly spaced steps in the grid, each a panel with its
/// caption and its action bars on the right; `draw` draws a step's scene
/// into the panel's area.
pub(crate) fn draw_panels(
    rec: &Recording,
    ep: &EpisodeRecording,
    path: &Path,
    layout: &Layout,
    mut draw: impl FnMut(
        &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
        usize,
    ) -> Result<(), String>,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, FILMSTRIP_SIZE_PX).into_drawing_area();
    root.fill(&WHITE).map_err(text)?;
    let (rows, columns) = layout.grid;
    let indices = panel_indices(ep.frames.len(), rows * columns);
    let last_t = ep.frames.last().map_or(0.0, |f| f.time_s);
    let title = format!(
        "{}  N={}  episode {}: {} of {} steps, t = 0 to {:.2} s{}",
        rec.task,
        rec.segments,
        ep.episode,
        indices.len(),
        ep.frames.len(),
        last_t,
        layout.title_note
    );
    let (title_band, grid) = root.split_vertically(FILMSTRIP_TITLE_PX);
    title_band
        .titled(
            &title,
            ("sans-serif", layout.title_font_px)
                .into_font()
                .color(&BLACK),
        )
        .map_err(text)?;
    let has_applied = ep
        .states
        .iter()
        .all(|s| s.applied_action.len() == s.action.len());
    let (band_w, _) = title_band.dim_in_pixel();
    draw_legend(
        &title_band,
        (band_w as i32 - layout.legend_from_right_px, 4),
        has_applied,
    )?;
    let panels = grid.split_evenly((rows, columns));
    for (panel, &index) in panels.iter().zip(&indices) {
        let state = &ep.states[index];
        let caption = panel_caption(state, ep.frames[index].time_s);
        let (panel_w, panel_h) = panel.dim_in_pixel();
        let (panel, strip) = panel.split_horizontally(panel_w.saturating_sub(PANEL_BARS_PX));
        let (left_px, top_px) = strip.get_base_pixel();
        let bars = ActionBars {
            left_px,
            top_px,
            size_px: (PANEL_BARS_PX.min(panel_w), panel_h),
            actuators: state.action.len(),
            labelled: false,
        };
        draw_action_bars(&strip, &bars, state)?;
        let area = panel
            .titled(&caption, ("sans-serif", 14).into_font().color(&BLACK))
            .map_err(text)?;
        draw(&area, index)?;
    }
    root.present().map_err(text)
}

/// A panel's caption: the step and its time, and on the hand the cube's
/// unwrapped yaw (the quantity its success reads, which a square cube's
/// picture shows only modulo 90 degrees).
fn panel_caption(state: &StateRecord, time_s: f64) -> String {
    match &state.hand {
        Some(hand) => format!(
            "step {}  t = {:.2} s  yaw {:+.0} deg",
            state.step,
            time_s,
            hand.cube_yaw_unwrapped_rad.to_degrees()
        ),
        None => format!("step {}  t = {:.2} s", state.step, time_s),
    }
}

/// `m` indices spread evenly over `0..n`, first and last included.
pub(crate) fn panel_indices(n: usize, m: usize) -> Vec<usize> {
    if n == 0 || m == 0 {
        return Vec::new();
    }
    let m = m.min(n);
    if m == 1 {
        return vec![0];
    }
    let mut v: Vec<usize> = (0..m)
        .map(|k| ((k * (n - 1)) as f64 / (m - 1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

#[cfg(test)]
mod tests {
    use super::{panel_caption, panel_indices};
    use crate::record::{HandState, StateRecord};

    #[test]
    fn evenly_spaced_with_ends() {
        assert_eq!(panel_indices(10, 12), (0..10).collect::<Vec<_>>());
        let v = panel_indices(100, 12);
        assert_eq!((v.len(), v[0], v[11]), (12, 0, 99));
        assert_eq!(panel_indices(1, 12), vec![0]);
    }

    #[test]
    fn a_hand_panel_names_the_unwrapped_yaw_a_picture_shows_modulo_90_degrees() {
        let mut state = StateRecord {
            task: "in_hand_manipulation".into(),
            segments: 10,
            episode: 0,
            step: 59,
            observation: Vec::new(),
            action: Vec::new(),
            applied_action: Vec::new(),
            applied_torque_n_m: Vec::new(),
            reward: 0.0,
            success: true,
            hand: Some(HandState {
                cube_pos_m: [0.0; 3],
                cube_quat_wxyz: [1.0, 0.0, 0.0, 0.0],
                cube_yaw_unwrapped_rad: 100f64.to_radians(),
                finger_points_m: Vec::new(),
            }),
        };
        assert_eq!(
            panel_caption(&state, 0.6),
            "step 59  t = 0.60 s  yaw +100 deg"
        );
        state.hand = None;
        assert_eq!(panel_caption(&state, 0.6), "step 59  t = 0.60 s");
    }
}
