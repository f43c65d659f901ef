//! One bracketed root finder for every model: the brake's event times, the plan's flywheel
//! speed, τ*, the stance pose, the restitution's damping ratio and the terrain outline all
//! locate where a function of one variable crosses a threshold.
//!
//! Hand-written because the crates on offer (`roots` 0.0.x) take an infallible `Fn(f64) ->
//! f64`: here an evaluation may be a whole simulation that fails with an error the caller must
//! see, and the caller decides which side of the crossing counts ("past") by a predicate, so a
//! one-sided event (a force falling to zero, not rising) and a yes/no question (did the
//! flywheel stop first?) are refined alike.

use std::convert::Infallible;

/// How the bracket shrinks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The midpoint each time: one bit per evaluation, for a function known only by its side
    /// (a predicate) or with kinks.
    Bisection,
    /// Illinois regula falsi: the secant through the ends, halving the value kept at an end
    /// that stays twice in a row; the midpoint where rounding puts the secant on an end.
    /// Superlinear on a smooth function.
    Illinois,
}

/// When to stop refining.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// How the bracket shrinks.
    pub method: Method,
    /// Stop when the bracket is at most this wide (same unit as x).
    pub x_tol: f64,
    /// Stop when |f| at the newest point is at most this (0: never).
    pub f_tol: f64,
    /// Stop after this many evaluations.
    pub max_evaluations: usize,
}

impl Tolerance {
    /// Bisection for exactly `n` evaluations (fewer only if the bracket closes first).
    pub fn bisection(n: usize) -> Tolerance {
        Tolerance {
            method: Method::Bisection,
            x_tol: 0.0,
            f_tol: 0.0,
            max_evaluations: n,
        }
    }
}

/// The final bracket: `before` is on the starting side of the crossing, `after` past it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// Where `past` was false (or the starting end).
    pub before: f64,
    /// Where `past` was true (or the far end).
    pub after: f64,
    /// The last point evaluated and its value.
    pub last: (f64, f64),
    /// Whether the last value met `f_tol`.
    pub converged: bool,
}

impl Bracket {
    /// The middle of the final bracket.
    pub fn mid(&self) -> f64 {
        0.5 * (self.before + self.after)
    }
}

/// Refines the bracket (a, f(a)) – (b, f(b)) of a crossing of `f`, where `past(f(a))` is false
/// and `past(f(b))` is true; a may be above b. With [`Method::Bisection`] the values fa and fb
/// are not used (pass anything).
pub fn refine<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (a, fa): (f64, f64),
    (b, fb): (f64, f64),
    past: impl Fn(f64) -> bool,
    tol: Tolerance,
) -> Result<Bracket, E> {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let mut last = (b, fb);
    // Which end moved last: 1 the far end (b), -1 the near end (a).
    let mut side = 0;
    for _ in 0..tol.max_evaluations {
        if (b - a).abs() <= tol.x_tol {
            break;
        }
        let mid = 0.5 * (a + b);
        let c = match tol.method {
            Method::Bisection => mid,
            Method::Illinois => {
                let c = (a * fb - b * fa) / (fb - fa);
                if c > a.min(b) && c < a.max(b) { c } else { mid }
            }
        };
        let fc = f(c)?;
        last = (c, fc);
        if past(fc) {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
        if tol.f_tol > 0.0 && fc.abs() <= tol.f_tol {
            return Ok(Bracket {
                before: a,
                after: b,
                last,
                converged: true,
            });
        }
    }
    Ok(Bracket {
        before: a,
        after: b,
        last,
        converged: false,
    })
}

/// [`refine`] for a function that cannot fail.
pub fn refine_pure(
    mut f: impl FnMut(f64) -> f64,
    a: (f64, f64),
    b: (f64, f64),
    past: impl Fn(f64) -> bool,
    tol: Tolerance,
) -> Bracket {
    match refine(|x| Ok::<_, Infallible>(f(x)), a, b, past, tol) {
        Ok(bracket) => bracket,
        Err(never) => match never {},
    }
}

/// Two points (x, f(x)) on either side of a crossing: before it, past it.
pub type Ends = ((f64, f64), (f64, f64));

/// Steps `x` by `next` from `start` until `past(f(x))`, at most `max_steps` times: the bracket
/// for [`refine`], or None when no step got past.
pub fn expand<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    start: (f64, f64),
    mut next: impl FnMut(f64) -> f64,
    past: impl Fn(f64) -> bool,
    max_steps: usize,
) -> Result<Option<Ends>, E> {
    let mut before = start;
    for _ in 0..max_steps {
        let x = next(before.0);
        let fx = f(x)?;
        if past(fx) {
            return Ok(Some((before, (x, fx))));
        }
        before = (x, fx);
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(f: impl Fn(f64) -> f64) -> impl FnMut(f64) -> Result<f64, Infallible> {
        move |x| Ok(f(x))
    }

    const TIGHT: Tolerance = Tolerance {
        method: Method::Illinois,
        x_tol: 0.0,
        f_tol: 0.0,
        max_evaluations: 200,
    };

    #[test]
    fn illinois_finds_the_cube_root_of_two_fast() {
        let mut n = 0;
        let f = |x: f64| {
            n += 1;
            Ok::<_, Infallible>(x * x * x - 2.0)
        };
        let tol = Tolerance {
            f_tol: 1e-15,
            ..TIGHT
        };
        let r = refine(f, (0.0, -2.0), (2.0, 6.0), |v| v >= 0.0, tol).unwrap();
        assert!(r.converged);
        assert!((r.last.0 - 2f64.cbrt()).abs() < 4e-16, "{r:?}");
        // Bisection would need ~50 evaluations for this; Illinois is superlinear.
        assert!(n < 20, "{n} evaluations");
    }

    #[test]
    fn bisection_brackets_a_predicate_from_either_side() {
        // The step at x = 0.3 is known only by its side; the bracket may run downwards.
        let side = |x: f64| if x >= 0.3 { 1.0 } else { -1.0 };
        let tol = Tolerance {
            method: Method::Bisection,
            x_tol: 1e-12,
            ..TIGHT
        };
        let up = refine(ok(side), (0.0, 0.0), (1.0, 0.0), |v| v > 0.0, tol).unwrap();
        assert!(up.before < 0.3 && up.after >= 0.3 && up.after - up.before <= 1e-12);
        let down = refine(ok(|x| -side(x)), (1.0, 0.0), (0.0, 0.0), |v| v > 0.0, tol).unwrap();
        assert!(down.before >= 0.3 && down.after < 0.3, "{down:?}");
    }

    #[test]
    fn a_one_sided_crossing_keeps_the_far_end_past_it() {
        // sin falls through 0 at π; `after` must be where it has fallen.
        let r = refine(
            ok(f64::sin),
            (3.0, 3f64.sin()),
            (3.5, 3.5f64.sin()),
            |v| v <= 0.0,
            TIGHT,
        )
        .unwrap();
        assert!(r.after.sin() <= 0.0 && r.before.sin() > 0.0);
        assert!((r.after - std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn errors_of_an_evaluation_reach_the_caller() {
        let f = |x: f64| if x > 0.5 { Err("failed") } else { Ok(x - 0.7) };
        assert_eq!(
            refine(f, (0.0, -0.7), (1.0, 0.3), |v| v >= 0.0, TIGHT),
            Err("failed")
        );
    }

    #[test]
    fn expand_steps_out_until_past() {
        let f = ok(|x: f64| x - 10.0);
        let b = expand(f, (1.0, -9.0), |x| 2.0 * x, |v| v >= 0.0, 10).unwrap();
        assert_eq!(b, Some(((8.0, -2.0), (16.0, 6.0))));
        let f = ok(|x: f64| x - 1e9);
        assert_eq!(
            expand(f, (1.0, 0.0), |x| 2.0 * x, |v| v >= 0.0, 5).unwrap(),
            None
        );
    }
}
