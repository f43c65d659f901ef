//! The engine's guards: what stops a run that cannot progress or would grow without
//! bound, each test named after what broke. Where validation refuses a scene first, the test
//! of that refusal lives with the scene tests; these are the guards a valid scene can reach.

use crate::util::{self, Edit};
use hopsim::engine::{Engine, HopperState};
use hopsim::scene::{Override, Scene};
use hopsim::{EventKind, SimError};
use rapier2d_f64::math::Vector;
use std::path::Path;

fn parsed(path: &str) -> Scene {
    util::load(path, &[])
}

/// Runs `scene` to its stop on an engine that is kept, so its time can be read after an error.
fn run_kept(scene: &Scene) -> (Engine, Result<(), SimError>) {
    let mut engine = Engine::new(scene).unwrap();
    let result = engine.run_to_stop();
    (engine, result)
}

/// Drops the upright body from 1 mm above its stance on flat ground and steps to the rest
/// event; returns the rest time (s) and the centre's height then (m).
fn drop_to_rest(gravity: f64) -> (f64, f64) {
    let s = parsed("scenes/landing_flat.ron").edit(|f| {
        f.environment.gravity = gravity;
    });
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let free = p.spike_length * p.spike_angle.cos();
    engine.set_state(HopperState {
        position: Vector::new(0.0, free + 1e-3),
        angle: 0.0,
        velocity: Vector::ZERO,
        rate: 0.0,
        flywheel_rate: 0.0,
    });
    while engine.time() < 30.0 {
        engine.step().unwrap();
        if let Some(e) = engine.events().iter().find(|e| e.kind == EventKind::Rest) {
            return (e.time_s, engine.state().position.y);
        }
    }
    panic!("no rest by t = 30 s at g = {gravity}");
}

#[test]
fn a_body_standing_still_at_earth_gravity_counts_as_at_rest() {
    // The step-end speed of a static body is g dt / 8 = 1.2e-4 m/s here, once above the
    // 1e-4 m/s threshold. Independent check: it rests where the two stance springs carry its
    // weight, l cos α − m g / (2 K), to 0.5 % of the sink (measured 0.16 % of 1.1 mm on Earth:
    // the dampers read that step-end speed and carry a part of the weight).
    for gravity in [9.81, 5.8e-3] {
        let (rest, y) = drop_to_rest(gravity);
        let s = parsed("scenes/landing_flat.ron");
        let p = s.params();
        let k = s.environment.contact.stiffness;
        let sink = p.mass * gravity / (2.0 * k);
        let expect = p.spike_length * p.spike_angle.cos() - sink;
        assert!(
            (y - expect).abs() < 5e-3 * sink,
            "g = {gravity}: y {y} vs {expect}"
        );
        // The drop's rebounds die out in well under a second of the 1 s still window on Earth;
        // on Phobos (impact 3.4 mm/s) within a few seconds.
        assert!(rest > 0.0 && rest < 10.0, "g = {gravity}: rest at {rest} s");
    }
}

#[test]
fn shipped_landing_scenes_rest_no_later_than_one_window_after_the_step_end_rule() {
    // The rest times under the step-end rule (speed < 1e-4 m/s + g dt, rate < 1e-3 rad/s for
    // 1 s). Where its samples stay below those for 1 s from t₀, the centre moves less than
    // (1e-4 m/s + g dt) × 0.1 s in any 0.1 s (semi-implicit Euler moves it by h times the
    // step-end velocity), so the window rule is still from the first window after t₀ (the body still for
    // 0.1 s more): at most one window (0.1 s) later, g dt = 5.8e-7 m/s being 0.6 % of the threshold on Phobos. It
    // can be earlier: these bodies creep in stick–slip below the threshold, and each slip's
    // flick of the step-end speed restarted the old rule's second. Measured: 0.094 s and
    // 0.142 s earlier; 0.5 s earlier would be a rest called in the middle of that creep's
    // last slips (margin ×3.5).
    for (path, step_end_rule) in [
        ("scenes/landing_flat.ron", 155.6764087447074),
        ("scenes/landing_slope.ron", 171.99045553826764),
    ] {
        let out = hopsim::engine::simulate(&parsed(path)).unwrap();
        let rest = out.summary.rest_time_s.unwrap();
        assert!(
            rest <= step_end_rule + 0.1 + 1e-9 && rest > step_end_rule - 0.5,
            "{path}: {rest} vs {step_end_rule}"
        );
    }
}

/// A constant brake below τ_min (Eq 6) cannot tip the body: known at load, it is refused there
/// with τ_min, where it once ran 246 s of contact (760 MB) to "no touchdown after the launch".
fn refused_below_tau_min(sets: &[&str]) {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let e = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &overrides)
        .expect_err("refused at load");
    let text = e.to_string();
    assert!(
        text.contains("maneuver.brake.torque") && text.contains("τ_min"),
        "{text}"
    );
}

#[test]
fn a_constant_brake_below_tau_min_stops_with_no_hop_not_after_an_hour_of_contact() {
    refused_below_tau_min(&["maneuver.brake=Constant(torque: 1e-9)"]);
}

#[test]
fn gravity_100_stops_with_no_hop_not_energy_growth_after_1080_s() {
    // τ_min = 27 N·m at g = 100 against the scene's 6 N·m brake: the body never tips, and once
    // ran 1080 s of contact until the ledger's drift read as instability.
    refused_below_tau_min(&["environment.gravity=100"]);
}

#[test]
fn a_stride_that_skips_and_settles_without_launching_is_no_hop_not_a_timeout() {
    // Earth gravity at 20,000 rpm: the body skips and settles back on its stance (it once ran
    // to "no rest by t = 60 s").
    let s = parsed("scenes/landing_flat.ron").edit(|f| {
        f.environment.gravity = 9.81;
        f.maneuver.flywheel_rpm = 20000.0;
        f.simulation.max_time = 60.0;
    });
    let (engine, result) = run_kept(&s);
    match result {
        Err(SimError::NoHop { reason }) => assert!(reason.contains("skip"), "{reason}"),
        other => panic!("expected NoHop, got {other:?}"),
    }
    assert!(engine.time() < 5.0, "stopped at {} s", engine.time());
}

#[test]
fn spin_up_1e_9_keeps_its_trajectory_bounded_and_its_motor_work_exact() {
    // τ = 1e-9 N·m: a build-up of I_f ω_f / τ = 1.5e8 s, once a row every 0.1 s of it.
    let s = parsed("scenes/hedgehog_phobos.ron").edit(|f| {
        f.maneuver.spin_up = Some(1e-9);
        f.environment.contact.friction = 10.0;
        f.simulation.stop = hopsim::scene::Stop::Liftoff;
    });
    let p = s.params();
    let out = hopsim::engine::simulate(&s).unwrap();
    let spin = p.flywheel_inertia * p.flywheel_speed / 1e-9;
    assert!(spin > 1e8);
    assert!(
        out.trajectory.rows.len() < 20_000,
        "{}",
        out.trajectory.rows.len()
    );
    // Energy: the motor's work is the flywheel's ½ I_f ω_f², to the 1e-6 of the 1e-3 N·m test.
    let fly = 0.5 * p.flywheel_inertia * p.flywheel_speed * p.flywheel_speed;
    let work = out.trajectory.last("motor_work_J").unwrap();
    assert!((work / fly - 1.0).abs() < 1e-6, "{work} vs {fly}");
}

#[test]
fn a_run_past_its_step_limit_stops_with_the_limit_at_that_many_steps() {
    // Every step lasts at least dt (flight steps are longer): the limit falls at ≥ 1000 dt.
    let s = parsed("scenes/hedgehog_phobos.ron");
    let mut engine = Engine::new(&s).unwrap();
    engine.set_step_limit(1000);
    match engine.run_to_stop() {
        Err(SimError::Limit { time_s, reason }) => {
            assert!(time_s >= 1000.0 * s.simulation.dt - 1e-12, "{time_s}");
            assert_eq!(time_s, engine.time());
            assert!(reason.contains("1000 engine steps"), "{reason}");
        }
        other => panic!("expected Limit, got {other:?}"),
    }
    assert_eq!(engine.steps(), 1000);
}

#[test]
fn cli_engine_no_hop_exits_1_with_the_reason_and_no_stdout() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args([
            "run",
            "scenes/landing_flat.ron",
            "--model",
            "engine",
            "--set",
            "environment.gravity=9.81",
            "--set",
            "maneuver.flywheel_rpm=20000",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("the rover does not hop"), "{stderr}");
}
