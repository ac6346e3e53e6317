//! The action beside the scene: per actuator, the policy's action (an
//! outlined bar) and the command the actuator held (a filled bar, the
//! action plus the task's action noise), both on one [-1, 1] scale, so a
//! render shows what the policy asked for and what the arm got.

use super::render::text;
use super::StateRecord;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;
use std::ops::Range;

/// Width of the bar strip at the right of a frame, pixels.
pub const FRAME_BARS_PX: u32 = 136;
/// Width of the bar strip at the right of a filmstrip panel, pixels.
pub(crate) const PANEL_BARS_PX: u32 = 80;

/// The outline of the policy's action.
const ACTION: RGBColor = RGBColor(25, 45, 120);
/// The fill of the command held.
const APPLIED: RGBColor = RGBColor(0, 150, 136);
const ZERO_LINE: RGBColor = RGBColor(110, 110, 110);
const SCALE_LINE: RGBColor = RGBColor(180, 180, 180);
/// Thickness of the action's outline, pixels.
const OUTLINE_PX: i32 = 2;

/// Where the bars of a strip go, in the pixels of the image it is drawn
/// in: what [`draw_action_bars`] draws, and what a reader of the PNG (a
/// test) looks at.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionBars {
    /// Left edge of the strip in the image, pixels.
    pub left_px: i32,
    /// Top edge of the strip in the image, pixels.
    pub top_px: i32,
    /// Strip size (width, height), pixels.
    pub size_px: (u32, u32),
    /// Actuators drawn.
    pub actuators: usize,
    /// Frame strips carry a legend and the scale's labels; panel strips
    /// are too small (the filmstrip's title band holds their legend).
    pub labelled: bool,
}

impl ActionBars {
    /// The strip at the right of a frame of `frame_px` pixels, under its
    /// title band of `title_px`.
    pub fn frame(frame_px: (u32, u32), title_px: u32, actuators: usize) -> ActionBars {
        ActionBars {
            left_px: (frame_px.0 - FRAME_BARS_PX) as i32,
            top_px: title_px as i32,
            size_px: (FRAME_BARS_PX, frame_px.1 - title_px),
            actuators,
            labelled: true,
        }
    }

    fn legend_px(&self) -> i32 {
        if self.labelled {
            56
        } else {
            8
        }
    }
    fn bottom_px(&self) -> i32 {
        if self.labelled {
            46
        } else {
            16
        }
    }
    fn scale_px(&self) -> i32 {
        if self.labelled {
            26
        } else {
            3
        }
    }

    /// Image row of the value `v` (clamped to [-1, 1]; +1 at the top).
    pub fn y_px(&self, v: f64) -> i32 {
        let top = self.top_px + self.legend_px();
        let bottom = self.top_px + self.size_px.1 as i32 - self.bottom_px();
        let zero = f64::from(top + bottom) / 2.0;
        let half = f64::from(bottom - top) / 2.0;
        (zero - v.clamp(-1.0, 1.0) * half).round() as i32
    }

    /// Image columns of actuator `k`'s column (both bars and their gaps).
    fn column_px(&self, k: usize) -> Range<i32> {
        let left = self.left_px + self.scale_px();
        let width = self.size_px.0 as i32 - self.scale_px() - 3;
        let n = self.actuators.max(1) as i32;
        let k = k as i32;
        left + k * width / n..left + (k + 1) * width / n
    }

    /// Width of one bar, pixels.
    fn bar_px(&self, column: &Range<i32>) -> i32 {
        ((column.end - column.start - 3) / 2).max(2)
    }

    /// Image columns of actuator `k`'s action bar (its outline included).
    pub fn action_x_px(&self, k: usize) -> Range<i32> {
        let c = self.column_px(k);
        let w = self.bar_px(&c);
        c.start + 1..c.start + 1 + w
    }

    /// Image columns of actuator `k`'s applied-command bar.
    pub fn applied_x_px(&self, k: usize) -> Range<i32> {
        let a = self.action_x_px(k);
        a.end + 1..a.end + 1 + (a.end - a.start)
    }
}

/// Draws the bars of `state` into `area`, the strip `bars` describes
/// (its `left_px`/`top_px` are where `area` sits in the image). Without
/// an applied command (recordings from before it) only the action is
/// drawn.
pub(crate) fn draw_action_bars(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    bars: &ActionBars,
    state: &StateRecord,
) -> Result<(), String> {
    // Work in the area's own pixels.
    let (ox, oy) = (bars.left_px, bars.top_px);
    let local = |x: i32, y: i32| (x - ox, y - oy);
    let rect = |x: &Range<i32>, y0: i32, y1: i32, color: RGBColor| {
        Rectangle::new(
            [local(x.start, y0.min(y1)), local(x.end - 1, y0.max(y1))],
            color.filled(),
        )
    };
    let first = bars.column_px(0).start;
    let last = bars.column_px(bars.actuators.max(1) - 1).end;
    let span = first..last;
    let line = |v: f64, color: RGBColor| {
        let y = bars.y_px(v);
        PathElement::new(vec![local(span.start, y), local(span.end - 1, y)], color)
    };
    for v in [1.0, -1.0] {
        area.draw(&line(v, SCALE_LINE)).map_err(text)?;
    }
    let has_applied = state.applied_action.len() == state.action.len();
    for k in 0..bars.actuators.min(state.action.len()) {
        let y0 = bars.y_px(0.0);
        let x = bars.action_x_px(k);
        let y = bars.y_px(state.action[k]);
        area.draw(&rect(&x, y0, y, ACTION)).map_err(text)?;
        let inner = x.start + OUTLINE_PX..x.end - OUTLINE_PX;
        let (top, bottom) = (y0.min(y) + OUTLINE_PX, y0.max(y) - OUTLINE_PX);
        if inner.start < inner.end && top <= bottom {
            area.draw(&rect(&inner, top, bottom, WHITE)).map_err(text)?;
        }
        if has_applied {
            let y = bars.y_px(state.applied_action[k]);
            area.draw(&rect(&bars.applied_x_px(k), y0, y, APPLIED))
                .map_err(text)?;
        }
    }
    area.draw(&line(0.0, ZERO_LINE)).map_err(text)?;
    if bars.labelled {
        draw_labels(area, bars, has_applied)?;
    }
    Ok(())
}

/// The frame strip's legend, scale and actuator indices.
fn draw_labels(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    bars: &ActionBars,
    has_applied: bool,
) -> Result<(), String> {
    let (ox, oy) = (bars.left_px, bars.top_px);
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    let right = font.pos(text_anchor::Pos::new(
        text_anchor::HPos::Right,
        text_anchor::VPos::Center,
    ));
    for (v, label) in [(1.0, "+1"), (0.0, "0"), (-1.0, "-1")] {
        area.draw_text(label, &right, (bars.scale_px() - 4, bars.y_px(v) - oy))
            .map_err(text)?;
    }
    let centre = font.pos(text_anchor::Pos::new(
        text_anchor::HPos::Center,
        text_anchor::VPos::Top,
    ));
    let bottom = bars.size_px.1 as i32 - bars.bottom_px();
    for k in 0..bars.actuators {
        let c = bars.column_px(k);
        area.draw_text(
            &k.to_string(),
            &centre,
            ((c.start + c.end) / 2 - ox, bottom + 9),
        )
        .map_err(text)?;
    }
    let mid = bars.size_px.0 as i32 / 2;
    area.draw_text("actuator", &centre, (mid, bottom + 26))
        .map_err(text)?;
    draw_legend(area, (6, 8), has_applied)
}

/// The two legend entries (outlined: action; filled: applied), one under
/// the other from `at` (pixels of `area`).
pub(crate) fn draw_legend(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    at: (i32, i32),
    has_applied: bool,
) -> Result<(), String> {
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    let (x, y) = at;
    area.draw(&Rectangle::new([(x, y), (x + 13, y + 13)], ACTION.filled()))
        .map_err(text)?;
    area.draw(&Rectangle::new(
        [
            (x + OUTLINE_PX, y + OUTLINE_PX),
            (x + 13 - OUTLINE_PX, y + 13 - OUTLINE_PX),
        ],
        WHITE.filled(),
    ))
    .map_err(text)?;
    area.draw_text("action", &font, (x + 19, y)).map_err(text)?;
    let applied = if has_applied {
        area.draw(&Rectangle::new(
            [(x, y + 20), (x + 13, y + 33)],
            APPLIED.filled(),
        ))
        .map_err(text)?;
        "applied"
    } else {
        "applied: none"
    };
    area.draw_text(applied, &font, (x + 19, y + 20))
        .map_err(text)?;
    Ok(())
}
