//! Drops and the contact's calibration from them: a drop is the engine's rover released just
//! above the scene's ground at `environment.start_x` with a given impact velocity and attitude,
//! stepped to its first liftoff; a calibration finds the scene fields (K, the damping or e, μ,
//! any numeric field) whose drops reproduce measured rebounds, by Levenberg–Marquardt least
//! squares on the rebound velocities, with the residuals and each field's standard error from
//! the Jacobian at the optimum, σ² (JᵀJ)⁻¹.

use crate::engine::Engine;
use crate::scene::{Override, Scene, SceneError, direction_from_up_deg};
use crate::{Error, SimError};
use glam::DVec2 as Vector;

/// One drop: the impact velocity and attitude, and (measured, or from the engine) the rebound.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Drop {
    /// m/s, the centre of mass's speed at the first contact.
    pub speed_mps: f64,
    /// degrees, its direction from straight down, > 0 moving towards +x.
    pub impact_angle_deg: f64,
    /// degrees, the body's rotation from its upright stance attitude (`environment.start_angle_deg`).
    pub attitude_deg: f64,
    /// m/s, the centre of mass's speed at the first liftoff after it.
    pub rebound_speed_mps: f64,
    /// degrees, its direction from straight up, > 0 moving towards +x.
    pub rebound_angle_deg: f64,
}

impl Drop {
    /// m/s, the rebound as a velocity (x, y).
    fn rebound(&self) -> Vector {
        self.rebound_speed_mps * direction_from_up_deg(self.rebound_angle_deg)
    }

    /// The whole-body coefficient of restitution: rebound speed over impact speed.
    pub fn ratio(&self) -> f64 {
        self.rebound_speed_mps / self.speed_mps
    }
}

/// m, the gap between the lowest part and the ground when a drop starts.
const DROP_GAP: f64 = 1e-4;

/// The engine's rebound of `scene`'s rover dropped at `speed_mps` (m/s), `impact_angle_deg`
/// from straight down and `attitude_deg` from its upright attitude onto the ground at
/// `environment.start_x`, released at rest in spin with its lowest part 0.1 mm above the
/// ground (the fall over that gap is taken out of the release speed). The rebound is the
/// velocity at the first step after the first contact at which no part touches.
pub fn simulate_drop(
    scene: &Scene,
    speed_mps: f64,
    impact_angle_deg: f64,
    attitude_deg: f64,
) -> Result<Drop, Error> {
    let scene = drop_scene(scene, speed_mps, impact_angle_deg, attitude_deg)?;
    let mut engine = Engine::new(&scene)?;
    let touching = |e: &Engine| e.tip_forces().iter().any(|f| f.normal > 0.0);
    let mut touched = false;
    // The drop's budget: ten times the fall through the gap and a slow contact.
    let limit = 2_000_000;
    for _ in 0..limit {
        engine.step()?;
        let now = touching(&engine);
        if now {
            touched = true;
        } else if touched {
            let v = engine.state().velocity;
            let n = up(&scene);
            let t = Vector::new(n.y, -n.x);
            let (vn, vt) = (v.dot(n), v.dot(t));
            return Ok(Drop {
                speed_mps,
                impact_angle_deg,
                attitude_deg,
                rebound_speed_mps: v.length(),
                rebound_angle_deg: vt.atan2(vn).to_degrees(),
            });
        }
    }
    Err(SimError::Limit {
        time_s: engine.time(),
        reason: format!("the drop did not rebound within {limit} steps"),
    }
    .into())
}

/// The ground's outward normal at `environment.start_x`.
fn up(scene: &Scene) -> Vector {
    scene.ground().surface_at(scene.environment.start_x).1
}

/// `scene` as a start in flight for a drop: flywheel at rest, the attitude, the velocity at
/// the release that reaches the given one at the first contact.
fn drop_scene(
    scene: &Scene,
    speed: f64,
    impact_angle_deg: f64,
    attitude_deg: f64,
) -> Result<Scene, Error> {
    let check = |field: &str, v: f64, ok: bool, range: &str| {
        if ok {
            Ok(())
        } else {
            Err(invalid(field, crate::common::short(v), range))
        }
    };
    check("speed_mps", speed, speed.is_finite() && speed > 0.0, "> 0")?;
    let a = impact_angle_deg;
    check(
        "impact_angle_deg",
        a,
        a.is_finite() && a.abs() < 90.0,
        "−90 < angle < 90",
    )?;
    check(
        "attitude_deg",
        attitude_deg,
        attitude_deg.is_finite(),
        "finite",
    )?;
    let set = |path: &str, value: String| Override::new(path, &value);
    let probe = scene.with_overrides(
        &[
            set("maneuver.flywheel_rpm", "0.0".into())?,
            set("maneuver.spin_up", "None".into())?,
            set("maneuver.program", "None".into())?,
            set("environment.start_height", "Some(1e6)".into())?,
            set("environment.start_angle_deg", format!("{attitude_deg:?}"))?,
            set("environment.start_rate_radps", "0.0".into())?,
        ],
        "drop",
    )?;
    // The lowest part below the centre of mass at this attitude (tips and the disk).
    let p = probe.params();
    let n = up(&probe);
    let turn = Vector::from_angle(probe.flight_start().map_or(0.0, |f| f.angle));
    let l = p.spike_length;
    let mut depth = probe.hopper.body_radius.unwrap_or(0.0);
    for s in probe.spike_directions() {
        let tip = turn.rotate(Vector::new(l * s.sin(), -l * s.cos()));
        depth = depth.max(-tip.dot(n));
    }
    // Down the normal at the impact, the fall through the gap taken out.
    let g = p.gravity;
    let t = Vector::new(n.y, -n.x);
    let d = direction_from_up_deg(impact_angle_deg);
    let (vn, vt) = (speed * d.y, speed * d.x);
    let along = -g * Vector::new(0.0, 1.0).dot(n);
    let vn0 = (vn * vn + 2.0 * along * DROP_GAP).max(0.0).sqrt();
    let v0 = -vn0 * n + vt * t;
    // The height is measured from the ground under start_x along y: on a slope, the normal
    // gap is the height times cos β.
    let height = (depth + DROP_GAP) / n.y.max(1e-9);
    Ok(probe.with_overrides(
        &[
            set("environment.start_height", format!("Some({height:?})"))?,
            set(
                "environment.start_velocity",
                format!("({:?}, {:?})", v0.x, v0.y),
            )?,
        ],
        "drop",
    )?)
}

/// A drop's or a calibration's input out of its range.
fn invalid(field: &str, value: String, allowed: &str) -> SceneError {
    SceneError::Invalid {
        origin: "calibration".into(),
        fields: vec![field.into()],
        value,
        allowed: allowed.into(),
    }
}

/// A scene field to fit: its path (a numeric field, `--set`'s syntax), its first guess and
/// its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct FitParameter {
    /// The field, e.g. `environment.contact.restitution`.
    pub path: String,
    /// The first guess.
    pub start: f64,
    /// The least value allowed.
    pub lower: f64,
    /// The largest value allowed.
    pub upper: f64,
}

impl FitParameter {
    /// `path` from `start`, within the field's physical range: restitution in (0, 1], any
    /// other field ≥ 0 (friction, stiffness, damping).
    pub fn new(path: &str, start: f64) -> FitParameter {
        let upper = if path.ends_with("restitution") {
            1.0
        } else {
            f64::INFINITY
        };
        let lower = if path.ends_with("restitution") {
            1e-6
        } else {
            0.0
        };
        FitParameter {
            path: path.into(),
            start,
            lower,
            upper,
        }
    }

    /// The value as the field takes it (`Some(e)` for the optional restitution).
    fn text(&self, v: f64) -> String {
        if self.path.ends_with("restitution") {
            format!("Some({v:?})")
        } else {
            format!("{v:?}")
        }
    }
}

/// What a calibration found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Calibration {
    /// Each fitted field.
    pub parameters: Vec<Fitted>,
    /// The drops the fit reproduces, in the order given, with the engine's rebounds.
    pub fitted: Vec<Drop>,
    /// m/s, the residuals (fit − measured) of the rebound velocity along x and y, per drop.
    pub residuals: Vec<(f64, f64)>,
    /// m/s, σ = √(RSS / (n − p)), n residuals and p fields.
    pub sigma: f64,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
    /// Whether the cost stopped falling (relative change below 1e-10) within the limit.
    pub converged: bool,
}

/// One fitted field.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Fitted {
    /// The field.
    pub path: String,
    /// Its value at the optimum.
    pub value: f64,
    /// Its standard error, √(σ² (JᵀJ)⁻¹)ᵢᵢ (∞ where the drops do not determine it).
    pub standard_error: f64,
    /// Whether it ended on one of its bounds (the standard error then says little).
    pub at_bound: bool,
}

/// Levenberg–Marquardt's iteration limit.
const MAX_ITERATIONS: usize = 60;

/// The `fit` fields of `scene` whose drops best reproduce the `measured` ones, in least squares
/// on the rebound velocities (x, y). Needs more residuals (2 per drop) than fields.
pub fn calibrate(
    scene: &Scene,
    measured: &[Drop],
    fit: &[FitParameter],
) -> Result<Calibration, Error> {
    let (n, p) = (2 * measured.len(), fit.len());
    if p == 0 || n <= p {
        return Err(invalid(
            "drops",
            format!("{} drops for {p} fields", measured.len()),
            "at least one field, and more than half as many drops as fields",
        )
        .into());
    }
    for f in fit {
        if !(f.start >= f.lower && f.start <= f.upper) {
            let range = format!("{} to {}", f.lower, f.upper);
            return Err(invalid(&f.path, crate::common::short(f.start), &range).into());
        }
    }
    let residuals = |x: &[f64]| -> Result<(Vec<f64>, Vec<Drop>), Error> {
        let sets = fit
            .iter()
            .zip(x)
            .map(|(f, v)| Override::new(&f.path, &f.text(*v)))
            .collect::<Result<Vec<_>, _>>()?;
        let s = scene.with_overrides(&sets, "calibration")?;
        let mut r = Vec::with_capacity(n);
        let mut drops = Vec::with_capacity(measured.len());
        for m in measured {
            let d = simulate_drop(&s, m.speed_mps, m.impact_angle_deg, m.attitude_deg)?;
            let gap = d.rebound() - m.rebound();
            r.extend([gap.x, gap.y]);
            drops.push(d);
        }
        Ok((r, drops))
    };
    let cost = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let mut x: Vec<f64> = fit.iter().map(|f| f.start).collect();
    let (mut r, mut drops) = residuals(&x)?;
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    let mut jacobian = jacobian_at(&residuals, fit, &x, &r)?;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let (jtj, jtr) = normal_equations(&jacobian, &r, p);
        let c0 = cost(&r);
        let mut improved = false;
        for _ in 0..12 {
            let mut a = jtj.clone();
            for i in 0..p {
                a[i * p + i] += lambda * jtj[i * p + i].max(1e-300);
            }
            let Some(step) = solve(&a, &jtr, p) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = (0..p)
                .map(|i| (x[i] - step[i]).clamp(fit[i].lower, fit[i].upper))
                .collect();
            let (rt, dt) = residuals(&trial)?;
            let ct = cost(&rt);
            if ct < c0 {
                let change = (c0 - ct) / c0.max(f64::MIN_POSITIVE);
                x = trial;
                r = rt;
                drops = dt;
                lambda = (lambda * 0.3).max(1e-12);
                improved = true;
                converged = change < 1e-10;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            converged = true;
        }
        if converged {
            break;
        }
        jacobian = jacobian_at(&residuals, fit, &x, &r)?;
    }
    jacobian = jacobian_at(&residuals, fit, &x, &r)?;
    let (jtj, _) = normal_equations(&jacobian, &r, p);
    let variance = cost(&r) / (n - p) as f64;
    let inverse = invert(&jtj, p);
    let parameters = fit
        .iter()
        .enumerate()
        .map(|(i, f)| Fitted {
            path: f.path.clone(),
            value: x[i],
            standard_error: inverse.as_ref().map_or(f64::INFINITY, |inv| {
                (variance * inv[i * p + i]).max(0.0).sqrt()
            }),
            at_bound: x[i] <= f.lower || x[i] >= f.upper,
        })
        .collect();
    Ok(Calibration {
        parameters,
        fitted: drops,
        residuals: r.chunks(2).map(|c| (c[0], c[1])).collect(),
        sigma: variance.sqrt(),
        iterations,
        converged,
    })
}

/// The Jacobian (n × p, row-major) of the residuals at `x` by central differences, each
/// field stepped by 1e-3 of its value (1e-3 × its upper bound or 1 at zero), kept in bounds.
fn jacobian_at(
    residuals: &impl Fn(&[f64]) -> Result<(Vec<f64>, Vec<Drop>), Error>,
    fit: &[FitParameter],
    x: &[f64],
    r: &[f64],
) -> Result<Vec<f64>, Error> {
    let (n, p) = (r.len(), x.len());
    let mut j = vec![0.0; n * p];
    for i in 0..p {
        let scale = if x[i] != 0.0 {
            x[i].abs()
        } else {
            fit[i].upper.min(1.0)
        };
        let h = 1e-3 * scale;
        let (lo, hi) = ((x[i] - h).max(fit[i].lower), (x[i] + h).min(fit[i].upper));
        let at = |v: f64| {
            let mut y = x.to_vec();
            y[i] = v;
            residuals(&y).map(|(r, _)| r)
        };
        let (rl, rh) = (at(lo)?, at(hi)?);
        for k in 0..n {
            j[k * p + i] = (rh[k] - rl[k]) / (hi - lo);
        }
    }
    Ok(j)
}

/// JᵀJ (p × p) and Jᵀr.
fn normal_equations(j: &[f64], r: &[f64], p: usize) -> (Vec<f64>, Vec<f64>) {
    let n = r.len();
    let mut jtj = vec![0.0; p * p];
    let mut jtr = vec![0.0; p];
    for k in 0..n {
        for a in 0..p {
            jtr[a] += j[k * p + a] * r[k];
            for b in 0..p {
                jtj[a * p + b] += j[k * p + a] * j[k * p + b];
            }
        }
    }
    (jtj, jtr)
}

/// The inverse of the p × p matrix `a` by Gauss–Jordan with partial pivoting (p is the
/// handful of fitted fields); None if singular.
fn invert(a: &[f64], p: usize) -> Option<Vec<f64>> {
    let mut m = a.to_vec();
    let mut inv = vec![0.0; p * p];
    for i in 0..p {
        inv[i * p + i] = 1.0;
    }
    let largest = a.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    for c in 0..p {
        let pivot = (c..p).max_by(|&x, &y| m[x * p + c].abs().total_cmp(&m[y * p + c].abs()))?;
        if m[pivot * p + c].abs() <= 1e-14 * largest {
            return None;
        }
        for k in 0..p {
            m.swap(c * p + k, pivot * p + k);
            inv.swap(c * p + k, pivot * p + k);
        }
        let d = m[c * p + c];
        for k in 0..p {
            m[c * p + k] /= d;
            inv[c * p + k] /= d;
        }
        for row in 0..p {
            if row != c {
                let f = m[row * p + c];
                for k in 0..p {
                    m[row * p + k] -= f * m[c * p + k];
                    inv[row * p + k] -= f * inv[c * p + k];
                }
            }
        }
    }
    Some(inv)
}

/// The solution of a x = b (p × p).
fn solve(a: &[f64], b: &[f64], p: usize) -> Option<Vec<f64>> {
    let inv = invert(a, p)?;
    Some(
        (0..p)
            .map(|i| (0..p).map(|k| inv[i * p + k] * b[k]).sum())
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_of_a_matrix_times_it_is_the_identity() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let inv = invert(&a, 3).unwrap();
        for i in 0..3 {
            for k in 0..3 {
                let v: f64 = (0..3).map(|m| a[i * 3 + m] * inv[m * 3 + k]).sum();
                assert!((v - if i == k { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        assert!(invert(&[1.0, 2.0, 2.0, 4.0], 2).is_none());
    }
}
