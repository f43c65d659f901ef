//! The unilateral Kelvin–Voigt contact's rebound: the coefficient of restitution of the linear
//! spring-damper cut at zero force, and its inverse, the damping ratio for a given rebound. Pure
//! closed forms (and their root), shared by the engine's contact law and the scene's stable-step
//! check, so that both read the damping the engine applies.

use super::roots::{self, Method, Tolerance};

/// Restitution of the unilateral linear law (cut at zero force, so it separates when
/// K x + C ẋ = 0, before the rest length, and never pulls) at damping ratio ζ, from the closed
/// form x = e^(−ζ ω t) sin(ω_d t) / ω_d: above the two-sided spring-damper's e = exp(−π ζ / √(1 − ζ²))
/// (by 2 % at ζ = 0.1, 8.6 % at ζ = 0.2), and above zero for any ζ ≥ 1.
///
/// The separation time is closed too (ω = 1): x + 2ζ ẋ ∝ (1 − 2ζ²) sin ω_d t + 2ζ ω_d cos ω_d t
/// vanishes first at ω_d t = π − atan2(2ζ ω_d, 1 − 2ζ²) below critical damping; above it,
/// with s = √(ζ² − 1), at e^(2 s t) = 1 + 4ζ s (2ζ² − 1 + 2ζ s) (t = 2 at ζ = 1).
pub fn unilateral_restitution(zeta: f64) -> f64 {
    if zeta <= 0.0 {
        return 1.0;
    }
    // ẋ at separation for a unit entry speed.
    let exit = if zeta < 1.0 {
        let wd = (1.0 - zeta * zeta).sqrt();
        let phase = std::f64::consts::PI - (2.0 * zeta * wd).atan2(1.0 - 2.0 * zeta * zeta);
        let t = phase / wd;
        let (sin, cos) = phase.sin_cos();
        (-zeta * t).exp() * (wd * cos - zeta * sin) / wd
    } else {
        let s = (zeta * zeta - 1.0).sqrt();
        let t = if s > 0.0 {
            (4.0 * zeta * s * (2.0 * zeta * zeta - 1.0 + 2.0 * zeta * s)).ln_1p() / (2.0 * s)
        } else {
            2.0
        };
        // sinh(s t) / s, well conditioned as s → 0 (→ t).
        let sinh_over_s = if s > 0.0 { (s * t).sinh() / s } else { t };
        (-zeta * t).exp() * ((s * t).cosh() - zeta * sinh_over_s)
    };
    (-exit).max(0.0)
}

/// Damping ratio whose unilateral rebound ([`unilateral_restitution`]) is `e` (0 < e ≤ 1).
pub fn damping_ratio_for_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let gap = |z: f64| unilateral_restitution(z) - e;
    let past = |g: f64| g <= 0.0;
    // The rebound falls with ζ: bracket from ζ = 0 (gap 1 − e), doubling from ½ past it.
    let half = (0.5, gap(0.5));
    let (lo, hi) = if past(half.1) {
        ((0.0, 1.0 - e), half)
    } else {
        let ends = roots::expand(
            |z| Ok::<_, std::convert::Infallible>(gap(z)),
            half,
            |z| 2.0 * z,
            past,
            11,
        );
        match ends {
            Ok(Some(ends)) => ends,
            _ => return 1024.0,
        }
    };
    // Smooth and monotone: Illinois to the last bits.
    let tol = Tolerance {
        method: Method::Illinois,
        x_tol: 1e-15,
        f_tol: 0.0,
        max_evaluations: 100,
    };
    roots::refine_pure(gap, lo, hi, past, tol).mid()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẍ = −x − 2ζẋ from x = 0, ẋ = 1, by RK4 at a fine step until x + 2ζẋ ≤ 0: the exit speed.
    fn integrated_rebound(zeta: f64) -> f64 {
        let rate = |(x, v): (f64, f64)| (v, -x - 2.0 * zeta * v);
        let (mut s, h) = ((0.0, 1.0), 1e-5);
        loop {
            let k1 = rate(s);
            let k2 = rate((s.0 + 0.5 * h * k1.0, s.1 + 0.5 * h * k1.1));
            let k3 = rate((s.0 + 0.5 * h * k2.0, s.1 + 0.5 * h * k2.1));
            let k4 = rate((s.0 + h * k3.0, s.1 + h * k3.1));
            let next = (
                s.0 + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
                s.1 + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
            );
            if next.0 + 2.0 * zeta * next.1 <= 0.0 {
                return -next.1;
            }
            s = next;
        }
    }

    #[test]
    fn the_closed_form_rebound_matches_an_integration_under_and_over_critical_damping() {
        // One step of 1e-5 at separation changes ẋ by about 1e-5 × |ẍ|: the margin.
        for zeta in [0.01, 0.1, 0.3, 0.7, 0.99, 1.0, 1.01, 1.5, 3.0, 10.0] {
            let (closed, integrated) = (unilateral_restitution(zeta), integrated_rebound(zeta));
            assert!(
                (closed - integrated).abs() < 3e-5,
                "ζ = {zeta}: {closed} against {integrated}"
            );
        }
    }

    #[test]
    fn the_damping_ratio_for_a_rebound_gives_that_rebound() {
        for e in [0.999, 0.9, 0.5, 0.2, 0.1, 0.01] {
            let zeta = damping_ratio_for_restitution(e);
            assert!(
                (unilateral_restitution(zeta) - e).abs() < 1e-12,
                "e = {e}: ζ = {zeta}"
            );
        }
        assert_eq!(damping_ratio_for_restitution(1.0), 0.0);
    }
}
