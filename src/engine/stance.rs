//! Stance: the initial pose, both stance tips on the ground in linear static equilibrium on
//! their springs (and, with `hopper.spike_suspension`, on the spikes' springs in series), the
//! forward one at `environment.start_x`; or a start in flight above it.

use super::terrain::Ground;
use crate::common::roots::{self, Tolerance};
use crate::scene::{FlightStart, Params, Scene, SpikeSuspension};
use glam::{DMat3, DVec3};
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
    /// m, the forward and the rear stance spike's static compression x behind full extension
    /// (zero on rigid spikes and in flight).
    pub travel: [f64; 2],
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
        let rigid = Stance {
            centre: front - a * chord + b * normal + u_t * chord + u_n * normal,
            angle: psi + phi,
            front,
            rear,
            travel: [0.0; 2],
        };
        match scene.hopper.spike_suspension {
            Some(law) => rigid.suspended(scene, p, ground, k, &law),
            None => rigid,
        }
    }

    /// The equilibrium on spikes that compress: each stance tip's axial load −F·u (F the
    /// ground's force on it, u the spike's outward axis) sets x = clamp((load − P) / k_s, 0,
    /// stroke), the tips then at (l − x) along their axes; the loads of the linear equilibrium
    /// on those tips set x again, to a fixed point (the loads move with the geometry only
    /// through the lever arms: a few passes). Every x zero: the rigid equilibrium as it is.
    fn suspended(
        self,
        scene: &Scene,
        p: &Params,
        ground: &Ground,
        k: f64,
        law: &SpikeSuspension,
    ) -> Stance {
        let (l, alpha) = (p.spike_length, p.spike_angle);
        let outward = [
            Vector::new(alpha.sin(), -alpha.cos()),
            Vector::new(-alpha.sin(), -alpha.cos()),
        ];
        let start_x = scene.environment.start_x;
        let (front, _) = ground.surface_at(start_x);
        let pen = scene.simulation.initial_penetration;
        let mut stance = self;
        let mut travel = [0.0; 2];
        for _ in 0..MAX_PASSES {
            let tips = [0, 1].map(|i| (l - travel[i]) * outward[i]);
            let span = tips[0] - tips[1];
            let chi = span.y.atan2(span.x);
            let rear = rear_contact(ground, start_x, front, span.length());
            let chord = (front - rear).normalize();
            let psi = chord.y.atan2(chord.x);
            let ((u_t, u_n, phi), loads) = linear_equilibrium(p, psi - chi, &tips, k, pen);
            let body = Vector::from_angle(psi - chi);
            let turn = Vector::from_angle(psi - chi + phi);
            stance = Stance {
                centre: front - body.rotate(tips[0]) + u_t * chord + u_n * chord.perp(),
                angle: psi - chi + phi,
                front,
                rear,
                travel,
            };
            let next = [0, 1].map(|i| {
                let load = -loads[i].dot(turn.rotate(outward[i]));
                ((load - law.preload) / law.stiffness).clamp(0.0, law.stroke)
            });
            if next == [0.0; 2] {
                return self;
            }
            let change = (next[0] - travel[0]).abs().max((next[1] - travel[1]).abs());
            travel = next;
            if change <= TRAVEL_TOLERANCE * law.stroke {
                break;
            }
        }
        stance.travel = travel;
        stance
    }
}

/// The fixed point's passes at most, and its tolerance on x (a fraction of the stroke).
const MAX_PASSES: usize = 64;
const TRAVEL_TOLERANCE: f64 = 1e-14;

/// The linear static equilibrium of the body at angle `angle` (rad) on the stance tips at
/// `tips` (body frame, from the centre), each on springs of stiffness `k` (N/m) along the
/// chord's normal and tangent: the centre's slide u_t and sink u_n along the chord and the
/// tilt φ that balance gravity's force and torque (the tip at r, chord frame, moves by
/// (u_t − φ r_n, u_n + φ r_t) and carries −k times that), or the sink `pen` where given. Returns
/// them and each tip's force from the ground (world axes, N).
fn linear_equilibrium(
    p: &Params,
    angle: f64,
    tips: &[Vector; 2],
    k: f64,
    pen: Option<f64>,
) -> ((f64, f64, f64), [Vector; 2]) {
    let turn = Vector::from_angle(angle);
    let chord_angle = angle + (tips[0] - tips[1]).to_angle();
    let to_chord = Vector::from_angle(-chord_angle);
    let r = tips.map(|t| to_chord.rotate(turn.rotate(t)));
    let mg = p.mass * p.gravity;
    let (g_t, g_n) = (mg * chord_angle.sin(), mg * chord_angle.cos());
    let (sx, sy) = (r[0].x + r[1].x, r[0].y + r[1].y);
    let s2 = r.iter().map(|r| r.length_squared()).sum::<f64>();
    // Rows: Σ F_t = g_t, Σ F_n = g_n (or u_n = −pen), Σ r × F = 0, over (u_t, u_n, φ).
    let normal_row = match pen {
        Some(_) => DVec3::new(0.0, 1.0, 0.0),
        None => DVec3::new(0.0, -2.0 * k, -k * sx),
    };
    let rows = DMat3::from_cols(
        DVec3::new(-2.0 * k, normal_row.x, k * sy),
        DVec3::new(0.0, normal_row.y, -k * sx),
        DVec3::new(k * sy, normal_row.z, -k * s2),
    );
    let rhs = DVec3::new(g_t, pen.map_or(g_n, |d| -d), 0.0);
    let u = rows.inverse() * rhs;
    let chord = Vector::from_angle(chord_angle);
    let loads = r.map(|r| {
        let f_t = -k * (u.x - u.z * r.y);
        let f_n = -k * (u.y + u.z * r.x);
        f_t * chord + f_n * chord.perp()
    });
    ((u.x, u.y, u.z), loads)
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
            travel: [0.0; 2],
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::paper_rover;

    /// Each stance tip's force from springs `k` along n and t, −k (tip − anchor), at the
    /// `stance`'s pose with the tips at full extension less their travel: the sums of force
    /// (N) and of torque about the centre (N·m).
    fn spring_balance(stance: &Stance, p: &Params, k: f64) -> (Vector, f64) {
        let (l, alpha) = (p.spike_length, p.spike_angle);
        let turn = Vector::from_angle(stance.angle);
        let mut force = Vector::ZERO;
        let mut torque = 0.0;
        for (i, (anchor, side)) in [(stance.front, 1.0), (stance.rear, -1.0)]
            .iter()
            .enumerate()
        {
            let outward = Vector::new(side * alpha.sin(), -alpha.cos());
            let r = turn.rotate((l - stance.travel[i]) * outward);
            let f = -k * (stance.centre + r - *anchor);
            force += f;
            torque += r.perp_dot(f);
        }
        (force, torque)
    }

    #[test]
    fn the_stance_springs_carry_the_weight_and_no_torque_on_flat_ground_and_on_slopes() {
        for slope in [0.0, 15.0, 30.0] {
            let scene = paper_rover(&[&format!("environment.slope_deg={slope}")]);
            let (p, ground) = (scene.params(), scene.ground());
            let k = scene.environment.contact.stiffness;
            let stance = Stance::equilibrium(&scene, &p, &ground, k);
            let (force, torque) = spring_balance(&stance, &p, k);
            let mg = p.mass * p.gravity;
            // The springs hold m g up, nothing sideways, no turn: the linear equilibrium is
            // exact but for its tilt φ's second order, ½ φ² l k per tip (φ = 1.5e-6 rad on
            // 15°: 1.9e-9 N; measured 2.4e-9 N), bounded at twice both tips' share; and for
            // rounding: a sag of 7e-7 m is read off positions of 0.1 m, ε l k per tip
            // (measured 8e-14 N on flat ground), bounded at 16 ε l k.
            // The tilt off the stance chord, the slope's line on a plane.
            let phi = stance.angle - (stance.front - stance.rear).to_angle();
            let l_k = p.spike_length * k;
            let second_order = 2.0 * phi * phi * l_k + 16.0 * f64::EPSILON * l_k;
            let miss = (force - Vector::new(0.0, mg)).length();
            assert!(
                miss < second_order,
                "{slope}°: {force:?} N against {mg} N (φ = {phi} rad)"
            );
            // Its torque balance takes the lever arms undeformed: the tips' deflection, of
            // order m g / k, leaves (m g)² / k (measured 2.2e-9 N·m against 1.8e-8 N·m on 15°).
            let levers = mg * mg / k + 16.0 * f64::EPSILON * l_k * p.spike_length;
            assert!(torque.abs() < levers, "{slope}°: {torque} N·m");
            // Both tips stand on the ground: the anchors are surface points a stance span apart.
            let span = 2.0 * p.spike_length * p.spike_angle.sin();
            assert!(((stance.front - stance.rear).length() - span).abs() < 1e-12);
        }
    }

    #[test]
    fn suspended_stance_spikes_sag_by_the_axial_share_of_the_weight_over_their_stiffness() {
        // On flat ground the pair shares m g with no friction: each spike's axial load is
        // m g cos α / 2, so x = (m g cos α / 2 − P) / k.
        let (k_s, preload) = (0.5, 1e-3);
        let scene = paper_rover(&[&format!(
            "hopper.spike_suspension=Some((stiffness: {k_s}, damping: 0.01, stroke: 0.02, \
             preload: {preload}))"
        )]);
        let (p, ground) = (scene.params(), scene.ground());
        let k = scene.environment.contact.stiffness;
        let stance = Stance::equilibrium(&scene, &p, &ground, k);
        let closed = (p.mass * p.gravity * p.spike_angle.cos() / 2.0 - preload) / k_s;
        for x in stance.travel {
            // The fixed point stops within TRAVEL_TOLERANCE of the stroke, 2e-16 m (measured
            // 2e-18 m off); bounded at ten times that.
            let bound = 10.0 * TRAVEL_TOLERANCE * 0.02;
            assert!(
                (x - closed).abs() < bound,
                "x = {x} m, closed form {closed} m"
            );
        }
        let (force, torque) = spring_balance(&stance, &p, k);
        let mg = p.mass * p.gravity;
        // Level, so no tilt: only rounding, as on rigid spikes (measured 8e-14 N, 0 N·m).
        let rounding = 16.0 * f64::EPSILON * p.spike_length * k;
        assert!(
            (force - Vector::new(0.0, mg)).length() < rounding,
            "{force:?} N"
        );
        assert!(torque.abs() < rounding * p.spike_length, "{torque} N·m");
        // Below the preload the spikes stay rigid.
        let stiff = paper_rover(&[
            "hopper.spike_suspension=Some((stiffness: 0.5, damping: 0.01, \
                             stroke: 0.02, preload: 1.0))",
        ]);
        let rigid = Stance::equilibrium(&stiff, &p, &ground, k);
        assert_eq!(rigid.travel, [0.0; 2]);
    }
}
