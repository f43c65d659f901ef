//! The ground the spikes touch: the terrain frame rotated by β about its origin.
//!
//! A minimal `Plane`-only stand-in with the terrain branch's API; the full version (polylines,
//! heightfields) replaces this file.

use crate::SimError;
use crate::scene::{Scene, Terrain};
use rapier2d_f64::math::Vector;

/// The closest point on the ground to a world point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceQuery {
    /// m, signed distance along the outward normal (> 0 above the ground).
    pub distance: f64,
    /// Outward unit normal at the closest point.
    pub normal: Vector,
    /// The closest point on the ground (world, m).
    pub point: Vector,
}

/// The ground of a scene in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Ground {
    tangent: Vector,
    normal: Vector,
}

impl Ground {
    /// The ground of `scene` (its terrain tilted by `environment.slope_deg`).
    pub fn from_scene(scene: &Scene) -> Result<Ground, SimError> {
        match scene.environment.terrain {
            Terrain::Plane => {
                let beta = scene.environment.slope_deg.to_radians();
                let tangent = Vector::new(beta.cos(), beta.sin());
                Ok(Ground {
                    tangent,
                    normal: Vector::new(-tangent.y, tangent.x),
                })
            }
            _ => Err(SimError::NotApplicable(
                "environment.terrain: only Plane is supported by this build of the engine".into(),
            )),
        }
    }

    /// Closest point on the ground to world point `p`.
    pub fn query(&self, p: Vector) -> SurfaceQuery {
        let distance = p.dot(self.normal);
        SurfaceQuery {
            distance,
            normal: self.normal,
            point: p - distance * self.normal,
        }
    }

    /// World point on the surface and outward normal at terrain-frame abscissa `x` (m).
    pub fn surface_at(&self, x: f64) -> (Vector, Vector) {
        (x * self.tangent, self.normal)
    }

    /// World polyline outline of the ground between world abscissae `x0` and `x1` (m).
    pub fn outline(&self, x0: f64, x1: f64) -> Vec<Vector> {
        [x0, x1]
            .iter()
            .map(|x| *x / self.tangent.x * self.tangent)
            .collect()
    }
}
