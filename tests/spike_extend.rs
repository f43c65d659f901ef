//! The spikes' commanded length (`Extend`) against closed forms: in flight the
//! change is kinematic (its duration |Δl| / v, the centre of mass on its ballistic parabola);
//! a hop that lengthens its spikes in flight touches down when a long tip meets the ground on
//! the ballistic arc; on the ground the motor's work lifts the body by Δl cos α against
//! gravity and the tips' sliding friction, and a motor weaker than the load stalls.

use crate::util::load;
use hopsim::engine::{Engine, HopperState};
use hopsim::scene::Scene;
use hopsim::{Event, EventKind};
use rapier2d_f64::math::Vector;

/// The Hedgehog on flat ground with `program`, stopped by the program's end.
fn programmed(program: &str, sets: &[&str]) -> Scene {
    let program = format!("maneuver.program=Some([{program}])");
    let mut all = vec!["simulation.stop=Rest", program.as_str()];
    all.extend_from_slice(sets);
    load("scenes/landing_flat.ron", &all)
}

/// s, the time of the first event `is` picks.
fn when(events: &[Event], is: impl Fn(&EventKind) -> bool) -> Option<f64> {
    events.iter().find(|e| is(&e.kind)).map(|e| e.time_s)
}

fn extend_start(k: &EventKind) -> bool {
    *k == EventKind::PhaseStart { phase: "extend" }
}

fn extend_end(k: &EventKind) -> bool {
    matches!(
        k,
        EventKind::PhaseEnd {
            phase: "extend",
            ..
        }
    )
}

#[test]
fn an_extension_in_flight_takes_its_travel_over_the_speed_and_leaves_the_parabola() {
    let (l1, speed) = (0.25, 0.01);
    let s = programmed(
        &format!("Extend(length: {l1}, speed: {speed}, force: 1.0)"),
        &["maneuver.flywheel_rpm=0.0"],
    );
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let start = HopperState {
        position: Vector::new(0.0, 3.0),
        angle: 0.2,
        velocity: Vector::new(0.02, 0.03),
        rate: 0.1,
        flywheel_rate: 0.0,
    };
    engine.set_state(start);
    let t0 = engine.time();
    let mut worst: f64 = 0.0;
    while when(engine.events(), extend_end).is_none() {
        engine.step().unwrap();
        let (s1, t) = (engine.state(), engine.time() - t0);
        let parabola =
            start.position + start.velocity * t + Vector::new(0.0, -0.5 * p.gravity) * t * t;
        worst = worst
            .max((s1.position - parabola).length())
            .max((s1.angle - (start.angle + start.rate * t)).abs() * p.spike_length);
        assert!(t < 100.0, "the extension never ended");
    }
    // The gravity half kicks make a ballistic step exact: measured 2e-15 m over the 8.2 s;
    // 1e-12 m leaves three orders for the steps' rounding.
    assert!(worst < 1e-12, "off the parabola by {worst} m");
    let events = engine.events();
    let took = when(events, extend_end).unwrap() - when(events, extend_start).unwrap();
    let closed = (l1 - p.spike_length) / speed;
    // The step lands on the arrival: the duration to round-off (measured 7e-15 s).
    assert!(
        { (took - closed).abs() < 1e-9 },
        "took {took} s, |Δl| / v = {closed} s"
    );
    for tip in engine.full_extension_tips() {
        assert!(
            (tip.length() - l1).abs() < 1e-12,
            "tip at {} m",
            tip.length()
        );
    }
    // Massless spikes: no energy in the ledger moved (no contact, no work).
    assert_eq!(engine.ledger().spike_work, 0.0);
}

/// s after `t0`, the first time a tip `l` m long at `angles` (rad from the body's down axis)
/// of a body on the ballistic arc from `s` (rotating at its rate) reaches the plane y = 0:
/// tip y = y_c(τ) − l cos(a + θ + ω τ); scanned at 1 ms, then bisected.
fn ballistic_touchdown(s: &HopperState, g: f64, l: f64, angles: &[f64]) -> f64 {
    let lowest = |tau: f64| {
        let y = s.position.y + s.velocity.y * tau - 0.5 * g * tau * tau;
        angles
            .iter()
            .map(|a| y - l * (a + s.angle + s.rate * tau).cos())
            .fold(f64::INFINITY, f64::min)
    };
    let mut tau = 0.0;
    while lowest(tau + 1e-3) > 0.0 {
        tau += 1e-3;
    }
    let (mut lo, mut hi) = (tau, tau + 1e-3);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if lowest(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Runs `engine` (from its start) to its landing after an extension to `l1` m in flight and
/// checks it against the first time a tip `l1` long meets the ground on the ballistic arc
/// from the extension's end, to 1e-6 s, and at least `apart` s before a tip of the scene's
/// length would.
fn lands_on_the_long_tips(engine: &mut Engine, s: &Scene, l1: f64, apart: f64) {
    let p = s.params();
    let angles = s.spike_directions();
    let mut at_end = None;
    let landed = |e: &[Event]| when(e, |k| matches!(k, EventKind::Landing { .. }));
    while landed(engine.events()).is_none() {
        engine.step().unwrap();
        if at_end.is_none() && when(engine.events(), extend_end).is_some() {
            at_end = Some((engine.state(), engine.time()));
        }
        assert!(engine.time() < 1000.0, "no landing");
    }
    let (s_end, t_end) = at_end.expect("the extension ended before the landing");
    let landing = landed(engine.events()).unwrap();
    let long = t_end + ballistic_touchdown(&s_end, p.gravity, l1, &angles);
    let short = t_end + ballistic_touchdown(&s_end, p.gravity, p.spike_length, &angles);
    assert!(
        (landing - long).abs() < 1e-6,
        "landed at {landing} s, closed form {long} s"
    );
    assert!(short - long > apart, "long {long} s, short {short} s");
}

#[test]
fn a_hop_that_lengthens_its_spikes_in_flight_lands_on_the_long_tips() {
    let l1 = 0.25;
    let s = programmed(
        &format!("WaitFlight, Extend(length: {l1}, speed: 0.05, force: 1.0), WaitRest"),
        &[],
    );
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let total0 = engine.ledger().total();
    // The touchdown is interpolated within its contact step: measured 4e-10 s off the closed
    // form; the long and the short spikes' touchdowns are 0.154 s apart.
    lands_on_the_long_tips(&mut engine, &s, l1, 0.1);
    engine.run_to_stop().unwrap();
    let s1 = engine.state();
    // At rest on the long stance pair: the centre of mass l₁ cos α up, less the springs' sag
    // (m g / 2 K = 7e-7 m at Phobos gravity; measured 7e-7 m below).
    let ledger = engine.ledger();
    let drift = (ledger.total() - total0).abs();
    let scale = ledger.brake_loss;
    // The brake's 11.5 J are the run's energy; measured drift 1.0e-4 J (8.8e-6 of it, the
    // contact springs' step error through the bounces), bounded at 1e-4 of it.
    assert!(drift < 1e-4 * scale, "ledger drift {drift} J of {scale} J");
    assert!(
        (s1.position.y - l1 * p.spike_angle.cos()).abs() < 1e-5,
        "at rest at y = {} m, not on the long spikes",
        s1.position.y
    );
}

/// The Hedgehog dropped onto its stance pair at g = 1 m/s² with friction `mu`, then at rest an
/// `Extend` to `l1` m at `speed` m/s and `force` N; the engine at the extension's start, the
/// state then and the ledger's sum after the drop's start.
fn at_rest_extending(
    l1: f64,
    (speed, force): (f64, f64),
    mu: f64,
) -> (Engine, HopperState, f64, Scene) {
    let s = programmed(
        &format!("WaitRest, Extend(length: {l1}, speed: {speed}, force: {force}), WaitRest"),
        &[
            "maneuver.flywheel_rpm=0.0",
            "environment.gravity=1.0",
            &format!("environment.contact.friction={mu}"),
        ],
    );
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    engine.set_state(HopperState {
        position: Vector::new(0.0, p.spike_length * p.spike_angle.cos() + 1e-3),
        angle: 0.0,
        velocity: Vector::ZERO,
        rate: 0.0,
        flywheel_rate: 0.0,
    });
    let total0 = engine.ledger().total();
    while when(engine.events(), extend_start).is_none() {
        engine.step().unwrap();
        assert!(engine.time() < 1000.0, "no rest");
    }
    let before = engine.state();
    (engine, before, total0, s)
}

/// [`at_rest_extending`] run to its program's end.
fn extended_at_rest(
    l1: f64,
    (speed, force): (f64, f64),
    mu: f64,
) -> (Engine, HopperState, f64, Scene) {
    let (mut engine, before, total0, s) = at_rest_extending(l1, (speed, force), mu);
    engine.run_to_stop().unwrap();
    (engine, before, total0, s)
}

#[test]
fn extending_at_rest_lifts_the_body_and_the_motor_does_the_work_of_lift_and_slide() {
    let (l1, mu) = (0.25, 0.3);
    let (engine, before, total0, s) = extended_at_rest(l1, (0.01, 10.0), mu);
    let p = s.params();
    let dl = l1 - p.spike_length;
    let after = engine.state();
    let (sin, cos) = p.spike_angle.sin_cos();
    // Both stance tips lengthen by Δl along ±α: the body rises Δl cos α and stays centred
    // (the springs' sag is the same at both rests). Measured 3e-15 m off.
    let rise = after.position.y - before.position.y;
    assert!(
        (rise - dl * cos).abs() < 1e-9,
        "rose {rise} m, Δl cos α = {}",
        dl * cos
    );
    assert!((after.position.x - before.position.x).abs() < 1e-6);
    // The tips slide outward by Δl sin α each under the friction μ m g / 2: the motor's work
    // m g Δl (cos α + μ sin α). Measured 0.09 % above it (the stick springs' loading before
    // the tips slide, the dampers at the start and stop); 1 % leaves a margin.
    let work = engine.ledger().spike_work;
    let closed = p.mass * p.gravity * dl * (cos + mu * sin);
    assert!(
        (work / closed - 1.0).abs() < 0.01,
        "work {work} J, closed form {closed} J"
    );
    let ledger = engine.ledger();
    let drift = (ledger.total() - total0).abs();
    // The ledger from the drop's start: measured 5.8e-6 J of the 0.17 J of work.
    assert!(drift < 1e-3 * work, "ledger drift {drift} J");
}

#[test]
fn a_length_motor_weaker_than_the_load_holds_its_spike_and_stalls() {
    let s_load = {
        let s = load("scenes/landing_flat.ron", &["environment.gravity=1.0"]);
        let p = s.params();
        // Each stance spike carries m g / 2 along the normal and none along the ground at a
        // symmetric rest: its axial load m g cos α / 2.
        0.5 * p.mass * p.gravity * p.spike_angle.cos()
    };
    let (l1, force) = (0.25, 0.5 * s_load);
    let (engine, before, _, s) = extended_at_rest(l1, (0.01, force), 0.3);
    let p = s.params();
    let stall = engine
        .events()
        .iter()
        .find_map(|e| match e.kind {
            EventKind::SpikeStalled {
                length,
                load,
                force: f,
            } => Some((length, load, f)),
            _ => None,
        })
        .expect("a stall");
    assert_eq!(stall.0, p.spike_length);
    assert_eq!(stall.2, force);
    // The held spike's load from the step's solve, at rest: measured 6e-12 below
    // m g cos α / 2; bounded at 1e-9.
    assert!(
        (stall.1 / s_load - 1.0).abs() < 1e-9,
        "load {} N, m g cos α / 2 = {s_load} N",
        stall.1
    );
    // Self-locking: the loaded stance pair never moves (no work), the two spikes in the air
    // run free to the length (massless: no work either), and the body stays where it was.
    assert_eq!(engine.ledger().spike_work, 0.0);
    let tips = engine.full_extension_tips();
    for tip in &tips[..2] {
        assert!((tip.length() - p.spike_length).abs() < 1e-12);
    }
    for tip in &tips[2..] {
        assert!((tip.length() - l1).abs() < 1e-12, "{}", tip.length());
    }
    assert!((engine.state().position.y - before.position.y).abs() < 1e-6);
}

#[test]
fn an_extension_is_refused_out_of_range_and_inside_the_body_or_the_stroke() {
    let base = "scenes/landing_flat.ron";
    let check = |program: &str, extra: &[&str], field: Option<&str>| {
        let program = format!("maneuver.program=Some([{program}])");
        let mut sets = vec![program.as_str()];
        sets.extend_from_slice(extra);
        let overrides: Vec<_> = sets
            .iter()
            .map(|s| hopsim::scene::Override::parse(s).unwrap())
            .collect();
        let loaded = Scene::load(std::path::Path::new(base), &overrides);
        match field {
            Some(field) => {
                let e = loaded.unwrap_err().to_string();
                assert!(e.contains(field), "{e}");
            }
            None => assert!(loaded.is_ok(), "{:?}", loaded.err()),
        }
    };
    check(
        "Extend(length: 0.4, speed: 0.01, force: 1.0)",
        &[],
        Some("maneuver.program[0].length"),
    );
    check(
        "Extend(length: 0.0, speed: 0.01, force: 1.0)",
        &[],
        Some("maneuver.program[0].length"),
    );
    check(
        "Extend(length: 0.2, speed: 0.0, force: 1.0)",
        &[],
        Some("maneuver.program[0].speed"),
    );
    check(
        "Extend(length: 0.2, speed: 0.01, force: -1.0)",
        &[],
        Some("maneuver.program[0].force"),
    );
    let suspension = "hopper.spike_suspension=Some((stiffness: 100.0, damping: 1.0, stroke: \
                      0.02, preload: 0.0))";
    let flight = "environment.start_height=Some(0.5)";
    let rpm = "maneuver.flywheel_rpm=0.0";
    check(
        "Extend(length: 0.2, speed: 0.01, force: 1.0)",
        &[suspension, flight, rpm],
        None,
    );
    check(
        "Extend(length: 0.015, speed: 0.01, force: 1.0)",
        &[suspension, flight, rpm],
        Some("hopper.spike_suspension.stroke"),
    );
    check(
        "Extend(length: 0.2, speed: 0.01, force: 1.0)",
        &["hopper.body_radius=Some(0.05)"],
        None,
    );
    check(
        "Extend(length: 0.04, speed: 0.01, force: 1.0)",
        &["hopper.body_radius=Some(0.05)"],
        Some("hopper.body_radius"),
    );
}

/// N, a stance spike's axial load at a symmetric frictionless rest at g = 1 m/s²: each tip
/// carries m g / 2 along the normal, m g cos α / 2 along its spike.
fn static_axial_load() -> f64 {
    let s = load("scenes/landing_flat.ron", &["environment.gravity=1.0"]);
    let p = s.params();
    0.5 * p.mass * p.gravity * p.spike_angle.cos()
}

#[test]
fn a_force_limited_motor_lifts_the_body_at_its_limit_then_runs_at_its_speed() {
    // Frictionless, the motor at its limit F on each stance spike: the ground's normal force
    // F / cos α at each tip, m ÿ = 2 F / cos α − m g = m g (F / S − 1) with S the static axial
    // load; ẏ = l̇ cos α, so the rise follows ½ a t² until l̇ reaches v, at t* = v cos α / a,
    // then runs at v: the extension takes Δl / v + t* / 2, and the motors' work is the lift
    // and the kinetic energy the body is given, m g Δl cos α + ½ m (v cos α)².
    let (l1, speed, ratio) = (0.25, 0.05, 1.1);
    let force = ratio * static_axial_load();
    let (mut engine, before, _, s) = at_rest_extending(l1, (speed, force), 0.0);
    let total0 = engine.ledger().total();
    let p = s.params();
    let (g, cos) = (p.gravity, p.spike_angle.cos());
    let a = g * (ratio - 1.0);
    let t_star = speed * cos / a;
    let t0 = engine.time();
    let mut worst: f64 = 0.0;
    while engine.time() - t0 < 0.9 * t_star {
        engine.step().unwrap();
        let t = engine.time() - t0;
        let rise = engine.state().position.y - before.position.y;
        worst = worst.max((rise - 0.5 * a * t * t).abs());
    }
    let scale = 0.5 * a * (0.9 * t_star).powi(2);
    // The ground springs' sag grows by (F / cos α − m g / 2) / K = 1e-5 m as the load comes
    // on, over the springs' time √(m / 2K): measured 4.0e-7 m off the 5.1e-3 m rise (8e-5 of
    // it); bounded at 1e-3 of it.
    assert!(
        worst < 1e-3 * scale,
        "rise off ½ a t² by {worst} m of {scale} m"
    );
    engine.run_to_stop().unwrap();
    let events = engine.events();
    let took = when(events, extend_end).unwrap() - when(events, extend_start).unwrap();
    let dl = l1 - p.spike_length;
    let closed = dl / speed + 0.5 * t_star;
    // Measured 3.6e-4 s short of the 1.82 s (the springs' sag at the start); bounded at 1e-3 s.
    assert!(
        (took - closed).abs() < 1e-3,
        "took {took} s, Δl / v + t* / 2 = {closed} s"
    );
    assert!(
        !events
            .iter()
            .any(|e| matches!(e.kind, EventKind::SpikeStalled { .. })),
        "a stall"
    );
    let work = engine.ledger().spike_work;
    let w_closed = p.mass * g * dl * cos + 0.5 * p.mass * (speed * cos).powi(2);
    // Measured 2.2e-5 above it (the dampers at the start and at the change to the speed
    // limit); bounded at 1e-4.
    assert!(
        (work / w_closed - 1.0).abs() < 1e-4,
        "work {work} J, closed form {w_closed} J"
    );
    let drift = (engine.ledger().total() - total0).abs();
    // From the extension's start: measured 1.1e-5 J of the 0.13 J of work (8e-5), through the
    // hop off the arrival and its landing; bounded at 3e-4 of it.
    assert!(drift < 3e-4 * work, "ledger drift {drift} J of {work} J");
    for tip in engine.full_extension_tips() {
        assert!((tip.length() - l1).abs() < 1e-12, "tip at {}", tip.length());
    }
}

#[test]
fn a_motor_below_the_static_load_holds_the_body_and_the_ledger_closes() {
    let (l1, ratio) = (0.25, 0.9);
    let force = ratio * static_axial_load();
    let (mut engine, before, _, s) = at_rest_extending(l1, (0.05, force), 0.0);
    let total0 = engine.ledger().total();
    engine.run_to_stop().unwrap();
    let p = s.params();
    assert!(
        engine
            .events()
            .iter()
            .any(|e| matches!(e.kind, EventKind::SpikeStalled { .. })),
        "no stall"
    );
    // Self-locking: the stance pair keeps its length and the body its height (measured 0 m).
    for tip in &engine.full_extension_tips()[..2] {
        assert!((tip.length() - p.spike_length).abs() < 1e-12);
    }
    let sink = (engine.state().position.y - before.position.y).abs();
    assert!(sink < 1e-9, "moved {sink} m");
    assert_eq!(engine.ledger().spike_work, 0.0);
    let drift = (engine.ledger().total() - total0).abs();
    // From the extension's start: measured 1.8e-7 J; bounded at 1e-6 J.
    assert!(drift < 1e-6, "ledger drift {drift} J");
}

#[test]
fn an_extension_in_flight_on_suspended_spikes_lands_on_the_long_tips() {
    // The spring's base moves with the length: a drop that extends before it lands touches
    // down where a tip at the new full extension meets the ground on the ballistic arc, and
    // rests on the long spikes (the preload 0.1 N beats the 6.7e-3 N a spike carries at rest,
    // so the travel stays 0).
    let l1 = 0.25;
    let s = load(
        "scenes/landing_flat.ron",
        &[
            "maneuver.flywheel_rpm=0.0",
            "environment.start_height=Some(1.0)",
            "hopper.spike_suspension=Some((stiffness: 200.0, damping: 10.0, stroke: 0.04, \
             preload: 0.1))",
            &format!(
                "maneuver.program=Some([Extend(length: {l1}, speed: 0.05, force: 1.0), WaitRest])"
            ),
        ],
    );
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let total0 = engine.ledger().total();
    // Measured 2e-15 s off (the touchdown interpolated within its step), the short spikes'
    // touchdown 0.58 s later.
    lands_on_the_long_tips(&mut engine, &s, l1, 0.3);
    engine.run_to_stop().unwrap();
    let y = engine.state().position.y;
    // At rest l₁ cos α up less the ground springs' sag (m g / 2 K = 7e-7 m; measured 7e-7 m).
    assert!(
        (y - l1 * p.spike_angle.cos()).abs() < 1e-5,
        "at rest at y = {y} m"
    );
    for x in &engine.spike_travel() {
        assert_eq!(*x, 0.0);
    }
    let drift = (engine.ledger().total() - total0).abs();
    let scale = p.mass * p.gravity * (1.0 - l1 * p.spike_angle.cos());
    // The fall's 0.011 J: measured drift 7.4e-6 J (6.8e-4 of it), bounded at 2e-3 of it.
    assert!(drift < 2e-3 * scale, "ledger drift {drift} J of {scale} J");
}

#[test]
fn an_extended_shaft_touches_a_peak_only_the_long_spike_reaches() {
    // Upright with a body of radius 0.0924 m, 0.23 m up over a peak 0.05 m tall at x = 0.15 m:
    // the 0.168 m forward shaft ends at x = 0.119 m, short of it; extended to 0.25 m (from
    // t = 1 s, the program's start in flight, to 2.64 s) it passes 0.15 m below the centre at
    // x = 0.15 m, so it meets the peak once the centre has fallen 0.03 m, at √(2 × 0.03 / g),
    // its tip still 0.023 m above the ground.
    let l1 = 0.25;
    let scene = |sets: &[&str]| {
        let mut all = vec![
            "environment.terrain=Polyline([(-1, 0), (0.145, 0), (0.15, 0.05), (0.155, 0), \
             (1, 0)])",
            "environment.start_height=Some(0.23)",
        ];
        all.extend_from_slice(sets);
        load("scenes/drop_body_boulder.ron", &all)
    };
    let program =
        format!("maneuver.program=Some([Extend(length: {l1}, speed: 0.05, force: 1.0), WaitRest])");
    let s = scene(&["simulation.stop=Time(3.3)", &program]);
    let g = s.params().gravity;
    let out = hopsim::engine::simulate(&s).unwrap();
    let td = &out.summary.touchdowns.as_ref().expect("a touchdown")[0];
    assert_eq!(td.part, hopsim::ContactPart::Shaft);
    let t = (2.0 * 0.03 / g).sqrt();
    // Interpolated within the contact step: measured 4.4e-11 s off; bound 1e-9 s.
    assert!((td.time_s - t).abs() < 1e-9, "{} vs {t} s", td.time_s);
    // Without the extension nothing but the short tips reaches the ground.
    let out = hopsim::engine::simulate(&scene(&["simulation.stop=FirstTouchdown"])).unwrap();
    let td = &out.summary.touchdowns.as_ref().expect("a touchdown")[0];
    assert_eq!(td.part, hopsim::ContactPart::Tip);
}
