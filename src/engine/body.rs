//! Whole-body contact (`hopper.body_radius`): the body's disk and each spike's shaft (the
//! segment from the disk's rim to the tip, a parry `Segment`) against the terrain, a parry
//! `Polyline` through the ground's vertices for a profile (tilted by β, flat beyond the ends
//! as the ground is). Each part gives at most one contact, at its deepest point. The disk: the
//! ground's exact closest point to its centre (`disk_on_ground`; parry's deepest point, read
//! against the ground's inside, was not a potential's). A shaft: on a plane none (a straight
//! shaft's deepest point is an end); on a profile the vertex that pierces it deepest beyond
//! the stretch in the ground with its tip (`vertices_on_shaft`); that stretch is the tip's,
//! one contact at the deeper of the tip's exact query and its deepest vertex. A shaft's
//! contact at either end of its segment is left to the tip's exact query or to the disk,
//! which hold that point already.

use super::terrain::Ground;
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::parry::shape::{Polyline, Segment};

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

/// Spike `k`'s contacts with its tip at `tip` (world): the tip's, the ground's exact query
/// there or, with a `body` on a profile, the deepest vertex over its shaft's stretch in the
/// ground with it where that is deeper (true: the contact is on the shaft), so that the stretch
/// is one contact at its deepest point (a tip leaving the ground on a boulder's flank while the
/// shaft still lies on the crest behind it hands the crest its force, and no contact enters
/// deep); then the shaft's own beyond that stretch (None on a plane or past the prediction).
pub(crate) fn spike_contacts(
    body: Option<&BodyShape>,
    k: usize,
    pose: &Pose,
    ground: &Ground,
    tip: Vector,
) -> ((PartContact, bool), Option<PartContact>) {
    let q = ground.query(tip);
    let (stretch, beyond) = match body {
        Some(
            b @ BodyShape {
                terrain: TerrainShape::Line(line),
                ..
            },
        ) => b.vertices_on_shaft(&b.shafts[k], pose, ground, line, q.distance < 0.0),
        _ => (None, None),
    };
    let tip_contact = match stretch.filter(|c| c.distance < q.distance) {
        Some(c) => (c, true),
        None => (
            PartContact {
                distance: q.distance,
                body_point: tip,
                ground_point: q.point,
                normal: q.normal,
            },
            false,
        ),
    };
    (tip_contact, beyond)
}

/// The terrain as a parry shape: a profile's polyline; a plane needs none.
enum TerrainShape {
    Plane,
    Line(Polyline),
}

/// The disk, the shafts (body frame) and the terrain shape.
pub(crate) struct BodyShape {
    terrain: TerrainShape,
    /// m, the disk's radius.
    radius: f64,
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
        ground: &Ground,
        plane: bool,
        radius: f64,
        tips: &[Vector],
        prediction: f64,
    ) -> BodyShape {
        let terrain = if plane {
            TerrainShape::Plane
        } else {
            TerrainShape::Line(Polyline::new(ground.outline(-REACH, REACH), None))
        };
        let shafts = tips.iter().map(|&tip| shaft(radius, tip)).collect();
        BodyShape {
            terrain,
            radius,
            shafts,
            prediction,
        }
    }

    /// The shafts from the disk's rim to the `tips` (body frame): a commanded spike length.
    pub fn set_tips(&mut self, tips: impl Iterator<Item = Vector>) {
        let radius = self.radius;
        for (s, tip) in self.shafts.iter_mut().zip(tips) {
            *s = shaft(radius, tip);
        }
    }

    /// Parts: the disk (0), then each shaft (1 + k).
    pub fn parts(&self) -> usize {
        1 + self.shafts.len()
    }

    /// The disk: the ground's exact closest point to its centre c at distance d gives the
    /// deepest point c − r n at depth r − d, along n, on a plane and on a profile alike. Its
    /// depth is a potential's, ½ K (r − d)²: the force K (r − d) n is its gradient, whichever
    /// of two faces of a hollow is nearer. Parry's deepest point against the polyline, with the
    /// ground's depth read at that point, was not: in a hollow between a boulder and the
    /// ground its depth rose while its law read the disk leaving, and the disk sank 20 µm
    /// unpushed, 2 % of a landing's energy over 1 s.
    /// None when farther than the prediction.
    pub fn disk_on_ground(&self, pose: &Pose, ground: &Ground) -> Option<PartContact> {
        let centre = pose * Vector::ZERO;
        let q = ground.query(centre);
        let distance = q.distance - self.radius;
        (distance < self.prediction).then(|| PartContact {
            distance,
            body_point: centre - self.radius * q.normal,
            ground_point: q.point,
            normal: q.normal,
        })
    }

    /// A shaft against a profile's vertices: a graph's terrain pierces a segment's interior only
    /// at a vertex above it (between two vertices the ground is a line, nearest the shaft at an
    /// end, which the tip or the disk holds), so a contact is the vertex over the shaft that
    /// lies farthest across its line, at the foot of its perpendicular. A tip inside the ground
    /// (`tip_inside`) holds the stretch of shaft that is in the ground with it (from the tip to
    /// the first vertex under the shaft): its deepest vertex first (the tip's,
    /// [`spike_contacts`]), then the deepest beyond it (the shaft's, within the prediction). A
    /// straight shaft's deepest point below a plane is an end of it (the tip, or the rim inside
    /// the disk), so on a plane a shaft has none.
    fn vertices_on_shaft(
        &self,
        s: &Segment,
        pose: &Pose,
        ground: &Ground,
        line: &Polyline,
        tip_inside: bool,
    ) -> (Option<PartContact>, Option<PartContact>) {
        let (a, b) = (pose * s.a, pose * s.b);
        let (ta, tb) = (ground.to_terrain(a), ground.to_terrain(b));
        if (tb.x - ta.x).abs() <= f64::EPSILON * (ta.x.abs() + tb.x.abs()) {
            return (None, None);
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
        let mut tips_stretch = tip_inside;
        // The deepest (distance, vertex) on the tip's stretch and beyond it.
        let mut stretch: Option<(f64, Vector)> = None;
        let mut beyond: Option<(f64, Vector)> = None;
        let mut visit = |(distance, v): (f64, Vector)| {
            tips_stretch &= distance < 0.0;
            let best = if tips_stretch {
                &mut stretch
            } else {
                &mut beyond
            };
            if best.is_none_or(|(d, _)| distance < d) {
                *best = Some((distance, v));
            }
        };
        // From the tip towards the rim.
        if tb.x > ta.x {
            over.rev().for_each(&mut visit);
        } else {
            over.for_each(&mut visit);
        }
        let contact = |(distance, v): (f64, Vector)| PartContact {
            distance,
            body_point: ground.to_world(v - distance * n),
            ground_point: ground.to_world(v),
            normal: ground.to_world(-n),
        };
        (
            stretch.map(contact),
            beyond.filter(|&(d, _)| d < self.prediction).map(contact),
        )
    }
}

/// The shaft from the rim of a disk of `radius` (m) to `tip` (body frame).
fn shaft(radius: f64, tip: Vector) -> Segment {
    Segment::new(tip.normalize() * radius, tip)
}
