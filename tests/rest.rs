//! Rest on suspended spikes: drops that never rested while the rest test read the step-end
//! velocity of a stiff spike's oscillation, their rest pose against the static sag's closed
//! form, and the trajectory after the rest against the rule the definitions page states.

use crate::util::load;
use hopsim::engine::Engine;
use hopsim::scene::Scene;

const DROP: &str = "scenes/drop_suspension.ron";
/// The rest rule (docs/src/definitions.md, "Rest"): m/s and s.
const REST_SPEED: f64 = 1e-4;
const REST_WINDOW: f64 = 0.1;
const REST_DURATION: f64 = 1.0;

/// `scenes/drop_suspension.ron` under g = 1 m/s² (each spike's load above its 0.1 N
/// preload, so the spring sags), run to rest within 60 s, with `sets`.
fn heavy_drop(sets: &[&str]) -> Scene {
    let mut all = vec![
        "environment.gravity=1.0",
        "simulation.stop=Rest",
        "simulation.max_time=60.0",
    ];
    all.extend(sets);
    load(DROP, &all)
}

/// Runs `scene` to its rest: the rest time, the spikes' travel, the centre's height above
/// the ground and the body's angle at the run's end (rad), and the trajectory's (t, x, y)
/// from the rest on.
fn rest_of(scene: &Scene) -> (f64, Vec<f64>, f64, f64, Vec<[f64; 3]>) {
    let mut engine = Engine::new(scene).unwrap();
    while !engine.done() {
        engine.step().unwrap();
    }
    let (travel, state) = (engine.spike_travel().to_vec(), engine.state());
    let start_angle = scene.environment.start_angle_deg.to_radians();
    let out = engine.into_output();
    let rest = out.summary.rest_time_s.expect("at rest");
    let after = out
        .trajectory
        .rows
        .iter()
        .filter(|r| r[0] >= rest)
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    // The origin is the ground point under the start: y is the height above flat ground.
    let height = out.trajectory.rows.last().unwrap()[2];
    (rest, travel, height, state.angle - start_angle, after)
}

/// Checks that the rows from the rest to the run's end (the rest's duration) keep the centre
/// within the rule's box: any 0.1 s of them lies across two of the rule's windows, so within
/// twice its box.
fn still_by_the_rule(after: &[[f64; 3]]) {
    let end = after.last().unwrap()[0];
    assert!(
        end - after[0][0] >= REST_DURATION - 2e-3,
        "rows over {} s",
        end - after[0][0]
    );
    for w in after.windows(2).map(|p| p[0][0]) {
        let inside: Vec<_> = after
            .iter()
            .filter(|r| r[0] >= w && r[0] <= w + REST_WINDOW)
            .collect();
        let span = |i: usize| {
            let values = inside.iter().map(|r| r[i]);
            values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
        };
        let spread = span(1).hypot(span(2));
        assert!(
            spread < 2.0 * REST_SPEED * REST_WINDOW,
            "the centre moved {spread} m in the window from {w} s"
        );
    }
}

/// Checks that `what` (m) is within the rule's box, 1e-5 m, of its closed form.
fn within_the_box(what: &str, engine: f64, closed: f64) {
    assert!(
        (engine - closed).abs() < REST_SPEED * REST_WINDOW,
        "{what}: {engine} m, closed form {closed} m"
    );
}

#[test]
fn a_frictionless_drop_onto_two_suspended_spikes_rests_at_the_static_sag() {
    // Before: "no rest by t = 60 s", the step-end vertical speed chattering at 4.2e-4 m/s
    // (threshold 1e-4 m/s + g dt = 2e-4 m/s) while the centre stood still to 2e-7 m.
    let scene = heavy_drop(&[
        "environment.contact.friction=0.0",
        "environment.start_angle_deg=0.0",
    ]);
    let (rest, travel, height, angle, after) = rest_of(&scene);
    let (h, e) = (&scene.hopper, &scene.environment);
    let law = h.spike_suspension.unwrap();
    let alpha = h.spike_angle_deg.to_radians();
    // Two stance spikes on flat, frictionless ground: each tip carries m g / 2, the part
    // m g cos α / 2 along its spike; the spring takes it above the preload, and the ground
    // sinks m g / 2K under the tip.
    let load = 0.5 * h.mass * e.gravity;
    let x = (load * alpha.cos() - law.preload) / law.stiffness;
    let y = (h.spike_length - x) * alpha.cos() - load / e.contact.stiffness;
    // Measured: rest at 1.58 s, both travels 1.6e-7 m from x = 3.566 mm and the centre
    // 1.1e-7 m from its closed-form height. The rule admits a motion within its box, 1e-5 m
    // over a window, about the equilibrium: that is the bound (margin ×60).
    assert!(rest < 5.0, "rest at {rest} s");
    for (i, &t) in travel[..2].iter().enumerate() {
        within_the_box(&format!("spike {i}'s travel"), t, x);
    }
    within_the_box("the centre's height", height, y);
    assert!(angle.abs() < 1e-9, "tilted {angle} rad");
    still_by_the_rule(&after);
}

#[test]
fn a_drop_onto_one_suspended_spike_at_restitution_0_3_rests_at_its_sag() {
    // One spike straight down (the scene's 45°), the ground's damper from e = 0.3. Before:
    // "no rest by t = 60 s", the step-end speed at 4.9e-4 m/s against a threshold of 2e-4.
    let scene = heavy_drop(&["environment.contact.restitution=Some(0.3)"]);
    let (rest, travel, height, _, after) = rest_of(&scene);
    let (h, e) = (&scene.hopper, &scene.environment);
    let law = h.spike_suspension.unwrap();
    // The spike's axis is vertical: it carries the whole weight.
    let weight = h.mass * e.gravity;
    let x = (weight - law.preload) / law.stiffness;
    let y = h.spike_length - x - weight / e.contact.stiffness;
    // Measured: rest at 4.17 s, the travel 1.8e-6 m from x = 11 mm and the centre 1.9e-6 m
    // from its height: the spring's oscillation, damped at ζ = 0.23, still inside the rule's
    // 1e-5 m box (the bound, margin ×5).
    assert!(rest < 10.0, "rest at {rest} s");
    let down = travel.iter().cloned().fold(0.0, f64::max);
    within_the_box("the travel", down, x);
    within_the_box("the centre's height", height, y);
    still_by_the_rule(&after);
}

#[test]
fn a_drop_that_bounces_for_a_minute_is_not_called_at_rest() {
    // The shipped scene on Phobos: its suspended spike throws the body back up for tens of
    // seconds at a time (touchdowns at 0.41 s, 38.3 s, 58.9 s), which is no rest.
    let scene = load(DROP, &["simulation.stop=Rest", "simulation.max_time=60.0"]);
    let err = Engine::new(&scene).unwrap().run().unwrap_err();
    assert!(err.to_string().contains("no rest by t = 60 s"), "{err}");
}
