//! Plane geometry for the trajectory picture: windows with equal axis scales, clipping of
//! paths and polygons to a window, and thinning of dense paths.

use glam::DVec2;

/// A window in the trajectory frame (m).
#[derive(Clone, Copy)]
pub(super) struct Window {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Window {
    /// The smallest window around `lo`–`hi` whose aspect is `w_px : h_px`, so both axes get
    /// the same metres per pixel, with a 5 % border.
    pub fn equal_scale(lo: DVec2, hi: DVec2, w_px: f64, h_px: f64) -> Window {
        let c = (lo + hi) * 0.5;
        let mut half = (hi - lo) * 0.55;
        if half.x * h_px < half.y * w_px {
            half.x = half.y * w_px / h_px;
        } else {
            half.y = half.x * h_px / w_px;
        }
        Window {
            x0: c.x - half.x,
            x1: c.x + half.x,
            y0: c.y - half.y,
            y1: c.y + half.y,
        }
    }

    pub fn contains(&self, p: DVec2, border: f64) -> bool {
        p.x >= self.x0 - border
            && p.x <= self.x1 + border
            && p.y >= self.y0 - border
            && p.y <= self.y1 + border
    }
}

/// The parts of a polyline inside the window (Liang–Barsky on each segment), as runs.
pub(super) fn clip_polyline(pts: &[DVec2], win: &Window) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for w in pts.windows(2) {
        let Some((a, b)) = clip_segment(w[0], w[1], win) else {
            open = false;
            continue;
        };
        let continues = open && a == w[0];
        if !continues {
            runs.push(vec![(a.x, a.y)]);
        }
        if let Some(run) = runs.last_mut() {
            run.push((b.x, b.y));
        }
        open = b == w[1];
    }
    runs
}

/// The part of segment a–b inside the window, if any.
fn clip_segment(a: DVec2, b: DVec2, win: &Window) -> Option<(DVec2, DVec2)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - win.x0),
        (d.x, win.x1 - a.x),
        (-d.y, a.y - win.y0),
        (d.y, win.y1 - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            a + d * t
        }
    };
    Some((at(t0), at(t1)))
}

/// A polygon clipped to the window (Sutherland–Hodgman, one edge at a time).
pub(super) fn clip_polygon(poly: &[(f64, f64)], win: &Window) -> Vec<(f64, f64)> {
    let mut pts: Vec<DVec2> = poly.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
    // Each edge as (inside test, intersection with the edge line).
    let edges: [(usize, f64, f64); 4] = [
        (0, win.x0, 1.0),
        (0, win.x1, -1.0),
        (1, win.y0, 1.0),
        (1, win.y1, -1.0),
    ];
    for (axis, at, side) in edges {
        let inside = |p: DVec2| side * (p[axis] - at) >= 0.0;
        let mut out = Vec::with_capacity(pts.len() + 4);
        for (i, &cur) in pts.iter().enumerate() {
            let prev = pts[(i + pts.len() - 1) % pts.len()];
            let cross = |p: DVec2, q: DVec2| p + (q - p) * ((at - p[axis]) / (q[axis] - p[axis]));
            match (inside(prev), inside(cur)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cross(prev, cur)),
                (false, true) => {
                    out.push(cross(prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
        }
        pts = out;
        if pts.is_empty() {
            break;
        }
    }
    pts.iter().map(|p| (p.x, p.y)).collect()
}

/// The points of a path that lie at least `tol` from the previous one kept, and the last:
/// a long run's path at sub-pixel spacing only bloats the file.
pub(super) fn thin(pts: &[DVec2], tol: f64) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(pts.len().min(8192));
    for &p in pts {
        if out.last().is_none_or(|&q| (p - q).length() >= tol) {
            out.push(p);
        }
    }
    if let (Some(&last), Some(&kept)) = (pts.last(), out.last())
        && kept != last
    {
        out.push(last);
    }
    out
}
