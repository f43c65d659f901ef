//! A start in flight: its fields, and the least height at which no part of the body
//! is in the ground.

use super::Checker;
use crate::common::roots::{self, Tolerance};
use crate::common::short as show;
use crate::scene::{Scene, SceneError};
use glam::DVec2;

/// The start in flight: finite fields, no maneuver (the flywheel stays locked at rest, so there
/// is nothing to brake or spin up), and every part of the body out of the ground.
pub(super) fn flight_start(scene: &Scene, ch: &Checker) -> Result<(), SceneError> {
    let e = &scene.environment;
    ch.finite("environment.start_velocity", e.start_velocity.0)?;
    ch.finite("environment.start_velocity", e.start_velocity.1)?;
    ch.finite("environment.start_angle_deg", e.start_angle_deg)?;
    ch.finite("environment.start_rate_radps", e.start_rate_radps)?;
    let Some(start) = scene.flight_start() else {
        return Ok(());
    };
    ch.positive("environment.start_height", start.height)?;
    let m = &scene.maneuver;
    if m.flywheel_rpm != 0.0 || m.spin_up.is_some() {
        return Err(ch.fail(
            &[
                "maneuver.flywheel_rpm",
                "maneuver.spin_up",
                "environment.start_height",
            ],
            format!(
                "flywheel_rpm = {}, spin_up = {:?}",
                show(m.flywheel_rpm),
                m.spin_up
            ),
            "flywheel_rpm = 0 and spin_up = None with a start in flight (the flywheel starts \
             locked at rest and the brake never engages; leave `maneuver` out)",
        ));
    }
    let least = least_start_height(scene, start.angle);
    if start.height < least {
        return Err(ch.fail(
            &["environment.start_height"],
            format!("{} m", show(start.height)),
            &format!(
                "≥ {} m for this attitude (start_angle_deg = {}°): lower, a spike tip{} is \
                 inside the ground",
                show(least),
                show(e.start_angle_deg),
                if scene.hopper.body_radius.is_some() {
                    " or the body"
                } else {
                    ""
                }
            ),
        ));
    }
    Ok(())
}

/// m, the least start height at platform angle `angle` (rad) at which every tip (and, with
/// `hopper.body_radius`, the disk) is out of the ground: bisection on the height, as raising
/// the body over a terrain that is a graph of x only ever takes a point out of it.
fn least_start_height(scene: &Scene, angle: f64) -> f64 {
    let ground = scene.ground();
    let l = scene.hopper.spike_length;
    let base = ground.surface_at(scene.environment.start_x).0;
    let turn = DVec2::from_angle(angle);
    let tips: Vec<DVec2> = scene
        .spike_directions()
        .into_iter()
        .map(|a| turn.rotate(DVec2::new(l * a.sin(), -l * a.cos())))
        .collect();
    let radius = scene.hopper.body_radius;
    let clear = |h: f64| {
        let c = base + DVec2::new(0.0, h);
        let tips = tips.iter().all(|d| ground.query(c + *d).distance >= 0.0);
        tips && radius.is_none_or(|r| ground.query(c).distance >= r)
    };
    if clear(0.0) {
        return 0.0;
    }
    let mut high = l;
    while !clear(high) && high < 1e9 {
        high *= 2.0;
    }
    let flag = |h: f64| if clear(h) { 1.0 } else { -1.0 };
    roots::refine_pure(
        flag,
        (0.0, -1.0),
        (high, 1.0),
        |v| v > 0.0,
        Tolerance::bisection(60),
    )
    .after
}
