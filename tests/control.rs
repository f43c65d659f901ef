//! The flywheel motor and the maneuver program against closed forms and
//! conservation laws: the motor's work, attitude control in flight (momentum conserved, the
//! target reached, or the reach of a saturated torque), and a tumble's move of one spike pitch.

use crate::util::load;
use hopsim::EventKind;
use hopsim::engine::{Engine, HopperState};
use hopsim::scene::Scene;
use rapier2d_f64::math::Vector;

/// The Hedgehog on flat Phobos with `program`, its flywheel at rest (the hop's brake locks it
/// at once), stopped by the program's end.
fn programmed(program: &str, sets: &[&str]) -> Scene {
    let program = format!("maneuver.program=Some([{program}])");
    let mut all = vec![
        "maneuver.flywheel_rpm=0.0",
        "simulation.stop=Rest",
        program.as_str(),
    ];
    all.extend_from_slice(sets);
    load("scenes/landing_flat.ron", &all)
}

/// The hopper at rest `height` m above the plane (centre of mass), upright, every tip clear.
fn dropped(engine: &mut Engine, height: f64) -> HopperState {
    let state = HopperState {
        position: Vector::new(0.0, height),
        angle: 0.0,
        velocity: Vector::ZERO,
        rate: 0.0,
        flywheel_rate: 0.0,
    };
    engine.set_state(state);
    state
}

/// Steps until the first program phase ends, checking the total spin momentum at every step;
/// returns the state then and the largest relative change of the momentum seen.
fn fly_to_touchdown(engine: &mut Engine) -> (HopperState, f64) {
    let l0 = engine.hopper().spin_momentum(&engine.state());
    let mut drift: f64 = 0.0;
    let ended = |e: &hopsim::Event| matches!(e.kind, EventKind::PhaseEnd { .. });
    while !engine.events().iter().any(ended) {
        engine.step().unwrap();
        let s = engine.state();
        let l = engine.hopper().spin_momentum(&s);
        if !engine.tip_forces().iter().any(|f| f.normal > 0.0) {
            drift = drift.max((l - l0).abs());
        }
        assert!(engine.time() < 100.0, "no touchdown");
    }
    (engine.state(), drift)
}

/// T, the time for the centre of mass to fall from `height` to l cos α above the plane (the
/// stance pair's tips touch), from rest: √(2 (h − l cos α) / g).
fn fall_time(s: &Scene, height: f64) -> f64 {
    let p = s.params();
    (2.0 * (height - p.spike_length * p.spike_angle.cos()) / p.gravity).sqrt()
}

#[test]
fn attitude_hold_reaches_a_reachable_target_by_touchdown_conserving_spin_momentum() {
    let s = programmed("AttitudeHold(target: Angle(20.0), max_torque: 0.01)", &[]);
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let mut start = dropped(&mut engine, 1.0);
    // Spinning at 0.2 rad/s: the controller has to stop the body, and can only do it by
    // handing its whole spin momentum to the flywheel.
    start.rate = 0.2;
    engine.set_state(start);
    let l0 = engine.hopper().spin_momentum(&start);
    let (end, drift) = fly_to_touchdown(&mut engine);
    // Conserved to round-off: measured 2e-17 kg·m²/s of 2.6e-3 (1e-14); the bound 1e-12
    // leaves two orders of magnitude for the steps' rounding.
    assert!(drift < 1e-12 * l0, "spin momentum drifted {drift} of {l0}");
    // Body at rest: the flywheel holds it all, ω_rel = L / I_f.
    let held = l0 / p.flywheel_inertia;
    assert!(
        (end.flywheel_rate / held - 1.0).abs() < 1e-9 && end.rate.abs() < 1e-9,
        "ω_rel {} vs L / I_f = {held}, body {}",
        end.flywheel_rate,
        end.rate
    );
    let out = engine.into_output();
    let error = out.summary.landing_attitude_error_deg.unwrap();
    // Measured 1e-13°: the loops settle in about 4 / k_p = 1.6 s of the 17 s flight, then
    // hold; 1e-6° bounds what the touchdown's last steps could add.
    assert!(error.abs() < 1e-6, "attitude error at touchdown {error}°");
    // Saturated only while stopping the body's 0.2 rad/s and turning it: at full torque
    // a = 0.83 rad/s² that takes ω₀ / a = 0.24 s; measured 0.64 s of the 17 s.
    let saturated = out.summary.attitude_saturated_s.unwrap();
    assert!(saturated > 0.2 / 0.83 && saturated < 1.0, "{saturated} s");
}

#[test]
fn a_saturated_attitude_hold_turns_as_far_as_its_torque_allows_in_the_flight() {
    let max_torque = 1e-4;
    // 90° is the next stance pair's pose (the Rhombus at α = 45°), so the predicted
    // touchdown time is the fall time of the pose at rest.
    let s = programmed(
        &format!("AttitudeHold(target: Angle(90.0), max_torque: {max_torque})"),
        &[],
    );
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let start = dropped(&mut engine, 1.0);
    let l_flywheel = p.flywheel_inertia * 1.0;
    let (end, drift) = fly_to_touchdown(&mut engine);
    assert!(drift < 1e-12 * l_flywheel, "spin momentum drifted {drift}");
    // Bang-bang from rest over the flight time T with |θ̈| ≤ a = τ_max / (I_r − I_f), at rest
    // at the end: full torque for T/2 each way, Δθ_max = a T² / 4. The law plans the
    // deceleration at r a (r = 0.8): full torque until a t₁ = r a (T − t₁), then r a, which
    // turns ½ a t₁² + ½ r a (T − t₁)² = a T² r / (2 (1 + r)).
    let t = fall_time(&s, 1.0);
    let a = max_torque / (p.inertia - p.flywheel_inertia);
    let r = hopsim::engine::REACH_SHARE;
    let bound = 0.25 * a * t * t;
    let reach = a * t * t * r / (2.0 * (1.0 + r));
    let turned = end.angle - start.angle;
    // Measured +0.84 %: the rate loop runs r a / k_v = 6.6e-4 rad/s ahead of the planned
    // deceleration for its 9.7 s (+6.4e-3 rad), less the turn a tip touching 0.45 s early
    // (it swings lower mid-turn) takes from the end (6e-4 rad). 2 % keeps a margin.
    assert!(
        (turned / reach - 1.0).abs() < 0.02 && turned < bound,
        "turned {turned} rad, closed form {reach} rad, time-optimal bound {bound} rad"
    );
    let out = engine.into_output();
    // Saturated while accelerating, t₁ = r T / (1 + r) = 7.7 s (measured 7.69 s).
    let t1 = r * t / (1.0 + r);
    let saturated = out.summary.attitude_saturated_s.unwrap();
    assert!(
        (saturated / t1 - 1.0).abs() < 0.02,
        "{saturated} s vs {t1} s"
    );
    let events = &out.events;
    assert!(
        events
            .iter()
            .any(|e| e.kind == EventKind::MotorSaturated { limit: "torque" })
    );
}

#[test]
fn a_tumble_moves_the_stance_one_spike_pitch_and_ends_at_rest() {
    for (direction, sense) in [("Forward", 1.0), ("Backward", -1.0)] {
        let s = programmed(&format!("Tumble(direction: {direction})"), &[]);
        let p = s.params();
        let mut engine = Engine::new(&s).unwrap();
        let x0 = engine.state().position.x;
        engine.run_to_stop().unwrap();
        let end = engine.state();
        // The Rhombus at α = 45°: the next pair (α, 180° − α) is as wide as the stance pair,
        // so the centre of mass, over the pair's middle at rest, moves by 2 l sin α.
        let pitch = 2.0 * p.spike_length * p.spike_angle.sin();
        let moved = sense * (end.position.x - x0);
        // Measured 0.2374887 m of 0.2375879 (−1.0e-4 m): the landing on the next pair
        // rebounds (a 6 mm hop of 2.5 s) and comes down that much short. 5e-4 m bounds it.
        assert!(
            (moved - pitch).abs() < 5e-4,
            "{direction}: {moved} m vs {pitch} m"
        );
        // A quarter turn, at rest, the flywheel despun and locked.
        let turn = -sense * end.angle;
        assert!(
            (turn - (std::f64::consts::PI - 2.0 * p.spike_angle)).abs() < 1e-3,
            "{turn}"
        );
        assert!(end.rate.abs() < 1e-3 && end.velocity.length() < 1e-4);
        assert!(end.flywheel_rate.abs() < 1e-12, "{direction}");
        assert_eq!(engine.phase(), hopsim::engine::BrakePhase::Locked);
    }
}

#[test]
fn a_power_limited_spin_up_takes_the_closed_form_time_and_draws_the_flywheel_energy() {
    let (torque, power) = (1.0e-3, 5.0e-3);
    let s = programmed(
        &format!("SpinUp(rpm: 100.0, torque: {torque})"),
        &[&format!("maneuver.motor.max_power={power}")],
    );
    let p = s.params();
    let out = Engine::new(&s).unwrap().run().unwrap();
    // Body held by its stance (τ < τ_min), so ω̇_rel = τ / I_f up to ω_p = P / τ, then
    // I_f ω ω̇ = P: t = I_f ω_p / τ + I_f (ω_e² − ω_p²) / (2 P); the work ½ I_f ω_e².
    let w_e = 100.0 * std::f64::consts::PI / 30.0;
    let w_p = power / torque;
    let i_f = p.flywheel_inertia;
    let t = i_f * w_p / torque + i_f * (w_e * w_e - w_p * w_p) / (2.0 * power);
    let end = out
        .events
        .iter()
        .find(|e| matches!(e.kind, EventKind::PhaseEnd { .. }))
        .unwrap();
    let work = out.summary.motor_energy_J.unwrap();
    let energy = 0.5 * i_f * w_e * w_e;
    // Measured 8.4e-5 s late (the speed is checked at each step's end: within one step, dt)
    // and 2.1e-6 more work (that step's overshoot, 2 τ dt / (I_f ω_e) = 1e-5 at most, plus
    // the stance springs' energy).
    assert!(
        end.time_s >= t && end.time_s - t <= s.simulation.dt,
        "end {} s vs {t} s",
        end.time_s
    );
    assert!((work / energy - 1.0).abs() < 1e-5, "{work} J vs {energy} J");
    assert!(
        out.events
            .iter()
            .any(|e| e.kind == EventKind::MotorSaturated { limit: "power" })
    );
}

#[test]
fn program_and_motor_values_out_of_range_name_their_field() {
    let cases = [
        (
            "maneuver.program=Some([SpinUp(rpm: 100.0, torque: 0.01)])",
            "maneuver.program[0].torque",
        ),
        (
            "maneuver.program=Some([WaitRest, AttitudeHold(target: LandingPose, max_torque: 0.0)])",
            "maneuver.program[1].max_torque",
        ),
        ("maneuver.motor.max_rpm=-1", "maneuver.motor.max_rpm"),
        // τ_min = 1.585e-3 N·m tips the Hedgehog over its forward tip on Phobos.
        (
            "maneuver.motor.max_torque=1.5e-3",
            "maneuver.motor.max_torque",
        ),
    ];
    for (set, field) in cases {
        let path = std::path::Path::new("scenes/control/tumble.ron");
        let o = hopsim::scene::Override::parse(set).unwrap();
        match Scene::load(path, &[o]) {
            Err(hopsim::scene::SceneError::Invalid { fields, .. }) => {
                assert_eq!(fields[0], field, "{set}")
            }
            other => panic!("{set}: {other:?}"),
        }
    }
}

#[test]
fn landing_pose_on_a_slope_sets_the_stance_pair_symmetric_about_its_normal() {
    let s = programmed(
        "AttitudeHold(target: LandingPose, max_torque: 0.01)",
        &["environment.slope_deg=10.0"],
    );
    let mut engine = Engine::new(&s).unwrap();
    dropped(&mut engine, 1.0);
    let (end, _) = fly_to_touchdown(&mut engine);
    // The Rhombus's pairs are a quarter turn apart: symmetric about the normal of a plane
    // tilted by β means a body angle of β + k π/2.
    let beta = s.params().slope;
    let quarter = 0.5 * std::f64::consts::PI;
    let off = end.angle - beta;
    let off = off - quarter * (off / quarter).round();
    // Measured 1e-13 rad (as on the flat: the loops settle long before touchdown).
    assert!(off.abs() < 1e-8, "{off} rad from the pose");
    // Both tips of the pair meet the ground together: at the first contact step their
    // depths agree (measured 4.560564e-6 m both, 3e-16 apart); 1e-12 m is far below one
    // step's travel (the fall speed 0.1 m/s × dt = 1e-5 m).
    let depths: Vec<f64> = engine.tip_forces().iter().map(|f| f.depth).collect();
    assert!(
        depths[0] > 0.0 && (depths[0] - depths[1]).abs() < 1e-12,
        "{depths:?}"
    );
}

#[test]
fn self_right_rolls_off_a_wide_pair_onto_a_hop_stance_or_names_the_torque_it_needs() {
    // α = 30°: the Rhombus's pairs alternate 2α = 60° (hop stances) and 180° − 2α = 120°. A
    // forward tumble from the stance lands on a wide pair; the self-right rolls on once more.
    let s = programmed(
        "Tumble(direction: Forward), SelfRight",
        &["hopper.spike_angle_deg=30.0"],
    );
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let x0 = engine.state().position.x;
    engine.run_to_stop().unwrap();
    let end = engine.state();
    // Over the 120° pair's chord 2 l sin 60°, then the 60° pair's 2 l sin 30°: the centre of
    // mass, over the middle of each pair at rest, moves by the half-chords of both ends.
    let l = p.spike_length;
    let a = p.spike_angle;
    let wide = 2.0 * l * (0.5 * std::f64::consts::PI - a).sin();
    let narrow = 2.0 * l * a.sin();
    let moved = end.position.x - x0;
    // Measured 0.459110 m of 0.458985 (+1.3e-4 m, the rebounds of the two landings, as in
    // the single tumble); 5e-4 m bounds it. A half turn: on the stance pair's mirror.
    assert!((moved - (wide + narrow)).abs() < 5e-4, "{moved} m");
    assert!(
        (end.angle + std::f64::consts::PI).abs() < 1e-3,
        "{}",
        end.angle
    );
    assert!(end.rate.abs() < 1e-3 && end.velocity.length() < 1e-4);
    // A weaker motor tips the body off its stance (τ_min = m g l sin 30° = 1.12e-3 N·m) but
    // not off the wide pair (m g l sin 60° = 1.94e-3 N·m): the self-right says so.
    let weak = programmed(
        "Tumble(direction: Forward), SelfRight",
        &[
            "hopper.spike_angle_deg=30.0",
            "maneuver.motor.max_torque=1.5e-3",
        ],
    );
    let err = Engine::new(&weak).unwrap().run_to_stop().unwrap_err();
    let needed = p.mass * p.gravity * l * (0.5 * std::f64::consts::PI - a).sin();
    match err {
        hopsim::SimError::Maneuver { reason, .. } => {
            assert!(reason.contains(&format!("{needed:.6e}")), "{reason}")
        }
        other => panic!("{other}"),
    }
}

#[test]
fn self_right_after_landings_leaves_each_rover_on_a_hop_stance() {
    // α = 30°: landings at 1400–1600 rpm come to rest on either kind of pair (1400 rpm on a
    // wide one, measured); after the self-right each rests with a hop stance's bisector along
    // the normal, a body angle of 0 or π on flat ground.
    let mut tumbled = 0;
    for rpm in [1400.0, 1500.0, 1600.0] {
        let rpm = format!("maneuver.flywheel_rpm={rpm}");
        let s = load(
            "scenes/landing_flat.ron",
            &[
                "hopper.spike_angle_deg=30.0",
                &rpm,
                "maneuver.program=Some([WaitRest, SelfRight])",
            ],
        );
        let mut engine = Engine::new(&s).unwrap();
        engine.run_to_stop().unwrap();
        let end = engine.state();
        let pi = std::f64::consts::PI;
        let off = end.angle - pi * (end.angle / pi).round();
        assert!(off.abs() < 1e-3, "{rpm}: {} rad", end.angle);
        assert!(
            end.rate.abs() < 1e-3 && end.velocity.length() < 1e-4,
            "{rpm}"
        );
        if engine.ledger().motor_work > 0.0 {
            tumbled += 1;
        }
    }
    assert!(tumbled > 0 && tumbled < 3, "{tumbled} of 3 needed a tumble");
}
