//! Inverse planning: the flywheel speed for a hop of a given distance (Eq 30, or root
//! finding on a simulated model).

use super::sweep::check_distance;
use crate::scene::{Brake, Scene, radps_to_rpm};
use crate::{Error, Model, SimError, Summary, analytic};

/// The flywheel speed that gives a hop of the asked distance.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// rpm, relative to the body when the brake engages.
    pub flywheel_rpm: f64,
    /// The hop at that speed, by the same model.
    pub summary: Summary,
    /// How the speed was found and which assumptions it rests on.
    pub notes: Vec<String>,
}

/// Relative tolerance on the distance of a numerical plan.
const DISTANCE_RTOL: f64 = 1.0e-6;
/// Model evaluations allowed to bracket and then to refine the root.
const MAX_EVALUATIONS: usize = 80;

/// The flywheel speed (rpm) for which `model` hops `distance` metres back to launch height
/// (`range_flat_m`, Eq 20).
///
/// `Analytic`: Eq 30, ω_f = √(d g / (η² l² sin 2(α + β))) with η = I_f / I_p (Eq 13
/// corrected), valid for 0 < α + β < 90°; it assumes the impulsive hop (angle α + β, Eq 29).
/// `Reduced` and `Engine`: the root of `range_flat_m(ω_f) − d`, bracketed from the Eq 30
/// estimate and refined by the Illinois method to 1e-6 relative in distance; an error if no
/// speed up to 1e7 rpm (or down to 1e-6 of the estimate) brackets it.
pub fn plan(scene: &Scene, distance: f64, model: Model) -> Result<Plan, Error> {
    check_distance(distance, "--distance")?;
    let p = scene.params();
    let stance = p.initial_stance_angle();
    if !(stance > 0.0 && stance < std::f64::consts::FRAC_PI_2) {
        return Err(SimError::NotApplicable(format!(
            "Eq 30 needs 0° < α + β < 90° (hopper.spike_angle_deg + environment.slope_deg = {:.3}°)",
            stance.to_degrees()
        ))
        .into());
    }
    let estimate = radps_to_rpm(analytic::required_flywheel_speed(&p, distance));
    let at = |rpm: f64| {
        let mut s = scene.clone();
        s.maneuver.flywheel_rpm = rpm;
        s
    };
    match model {
        Model::Analytic => {
            let mut notes = vec![format!(
                "Eq 30 with η = I_f / I_p = {:.6}",
                analytic::energy_efficiency(&p)
            )];
            if let Brake::Constant { torque } = scene.maneuver.brake {
                notes.push(format!(
                    "Eq 30 assumes the impulsive hop angle α + β; the scene's constant brake \
                     ({torque} N·m) launches at another angle, so its hop differs from {distance} m"
                ));
            }
            Ok(Plan {
                flywheel_rpm: estimate,
                summary: analytic::summarize(&at(estimate)),
                notes,
            })
        }
        Model::Reduced | Model::Engine => {
            let mut evaluations = 0;
            let mut eval = |rpm: f64| -> Result<(f64, Summary), Error> {
                evaluations += 1;
                let summary = super::run(&at(rpm), model)?.summary;
                let miss = summary.range_flat_m - distance;
                if !miss.is_finite() {
                    return Err(SimError::NotApplicable(format!(
                        "{model} model: range_flat_m is {} at {rpm} rpm",
                        summary.range_flat_m
                    ))
                    .into());
                }
                Ok((miss, summary))
            };
            let (rpm, summary) = find_root(&mut eval, estimate, distance * DISTANCE_RTOL, model)?;
            let notes = vec![format!(
                "root of range_flat_m(flywheel_rpm) = {distance} m by the {model} model, to \
                 {DISTANCE_RTOL:e} relative, from the Eq 30 estimate {estimate:.3} rpm"
            )];
            Ok(Plan {
                flywheel_rpm: rpm,
                summary,
                notes,
            })
        }
    }
}

/// Brackets a sign change of `f` by growing steps away from `x0`, then refines it with the
/// Illinois variant of regula falsi until |f| ≤ `ftol`. Returns the root and its summary.
fn find_root(
    f: &mut dyn FnMut(f64) -> Result<(f64, Summary), Error>,
    x0: f64,
    ftol: f64,
    model: Model,
) -> Result<(f64, Summary), Error> {
    let (f0, s0) = f(x0)?;
    if f0.abs() <= ftol {
        return Ok((x0, s0));
    }
    // The range grows with the flywheel speed: go up when short, down when long.
    let up = f0 < 0.0;
    let (mut a, mut fa, mut sa) = (x0, f0, s0);
    let mut step = 1.25;
    let mut bracket = None;
    for _ in 0..MAX_EVALUATIONS / 2 {
        let b = if up { a * step } else { a / step };
        if b > 1.0e7 || b < x0 * 1.0e-6 {
            break;
        }
        let (fb, sb) = f(b)?;
        if fb.abs() <= ftol {
            return Ok((b, sb));
        }
        if (fb < 0.0) != (fa < 0.0) {
            bracket = Some(((a, fa, sa), (b, fb, sb)));
            break;
        }
        (a, fa, sa) = (b, fb, sb);
        step *= step;
    }
    let Some(((mut a, mut fa, _), (mut b, mut fb, _))) = bracket else {
        return Err(SimError::NotApplicable(format!(
            "{model} model: no flywheel speed brackets the distance (searched {} from {x0:.3} \
             rpm; the last miss was {fa:.6e} m)",
            if up { "upwards" } else { "downwards" }
        ))
        .into());
    };
    // Illinois: regula falsi, halving the value of an end that is kept twice in a row.
    for _ in 0..MAX_EVALUATIONS {
        let c = (a * fb - b * fa) / (fb - fa);
        let (fc, sc) = f(c)?;
        if fc.abs() <= ftol || (b - a).abs() <= 1.0e-14 * b.abs() {
            return Ok((c, sc));
        }
        if (fc < 0.0) != (fb < 0.0) {
            (a, fa) = (b, fb);
        } else {
            fa *= 0.5;
        }
        (b, fb) = (c, fc);
    }
    Err(SimError::NotApplicable(format!(
        "{model} model: the flywheel speed for the distance did not converge in \
         {MAX_EVALUATIONS} steps (bracket {a:.6} to {b:.6} rpm)"
    ))
    .into())
}
