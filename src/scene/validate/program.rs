//! The flywheel motor's limits and the maneuver program's phases.

use super::{Checker, MAX_FLYWHEEL_RPM};
use crate::common::short as show;
use crate::scene::{AttitudeTarget, Brake, Direction, Phase, Scene, SceneError};

/// The longest commanded spike, in spike lengths (`hopper.spike_length`).
const MAX_EXTENSION: f64 = 2.0;

/// `maneuver.motor`'s limits (positive; the hop's spin-up within them) and each phase of
/// `maneuver.program` (positive torques and speeds; a spin-up below τ_min, Eq 6; an extension
/// within (0, `MAX_EXTENSION` l), beyond the body's radius and the suspension's stroke).
pub(super) fn validate_motor_and_program(ch: &Checker, scene: &Scene) -> Result<(), SceneError> {
    let m = &scene.maneuver;
    let motor = &m.motor;
    for (field, v) in [
        ("maneuver.motor.max_torque", motor.max_torque),
        ("maneuver.motor.max_rpm", motor.max_rpm),
        ("maneuver.motor.max_power", motor.max_power),
    ] {
        if let Some(v) = v {
            ch.positive(field, v)?;
        }
    }
    if let (Some(tau), Some(max)) = (m.spin_up, motor.max_torque)
        && tau > max
    {
        return Err(ch.fail(
            &["maneuver.spin_up", "maneuver.motor.max_torque"],
            format!("{} N·m", show(tau)),
            &format!("≤ maneuver.motor.max_torque = {} N·m", show(max)),
        ));
    }
    if let (Some(_), Some(max)) = (m.spin_up, motor.max_rpm)
        && m.flywheel_rpm > max
    {
        return Err(ch.fail(
            &["maneuver.flywheel_rpm", "maneuver.motor.max_rpm"],
            format!("{} rpm", show(m.flywheel_rpm)),
            &format!(
                "≤ maneuver.motor.max_rpm = {} rpm with a spin-up",
                show(max)
            ),
        ));
    }
    let tau_min = scene.params().tau_min();
    for (i, phase) in m.program.iter().flatten().enumerate() {
        let field = |name: &str| format!("maneuver.program[{i}].{name}");
        match *phase {
            Phase::SpinUp { rpm, torque } => {
                ch.range(&field("rpm"), rpm, 0.0, false, Some(MAX_FLYWHEEL_RPM))?;
                ch.positive(&field("torque"), torque)?;
                if torque >= tau_min {
                    return Err(ch.fail(
                        &[&field("torque")],
                        format!("{} N·m", show(torque)),
                        &format!("< τ_min = m g l sin(α + β) = {tau_min:.6e} N·m (Eq 6)"),
                    ));
                }
            }
            Phase::Brake(Brake::Constant { torque }) => ch.positive(&field("torque"), torque)?,
            Phase::AttitudeHold { target, max_torque } => {
                ch.positive(&field("max_torque"), max_torque)?;
                if let AttitudeTarget::Angle(deg) = target {
                    ch.finite(&field("target"), deg)?;
                }
            }
            Phase::Tumble { direction } => {
                // The motor's reaction must tip the body over the pivot tip: Eq 6 about the
                // forward tip, m g l sin(α − β) about the rear one.
                let p = scene.params();
                let lean = match direction {
                    Direction::Forward => p.spike_angle + p.slope,
                    Direction::Backward => p.spike_angle - p.slope,
                };
                let needed = p.mass * p.gravity * p.spike_length * lean.sin();
                if let Some(max) = motor.max_torque
                    && max <= needed
                {
                    return Err(ch.fail(
                        &["maneuver.motor.max_torque", &field("direction")],
                        format!("{} N·m", show(max)),
                        &format!(
                            "> m g l sin(α ± β) = {needed:.6e} N·m for this tumble (Eq 6 about \
                             its pivot tip): a weaker motor cannot tip the body over it"
                        ),
                    ));
                }
            }
            Phase::Extend {
                length,
                speed,
                force,
            } => {
                let l = scene.hopper.spike_length;
                ch.range(
                    &field("length"),
                    length,
                    0.0,
                    false,
                    Some(MAX_EXTENSION * l),
                )?;
                ch.positive(&field("speed"), speed)?;
                ch.positive(&field("force"), force)?;
                // The shafts run from the disk's rim, a suspended tip sits up to the stroke
                // behind its spring's base: the spike must reach beyond both.
                let h = &scene.hopper;
                for (other, inner) in [
                    ("hopper.body_radius", h.body_radius),
                    (
                        "hopper.spike_suspension.stroke",
                        h.spike_suspension.map(|s| s.stroke),
                    ),
                ] {
                    if let Some(inner) = inner.filter(|&r| length <= r) {
                        return Err(ch.fail(
                            &[&field("length"), other],
                            format!("{} m", show(length)),
                            &format!("> {other} = {} m", show(inner)),
                        ));
                    }
                }
            }
            Phase::Brake(Brake::Impulsive)
            | Phase::WaitRest
            | Phase::WaitFlight
            | Phase::SelfRight => {}
        }
    }
    Ok(())
}
