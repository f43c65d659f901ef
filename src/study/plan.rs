//! Inverse planning: the flywheel speed for a hop of a given distance (Eq 30, or root
//! finding on a simulated model).

use crate::common::roots::{self, Method, Tolerance};
use crate::common::short;
use crate::scene::{Brake, MAX_FLYWHEEL_RPM, Scene, SceneError, radps_to_rpm};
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
/// estimate and refined by the Illinois method ([`roots`]) to 1e-6 relative in distance; an error if no
/// speed up to [`MAX_FLYWHEEL_RPM`] (1e6 rpm) (or down to 1e-6 of the estimate) brackets it.
///
/// ```
/// use hopsim::prelude::*;
/// use hopsim::study::plan;
/// use std::path::Path;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let scene = Scene::load(Path::new("scenes/hedgehog_phobos_impulsive.ron"), &[])?;
/// let aim = plan(&scene, 50.0, Model::Reduced)?;
/// // The stride model at that speed hops the 50 m.
/// assert!((aim.summary.range_flat_m - 50.0).abs() < 1e-4);
/// # Ok(())
/// # }
/// ```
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
    if !estimate.is_finite() || estimate > MAX_FLYWHEEL_RPM {
        // ω_f ∝ √d (Eq 30): the farthest hop within the rpm limit, scaled from 1 m.
        let per_metre = radps_to_rpm(analytic::required_flywheel_speed(&p, 1.0));
        let farthest = (MAX_FLYWHEEL_RPM / per_metre).powi(2);
        return Err(SceneError::Invalid {
            origin: "plan".into(),
            fields: vec!["--distance".into()],
            value: format!("{distance:?} m"),
            allowed: format!(
                "> 0 m and ≤ {farthest:.6e} m, the Eq 30 hop at maneuver.flywheel_rpm = \
                 {MAX_FLYWHEEL_RPM:e} (its upper limit)"
            ),
        }
        .into());
    }
    let at = |rpm: f64| {
        let mut file = scene.file().clone();
        file.maneuver.flywheel_rpm = rpm;
        scene.revise(file, &format!("plan at {} rpm", short(rpm)))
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
                     ({} N·m) launches at another angle, so its hop differs from {} m",
                    short(torque),
                    short(distance)
                ));
            }
            Ok(Plan {
                flywheel_rpm: estimate,
                summary: analytic::summarize(&at(estimate)?)?,
                notes,
            })
        }
        Model::Reduced | Model::Engine => {
            let mut evaluations = 0;
            let mut eval = |rpm: f64| -> Result<(f64, Summary), Error> {
                evaluations += 1;
                let summary = super::summary(&at(rpm)?, model)?;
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
/// Illinois method ([`roots::refine`]) until |f| ≤ `ftol`. Returns the root and its summary.
fn find_root(
    f: &mut dyn FnMut(f64) -> Result<(f64, Summary), Error>,
    x0: f64,
    ftol: f64,
    model: Model,
) -> Result<(f64, Summary), Error> {
    let mut seen: Vec<(f64, Summary)> = Vec::new();
    let root = {
        let mut miss = |x: f64| -> Result<f64, Error> {
            let (m, s) = f(x)?;
            seen.push((x, s));
            Ok(m)
        };
        bracket_and_refine(&mut miss, x0, ftol, model)?
    };
    let at = seen
        .iter()
        .rposition(|(x, _)| *x == root)
        .unwrap_or(seen.len() - 1);
    Ok(seen.swap_remove(at))
}

/// The speed at which `miss` (distance short of the goal, m) is within `ftol`.
fn bracket_and_refine(
    miss: &mut dyn FnMut(f64) -> Result<f64, Error>,
    x0: f64,
    ftol: f64,
    model: Model,
) -> Result<f64, Error> {
    let f0 = miss(x0)?;
    if f0.abs() <= ftol {
        return Ok(x0);
    }
    // The range grows with the flywheel speed: go up when short, down when long.
    let up = f0 < 0.0;
    let past = |m: f64| (m < 0.0) != up || m.abs() <= ftol;
    let mut step = 1.25;
    let next = |x: f64| {
        let y = if up { x * step } else { x / step };
        step *= step;
        y
    };
    let within = |x: f64| (x0 * 1.0e-6..=MAX_FLYWHEEL_RPM).contains(&x);
    let bracket = roots::expand(
        |x| if within(x) { miss(x) } else { Ok(f64::NAN) },
        (x0, f0),
        next,
        |m| m.is_nan() || past(m),
        MAX_EVALUATIONS / 2,
    )?;
    let Some((a, b)) = bracket.filter(|(_, b)| !b.1.is_nan()) else {
        return Err(SimError::NotApplicable(format!(
            "{model} model: no flywheel speed up to {MAX_FLYWHEEL_RPM:e} rpm or down to 1e-6 of {x0:.3} rpm \
             brackets the distance (searched {})",
            if up { "upwards" } else { "downwards" },
        ))
        .into());
    };
    if b.1.abs() <= ftol {
        return Ok(b.0);
    }
    let tol = Tolerance {
        method: Method::Illinois,
        x_tol: 1.0e-14 * a.0.abs().max(b.0.abs()),
        f_tol: ftol,
        max_evaluations: MAX_EVALUATIONS,
    };
    let r = roots::refine(miss, a, b, past, tol)?;
    if !r.converged && (r.after - r.before).abs() > tol.x_tol {
        return Err(SimError::NotApplicable(format!(
            "{model} model: the flywheel speed for the distance did not converge in \
             {MAX_EVALUATIONS} steps (bracket {:.6} to {:.6} rpm)",
            r.before, r.after
        ))
        .into());
    }
    Ok(r.last.0)
}

/// A hop distance must be finite and positive.
pub(crate) fn check_distance(distance: f64, field: &str) -> Result<(), Error> {
    if distance.is_finite() && distance > 0.0 {
        Ok(())
    } else {
        Err(SceneError::Invalid {
            origin: "plan".into(),
            fields: vec![field.into()],
            value: format!("{distance:?}"),
            allowed: "a finite distance > 0 m".into(),
        }
        .into())
    }
}
