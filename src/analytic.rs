//! The paper's closed-form model (its §3), one function per equation, with the corrections of
//! the book's *Conventions and corrected equations* (Eqs 13, 28). Angles in radians, SI units; θ is the stance spike's angle from the vertical,
//! decreasing during a hop from θ(0) = α + β.
//!
//! ```
//! use hopsim::analytic;
//! use hopsim::scene::Scene;
//! use std::path::Path;
//!
//! # fn main() -> Result<(), hopsim::Error> {
//! let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[])?;
//! let p = scene.params();
//! // Eq 6 for Table 1 on Phobos: m g l sin α = 2.3 × 5.8e-3 × 0.168 × sin 45°.
//! let tau_min = analytic::tipping_torque(&p);
//! assert!((tau_min - 2.3 * 5.8e-3 * 0.168 * 45f64.to_radians().sin()).abs() < 1e-15);
//! // Eq 30 then Eq 29 and Eq 20: the speed for 50 m gives back 50 m.
//! let omega = analytic::required_flywheel_speed(&p, 50.0);
//! assert!((omega * 60.0 / std::f64::consts::TAU - 2510.5).abs() < 0.1);
//! # Ok(())
//! # }
//! ```

use crate::common::roots::{self, Tolerance};
use crate::error::SimError;
use crate::scene::{Params, Scene};
use crate::summary::{Launch, Model, Summary};

/// Eq 6: τ_min = m g l sin(α + β) (N·m), the torque that tips the body over. A spin-up
/// torque must stay below it (the build-up strategy). The same as [`Params::tau_min`], which
/// the validation uses.
pub fn tipping_torque(p: &Params) -> f64 {
    p.tau_min()
}

/// Eq 9 (with Eq 28's sign fixed): |θ̇₀| = I_f ω_f / I_p (rad/s), the body's rate after an
/// impulsive brake, by conservation of angular momentum about the pinned tip.
pub fn impulsive_body_rate(p: &Params) -> f64 {
    p.flywheel_inertia * p.flywheel_speed / p.inertia_about_tip()
}

/// Eq 13, corrected: η = E(t⁺) / E(t⁻) = I_f / I_p, the fraction of the flywheel's energy that
/// an impulsive brake gives the body; also the speed ratio |θ̇₀| / ω_f.
pub fn energy_efficiency(p: &Params) -> f64 {
    p.flywheel_inertia / p.inertia_about_tip()
}

/// Eq 14: Δt = I_f ω_f / τ̄ (s), how long a constant brake torque τ̄ takes to stop the flywheel.
pub fn brake_duration(p: &Params, torque: f64) -> f64 {
    p.flywheel_inertia * p.flywheel_speed / torque
}

/// Eq 17: θ̇(t) = −τ̄ t / I_p (rad/s), the aggressive-hop limit τ̄ ≫ m g l sin θ (Eq 16).
pub fn aggressive_rate(p: &Params, torque: f64, t: f64) -> f64 {
    -torque * t / p.inertia_about_tip()
}

/// Eq 18: θ(t) = α + β − ½ τ̄ t² / I_p (rad), the aggressive-hop limit.
pub fn aggressive_angle(p: &Params, torque: f64, t: f64) -> f64 {
    p.initial_stance_angle() - 0.5 * torque * t * t / p.inertia_about_tip()
}

/// Eq 19 as a force: R_N = m [g cos β − l θ̇² cos(θ − β) − l θ̈ sin(θ − β)] (N), the normal
/// reaction on the pinned tip. The hop condition holds when R_N ≤ 0.
pub fn normal_reaction(p: &Params, theta: f64, rate: f64, acceleration: f64) -> f64 {
    let phi = theta - p.slope;
    p.mass
        * (p.gravity * p.slope.cos()
            - p.spike_length * rate * rate * phi.cos()
            - p.spike_length * acceleration * phi.sin())
}

/// Eq 19: θ̇² > g cos β / (l cos(θ − β)) − θ̈ tan(θ − β), the condition to leave the ground.
pub fn hop_condition(p: &Params, theta: f64, rate: f64, acceleration: f64) -> bool {
    let phi = theta - p.slope;
    rate * rate
        > p.gravity * p.slope.cos() / (p.spike_length * phi.cos()) - acceleration * phi.tan()
}

/// Eq 20: d_h = v_h² sin(2 θ_h) / g (m), the ballistic range back to launch height, with the
/// hop speed v_h (m/s) and hop angle θ_h (rad).
pub fn ballistic_range(speed: f64, hop_angle: f64, gravity: f64) -> f64 {
    speed * speed * (2.0 * hop_angle).sin() / gravity
}

/// Eq 29: the impulsive hop, (θ_h, |θ̇_h|) = (α + β, I_f ω_f / I_p): zero stride, liftoff at once.
pub fn impulsive_hop(p: &Params) -> (f64, f64) {
    (p.initial_stance_angle(), impulsive_body_rate(p))
}

/// Eq 30: ω_f(d_h) = √(d_h g / (η² l² sin 2(α + β))) (rad/s), the flywheel speed for an
/// impulsive hop of d_h metres back to launch height. Valid for 0 < α + β < 90°.
pub fn required_flywheel_speed(p: &Params, distance: f64) -> f64 {
    let eta = energy_efficiency(p);
    let l = p.spike_length;
    (distance * p.gravity / (eta * eta * l * l * (2.0 * p.initial_stance_angle()).sin())).sqrt()
}

/// The analytic model's summary for a scene: Eq 29 for the impulsive brake; for a constant
/// brake, the aggressive-hop limit (Eqs 16–18) ending at Δt (Eq 14), with notes where its
/// assumptions fail. [`SimError::NoHop`] when Eq 19 never holds: at once after an impulsive
/// brake, nor during or at the end of a constant brake.
pub fn summarize(scene: &Scene) -> Result<Summary, SimError> {
    if let Some(why) = scene.stance_only("analytic") {
        return Err(SimError::NotApplicable(why));
    }
    let p = scene.params();
    let tau_min = tipping_torque(&p);
    let l = p.spike_length;
    let mut notes: Vec<String> = scene.rigid_spikes_note("analytic").into_iter().collect();
    let (theta_h, rate, stride) = match p.brake_torque {
        None => {
            let (theta, rate) = impulsive_hop(&p);
            leaves_ground(&p, theta, rate, "after the impulsive brake")?;
            (theta, rate, 0.0)
        }
        Some(torque) => {
            let dt = brake_duration(&p, torque);
            let theta = aggressive_angle(&p, torque, dt);
            let rate = -aggressive_rate(&p, torque, dt);
            let ratio = torque / tau_min;
            if ratio < 10.0 {
                notes.push(format!(
                    "the aggressive-hop assumption τ̄ ≫ m g l sin θ does not hold: τ̄ / τ_min = {ratio:.3}"
                ));
            }
            match early_liftoff(&p, torque, dt) {
                Some(t) => notes.push(format!(
                    "Eq 19 is met at t = {t:.6} s, before the brake ends at Δt = {dt:.6} s: the \
                     flywheel would not stop before liftoff"
                )),
                None => leaves_ground(&p, theta, rate, "when the brake ends")?,
            }
            if theta <= p.slope {
                notes.push(format!(
                    "θ(Δt) = {:.3}° is at or below the slope: the spike would be flat on the \
                     ground before the brake ends",
                    theta.to_degrees()
                ));
            }
            (theta, rate, dt)
        }
    };
    let speed = l * rate;
    let launch = Launch::from_velocity(
        speed * theta_h.cos(),
        speed * theta_h.sin(),
        p.gravity,
        p.slope,
    );
    Ok(Summary {
        efficiency: energy_efficiency(&p),
        stride_duration_s: stride,
        body_rate_radps: rate,
        flywheel_stopped_before_liftoff: true,
        notes,
        ..Summary::from_launch(Model::Analytic, tau_min, &launch)
    })
}

/// Eq 19 with the free body's angular acceleration under gravity about the tip,
/// θ̈ = m g l sin θ / I_p: `Ok` when the tip leaves the ground at (θ, |θ̇|).
fn leaves_ground(p: &Params, theta: f64, rate: f64, when: &str) -> Result<(), SimError> {
    let acc = p.mass * p.gravity * p.spike_length * theta.sin() / p.inertia_about_tip();
    if hop_condition(p, theta, rate, acc) {
        return Ok(());
    }
    Err(SimError::NoHop {
        reason: format!(
            "Eq 19: the normal reaction stays positive ({:e} N) {when} at {} rpm: the rover \
             rotates over its tip without leaving the ground",
            normal_reaction(p, theta, rate, acc),
            crate::common::short(crate::common::radps_to_rpm(p.flywheel_speed)),
        ),
    })
}

/// The first time in (0, Δt) at which Eq 19 holds along the aggressive-hop motion, if any.
fn early_liftoff(p: &Params, torque: f64, dt: f64) -> Option<f64> {
    let acc = -torque / p.inertia_about_tip();
    let reaction = |t: f64| {
        normal_reaction(
            p,
            aggressive_angle(p, torque, t),
            aggressive_rate(p, torque, t),
            acc,
        )
    };
    let n = 256;
    let past = |r: f64| r <= 0.0;
    let mut prev = 0.0;
    for i in 1..=n {
        let t = dt * i as f64 / n as f64;
        if past(reaction(t)) {
            return Some(
                roots::refine_pure(
                    reaction,
                    (prev, 0.0),
                    (t, 0.0),
                    past,
                    Tolerance::bisection(60),
                )
                .after,
            );
        }
        prev = t;
    }
    None
}
