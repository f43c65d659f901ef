//! Whole-body contact (`hopper.body_radius`): the body's disk and each spike's shaft (the
//! segment from the disk's rim to the tip) against the terrain as a parry shape, built once:
//! a `HalfSpace` for a plane, a `Polyline` through the ground's vertices (tilted by β, flat
//! beyond the ends as the ground is) for any other terrain. Each part gives at most one
//! contact at parry's deepest point (`query::contact`); a shaft's contact at either end of its
//! segment is left to the tip's exact query or to the disk, which hold that point already.
//! Parry's polyline is a curve with two sides: a part that has passed under a segment may get
//! its underside's normal (downward in the terrain frame, which no outward normal of a graph
//! is) or a neighbour's. A deepest point inside the ground therefore takes the ground's exact
//! query there, as a tip does; parry's answer stays where that point is outside (a terrain
//! vertex piercing a shaft).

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
        let shafts = tips
            .iter()
            .map(|&tip| Segment::new(tip.normalize() * radius, tip))
            .collect();
        BodyShape {
            terrain,
            disk: Ball::new(radius),
            shafts,
            prediction,
        }
    }

    /// Parts: the disk (0), then each shaft (1 + k).
    pub fn parts(&self) -> usize {
        1 + self.shafts.len()
    }

    /// The contact of part `i` with the body at `pose` on `ground`, None when farther than the
    /// prediction or, for a shaft, at an end of it.
    pub fn contact(&self, i: usize, pose: &Pose, ground: &Ground) -> Option<PartContact> {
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
}
