//! The ground under the hopper: the scene's terrain profile tilted by the slope β, with exact
//! closest-point queries for the engine's spike-tip contact law and an outline for plots.
//!
//! The terrain frame has x along the untilted ground and y up; the world is that frame rotated
//! by β = `environment.slope_deg` (counterclockwise, so β > 0 rises towards +x) about the
//! terrain origin. A `Polyline` or `Heightfield` is the graph of a piecewise-linear height
//! h(x) through its samples; beyond its first and last sample it continues **flat** (in the
//! terrain frame) at the end height, so the ground is defined for every x and never runs
//! away as an extrapolated rough segment would.
//!
//! Queries cost O(log n) and allocate nothing. The segment under the point gives a first
//! distance r; only segments whose x-range comes within r of the point can be closer, so the
//! neighbours are scanned outwards until their x-gap exceeds the best distance so far (the
//! closest point of a steep terrain may lie several samples away). A point far above the
//! ground (more than a few dozen samples' reach) is finished by a branch-and-bound search of
//! a bounding-box hierarchy over groups of segments. Measured (`cargo bench --bench
//! terrain_query`, the 300 m asset): about 50 ns per query within 5 cm of the ground, about
//! 1 µs at 1–100 m, 0.3 µs for [`Ground::clearance_lower_bound`]; a plane takes a few ns.

mod aabb;
pub mod generated;

use crate::common::roots::{self, Tolerance};
use aabb::Aabb;
use glam::DVec2;
use std::sync::Arc;

/// Segments per leaf of the bounding-box hierarchy.
const LEAF: usize = 8;
/// Greatest depth of the hierarchy: 2^48 leaves is beyond any heightfield in memory.
const MAX_LEVELS: usize = 48;

/// The ground in world coordinates: the terrain frame (x along the untilted ground, y up)
/// rotated by β = `environment.slope_deg` about the terrain origin.
#[derive(Debug, Clone)]
pub struct Ground {
    cos_b: f64,
    sin_b: f64,
    profile: Profile,
}

/// The terrain's shape in its own frame, before the tilt: checked and indexed once when the
/// scene is loaded, shared (not copied) by every clone, every sweep case and every run.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile(Shape);

/// Closest point on the ground to a world point (see [`Ground::query`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceQuery {
    /// m, signed distance: > 0 above the ground, < 0 inside it (penetration is −distance).
    pub distance: f64,
    /// Outward unit normal of the closest feature, world frame.
    pub normal: DVec2,
    /// m, the closest point on the ground, world frame.
    pub point: DVec2,
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Plane,
    Graph(Arc<Graph>),
}

/// A piecewise-linear height profile in the terrain frame, flat beyond its ends.
#[derive(Debug, Clone, PartialEq)]
struct Graph {
    /// Vertices, x strictly increasing, at least two.
    pts: Vec<DVec2>,
    /// m, Some(spacing) for a heightfield (x_i = i·spacing): the segment of an x is found by
    /// division instead of bisection.
    spacing: Option<f64>,
    /// Bounding boxes: `levels[0][k]` covers segments `k·LEAF .. (k+1)·LEAF`, each higher level
    /// pairs the boxes below it; the last level is the single root.
    levels: Vec<Vec<Aabb>>,
}

/// Where on the profile a closest point lies.
#[derive(Debug, Clone, Copy)]
enum Feature {
    /// Inside segment i (between vertices i and i + 1).
    Segment(usize),
    /// The flat continuation beyond the first or the last vertex.
    Ray,
    /// Vertex i (a segment's end or the start of a ray).
    Vertex(usize),
}

impl Graph {
    fn new(pts: Vec<DVec2>, spacing: Option<f64>) -> Graph {
        let nseg = pts.len() - 1;
        let mut level: Vec<Aabb> = (0..nseg.div_ceil(LEAF))
            .map(|k| {
                let last = ((k + 1) * LEAF).min(nseg);
                let first = pts[k * LEAF];
                pts[k * LEAF + 1..=last].iter().fold(
                    Aabb {
                        lo: first,
                        hi: first,
                    },
                    |b, &p| Aabb {
                        lo: b.lo.min(p),
                        hi: b.hi.max(p),
                    },
                )
            })
            .collect();
        let mut levels = Vec::new();
        while level.len() > 1 {
            let up = level
                .chunks(2)
                .map(|c| c.iter().skip(1).fold(c[0], |a, &b| a.union(b)))
                .collect();
            levels.push(std::mem::replace(&mut level, up));
        }
        levels.push(level);
        Graph {
            pts,
            spacing,
            levels,
        }
    }

    fn first(&self) -> DVec2 {
        self.pts[0]
    }

    fn last(&self) -> DVec2 {
        self.pts[self.pts.len() - 1]
    }

    /// Index i of the segment [x_i, x_{i+1}] that holds x, clamped to the profile.
    fn segment_of(&self, x: f64) -> usize {
        let nseg = self.pts.len() - 1;
        let i = match self.spacing {
            Some(s) => {
                let f = (x / s).floor();
                if f.is_nan() || f < 0.0 {
                    0
                } else {
                    (f as usize).min(nseg - 1)
                }
            }
            None => self.pts.partition_point(|p| p.x <= x).saturating_sub(1),
        };
        // Bisection and rounding of x / s can land one off at a vertex; settle it.
        let mut i = i.min(nseg - 1);
        while i > 0 && x < self.pts[i].x {
            i -= 1;
        }
        while i + 1 < nseg && x >= self.pts[i + 1].x {
            i += 1;
        }
        i
    }

    /// Height h(x), flat beyond the ends.
    fn height(&self, x: f64) -> f64 {
        self.height_on(self.segment_of(x), x)
    }

    /// Height at x, given the segment i that holds it (from `segment_of`).
    fn height_on(&self, i: usize, x: f64) -> f64 {
        if x <= self.first().x {
            return self.first().y;
        }
        if x >= self.last().x {
            return self.last().y;
        }
        let (a, b) = (self.pts[i], self.pts[i + 1]);
        let t = (x - a.x) / (b.x - a.x);
        a.y + t * (b.y - a.y)
    }

    fn segment_normal(&self, i: usize) -> DVec2 {
        let d = self.pts[i + 1] - self.pts[i];
        DVec2::new(-d.y, d.x) / d.length()
    }

    /// Outward normal at vertex i: the mean of the normals of the two features meeting there.
    fn vertex_normal(&self, i: usize) -> DVec2 {
        let up = DVec2::Y;
        let before = if i == 0 {
            up
        } else {
            self.segment_normal(i - 1)
        };
        let after = if i + 1 == self.pts.len() {
            up
        } else {
            self.segment_normal(i)
        };
        // The sum of two unit normals of a graph never vanishes: both have y > 0.
        (before + after).normalize()
    }

    /// Closest point of segment i to q: (squared distance, point, feature).
    fn closest_on_segment(&self, i: usize, q: DVec2) -> (f64, DVec2, Feature) {
        let (a, b) = (self.pts[i], self.pts[i + 1]);
        let d = b - a;
        let t = (q - a).dot(d) / d.length_squared();
        let (c, f) = if t <= 0.0 {
            (a, Feature::Vertex(i))
        } else if t >= 1.0 {
            (b, Feature::Vertex(i + 1))
        } else {
            (a + d * t, Feature::Segment(i))
        };
        ((q - c).length_squared(), c, f)
    }

    /// Closest point of the two flat continuations beyond the ends.
    fn closest_on_rays(&self, q: DVec2) -> (f64, DVec2, Feature) {
        let (a, b) = (self.first(), self.last());
        let left = if q.x < a.x {
            (DVec2::new(q.x, a.y), Feature::Ray)
        } else {
            (a, Feature::Vertex(0))
        };
        let right = if q.x > b.x {
            (DVec2::new(q.x, b.y), Feature::Ray)
        } else {
            (b, Feature::Vertex(self.pts.len() - 1))
        };
        let dl = (q - left.0).length_squared();
        let dr = (q - right.0).length_squared();
        if dl <= dr {
            (dl, left.0, left.1)
        } else {
            (dr, right.0, right.1)
        }
    }

    /// Exact closest point to q, given the segment i0 under q: the segments next to it are
    /// scanned outwards while their x-gap to q is below the best distance so far (no farther
    /// segment can be closer); if that takes more than `SCAN` segments on a side (q far from
    /// the ground), the hierarchy finishes the search.
    fn closest(&self, q: DVec2, i0: usize) -> (f64, DVec2, Feature) {
        const SCAN: usize = 24;
        let nseg = self.pts.len() - 1;
        let mut best = self.closest_on_segment(i0, q);
        let rays = self.closest_on_rays(q);
        if rays.0 < best.0 {
            best = rays;
        }
        let mut done = true;
        let mut i = i0 + 1;
        while i < nseg && gap_below(self.pts[i].x - q.x, best.0) {
            if i - i0 > SCAN {
                done = false;
                break;
            }
            let c = self.closest_on_segment(i, q);
            if c.0 < best.0 {
                best = c;
            }
            i += 1;
        }
        let mut i = i0;
        while done && i > 0 && gap_below(q.x - self.pts[i].x, best.0) {
            if i0 - i >= SCAN {
                done = false;
                break;
            }
            i -= 1;
            let c = self.closest_on_segment(i, q);
            if c.0 < best.0 {
                best = c;
            }
        }
        if done {
            best
        } else {
            self.search(q, true, best)
        }
    }

    /// Branch-and-bound over the hierarchy from the candidate `best`. With `exact`, leaves
    /// are searched segment by segment and the closest point is returned; without, leaves
    /// count by their box, which gives a lower bound on the squared distance (point and
    /// feature then meaningless).
    fn search(
        &self,
        q: DVec2,
        exact: bool,
        mut best: (f64, DVec2, Feature),
    ) -> (f64, DVec2, Feature) {
        let nseg = self.pts.len() - 1;
        let top = self.levels.len() - 1;
        let mut stack = [(0usize, 0usize); 2 * MAX_LEVELS + 2];
        stack[0] = (top, 0);
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let (level, k) = stack[len];
            let bbox = self.levels[level][k];
            let d2 = bbox.distance_sq(q);
            if d2 >= best.0 {
                continue;
            }
            if level == 0 {
                if exact {
                    for i in k * LEAF..((k + 1) * LEAF).min(nseg) {
                        let c = self.closest_on_segment(i, q);
                        if c.0 < best.0 {
                            best = c;
                        }
                    }
                } else {
                    best = (d2, best.1, best.2);
                }
                continue;
            }
            let below = &self.levels[level - 1];
            let (a, b) = (2 * k, 2 * k + 1);
            if b >= below.len() {
                stack[len] = (level - 1, a);
                len += 1;
                continue;
            }
            // Push the farther child first so the nearer is searched first.
            let (da, db) = (below[a].distance_sq(q), below[b].distance_sq(q));
            let (near, far) = if da <= db { (a, b) } else { (b, a) };
            stack[len] = (level - 1, far);
            stack[len + 1] = (level - 1, near);
            len += 2;
        }
        best
    }

    fn normal(&self, f: Feature) -> DVec2 {
        match f {
            Feature::Segment(i) => self.segment_normal(i),
            Feature::Ray => DVec2::Y,
            Feature::Vertex(i) => self.vertex_normal(i),
        }
    }

    /// Exact closest point in the terrain frame: (signed distance, normal, point).
    fn query(&self, q: DVec2) -> (f64, DVec2, DVec2) {
        if !q.is_finite() {
            // Let a NaN state show as such instead of searching the whole hierarchy.
            return (f64::NAN, DVec2::Y, q);
        }
        let i0 = self.segment_of(q.x);
        let (d2, c, f) = self.closest(q, i0);
        let above = q.y >= self.height_on(i0, q.x);
        let sign = if above { 1.0 } else { -1.0 };
        let dist = d2.sqrt();
        let normal = match f {
            // At a vertex the direction to q is the normal, and it varies continuously; too
            // close to the vertex for that direction to be accurate, take the vertices' mean.
            Feature::Vertex(_) if dist > 1e-12 * (1.0 + c.abs().max_element()) => {
                (q - c) * (sign / dist)
            }
            _ => self.normal(f),
        };
        (sign * dist, normal, c)
    }
}

impl Profile {
    /// The line y = 0.
    pub fn plane() -> Profile {
        Profile(Shape::Plane)
    }

    /// Straight segments through `points` (m): at least two, finite, x strictly increasing.
    /// The error says which rule the points break.
    pub fn polyline(points: &[(f64, f64)]) -> Result<Profile, String> {
        let pts: Vec<DVec2> = points.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        check_profile(&pts)?;
        Ok(Profile(Shape::Graph(Arc::new(Graph::new(pts, None)))))
    }

    /// Heights (m) at x = i · `spacing` (m, > 0): at least two, finite.
    pub fn heightfield(heights: &[f64], spacing: f64) -> Result<Profile, String> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(format!("spacing {spacing} m is not > 0"));
        }
        let pts: Vec<DVec2> = heights
            .iter()
            .enumerate()
            .map(|(i, &h)| DVec2::new(i as f64 * spacing, h))
            .collect();
        check_profile(&pts)?;
        Ok(Profile(Shape::Graph(Arc::new(Graph::new(
            pts,
            Some(spacing),
        )))))
    }

    /// The heights (m) and their spacing (m) of a heightfield profile; None for the others.
    pub fn heightfield_samples(&self) -> Option<(f64, Vec<f64>)> {
        match &self.0 {
            Shape::Graph(g) => g.spacing.map(|h| (h, g.pts.iter().map(|p| p.y).collect())),
            Shape::Plane => None,
        }
    }

    /// Number of vertices (0 for a plane).
    pub fn vertices(&self) -> usize {
        match &self.0 {
            Shape::Plane => 0,
            Shape::Graph(g) => g.pts.len(),
        }
    }
}

impl Ground {
    /// `profile` tilted by the slope β (rad, counterclockwise: β > 0 rises towards +x).
    pub fn new(profile: &Profile, slope: f64) -> Ground {
        Ground {
            cos_b: slope.cos(),
            sin_b: slope.sin(),
            profile: profile.clone(),
        }
    }

    /// Terrain frame to world frame (rotation by β).
    pub fn to_world(&self, t: DVec2) -> DVec2 {
        DVec2::new(
            self.cos_b * t.x - self.sin_b * t.y,
            self.sin_b * t.x + self.cos_b * t.y,
        )
    }

    /// World frame to terrain frame (rotation by −β).
    pub fn to_terrain(&self, w: DVec2) -> DVec2 {
        DVec2::new(
            self.cos_b * w.x + self.sin_b * w.y,
            -self.sin_b * w.x + self.cos_b * w.y,
        )
    }

    /// m, terrain-frame height h(x) at terrain-frame abscissa x (0 for a plane; flat beyond the
    /// ends of a polyline or heightfield).
    pub fn height_at(&self, x: f64) -> f64 {
        match &self.profile.0 {
            Shape::Plane => 0.0,
            Shape::Graph(g) => g.height(x),
        }
    }

    /// Closest point on the ground to world point p: signed distance (> 0 above ground,
    /// measured along the outward normal of the closest feature), outward unit normal, closest
    /// point, all in the world frame.
    ///
    /// Exact for every terrain. "Above" means above the graph of h in the terrain frame, so the
    /// sign is unambiguous at vertices. The normal is the closest segment's normal, or at a
    /// vertex (convex or concave) the direction from the vertex to p, which turns continuously
    /// between the two segments' normals. Beyond the ends the ground is flat at the end height.
    /// O(log n) in the number of samples, no allocation. A non-finite p gives a NaN distance.
    pub fn query(&self, p: DVec2) -> SurfaceQuery {
        let q = self.to_terrain(p);
        let (distance, normal, point) = match &self.profile.0 {
            Shape::Plane => (q.y, DVec2::Y, DVec2::new(q.x, 0.0)),
            Shape::Graph(g) => g.query(q),
        };
        SurfaceQuery {
            distance,
            normal: self.to_world(normal),
            point: self.to_world(point),
        }
    }

    /// m, a lower bound on `query(p).distance`, cheaper to get: for flight stepping (no tip
    /// can reach the ground within a step while its clearance exceeds its travel).
    ///
    /// Exact for a plane and for points inside the ground; above a polyline or heightfield
    /// it is the distance to the nearest bounding box of a group of segments, which
    /// underestimates by at most the height range within a group of samples (a few cm on
    /// rough ground) and is 0 near the surface.
    pub fn clearance_lower_bound(&self, p: DVec2) -> f64 {
        let q = self.to_terrain(p);
        match &self.profile.0 {
            Shape::Plane => q.y,
            Shape::Graph(g) => {
                if !q.is_finite() || q.y < g.height(q.x) {
                    g.query(q).0
                } else {
                    g.search(q, false, g.closest_on_rays(q)).0.sqrt()
                }
            }
        }
    }

    /// World point on the surface and its outward unit normal at terrain-frame abscissa x.
    /// Exactly at a vertex the normal is the mean of the two segments' normals.
    pub fn surface_at(&self, x: f64) -> (DVec2, DVec2) {
        let (point, normal) = match &self.profile.0 {
            Shape::Plane => (DVec2::new(x, 0.0), DVec2::Y),
            Shape::Graph(g) => {
                let point = DVec2::new(x, g.height(x));
                let normal = if x < g.first().x || x > g.last().x {
                    DVec2::Y
                } else {
                    let i = g.segment_of(x);
                    if x == g.pts[i].x {
                        g.vertex_normal(i)
                    } else if x == g.pts[i + 1].x {
                        g.vertex_normal(i + 1)
                    } else {
                        g.segment_normal(i)
                    }
                };
                (point, normal)
            }
        };
        (self.to_world(point), self.to_world(normal))
    }

    /// World polyline outline of the ground between world x0 and x1 (x0 < x1), for plots:
    /// the surface points at the ends and every vertex in between, in order along the terrain.
    /// On a slope the ends are the terrain abscissae whose surface points first reach x0 and
    /// x1, so the outline may overhang the interval by a little where the ground is steep.
    pub fn outline(&self, x0: f64, x1: f64) -> Vec<DVec2> {
        let (s0, s1) = match &self.profile.0 {
            Shape::Plane => (
                self.abscissa_of(x0, 0.0, 0.0),
                self.abscissa_of(x1, 0.0, 0.0),
            ),
            Shape::Graph(g) => {
                let (lo, hi) = g.levels[g.levels.len() - 1]
                    .first()
                    .map(|b| (b.lo.y, b.hi.y))
                    .unwrap_or((0.0, 0.0));
                (self.abscissa_of(x0, lo, hi), self.abscissa_of(x1, lo, hi))
            }
        };
        let (s0, s1) = (s0.min(s1), s0.max(s1));
        let mut out = vec![self.surface_at(s0).0];
        if let Shape::Graph(g) = &self.profile.0 {
            let start = g.pts.partition_point(|p| p.x <= s0);
            let end = g.pts.partition_point(|p| p.x < s1);
            out.extend(g.pts[start..end].iter().map(|&p| self.to_world(p)));
        }
        out.push(self.surface_at(s1).0);
        out
    }

    /// A terrain abscissa s whose surface point has world x = `xw`. The surface's world x is
    /// s cos β − h(s) sin β with h in [lo, hi], so s lies between (xw + lo sin β) / cos β and
    /// (xw + hi sin β) / cos β; bisection finds it there.
    fn abscissa_of(&self, xw: f64, lo: f64, hi: f64) -> f64 {
        let a = (xw + lo * self.sin_b) / self.cos_b;
        let b = (xw + hi * self.sin_b) / self.cos_b;
        match &self.profile.0 {
            Shape::Plane => a,
            Shape::Graph(g) => {
                let world_x = |s: f64| self.cos_b * s - self.sin_b * g.height(s);
                let (l, r) = (a.min(b), a.max(b));
                if world_x(l) >= xw {
                    return l;
                }
                if world_x(r) <= xw {
                    return r;
                }
                let gap = |s: f64| world_x(s) - xw;
                roots::refine_pure(
                    gap,
                    (l, 0.0),
                    (r, 0.0),
                    |d| d >= 0.0,
                    Tolerance::bisection(80),
                )
                .mid()
            }
        }
    }

    /// The slope β in radians.
    pub fn slope(&self) -> f64 {
        self.sin_b.atan2(self.cos_b)
    }
}

/// Whether a segment at x-gap `gap` (≤ 0: overlapping q's abscissa) can be closer than the
/// squared distance `best2`.
fn gap_below(gap: f64, best2: f64) -> bool {
    gap <= 0.0 || gap * gap < best2
}

/// The terrain rules, in one place: at least two vertices, all finite, x strictly increasing.
fn check_profile(pts: &[DVec2]) -> Result<(), String> {
    if pts.len() < 2 {
        return Err(format!("{} points; a profile needs at least 2", pts.len()));
    }
    if let Some(p) = pts.iter().find(|p| !p.is_finite()) {
        return Err(format!("the point ({}, {}) is not finite", p.x, p.y));
    }
    if let Some(w) = pts.windows(2).find(|w| w[1].x <= w[0].x) {
        return Err(format!(
            "x must increase strictly: {} follows {}",
            w[1].x, w[0].x
        ));
    }
    Ok(())
}
