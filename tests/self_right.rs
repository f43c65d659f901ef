//! Self-righting from the rest poses random landings with a body produce, from the
//! body alone, and the motor's torque against statics on flat ground and on a slope.

use crate::util::load;
use hopsim::engine::{Engine, HopperState};
use hopsim::montecarlo::{Study, sample_scene};
use hopsim::scene::{Override, Scene};
use hopsim::{EventKind, RestPose, SimError};
use rapier2d_f64::math::Vector;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;

/// m, the paper's disk: 0.55 l for the Table 1 Hedgehog (l = 0.168 m).
const RADIUS: f64 = 0.0924;
/// The Rhombus at α = 30° with the disk, waiting for rest and then self-righting. At 30° its
/// 120° gaps hold the disk (2 arccos(r / l) = 113° < 120°), so the rover can rest on it.
const SETS: [&str; 3] = [
    "hopper.body_radius=Some(0.0924)",
    "hopper.spike_angle_deg=30.0",
    "maneuver.program=Some([WaitRest, SelfRight])",
];
/// Landings in `landing_drop_flat.ron`'s distributions (its seed), with the disk: a sample
/// count the test suite can afford.
const SAMPLES: usize = 30;

/// The tips (world, m) of a hopper in state `s` with spikes of length `l` at `deg` (from the
/// body's down axis, counterclockwise): c + R(θ) (l sin a, −l cos a).
fn tips(s: &HopperState, deg: &[f64], l: f64) -> Vec<Vector> {
    deg.iter()
        .map(|a| {
            let a = a.to_radians() + s.angle;
            s.position + Vector::new(l * a.sin(), -l * a.cos())
        })
        .collect()
}

/// The Rhombus's spikes at α = 30°, in the scene's order.
const SPIKES: [f64; 4] = [30.0, -30.0, 150.0, 210.0];

/// Steps `engine` until its self-right starts; the state then.
fn to_self_right(engine: &mut Engine) -> Result<HopperState, SimError> {
    let started = |e: &Engine| {
        e.events()
            .iter()
            .any(|ev| matches!(ev.kind, EventKind::PhaseStart { phase } if phase == "self_right"))
    };
    while !started(engine) {
        engine.step()?;
    }
    Ok(engine.state())
}

/// The end of a self-right on flat ground (checked apart from the engine's classifier): on a
/// hop stance, the stance pair or its mirror under the centre of mass (a body angle of 0 or
/// π), l cos α high, at rest.
fn assert_on_hop_stance(s: &HopperState, p: &hopsim::scene::Params, what: &str) {
    let off = s.angle - PI * (s.angle / PI).round();
    let height = p.spike_length * p.spike_angle.cos();
    // Measured within 1e-9 rad and the static sag m g / (2 K cos α)-ish 1e-6 m; the bounds
    // are the tumble test's (1e-3 rad) and 1e-4 m.
    assert!(off.abs() < 1e-3, "{what}: angle {} rad", s.angle);
    assert!(
        (s.position.y - height).abs() < 1e-4,
        "{what}: y {}",
        s.position.y
    );
    assert!(s.rate.abs() < 1e-3 && s.velocity.length() < 1e-4, "{what}");
}

/// m, how far the centre of mass moves in a self-right off a tip and the disk on flat ground:
/// from over the disk's contact to the tip, √(l² − r²) (the tip touches where l cos φ = r),
/// then over the tip to the middle of the stance pair, l sin α.
fn move_off_tip(p: &hopsim::scene::Params) -> f64 {
    let l = p.spike_length;
    (l * l - RADIUS * RADIUS).sqrt() + l * p.spike_angle.sin()
}

#[test]
fn self_right_from_every_rest_pose_of_random_landings_with_a_body_ends_on_a_hop_stance() {
    let sets: Vec<Override> = SETS.iter().map(|s| Override::parse(s).unwrap()).collect();
    let study = Study::load(Path::new("scenes/studies/landing_drop_flat.ron"), &sets).unwrap();
    let seed = study.file.seed;
    let runs: Vec<_> = (0..SAMPLES)
        .into_par_iter()
        .map(|i| {
            let scene = sample_scene(&study, seed, i).unwrap();
            let mut engine = Engine::new(&scene).unwrap();
            let rest = to_self_right(&mut engine).unwrap();
            let pose = engine.resting_on();
            engine.run_to_stop().unwrap();
            // The summary's `rest_pose` is the landing's rest, the one the self-right left.
            assert_eq!(engine.summary().rest_pose, pose, "sample {i}");
            (
                i,
                scene,
                rest,
                pose,
                engine.state(),
                engine.ledger().motor_work,
            )
        })
        .collect();
    let mut tally = [0usize; 4];
    for (i, scene, rest, pose, end, work) in runs {
        let p = scene.params();
        let l = p.spike_length;
        let what = format!("sample {i}");
        let lowest = tips(&rest, &SPIKES, l)
            .iter()
            .map(|t| t.y)
            .fold(f64::INFINITY, f64::min);
        let moved = end.position.x - rest.position.x;
        match pose {
            Some(RestPose::Stance) => {
                // Nothing to do: no motor work, no move.
                assert_on_hop_stance(&rest, &p, &what);
                // (measured 1e-13 m: the settling the phase waits for)
                assert!(
                    work == 0.0 && moved.abs() < 1e-9,
                    "{what}: {work} J, {moved} m"
                );
            }
            Some(RestPose::SpikeBody) => {
                // On the disk (centre of mass r up) and a tip (at the ground).
                assert!(
                    (rest.position.y - RADIUS).abs() < 1e-4,
                    "{what}: y {}",
                    rest.position.y
                );
                assert!(lowest.abs() < 1e-3 * l, "{what}: lowest tip at {lowest} m");
                // Over the tip, whichever side it is on (forward in 15, backward in 7),
                // lowered onto the pair: measured 0.224150–0.224151 m of 0.224308
                // (−0.16 mm); 5e-4 m bounds it.
                let expected = move_off_tip(&p);
                assert!(
                    (moved.abs() - expected).abs() < 5e-4,
                    "{what}: moved {moved} m, closed form {expected} m"
                );
            }
            other => panic!("{what}: a rest on {other:?} on flat ground at α = 30°"),
        }
        assert_on_hop_stance(&end, &p, &what);
        let k = match pose {
            Some(RestPose::Stance) => 0,
            Some(RestPose::Pair) => 1,
            Some(RestPose::SpikeBody) => 2,
            _ => 3,
        };
        tally[k] += 1;
    }
    // Both poses occur (measured: 8 stance, 22 spike_body of 30; the wide pair cannot hold
    // the disk off the ground, and the disk rolls on until a tip stops it).
    eprintln!("rest poses of {SAMPLES}: stance, pair, spike_body, body = {tally:?}");
    assert!(tally[0] > 0 && tally[2] > 0, "{tally:?}");
}

/// The rover at rest on the ground of `scene`'s engine at body angle `angle` (rad), its centre
/// of mass `height` m along the normal above the ground's point under `x`.
fn placed(scene: &Scene, x: f64, angle: f64, height: f64) -> Engine {
    let mut engine = Engine::new(scene).unwrap();
    let q = engine.ground().query(Vector::new(x, 1.0));
    engine.set_state(HopperState {
        position: q.point + q.normal * height,
        angle,
        velocity: Vector::ZERO,
        rate: 0.0,
        flywheel_rate: 0.0,
    });
    engine
}

#[test]
fn self_right_from_the_body_alone_rolls_the_disk_onto_a_tip_and_over_it() {
    let scene = load("scenes/drop_flat.ron", &SETS);
    let p = scene.params();
    let l = p.spike_length;
    // The middle of a 120° gap straight down: body angle −90°, the gap's spikes (30°, 150°)
    // at ±60° from the vertical, their tips r − l cos 60° = 8.4 mm up.
    let mut engine = placed(&scene, 0.0, -0.5 * PI, RADIUS);
    let rest = to_self_right(&mut engine).unwrap();
    let t0 = engine.time();
    assert_eq!(engine.resting_on(), Some(RestPose::Body));
    // Turned forward (clockwise) on the disk until the forward spike is arccos(r / l) from
    // the vertical: by 60° − arccos(r / l).
    let lowest = |s: &HopperState| {
        tips(s, &SPIKES, l)
            .iter()
            .map(|t| t.y)
            .fold(f64::INFINITY, f64::min)
    };
    while lowest(&engine.state()) > 1e-3 * l {
        engine.step().unwrap();
    }
    let touch = engine.state();
    let roll = PI / 3.0 - (RADIUS / l).acos();
    let turned = rest.angle - touch.angle;
    // The tip is caught 1e-3 l up, 1e-3 l / (l sin φ) = 1.2e-3 rad early: measured 1.20e-3
    // rad short; bound 2e-3 rad.
    assert!(
        (turned - roll).abs() < 2e-3,
        "turned {turned} rad, closed form {roll}"
    );
    // The disk slides: rolling at the tumble's rate ω* would need the centre of mass at
    // r ω* = 8.6 mm/s within the rate loop's 0.5 s, more than friction's μ g gives. Sliding
    // all the way, Coulomb's law moves it by ½ μ g t² at μ g t.
    let t = engine.time() - t0;
    let mu_g = scene.environment.contact.friction * p.gravity;
    let rolled = touch.position.x - rest.position.x;
    assert!(mu_g * t < RADIUS * touch.rate.abs(), "no longer sliding");
    // Measured −0.63 % in the distance and −0.32 % in the speed (the stick spring's first
    // stretch before the slide); bound 2 %.
    let slide = 0.5 * mu_g * t * t;
    assert!(
        (rolled / slide - 1.0).abs() < 0.02,
        "slid {rolled} m, Coulomb {slide} m"
    );
    let speed = touch.velocity.x / (mu_g * t);
    assert!((speed - 1.0).abs() < 0.02, "{} m/s", touch.velocity.x);
    engine.run_to_stop().unwrap();
    let end = engine.state();
    assert_on_hop_stance(&end, &p, "off the body");
    let json = hopsim::output::json::summary_json(&engine.summary()).unwrap();
    assert!(json.contains("\"rest_pose\": \"body\""), "{json}");
    let expected = rolled + move_off_tip(&p);
    let moved = end.position.x - rest.position.x;
    // Measured 0.226957 m of 0.227072 (−0.11 mm, as off a tip in the test above); 5e-4 m.
    assert!(
        (moved - expected).abs() < 5e-4,
        "moved {moved} m, closed form {expected} m"
    );
}

/// The torque a self-right's error names (N·m).
fn named_torque(err: SimError) -> f64 {
    let SimError::Maneuver { reason, .. } = err else {
        panic!("{err}");
    };
    let number = reason.rsplit("= ").next().unwrap().trim_end_matches(" N·m");
    number.parse().unwrap_or_else(|_| panic!("{reason}"))
}

#[test]
fn a_motor_too_weak_for_a_rest_on_a_tip_and_the_body_names_the_torque_statics_needs() {
    for slope in [0.0, -10.0f64] {
        let slope_set = format!("environment.slope_deg={slope}");
        let mut sets = SETS.to_vec();
        sets.extend(["maneuver.motor.max_torque=1.5e-3", &slope_set]);
        let scene = load("scenes/drop_flat.ron", &sets);
        let p = scene.params();
        let (l, beta) = (p.spike_length, p.slope);
        // On the disk with the forward spike of the gap touching (l cos φ = r in the slope's
        // frame); on the slope (falling towards +x) the disk rolls down onto it anyway.
        let touch = (RADIUS / l).acos();
        let angle = beta - 0.5 * PI - (PI / 3.0 - touch);
        let mut engine = placed(&scene, 0.0, angle, RADIUS);
        let err = engine.run_to_stop().unwrap_err();
        let rest = engine.state();
        assert_eq!(engine.resting_on(), Some(RestPose::SpikeBody));
        // m g × the lever about the tip: from the state, the lowest tip's horizontal offset;
        // in closed form, the tip √(l² − r²) down the slope from the disk's contact and the
        // centre of mass r along the normal: |−r sin β − √(l² − r²) cos β| horizontally.
        let weight = p.mass * p.gravity;
        let tip = tips(&rest, &SPIKES, l)
            .into_iter()
            .min_by(|a, b| a.y.total_cmp(&b.y))
            .unwrap();
        let from_state = weight * (rest.position.x - tip.x).abs();
        let d = (l * l - RADIUS * RADIUS).sqrt();
        let closed = weight * (RADIUS * beta.sin() + d * beta.cos()).abs();
        let named = named_torque(err);
        // The message prints 7 digits (5e-7 relative). At rest the disk has rolled a little
        // off the tip (it carries nothing on flat ground), the tip tens of µm up, within the
        // touch test's 1e-3 l: measured 2.0e-4 from the closed form; bound 1e-3.
        assert!(
            (named / from_state - 1.0).abs() < 1e-6,
            "{named} vs {from_state}"
        );
        assert!(
            (named / closed - 1.0).abs() < 1e-3,
            "β = {slope}°: {named} vs {closed}"
        );
        // A motor between the slope's need (1.63e-3 N·m) and the flat ground's (1.87e-3)
        // rights the rover on the slope only.
        let between = "maneuver.motor.max_torque=1.75e-3";
        sets.push(between);
        let scene = load("scenes/drop_flat.ron", &sets);
        let mut engine = placed(&scene, 0.0, angle, RADIUS);
        let righted = to_self_right(&mut engine).and_then(|rest| {
            engine.run_to_stop()?;
            Ok(rest)
        });
        assert_eq!(righted.is_ok(), slope != 0.0, "β = {slope}°: {righted:?}");
        if let Ok(rest) = righted {
            // On the stance pair's mirror, its bisector along the normal: a body angle of
            // β + π (measured within 1e-9 rad), at rest, having moved from over the disk's
            // contact P + r n to over the pair's middle P + (√(l² − r²) + l sin α) t
            // + l cos α n: horizontally (√(l² − r²) + l sin α) cos β − (l cos α − r) sin β.
            let end = engine.state();
            let off = end.angle - beta - PI * ((end.angle - beta) / PI).round();
            assert!(off.abs() < 1e-3, "β = {slope}°: angle {}", end.angle);
            assert!(end.rate.abs() < 1e-3 && end.velocity.length() < 1e-4);
            let a = p.spike_angle;
            let expected = (d + l * a.sin()) * beta.cos() - (l * a.cos() - RADIUS) * beta.sin();
            let moved = end.position.x - rest.position.x;
            // Measured 0.23170 m of 0.23012 (+1.6 mm: down the slope the pair rocks up to 11° before
            // it settles, and its tips slide); 5e-3 m bounds it.
            assert!(
                (moved - expected).abs() < 5e-3,
                "moved {moved} m, closed form {expected}"
            );
        }
    }
}
