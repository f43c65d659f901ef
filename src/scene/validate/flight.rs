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
                "≥ {} m for this attitude (start_angle_deg = {}°) over the ground here: lower, \
                 a spike tip{} is inside the ground",
                show(least),
                show(e.start_angle_deg),
                if scene.hopper.body_radius.is_some() {
                    ", a shaft or the body"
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
    // With a body its shafts touch too, from the disk's rim to the tip: a boulder beside the
    // start can reach a shaft while the tip and the disk are clear of it. With both ends out
    // of the ground, a shaft is out of it unless it crosses the surface's outline.
    let shafts_clear = |c: DVec2| {
        let Some(r) = radius else { return true };
        tips.iter().all(|d| {
            let (a, b) = (c + *d * (r / l), c + *d);
            let (x0, x1) = (a.x.min(b.x), a.x.max(b.x));
            let pad = 1e-9 * (1.0 + x1.abs());
            let outline = ground.outline(x0 - pad, x1 + pad);
            !outline.windows(2).any(|e| crosses(a, b, e[0], e[1]))
        })
    };
    let clear = |h: f64| {
        let c = base + DVec2::new(0.0, h);
        let tips = tips.iter().all(|d| ground.query(c + *d).distance >= 0.0);
        tips && radius.is_none_or(|r| ground.query(c).distance >= r) && shafts_clear(c)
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

/// Whether segments ab and pq cross or touch.
fn crosses(a: DVec2, b: DVec2, p: DVec2, q: DVec2) -> bool {
    let side = |o: DVec2, u: DVec2, v: DVec2| (u - o).perp_dot(v - o);
    let (d1, d2) = (side(a, b, p), side(a, b, q));
    let (d3, d4) = (side(p, q, a), side(p, q, b));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0
}
