//! Range checks: each rule names every field it involves, the value and the allowed range.

use super::{
    Boulders, Brake, Roughness, Scene, SceneError, SpikeLayout, Stop, params::has_stance_pair,
};
use flight::flight_start;
use program::validate_motor_and_program;
pub use step::{ContactDamping, contact_damping, contact_step_limit, stride_penetration};

mod flight;
mod program;
mod step;

/// m/s², the largest `environment.gravity` (beyond any planet's surface gravity; past it
/// the models' figures overflow or the contact step vanishes).
pub const MAX_GRAVITY: f64 = 1e3;
/// rpm, the largest `maneuver.flywheel_rpm` (its energy stays finite and the reduced model's
/// step stays above 1e-9 s).
pub const MAX_FLYWHEEL_RPM: f64 = 1e6;
/// rpm, the smallest non-zero `maneuver.flywheel_rpm`: one turn in two years hops on no body,
/// and far below it the squared speeds of Eq 19 underflow (the reduced model's steps then
/// grow without bound at 1e-200 rpm). Zero stays allowed: "no momentum" is a clear no-hop.
pub const MIN_FLYWHEEL_RPM: f64 = 1e-6;
/// The most trajectory rows a run may ask for: `simulation.output_interval` against the run's
/// span (the `Time` stop, else `simulation.max_time`) is refused past it at load. The same figure
/// as the engine's recorder limit (`engine::MAX_ROWS`, about 200 MB of rows).
pub const MAX_TRAJECTORY_ROWS: f64 = 1e6;
/// The most spikes of a `Custom` layout: every tip is checked against the ground at every
/// step, and the trajectory SVG draws each one (50,000 spikes made a 48 MB picture).
pub const MAX_SPIKES: usize = 1000;
/// The most points of a `Polyline` terrain or samples of a `Heightfield` file: the same
/// figure as a `Generated` profile's (4e6 intervals), about 64 MB of profile and index.
pub const MAX_TERRAIN_SAMPLES: usize = 4_000_001;
/// The largest heightfield file read, in bytes (MAX_TERRAIN_SAMPLES numbers of up to about
/// 60 characters each); a larger file is refused before it is read.
pub const MAX_TERRAIN_FILE_BYTES: u64 = 256 << 20;
/// The largest `simulation.initial_penetration` as a fraction of `hopper.spike_length`: deeper,
/// the preload is not a contact but the spike buried.
pub const MAX_PENETRATION_FRACTION: f64 = 0.1;

use crate::common::short as show;

struct Checker<'a> {
    origin: &'a str,
}

impl Checker<'_> {
    fn fail(&self, fields: &[&str], value: String, allowed: &str) -> SceneError {
        SceneError::Invalid {
            origin: self.origin.to_string(),
            fields: fields.iter().map(|f| f.to_string()).collect(),
            value,
            allowed: allowed.to_string(),
        }
    }

    fn finite(&self, field: &str, v: f64) -> Result<(), SceneError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.fail(&[field], show(v), "a finite number"))
        }
    }

    /// `v` finite and `low < v` (or `low <= v` when `closed`), and `v < high` when given.
    fn range(
        &self,
        field: &str,
        v: f64,
        low: f64,
        closed: bool,
        high: Option<f64>,
    ) -> Result<(), SceneError> {
        self.finite(field, v)?;
        let above = if closed { v >= low } else { v > low };
        let below = high.is_none_or(|h| v < h);
        if above && below {
            return Ok(());
        }
        let lo = if closed {
            format!("≥ {}", show(low))
        } else {
            format!("> {}", show(low))
        };
        let allowed = match high {
            Some(h) => format!("{lo} and < {}", show(h)),
            None => lo,
        };
        Err(self.fail(&[field], show(v), &allowed))
    }

    fn positive(&self, field: &str, v: f64) -> Result<(), SceneError> {
        self.range(field, v, 0.0, false, None)
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<(), SceneError> {
        self.range(field, v, 0.0, true, None)
    }
}

/// The least stance angle α (rad) from the surface normal for a constant brake τ̄ (N·m), when
/// the scene's α is below it; `None` when α is enough.
///
/// Under the brake the body turns about the stance tip with |θ̈| = a = τ̄ / I_b (Eqs 17–18;
/// gravity's torque, left out, only slows it), from rest, so at φ = θ − β the rate is
/// θ̇² = 2 a (α − φ). Eq 19 then reads R_N / m = g cos β + l a sin φ − 2 l a (α − φ) cos φ,
/// which over 0 ≤ φ ≤ α is smallest at the surface normal φ = 0, where it is g cos β − 2 l a α:
/// the tip leaves the ground before the normal only if α ≥ α* = g cos β I_b / (2 l τ̄), at any
/// angle (no small-angle step). Below it the body vaults over its tip on the ground and the
/// velocity at any later liftoff points into the ground. I_b = I_p − I_f, the platform about
/// the tip, turns fastest (the coupled and engine models), and gravity's torque makes the true
/// bound larger, so this one refuses only what no model can launch. It applies while the brake acts: if it stops the flywheel (Eq 14) before
/// the body has turned by α, the coast is Eq 19's case, which the models check.
fn least_spike_angle(p: &crate::common::Params, torque: f64) -> Option<f64> {
    let i_b = p.inertia_about_tip() - p.flywheel_inertia;
    let least = p.gravity * p.slope.cos() * i_b / (2.0 * p.spike_length * torque);
    let brake_s = p.flywheel_inertia * p.flywheel_speed / torque;
    let turned_by_brake_end = 0.5 * torque / i_b * brake_s * brake_s;
    (p.spike_angle < least && turned_by_brake_end > p.spike_angle).then_some(least)
}

pub(super) fn validate(scene: &Scene, origin: &str) -> Result<(), SceneError> {
    let ch = Checker { origin };
    let h = &scene.hopper;
    ch.positive("hopper.mass", h.mass)?;
    ch.positive("hopper.inertia", h.inertia)?;
    ch.positive("hopper.flywheel_inertia", h.flywheel_inertia)?;
    if h.flywheel_inertia >= h.inertia {
        return Err(ch.fail(
            &["hopper.flywheel_inertia", "hopper.inertia"],
            format!("{} ≥ {}", show(h.flywheel_inertia), show(h.inertia)),
            "flywheel_inertia < inertia (the inertia is the total, flywheel included)",
        ));
    }
    ch.positive("hopper.spike_length", h.spike_length)?;
    ch.range(
        "hopper.spike_angle_deg",
        h.spike_angle_deg,
        0.0,
        false,
        Some(90.0),
    )?;
    if let SpikeLayout::Custom(angles) = &h.spikes {
        if angles.len() > MAX_SPIKES {
            return Err(ch.fail(
                &["hopper.spikes"],
                format!("{} spikes", angles.len()),
                &format!(
                    "≤ {MAX_SPIKES} spikes: each tip is checked against the ground at every \
                     step and drawn in the trajectory SVG"
                ),
            ));
        }
        for a in angles {
            ch.finite("hopper.spikes", *a)?;
        }
        if !has_stance_pair(h) {
            return Err(ch.fail(
                &["hopper.spikes", "hopper.spike_angle_deg"],
                format!("{angles:?}"),
                "a list that holds the stance pair ±spike_angle_deg",
            ));
        }
    }

    if let Some(r) = h.body_radius {
        ch.range("hopper.body_radius", r, 0.0, false, Some(h.spike_length))?;
    }
    if let Some(s) = &h.spike_suspension {
        ch.positive("hopper.spike_suspension.stiffness", s.stiffness)?;
        ch.non_negative("hopper.spike_suspension.damping", s.damping)?;
        ch.range(
            "hopper.spike_suspension.stroke",
            s.stroke,
            0.0,
            false,
            Some(h.spike_length),
        )?;
        ch.non_negative("hopper.spike_suspension.preload", s.preload)?;
    }

    let e = &scene.environment;
    ch.range(
        "environment.gravity",
        e.gravity,
        0.0,
        false,
        Some(MAX_GRAVITY),
    )?;
    ch.range(
        "environment.slope_deg",
        e.slope_deg,
        -90.0,
        false,
        Some(90.0),
    )?;
    let stance = h.spike_angle_deg + e.slope_deg;
    if !(stance > 0.0 && stance < 90.0) {
        return Err(ch.fail(
            &["hopper.spike_angle_deg", "environment.slope_deg"],
            format!("θ(0) = α + β = {}°", show(stance)),
            "0° < α + β < 90°",
        ));
    }
    let c = &e.contact;
    ch.positive("environment.contact.stiffness", c.stiffness)?;
    ch.non_negative("environment.contact.damping", c.damping)?;
    ch.non_negative("environment.contact.friction", c.friction)?;
    if let Some(r) = c.restitution {
        ch.finite("environment.contact.restitution", r)?;
        if !(r > 0.0 && r <= 1.0) {
            return Err(ch.fail(&["environment.contact.restitution"], show(r), "0 < e ≤ 1"));
        }
    }
    ch.finite("environment.start_x", e.start_x)?;
    if let Some((from, to)) = scene.field_extent()
        && !(from..=to).contains(&e.start_x)
    {
        return Err(ch.fail(
            &["environment.start_x", "environment.terrain"],
            format!("{} m", show(e.start_x)),
            &format!(
                "within the terrain, {} … {} m: beyond its ends the ground is flat at the end \
                 height, not terrain",
                show(from),
                show(to)
            ),
        ));
    }
    flight_start(scene, &ch)?;

    let m = &scene.maneuver;
    ch.range(
        "maneuver.flywheel_rpm",
        m.flywheel_rpm,
        0.0,
        true,
        Some(MAX_FLYWHEEL_RPM),
    )?;
    if m.flywheel_rpm > 0.0 && m.flywheel_rpm < MIN_FLYWHEEL_RPM {
        return Err(ch.fail(
            &["maneuver.flywheel_rpm"],
            show(m.flywheel_rpm),
            &format!(
                "0 or ≥ {} rpm and < {}",
                show(MIN_FLYWHEEL_RPM),
                show(MAX_FLYWHEEL_RPM)
            ),
        ));
    }
    if let Brake::Constant { torque } = m.brake {
        ch.positive("maneuver.brake.torque", torque)?;
        let tau_min = scene.params().tau_min();
        if torque < tau_min {
            return Err(ch.fail(
                &[
                    "maneuver.brake.torque",
                    "hopper.mass",
                    "hopper.spike_length",
                    "hopper.spike_angle_deg",
                    "environment.gravity",
                    "environment.slope_deg",
                ],
                format!("{} N·m", show(torque)),
                &format!(
                    "≥ τ_min = m g l sin(α + β) = {tau_min:.6e} N·m (Eq 6): below it the body \
                     never tips and the rover does not hop"
                ),
            ));
        }
    }
    if let Brake::Constant { torque } = m.brake {
        let p = scene.params();
        if let Some(least) = least_spike_angle(&p, torque) {
            return Err(ch.fail(
                &[
                    "hopper.spike_angle_deg",
                    "maneuver.brake.torque",
                    "environment.gravity",
                    "environment.slope_deg",
                    "hopper.spike_length",
                ],
                format!("{}°", show(h.spike_angle_deg)),
                &format!(
                    "≥ g cos β (I_p − I_f) / (2 l τ̄) = {}° for this brake (or a stronger brake): \
                     a smaller α turns the stance spike past the surface normal before the tip \
                     can leave the ground (Eq 19 at θ = β), and the launch would point into the \
                     ground",
                    show(least.to_degrees())
                ),
            ));
        }
    }
    ch.non_negative("maneuver.hold_s", m.hold_s)?;
    if let Some(tau) = m.spin_up {
        ch.positive("maneuver.spin_up", tau)?;
        let p = scene.params();
        if !p.spin_up_allowed(tau) {
            let tau_min = p.tau_min();
            return Err(ch.fail(
                &[
                    "maneuver.spin_up",
                    "hopper.mass",
                    "hopper.spike_length",
                    "hopper.spike_angle_deg",
                    "environment.gravity",
                    "environment.slope_deg",
                ],
                format!("{} N·m", show(tau)),
                &format!("< τ_min = m g l sin(α + β) = {tau_min:.6e} N·m (Eq 6)"),
            ));
        }
    }
    validate_motor_and_program(&ch, scene)?;

    let s = &scene.simulation;
    if let Some(p) = s.initial_penetration {
        let deepest = MAX_PENETRATION_FRACTION * h.spike_length;
        ch.range("simulation.initial_penetration", p, 0.0, false, None)?;
        if p > deepest {
            return Err(ch.fail(
                &["simulation.initial_penetration", "hopper.spike_length"],
                format!("{} m", show(p)),
                &format!(
                    "> 0 and ≤ {MAX_PENETRATION_FRACTION} · spike_length = {} m",
                    show(deepest)
                ),
            ));
        }
    }
    ch.positive("simulation.dt", s.dt)?;
    let Some(limit) = contact_step_limit(scene) else {
        return Err(ch.fail(
            &[
                "environment.contact.stiffness",
                "environment.contact.damping",
                "hopper.mass",
            ],
            format!(
                "K = {:e} N/m, C = {:e} N·s/m, m = {:e} kg",
                c.stiffness, c.damping, h.mass
            ),
            "K, C and m whose stable contact step 2 m_eff / (C + √(C² + 2 K m_eff)) is a \
             positive finite number",
        ));
    };
    if s.dt > limit {
        let damping = contact_damping(scene);
        let which = match damping.depth {
            Some(depth) => format!(
                "Hunt–Crossley's C δ = {} N·s/m² × {depth:.3e} m = {:.3e} N·s/m at the deepest \
                 penetration the stride reaches",
                show(c.damping),
                damping.damping
            ),
            None => format!(
                "C = {:.3e} N·s/m{}",
                damping.damping,
                if c.restitution.is_some() {
                    " (from environment.contact.restitution)"
                } else {
                    ""
                }
            ),
        };
        return Err(ch.fail(
            &[
                "simulation.dt",
                "environment.contact.stiffness",
                "environment.contact.damping",
                "hopper.mass",
            ],
            format!("{} s", show(s.dt)),
            &format!(
                "≤ {limit:.3e} s, the stable explicit contact step for K = {} N/m, {which} and \
                 the tip's effective mass {:.3e} kg",
                show(c.stiffness),
                scene.params().tip_effective_mass()
            ),
        ));
    }
    ch.finite("simulation.flight_dt", s.flight_dt)?;
    if !(s.flight_dt >= s.dt && s.flight_dt <= 10.0) {
        return Err(ch.fail(
            &["simulation.flight_dt", "simulation.dt"],
            format!("{} s", show(s.flight_dt)),
            "dt ≤ flight_dt ≤ 10 s",
        ));
    }
    ch.range("simulation.rtol", s.rtol, 1e-14, true, Some(1e-2))?;
    ch.range("simulation.atol", s.atol, 0.0, false, Some(1e-2))?;
    if let Some(dt) = s.output_interval {
        ch.positive("simulation.output_interval", dt)?;
    }
    ch.positive("simulation.max_time", s.max_time)?;
    let span = match s.stop {
        Stop::Time(t) => {
            ch.positive("simulation.stop", t)?;
            if t > s.max_time {
                return Err(ch.fail(
                    &["simulation.stop", "simulation.max_time"],
                    format!("Time({}) s", show(t)),
                    &format!("≤ max_time = {} s", show(s.max_time)),
                ));
            }
            ("simulation.stop", t)
        }
        _ => ("simulation.max_time", s.max_time),
    };
    if let Some(dt) = s.output_interval {
        let rows = span.1 / dt;
        if rows > MAX_TRAJECTORY_ROWS {
            return Err(ch.fail(
                &["simulation.output_interval", span.0],
                format!(
                    "{} s / {} s = {} trajectory rows",
                    show(span.1),
                    show(dt),
                    show(rows.ceil())
                ),
                &format!(
                    "≤ {} rows (the recorder's limit): raise output_interval or shorten {}",
                    show(MAX_TRAJECTORY_ROWS),
                    span.0
                ),
            ));
        }
    }
    Ok(())
}

/// A terrain's point or sample count against [`MAX_TERRAIN_SAMPLES`], checked before the
/// profile is built.
pub(super) fn terrain_samples(
    origin: &str,
    field: &str,
    count: usize,
    what: &str,
) -> Result<(), SceneError> {
    if count <= MAX_TERRAIN_SAMPLES {
        return Ok(());
    }
    Err(Checker { origin }.fail(
        &[field],
        format!("{count} {what}"),
        &format!("≤ {MAX_TERRAIN_SAMPLES} {what}"),
    ))
}

/// The fields of `Terrain::Generated`, checked before generating: they bound its size.
pub(super) fn validate_generated(
    origin: &str,
    length: f64,
    spacing: f64,
    roughness: Option<&Roughness>,
    boulders: Option<&Boulders>,
) -> Result<(), SceneError> {
    use crate::common::terrain::generated::{MAX_BOULDERS, MAX_INTERVALS};
    let ch = Checker { origin };
    ch.positive("environment.terrain.spacing", spacing)?;
    ch.positive("environment.terrain.length", length)?;
    if length / spacing > MAX_INTERVALS {
        return Err(ch.fail(
            &["environment.terrain.length", "environment.terrain.spacing"],
            format!(
                "{} / {} = {} intervals",
                show(length),
                show(spacing),
                show(length / spacing)
            ),
            &format!("length / spacing ≤ {}", show(MAX_INTERVALS)),
        ));
    }
    if let Some(r) = roughness {
        ch.positive("environment.terrain.roughness.rms", r.rms)?;
        ch.finite("environment.terrain.roughness.correlation", r.correlation)?;
        if !(r.correlation > spacing && r.correlation < length) {
            return Err(ch.fail(
                &[
                    "environment.terrain.roughness.correlation",
                    "environment.terrain.spacing",
                    "environment.terrain.length",
                ],
                show(r.correlation),
                &format!(
                    "spacing < correlation < length ({} to {} m)",
                    show(spacing),
                    show(length)
                ),
            ));
        }
        ch.finite("environment.terrain.roughness.hurst", r.hurst)?;
        if !(r.hurst > 0.0 && r.hurst <= 1.0) {
            return Err(ch.fail(
                &["environment.terrain.roughness.hurst"],
                show(r.hurst),
                "0 < hurst ≤ 1",
            ));
        }
    }
    if let Some(b) = boulders {
        ch.non_negative("environment.terrain.boulders.density", b.density)?;
        ch.positive("environment.terrain.boulders.d_min", b.d_min)?;
        ch.finite("environment.terrain.boulders.d_max", b.d_max)?;
        if b.d_max <= b.d_min {
            return Err(ch.fail(
                &[
                    "environment.terrain.boulders.d_max",
                    "environment.terrain.boulders.d_min",
                ],
                format!("{} ≤ {}", show(b.d_max), show(b.d_min)),
                "d_max > d_min",
            ));
        }
        ch.positive("environment.terrain.boulders.exponent", b.exponent)?;
        if b.density * length > MAX_BOULDERS {
            return Err(ch.fail(
                &[
                    "environment.terrain.boulders.density",
                    "environment.terrain.length",
                ],
                format!(
                    "{} · {} = {} boulders",
                    show(b.density),
                    show(length),
                    show(b.density * length)
                ),
                &format!("density · length ≤ {}", show(MAX_BOULDERS)),
            ));
        }
    }
    Ok(())
}
