//! The contact laws' rebounds and their inverses: the unilateral Kelvin–Voigt law's coefficient
//! of restitution (the linear spring-damper cut at zero force) and the damping ratio for a given
//! rebound; Hunt–Crossley's (K δ + C δ δ̇) from its first integral and the damping for a given
//! rebound at a given approach speed. Pure closed forms (and their roots), shared by the engine's
//! contact law and the scene's stable-step check, so that both read the damping the engine
//! applies.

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

/// s − ln(1 + s) for s > −1, by its series where the difference cancels.
fn excess(s: f64) -> f64 {
    if s.abs() < 1e-3 {
        s * s * (0.5 - s * (1.0 / 3.0 - s * (0.25 - s / 5.0)))
    } else {
        s - s.ln_1p()
    }
}

/// Restitution of the Hunt–Crossley law F = K δ + C δ δ̇ (never pulling) for a point mass
/// entering at speed v₀, as a function of x = C v₀ / K alone: m u du/dδ = −δ (K + C u) with
/// u = δ̇ separates, and the exit speed w solves g(−a w) = g(a v₀), g(s) = s − ln(1 + s),
/// a = C / K. The mass does not enter: the rebound of one contact is that of any number of
/// such contacts landing together.
pub fn hunt_crossley_restitution(x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    // y = a w in (0, 1): g(−y) rises from 0 to ∞ there.
    let target = excess(x);
    let gap = |y: f64| {
        if y >= 1.0 {
            f64::INFINITY
        } else {
            excess(-y) - target
        }
    };
    roots::refine_pure(gap, (0.0, 0.0), (1.0, 0.0), |g| g >= 0.0, BISECT).mid() / x
}

/// x = C v₀ / K whose Hunt–Crossley rebound ([`hunt_crossley_restitution`]) is `e`
/// (0 < e ≤ 1): the exact inverse, valid over the whole range, where Hunt and Crossley's
/// 3 (1 − e) / 2 holds only near e = 1. The damping for an impact at v₀ is C = K x / v₀.
pub fn hunt_crossley_factor(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    // With y = e x in (0, 1): h(y) = g(−y) − g(y / e) is negative near 0 (≈ y² (1 − 1/e²) / 2)
    // and falls then rises to +∞ at y = 1, one root between.
    let gap = |y: f64| {
        if y >= 1.0 {
            f64::INFINITY
        } else {
            excess(-y) - excess(y / e)
        }
    };
    roots::refine_pure(gap, (0.0, 0.0), (1.0, 0.0), |g| g >= 0.0, BISECT).mid() / e
}

/// Bisection to 5e-20 in y over (0, 1) (the gap is infinite at one end, so no secant; the ends'
/// values are not read).
const BISECT: Tolerance = Tolerance {
    method: Method::Bisection,
    x_tol: 0.0,
    f_tol: 0.0,
    max_evaluations: 64,
};

#[cfg(test)]
mod tests {
    use super::*;

    /// One classical Runge–Kutta step of h for the state (x, ẋ) under `rate`.
    fn rk4(rate: &impl Fn((f64, f64)) -> (f64, f64), s: (f64, f64), h: f64) -> (f64, f64) {
        let k1 = rate(s);
        let k2 = rate((s.0 + 0.5 * h * k1.0, s.1 + 0.5 * h * k1.1));
        let k3 = rate((s.0 + 0.5 * h * k2.0, s.1 + 0.5 * h * k2.1));
        let k4 = rate((s.0 + h * k3.0, s.1 + h * k3.1));
        (
            s.0 + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            s.1 + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    }

    /// ẍ = −x − 2ζẋ from x = 0, ẋ = 1, by RK4 at a fine step until x + 2ζẋ ≤ 0: the exit speed.
    fn integrated_rebound(zeta: f64) -> f64 {
        let rate = |(x, v): (f64, f64)| (v, -x - 2.0 * zeta * v);
        let (mut s, h) = ((0.0, 1.0), 1e-5);
        loop {
            let next = rk4(&rate, s, h);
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

    /// The Hunt–Crossley point mass (m = K = v₀ = 1, so a = x) integrated by RK4 at a fine step
    /// until it is out of the ground, the exit interpolated: the rebound.
    fn integrated_hunt_crossley(x: f64) -> f64 {
        let rate = |(d, u): (f64, f64)| (u, -(d * (1.0 + x * u)).max(0.0));
        let (mut s, h) = ((0.0, 1.0), 1e-4);
        loop {
            let next = rk4(&rate, s, h);
            if next.0 <= 0.0 {
                let t = s.0 / (s.0 - next.0);
                return -(s.1 + t * (next.1 - s.1));
            }
            s = next;
        }
    }

    #[test]
    fn hunt_crossleys_damping_for_a_rebound_gives_that_rebound_over_the_whole_range() {
        // Measured: the integration (h = 1e-4 of the contact's unit time) is within 2.2e-10 of
        // e; 1e-8 is 45 times that. The published mappings, derived for the Hertzian K δ^1.5 and
        // read here as x = C v₀ / K, miss on this linear spring: Hunt–Crossley's 3 (1 − e) / 2
        // gives 0.50, 0.58, 0.85 for 0.05, 0.3, 0.83; Flores's 8 (1 − e) / (5 e) 0.033, 0.256,
        // 0.820; Gonthier's (1 − e²) / e 0.050, 0.304, 0.799.
        for e in [0.01, 0.05, 0.3, 0.5, 0.83, 0.99, 0.999] {
            let x = hunt_crossley_factor(e);
            let integrated = integrated_hunt_crossley(x);
            assert!(
                (integrated - e).abs() < 1e-8,
                "e = {e}: x = {x} rebounds at {integrated}"
            );
            assert!((hunt_crossley_restitution(x) - e).abs() < 1e-12, "e = {e}");
        }
        assert_eq!(hunt_crossley_factor(1.0), 0.0);
        let misses = |x: f64, e: f64| (integrated_hunt_crossley(x) - e).abs();
        assert!(misses(1.5 * 0.95, 0.05) > 0.4);
        assert!(misses(1.6 * 0.95 / 0.05, 0.05) > 0.015);
        assert!(misses((1.0 - 0.83 * 0.83) / 0.83, 0.83) > 0.03);
    }
}
