//! Axis-aligned bounding boxes of groups of terrain segments, for the far-field search.

use glam::DVec2;

/// The box [lo, hi] in the terrain frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Aabb {
    pub(super) lo: DVec2,
    pub(super) hi: DVec2,
}

impl Aabb {
    pub(super) fn union(self, o: Aabb) -> Aabb {
        Aabb {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// Squared distance from `q` to the box (0 inside).
    pub(super) fn distance_sq(&self, q: DVec2) -> f64 {
        let d = (self.lo - q).max(q - self.hi).max(DVec2::ZERO);
        d.length_squared()
    }
}
