//! The flywheel motor: a commanded torque cut to the motor's limits (torque, speed, power).

use crate::common::MotorLimits;

/// The torque (N·m, on the flywheel) the motor gives for `command` at the flywheel's speed
/// `relative` (rad/s, relative to the body) under `limits`, and the limit that cut it: the
/// torque limit, then no drive beyond the speed limit, then |τ ω_rel| ≤ the power limit.
pub(crate) fn deliver(
    limits: &MotorLimits,
    command: f64,
    relative: f64,
) -> (f64, Option<&'static str>) {
    let mut torque = command;
    let mut cut = None;
    if torque.abs() > limits.max_torque {
        torque = limits.max_torque.copysign(torque);
        cut = Some("torque");
    }
    if torque * relative > 0.0 && relative.abs() >= limits.max_speed {
        torque = 0.0;
        cut = Some("speed");
    }
    let power = (torque * relative).abs();
    if power > limits.max_power {
        torque *= limits.max_power / power;
        cut = Some("power");
    }
    (torque, cut)
}
