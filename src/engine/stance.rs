//! Stance: the initial pose, both stance tips on the ground in linear static equilibrium on
//! their springs, the forward one at `environment.start_x`; or a start in flight above it.

use super::terrain::Ground;
use crate::common::roots::{self, Tolerance};
use crate::scene::{FlightStart, Params, Scene};
use rapier2d_f64::math::Vector;
use std::convert::Infallible;

/// The hopper's initial pose and its stance tips' ground points.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stance {
    /// m, the centre of mass.
    pub centre: Vector,
    /// rad, the platform's angle.
    pub angle: f64,
    /// The forward and the rear stance tip's ground points (the forward one is the
    /// trajectory's origin).
    pub front: Vector,
    pub rear: Vector,
}

impl Stance {
    /// In static equilibrium on two tip springs of stiffness `k` (N/m) along n and t: sink
    /// u_n, slide u_t, tilt φ, with the anchors at the touching points; the sink is
    /// `simulation.initial_penetration` where given.
    pub fn equilibrium(scene: &Scene, p: &Params, ground: &Ground, k: f64) -> Stance {
        let l = p.spike_length;
        let a = l * p.spike_angle.sin();
        let b = l * p.spike_angle.cos();
        let (front, _) = ground.surface_at(scene.environment.start_x);
        let rear = rear_contact(ground, scene.environment.start_x, front, 2.0 * a);
        let chord = (front - rear).normalize();
        let psi = chord.y.atan2(chord.x);
        let normal = chord.perp();
        let mg = p.mass * p.gravity;
        let (g_t, g_n) = (mg * psi.sin(), mg * psi.cos());
        let u_n = match scene.simulation.initial_penetration {
            Some(pen) => -pen,
            None => -g_n / (2.0 * k),
        };
        let phi = b * g_t / (2.0 * k * a * a);
        let u_t = -g_t / (2.0 * k) - phi * b;
        Stance {
            centre: front - a * chord + b * normal + u_t * chord + u_n * normal,
            angle: psi + phi,
            front,
            rear,
        }
    }
}

impl Stance {
    /// A start in flight: the centre of mass `start.height` above the surface point at
    /// `environment.start_x`, which is the trajectory's origin (both "stance points": no tip
    /// touches).
    pub fn in_flight(scene: &Scene, ground: &Ground, start: &FlightStart) -> Stance {
        let origin = ground.surface_at(scene.environment.start_x).0;
        Stance {
            centre: start.centre(ground, scene.environment.start_x),
            angle: start.angle,
            front: origin,
            rear: origin,
        }
    }
}

/// The rear stance tip's ground point: the surface point behind `front` at chord `span` (m),
/// bracketed by steps of `span` backwards from `start_x`, then bisected.
fn rear_contact(ground: &Ground, start_x: f64, front: Vector, span: f64) -> Vector {
    let gap = |x: f64| (ground.surface_at(x).0 - front).length() - span;
    let past = |g: f64| g >= 0.0;
    let ends = roots::expand(
        |x| Ok::<_, Infallible>(gap(x)),
        (start_x, f64::NAN),
        |x| x - span,
        past,
        61,
    );
    let x = match ends {
        Ok(Some((before, after))) => {
            roots::refine_pure(gap, before, after, past, Tolerance::bisection(80)).mid()
        }
        // No terrain bends a chord that far: stand the rear tip a span behind.
        _ => start_x - span,
    };
    ground.surface_at(x).0
}
