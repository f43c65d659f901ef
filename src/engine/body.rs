//! Whole-body contact (`hopper.body_radius`): the body's disk and each spike's shaft (the
//! segment from the disk's rim to the tip) against the terrain, built once as a parry shape:
//! a `HalfSpace` for a plane, a `Polyline` through the ground's vertices (tilted by β, flat
//! beyond the ends as the ground is) for any other terrain. Each part gives at most one
//! contact. The disk: parry's deepest point (`query::contact`); parry's polyline is a curve
//! with two sides, so a deepest point inside the ground takes the ground's exact query there,
//! as a tip does (a part that has passed under a segment gets its underside's normal from
//! parry, downward in the terrain frame, which no outward normal of a graph is). A shaft: on
//! the plane parry's (always at an end, so none); on a profile the vertex that pierces it
//! deepest (`shaft_on_vertices`). A shaft's contact at either end of its segment is left to
//! the tip's exact query or to the disk, which hold that point already.

use super::terrain::Ground;
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::parry::query;
use rapier2d_f64::parry::shape::{Ball, HalfSpace, Polyline, Segment, Shape};

/// m, how far beyond the far end of any terrain the flat polyline reaches (the ground's
/// profile is flat beyond its ends).
const REACH: f64 = 1e6;
/// A shaft's contact within this fraction of its length from an end is that end's.
const END_FRACTION: f64 = 1e-6;

/// One part's contact with the terrain, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PartContact {
    /// m, signed distance (< 0: penetration).
    pub distance: f64,
    /// m, the deepest point of the part.
    pub body_point: Vector,
    /// m, its partner on the terrain's surface.
    pub ground_point: Vector,
    /// The terrain's outward unit normal there.
    pub normal: Vector,
}

/// The terrain as a parry shape.
enum TerrainShape {
    Plane(HalfSpace),
    Line(Polyline),
}

/// The disk, the shafts (body frame) and the terrain shape.
pub(crate) struct BodyShape {
    terrain: TerrainShape,
    disk: Ball,
    shafts: Vec<Segment>,
    /// m, parts farther than this from the terrain report no contact (their distance is at
    /// least this).
    pub prediction: f64,
}

impl BodyShape {
    /// The disk of `radius` (m) and shafts from its rim to the `tips` (body frame), against
    /// `ground` (a `plane`, or a profile through vertices); contacts reported within
    /// `prediction` (m).
    pub fn new(
        (ground, plane): (&Ground, bool),
        radius: f64,
        tips: &[Vector],
        prediction: f64,
    ) -> BodyShape {
        let terrain = if plane {
            TerrainShape::Plane(HalfSpace::new(ground.to_world(Vector::Y)))
        } else {
            TerrainShape::Line(Polyline::new(ground.outline(-REACH, REACH), None))
        };
        let shafts = tips.iter().map(|&tip| shaft(radius, tip)).collect();
        BodyShape {
            terrain,
            disk: Ball::new(radius),
            shafts,
            prediction,
        }
    }

    /// The shafts from the disk's rim to the `tips` (body frame): a commanded spike length.
    pub fn set_tips(&mut self, tips: &[Vector]) {
        let radius = self.disk.radius;
        for (s, &tip) in self.shafts.iter_mut().zip(tips) {
            *s = shaft(radius, tip);
        }
    }

    /// Parts: the disk (0), then each shaft (1 + k).
    pub fn parts(&self) -> usize {
        1 + self.shafts.len()
    }

    /// The contact of part `i` with the body at `pose` on `ground`, None when farther than the
    /// prediction or, for a shaft, at an end of it.
    pub fn contact(&self, i: usize, pose: &Pose, ground: &Ground) -> Option<PartContact> {
        if i > 0
            && let TerrainShape::Line(line) = &self.terrain
        {
            return self.shaft_on_vertices(&self.shafts[i - 1], pose, ground, line);
        }
        let terrain: &dyn Shape = match &self.terrain {
            TerrainShape::Plane(h) => h,
            TerrainShape::Line(l) => l,
        };
        let part: &dyn Shape = match i {
            0 => &self.disk,
            k => &self.shafts[k - 1],
        };
        // The terrain first: parry 0.31's support-map–half-space contact reads the half-space
        // first's relative pose whichever order it is given in.
        let c = query::contact(&Pose::IDENTITY, terrain, pose, part, self.prediction).ok()??;
        if i > 0 {
            let s = &self.shafts[i - 1];
            let along = (pose.inverse_transform_point(c.point2) - s.a).dot(s.b - s.a)
                / (s.b - s.a).length_squared();
            if !(END_FRACTION..=1.0 - END_FRACTION).contains(&along) {
                return None;
            }
        }
        let q = ground.query(c.point2);
        Some(
            if q.distance > 0.0 && ground.to_terrain(c.normal1).y > 0.0 {
                PartContact {
                    distance: c.dist,
                    body_point: c.point2,
                    ground_point: c.point1,
                    normal: c.normal1,
                }
            } else {
                PartContact {
                    distance: q.distance,
                    body_point: c.point2,
                    ground_point: q.point,
                    normal: q.normal,
                }
            },
        )
    }

    /// A shaft against a profile's vertices: a graph's terrain pierces a segment's interior only
    /// at a vertex above it (between two vertices the ground is a line, nearest the shaft at an
    /// end, which the tip or the disk holds), so the contact is the vertex over the shaft that
    /// lies farthest across its line, at the foot of its perpendicular. A tip inside the ground
    /// holds the stretch of shaft that is in the ground with it: the vertices over that stretch
    /// (from the tip to the first vertex under the shaft) are the tip's, which hands them over
    /// at zero depth, where the shaft comes out of the ground.
    fn shaft_on_vertices(
        &self,
        s: &Segment,
        pose: &Pose,
        ground: &Ground,
        line: &Polyline,
    ) -> Option<PartContact> {
        let (a, b) = (pose * s.a, pose * s.b);
        let (ta, tb) = (ground.to_terrain(a), ground.to_terrain(b));
        if (tb.x - ta.x).abs() <= f64::EPSILON * (ta.x.abs() + tb.x.abs()) {
            return None;
        }
        let ab = tb - ta;
        // Down the line's normal, in the terrain frame.
        let mut n = Vector::new(-ab.y, ab.x).normalize();
        if n.y > 0.0 {
            n = -n;
        }
        let vertices = line.vertices();
        let (lo, hi) = (ta.x.min(tb.x), ta.x.max(tb.x));
        let first = vertices.partition_point(|v| ground.to_terrain(*v).x <= lo);
        let last = vertices.partition_point(|v| ground.to_terrain(*v).x < hi);
        let over = vertices[first..last.max(first)]
            .iter()
            .map(|v| ground.to_terrain(*v))
            .filter(|v| {
                (END_FRACTION..=1.0 - END_FRACTION)
                    .contains(&((*v - ta).dot(ab) / ab.length_squared()))
            })
            .map(|v| ((v - ta).dot(n), v));
        let mut tips_stretch = ground.query(b).distance < 0.0;
        let mut best: Option<(f64, Vector)> = None;
        let mut visit = |(distance, v): (f64, Vector)| {
            tips_stretch &= distance < 0.0;
            if !tips_stretch && best.is_none_or(|(d, _)| distance < d) {
                best = Some((distance, v));
            }
        };
        // From the tip towards the rim.
        if tb.x > ta.x {
            over.rev().for_each(&mut visit);
        } else {
            over.for_each(&mut visit);
        }
        let (distance, v) = best.filter(|&(d, _)| d < self.prediction)?;
        Some(PartContact {
            distance,
            body_point: ground.to_world(v - distance * n),
            ground_point: ground.to_world(v),
            normal: ground.to_world(-n),
        })
    }
}

/// The shaft from the rim of a disk of `radius` (m) to `tip` (body frame).
fn shaft(radius: f64, tip: Vector) -> Segment {
    Segment::new(tip.normalize() * radius, tip)
}
