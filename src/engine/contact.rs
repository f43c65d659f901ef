//! The spike-tip contact law (DESIGN.md §5): a unilateral spring-damper along the ground's
//! normal and Coulomb friction with a tangential spring anchor (stick–slip).
//!
//! Normal: F_n = K δ + C δ̇ (Kelvin–Voigt, paper Eq 21) or K δ + C δ δ̇ (Hunt–Crossley), cut at
//! zero so the ground never pulls. Tangential: the tip is tied to an anchor on the ground by a
//! spring and damper; while the spring force stays within μ F_n the tip sticks, beyond it the
//! anchor slides to hold the force at μ F_n (the slip dissipates the spring's excess). The stick
//! spring is a regularisation of Coulomb's ideal stick, not a property of the ground: it is the
//! stiffest the contact step integrates accurately (ω_t dt = √κ with κ = [`STICK_STEP`], against
//! the tip's smallest effective mass), critically damped, and never softer than K. Sticking
//! thus tends to the ideal as dt → 0, holds a static pin for any μ (no creep: the anchor only
//! moves in slip) and stays stable at the contact step for μ from 0.1 to 100 and beyond.

use crate::common::roots::{self, Tolerance};
use crate::scene::{ContactLaw, Scene};
use rapier2d_f64::math::Vector;
use std::convert::Infallible;

/// κ = k_t dt² / m_eff of the stick spring (see the module notes).
pub const STICK_STEP: f64 = 0.05;

/// Normal and tangential laws of one scene, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// The normal law.
    pub law: ContactLaw,
    /// N/m, K.
    pub stiffness: f64,
    /// Kelvin–Voigt: N·s/m; Hunt–Crossley: N·s/m² (None: derived per impact from `restitution`).
    pub damping: Option<f64>,
    /// Coefficient of restitution the damping is derived from, if given.
    pub restitution: Option<f64>,
    /// N/m, the stick spring.
    pub tangential_stiffness: f64,
    /// N·s/m, its damper.
    pub tangential_damping: f64,
    /// Coulomb μ.
    pub friction: f64,
}

/// Restitution of the unilateral linear law (cut at zero force, so it separates when
/// K x + C ẋ = 0, before the rest length, and never pulls) at damping ratio ζ, from the closed
/// form x = e^(−ζ ω t) sin(ω_d t) / ω_d: above the two-sided spring-damper's e = exp(−π ζ / √(1 − ζ²))
/// (by 2 % at ζ = 0.1, 8.6 % at ζ = 0.2), and above zero for any ζ ≥ 1.
pub fn unilateral_restitution(zeta: f64) -> f64 {
    if zeta <= 0.0 {
        return 1.0;
    }
    // In units of ω = 1: x(t) and ẋ(t) for a unit entry speed, damped harmonic or not.
    let motion = |t: f64| -> (f64, f64) {
        if zeta < 1.0 {
            let wd = (1.0 - zeta * zeta).sqrt();
            let decay = (-zeta * t).exp();
            let (sin, cos) = (wd * t).sin_cos();
            (decay * sin / wd, decay * (wd * cos - zeta * sin) / wd)
        } else {
            let s = (zeta * zeta - 1.0).sqrt().max(1e-9);
            let (a, b) = (-zeta + s, -zeta - s);
            let (ea, eb) = ((a * t).exp(), (b * t).exp());
            ((ea - eb) / (a - b), (a * ea - b * eb) / (a - b))
        }
    };
    let x = |t: f64| motion(t).0;
    let v = |t: f64| motion(t).1;
    let force = |t: f64| x(t) + 2.0 * zeta * v(t);
    // The force starts at 2ζ > 0; step out to its first sign change, then bisect.
    let past = |f: f64| f <= 0.0;
    let next = |t: f64| if t == 0.0 { 0.05 } else { 1.5 * t };
    let ends = roots::expand(
        |t| Ok::<_, Infallible>(force(t)),
        (0.0, 2.0 * zeta),
        next,
        past,
        32,
    );
    let end = match ends {
        Ok(Some((before, after))) => {
            roots::refine_pure(force, before, after, past, Tolerance::bisection(200)).after
        }
        _ => return 0.0,
    };
    (-v(end)).max(0.0)
}

/// Damping ratio whose unilateral rebound ([`unilateral_restitution`]) is `e` (0 < e ≤ 1).
pub fn damping_ratio_for_restitution(e: f64) -> f64 {
    let past = |r: f64| r <= e;
    // Doubling from ζ = 1 brackets the crossing (the rebound falls with ζ); bisect from 0.
    let ends = roots::expand(
        |z| Ok::<_, Infallible>(unilateral_restitution(z)),
        (0.5, f64::NAN),
        |z| 2.0 * z,
        past,
        11,
    );
    let hi = match ends {
        Ok(Some((_, (z, _)))) => z,
        _ => 1024.0,
    };
    let bracket = roots::refine_pure(
        unilateral_restitution,
        (0.0, f64::NAN),
        (hi, f64::NAN),
        past,
        Tolerance::bisection(100),
    );
    bracket.mid()
}

impl ContactModel {
    /// The contact of `scene`. With `restitution: Some(e)`, the linear law's damping is
    /// C = 2 ζ √(K m) with the ζ whose rebound *with the cut-off* is e
    /// ([`damping_ratio_for_restitution`]; the two-sided law's e = exp(−π ζ / √(1 − ζ²)) would
    /// overshoot e by up to 20 % at ζ = 0.3), for the rover's mass m on one spring: a landing on
    /// one tip along the line through the centre of mass. Hunt–Crossley's damping is set at each
    /// touchdown from the tip's approach speed v: C = 3 K (1 − e) / (2 v) (Hunt & Crossley 1975,
    /// accurate for e near 1; with this linear spring e = 0.9 gives 0.91, e = 0.5 gives 0.66).
    pub fn from_scene(scene: &Scene) -> ContactModel {
        let c = &scene.environment.contact;
        let m = scene.hopper.mass;
        let m_eff = scene.params().tip_effective_mass();
        let dt = scene.simulation.dt;
        let tangential_stiffness = (STICK_STEP * m_eff / (dt * dt)).max(c.stiffness);
        // Critically damped, but within half the explicit stability bound when K sets k_t.
        let bound = (2.0 - dt * dt * tangential_stiffness / m_eff).max(0.0) * m_eff / (2.0 * dt);
        let tangential_damping = bound;
        let damping = match (c.restitution, c.law) {
            (None, _) => Some(c.damping),
            (Some(e), ContactLaw::KelvinVoigt) => {
                Some(2.0 * damping_ratio_for_restitution(e) * (c.stiffness * m).sqrt())
            }
            (Some(_), ContactLaw::HuntCrossley) => None,
        };
        ContactModel {
            law: c.law,
            stiffness: c.stiffness,
            damping,
            restitution: c.restitution,
            tangential_stiffness,
            tangential_damping,
            friction: c.friction,
        }
    }
}

/// What one tip does against the ground during one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TipForce {
    /// N, along the outward normal (≥ 0).
    pub normal: f64,
    /// N, the normal law before its cut at zero (K δ + damping while inside; −K × the distance
    /// outside): its sign tells contact, its zero crossing the instant of liftoff or touchdown.
    pub raw_normal: f64,
    /// N, along the tangent t = (n_y, −n_x) (towards +x on flat ground).
    pub tangential: f64,
    /// Whether the tip slides (|F_t| = μ F_n).
    pub slipping: bool,
    /// N, force vector in world axes.
    pub force: Vector,
    /// N, the part of the force that is viscous (normal and tangential dampers), world axes.
    pub viscous: Vector,
    /// J, spring energy stored (normal ½ K δ² and tangential ½ K s²) at the step's start.
    pub spring_energy: f64,
    /// J, dissipated by the anchor's slide (μ F_n times its length).
    pub slip_loss: f64,
}

/// Contact state of one spike tip: its anchor on the ground while it touches.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TipContact {
    /// World point where the tangential spring is tied (None: not in contact).
    pub anchor: Option<Vector>,
    /// Hunt–Crossley with restitution: the damping set at this contact's touchdown.
    pub impact_damping: Option<f64>,
}

impl TipContact {
    /// The force on a tip at penetration `depth` (m, > 0 inside) with the ground's closest point
    /// `point`, outward `normal` and the tip's world velocity `velocity`; updates the anchor.
    pub fn force(
        &mut self,
        model: &ContactModel,
        depth: f64,
        point: Vector,
        normal: Vector,
        velocity: Vector,
    ) -> TipForce {
        if depth <= 0.0 {
            *self = TipContact::default();
            return TipForce {
                raw_normal: model.stiffness * depth,
                ..TipForce::default()
            };
        }
        let k = model.stiffness;
        let rate = -velocity.dot(normal);
        let tangent = Vector::new(normal.y, -normal.x);
        let damping = match (model.damping, model.law) {
            (Some(c), _) => c,
            (None, _) => *self.impact_damping.get_or_insert_with(|| {
                // The approach speed is floored so that a resting touchdown stays finite.
                let v = rate.max(1e-3);
                3.0 * k * (1.0 - model.restitution.unwrap_or(1.0)) / (2.0 * v)
            }),
        };
        let elastic = k * depth;
        let viscous = match model.law {
            ContactLaw::KelvinVoigt => damping * rate,
            ContactLaw::HuntCrossley => damping * depth * rate,
        };
        let normal_force = (elastic + viscous).max(0.0);

        let anchor = *self.anchor.get_or_insert(point);
        let mut stretch = (point - anchor).dot(tangent);
        let limit = model.friction * normal_force;
        let mut slip_loss = 0.0;
        let mut slipping = false;
        let k_t = model.tangential_stiffness;
        if (k_t * stretch).abs() > limit {
            // Slide the anchor so the spring holds exactly μ F_n. The slide dissipates μ F_n
            // times its length: the work the tip did against the held force while it moved
            // (the spring's excess beyond that is the step's discretisation, not friction).
            let held = limit / k_t * stretch.signum();
            slip_loss = limit * (stretch - held).abs();
            self.anchor = Some(point - held * tangent);
            stretch = held;
            slipping = true;
        }
        let spring_t = -k_t * stretch;
        let tangential = if slipping {
            spring_t
        } else {
            (spring_t - model.tangential_damping * velocity.dot(tangent)).clamp(-limit, limit)
        };
        let viscous_t = tangential - spring_t;
        let viscous_n = normal_force - elastic;
        TipForce {
            normal: normal_force,
            raw_normal: elastic + viscous,
            tangential,
            slipping,
            force: normal_force * normal + tangential * tangent,
            viscous: viscous_n * normal + viscous_t * tangent,
            spring_energy: 0.5 * (k * depth * depth + k_t * stretch * stretch),
            slip_loss,
        }
    }
}
