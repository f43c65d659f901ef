//! The unilateral Kelvin–Voigt contact's rebound: the coefficient of restitution of the linear
//! spring-damper cut at zero force, and its inverse, the damping ratio for a given rebound. Pure
//! closed forms (and their root), shared by the engine's contact law and the scene's stable-step
//! check, so that both read the damping the engine applies.

use super::roots::{self, Tolerance};
use std::convert::Infallible;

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
