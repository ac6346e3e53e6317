//! The 2D view a render uses: which world plane, projected to centimetres,
//! and a fixed, equal-scale window that holds a whole episode.

use super::{BlockPose, ObstaclePose, SceneFrame};
use nalgebra as na;
use std::ops::Range;

/// The plane of motion a task is seen in, looking along its normal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Plane {
    /// planar_reach: world y to the right, world z up (so the hanging
    /// arm's -z points down the image); seen from +x.
    Yz,
    /// block_push: world x to the right, world y up; seen from above (+z).
    Xy,
    /// The hand's side view: world x to the right, world z up; seen from
    /// -y.
    Xz,
}

impl Plane {
    /// `block_push` (or any scene with a floor) is seen from above, the
    /// rest in the reaching plane.
    pub fn for_task(task: &str, floor: bool) -> Plane {
        match task {
            "block_push" => Plane::Xy,
            "planar_reach" | "planar_reach_obstacle" => Plane::Yz,
            _ if floor => Plane::Xy,
            _ => Plane::Yz,
        }
    }

    /// Image coordinates (right, up) of a world point, in cm.
    pub fn project(self, p: [f64; 3]) -> (f64, f64) {
        match self {
            Plane::Yz => (p[1] * 100.0, p[2] * 100.0),
            Plane::Xy => (p[0] * 100.0, p[1] * 100.0),
            Plane::Xz => (p[0] * 100.0, p[2] * 100.0),
        }
    }

    /// Axis titles (horizontal, vertical).
    pub fn axis_titles(self) -> (&'static str, &'static str) {
        match self {
            Plane::Yz => ("world y (cm)", "world z (cm)"),
            Plane::Xy => ("world x (cm)", "world y (cm)"),
            Plane::Xz => ("world x (cm)", "world z (cm)"),
        }
    }
}

/// A window in plane coordinates (cm) with the same scale on both axes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Window {
    /// Horizontal range, cm.
    pub x: Range<f64>,
    /// Vertical range, cm.
    pub y: Range<f64>,
}

impl Window {
    /// Centimetres per pixel for a plot area `px` wide.
    pub fn cm_per_px(&self, width_px: u32) -> f64 {
        (self.x.end - self.x.start) / f64::from(width_px.max(1))
    }
}

/// Extra room around the episode's extent, as a fraction and at least 2 cm.
const MARGIN_FRACTION: f64 = 0.08;
const MARGIN_MIN_CM: f64 = 2.0;

/// The smallest window of aspect `plot_px` (w, h) holding every arm point,
/// tip, target, block corner and obstacle of `frames`, plus a margin.
pub(crate) fn fit_window<'a>(
    plane: Plane,
    frames: impl IntoIterator<Item = &'a SceneFrame>,
    plot_px: (u32, u32),
) -> Window {
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut add = |(u, v): (f64, f64)| {
        lo = (lo.0.min(u), lo.1.min(v));
        hi = (hi.0.max(u), hi.1.max(v));
    };
    for f in frames {
        let r_cm = f.arm_radius_m * 100.0;
        for &p in &f.arm_points_m {
            let (u, v) = plane.project(p);
            add((u - r_cm, v - r_cm));
            add((u + r_cm, v + r_cm));
        }
        add(plane.project(f.tip_m));
        add(plane.project(f.target_m));
        if let Some(b) = &f.block {
            block_outline(plane, b).into_iter().for_each(&mut add);
        }
        if let Some(o) = &f.obstacle {
            obstacle_outline(plane, o).into_iter().for_each(&mut add);
        }
    }
    fit_bounds(lo, hi, plot_px)
}

/// The centre and scale (cm per pixel) of the smallest window of aspect
/// `plot_px` holding the box `lo`..`hi` (cm) plus a margin; an empty box
/// (no points) is the square of 20 cm around the origin.
pub(crate) fn bounds_scale(
    mut lo: (f64, f64),
    mut hi: (f64, f64),
    plot_px: (u32, u32),
) -> ((f64, f64), f64) {
    if !(lo.0.is_finite() && hi.0.is_finite()) {
        lo = (-10.0, -10.0);
        hi = (10.0, 10.0);
    }
    let (w_px, h_px) = (f64::from(plot_px.0.max(1)), f64::from(plot_px.1.max(1)));
    let margin = |span: f64| (span * MARGIN_FRACTION).max(MARGIN_MIN_CM);
    let span_x = hi.0 - lo.0;
    let span_y = hi.1 - lo.1;
    let span_x = span_x + 2.0 * margin(span_x);
    let span_y = span_y + 2.0 * margin(span_y);
    let scale = (span_x / w_px).max(span_y / h_px);
    (((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0), scale)
}

/// The window of `plot_px` pixels centred at `centre` (cm) at `scale` cm
/// per pixel.
pub(crate) fn window_at(centre: (f64, f64), scale: f64, plot_px: (u32, u32)) -> Window {
    let (w_px, h_px) = (f64::from(plot_px.0.max(1)), f64::from(plot_px.1.max(1)));
    let (cx, cy) = centre;
    let (hx, hy) = (scale * w_px / 2.0, scale * h_px / 2.0);
    Window {
        x: cx - hx..cx + hx,
        y: cy - hy..cy + hy,
    }
}

/// [`bounds_scale`]'s window.
fn fit_bounds(lo: (f64, f64), hi: (f64, f64), plot_px: (u32, u32)) -> Window {
    let (centre, scale) = bounds_scale(lo, hi, plot_px);
    window_at(centre, scale, plot_px)
}

/// Outline of a box (centre, orientation, half extents) seen in `plane`:
/// convex hull of its projected corners, in cm.
pub(crate) fn box_outline(
    plane: Plane,
    pos_m: [f64; 3],
    quat_wxyz: [f64; 4],
    half_m: [f64; 3],
) -> Vec<(f64, f64)> {
    let [w, x, y, z] = quat_wxyz;
    let rot = na::UnitQuaternion::try_new(na::Quaternion::new(w, x, y, z), 0.0)
        .unwrap_or_else(na::UnitQuaternion::identity)
        .to_rotation_matrix();
    let pos = na::Vector3::from(pos_m);
    let mut corners = Vec::with_capacity(8);
    for sx in [-half_m[0], half_m[0]] {
        for sy in [-half_m[1], half_m[1]] {
            for sz in [-half_m[2], half_m[2]] {
                let world = pos + rot * na::Vector3::new(sx, sy, sz);
                corners.push(plane.project(world.into()));
            }
        }
    }
    convex_hull(corners)
}

/// Outline of the block seen in `plane`: convex hull of its projected
/// corners (a rotated square when it sits flat), in cm.
pub(crate) fn block_outline(plane: Plane, b: &BlockPose) -> Vec<(f64, f64)> {
    let h = b.edge_m / 2.0;
    box_outline(plane, b.pos_m, b.quat_wxyz, [h; 3])
}

/// Outline of the obstacle seen in `plane`: convex hull of its two end
/// circles projected (a disk when its axis is the plane's normal), in cm.
pub(crate) fn obstacle_outline(plane: Plane, o: &ObstaclePose) -> Vec<(f64, f64)> {
    let (a, b) = (na::Vector3::from(o.from_m), na::Vector3::from(o.to_m));
    let axis = na::Unit::try_new(b - a, 1e-12).unwrap_or_else(na::Vector3::z_axis);
    // Two unit vectors across the axis.
    let helper = if axis.x.abs() < 0.9 {
        na::Vector3::x()
    } else {
        na::Vector3::y()
    };
    let u = axis.cross(&helper).normalize();
    let v = axis.cross(&u);
    let mut pts = Vec::with_capacity(96);
    for end in [a, b] {
        for k in 0..48 {
            let t = std::f64::consts::TAU * k as f64 / 48.0;
            let p = end + o.radius_m * (t.cos() * u + t.sin() * v);
            pts.push(plane.project(p.into()));
        }
    }
    convex_hull(pts)
}

/// Andrew's monotone chain; counter-clockwise, no repeated first point.
fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 1e-12
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_block_turned_45_degrees_is_a_diamond() {
        let half = std::f64::consts::FRAC_PI_8;
        let b = BlockPose {
            pos_m: [0.0, 0.0, 0.005],
            quat_wxyz: [half.cos(), 0.0, 0.0, half.sin()],
            edge_m: 0.01,
        };
        let hull = block_outline(Plane::Xy, &b);
        assert_eq!(hull.len(), 4, "{hull:?}");
        let r = 0.5 * 2f64.sqrt();
        for (u, v) in hull {
            assert!(((u * u + v * v).sqrt() - r).abs() < 1e-9);
        }
    }

    #[test]
    fn tilted_block_outline_matches_the_rotation_matrix_formula() {
        // Unnormalized on purpose: the outline normalizes first.
        let [w, x, y, z] = [0.9f64, 0.3, -0.2, 0.4];
        let b = BlockPose {
            pos_m: [0.1, -0.05, 0.02],
            quat_wxyz: [3.0 * w, 3.0 * x, 3.0 * y, 3.0 * z],
            edge_m: 0.03,
        };
        let n = (w * w + x * x + y * y + z * z).sqrt();
        let (w, x, y, z) = (w / n, x / n, y / n, z / n);
        // Third row (world z) is not needed for the top view.
        let rot = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
        ];
        let h = b.edge_m / 2.0;
        let mut want = Vec::new();
        for l in [-h, h].iter().flat_map(|&a| [-h, h].map(|c| (a, c))) {
            for sz in [-h, h] {
                let local = [l.0, l.1, sz];
                let p: [f64; 2] = std::array::from_fn(|i| {
                    b.pos_m[i] + (0..3).map(|j| rot[i][j] * local[j]).sum::<f64>()
                });
                want.push((p[0] * 100.0, p[1] * 100.0));
            }
        }
        let want = convex_hull(want);
        let got = block_outline(Plane::Xy, &b);
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12);
        }
    }

    #[test]
    fn window_is_equal_scale_and_holds_points() {
        let f = SceneFrame {
            time_s: 0.0,
            arm_points_m: vec![[0.0, 0.0, 0.0], [0.0, 0.1, -0.4]],
            arm_radius_m: 0.005,
            tip_m: [0.0, 0.1, -0.4],
            target_m: [0.0, -0.2, -0.3],
            block: None,
            obstacle: None,
            floor: false,
            hand: None,
        };
        let w = fit_window(Plane::Yz, &[f], (500, 400));
        let sx = (w.x.end - w.x.start) / 500.0;
        let sy = (w.y.end - w.y.start) / 400.0;
        assert!((sx - sy).abs() < 1e-12);
        assert!(w.x.start < -20.0 && w.x.end > 10.0 && w.y.start < -40.0 && w.y.end > 0.0);
    }
}
