//! Multi-hop traverses: hops, self-rights and tumbles chained to a goal, against
//! the Eq 30 range, the spike pitch 2 l sin α and the bookkeeping of the primitives.

use crate::util::{hopsim, load};
use hopsim::scene::{Scene, SceneError};
use hopsim::study::{Aim, PrimitiveKind, Traverse, TraverseOptions, traverse};
use hopsim::{Error, analytic};

const FLAT: &str = "scenes/landing_flat.ron";

/// The centre of mass's abscissa at the scene's start: the forward tip at `start_x`, the
/// centre l sin α behind it on the flat.
fn start_x(s: &Scene) -> f64 {
    let p = s.params();
    s.environment.start_x - p.spike_length * p.spike_angle.sin()
}

fn pitch(s: &Scene) -> f64 {
    let p = s.params();
    2.0 * p.spike_length * p.spike_angle.sin()
}

fn run(s: &Scene, goal: f64, max_hops: usize) -> Traverse {
    run_within(s, goal, None, max_hops)
}

fn run_within(s: &Scene, goal: f64, tolerance: Option<f64>, max_hops: usize) -> Traverse {
    let options = TraverseOptions {
        goal,
        tolerance,
        max_hops,
        aim: Aim::Predicted,
    };
    traverse(s, &options).expect("traverse")
}

/// Each primitive starts where and when the last ended; times grow; and the displacements
/// add up to the whole move. The stitched trajectory is checked at each primitive's end
/// against the primitive's own end (x relative to the first origin, the flat's start_x).
fn check_chain(s: &Scene, t: &Traverse) {
    let x0 = start_x(s);
    let mut x = x0;
    let mut time = 0.0;
    for p in &t.primitives {
        // Measured exactly equal on the plane; 1e-9 m leaves room for round-off.
        assert!((p.x_start_m - x).abs() < 1e-9, "{p:?} after x = {x}");
        assert_eq!(p.start_s, time, "{p:?}");
        assert!(p.end_s > p.start_s, "{p:?}");
        x = p.x_end_m;
        time = p.end_s;
    }
    let moved: f64 = t.primitives.iter().map(|p| p.x_end_m - p.x_start_m).sum();
    assert!(
        (moved - (t.final_x_m - x0)).abs() < 1e-9,
        "{moved} vs {}",
        t.final_x_m - x0
    );
    assert_eq!(t.time_s, time);
    let traj = &t.trajectory;
    let (it, ix) = (traj.index("t_s").unwrap(), traj.index("x_m").unwrap());
    let last = traj.rows.last().unwrap();
    // The last row is the rest at the end: its time and centre as the summary's.
    assert!((last[it] - t.time_s).abs() < 1e-9);
    assert!((last[ix] + t.origin.x - t.final_x_m).abs() < 1e-9);
    assert!(traj.rows.windows(2).all(|w| w[1][it] >= w[0][it]));
}

#[test]
fn a_traverse_of_two_eq30_ranges_reaches_the_goal_in_few_hops() {
    let s = load(FLAT, &[]);
    // Eq 30's hop at the scene's 1500 rpm: 17.8 m on Phobos.
    let range = analytic::summarize(&s).unwrap().range_flat_m;
    let goal = start_x(&s) + 2.0 * range;
    let t = run(&s, goal, 10);
    assert!(t.reached, "{:?}", t.reason);
    let tolerance = pitch(&s);
    assert!(t.final_distance_m <= tolerance, "{}", t.final_distance_m);
    assert!((t.final_x_m - goal).abs() == t.final_distance_m);
    // Measured 3 hops (28.6, 3.5, 3.4 m, ending 0.187 m short: the landings' rebounds carry
    // 0–30 m past the ballistic range, so the first aim is cut short); 6 leaves room for a
    // changed contact.
    assert!(t.hops >= 2 && t.hops <= 6, "{} hops", t.hops);
    check_chain(&s, &t);
    // Each hop draws ½ I_f ω_f² to spin up (the brake then dissipates what the hop does not
    // keep); the sum over the hops is the traverse's motor energy.
    let i_f = s.params().flywheel_inertia;
    let spin: f64 = t
        .primitives
        .iter()
        .map(|p| 0.5 * i_f * (p.flywheel_rpm * std::f64::consts::PI / 30.0).powi(2))
        .sum();
    assert!(
        (t.motor_energy_J / spin - 1.0).abs() < 1e-12,
        "{} vs {spin}",
        t.motor_energy_J
    );
}

#[test]
fn a_goal_one_pitch_ahead_is_reached_by_one_tumble_of_the_pitch() {
    let s = load(FLAT, &[]);
    let goal = start_x(&s) + pitch(&s);
    // A tolerance of a fifth of the pitch: the start (one pitch away) is not within it.
    let t = run_within(&s, goal, Some(0.2 * pitch(&s)), 10);
    assert!(
        t.reached && t.hops == 0 && t.tumbles == 1,
        "{:?} {:?}",
        t.reason,
        t.primitives
    );
    let p = &t.primitives[0];
    assert_eq!(p.kind, PrimitiveKind::Tumble);
    // 2 l sin α = 0.2376 m; the tumble test's 5e-4 m (the landing's rebound on the next pair).
    assert!((p.x_end_m - p.x_start_m - pitch(&s)).abs() < 5e-4, "{p:?}");
    assert!(p.motor_energy_J > 0.0);
    check_chain(&s, &t);
}

#[test]
fn a_goal_behind_or_beyond_the_hops_allowed_is_not_reached_with_a_reason() {
    let s = load(FLAT, &[]);
    let behind = run(&s, start_x(&s) - 2.0, 10);
    assert!(!behind.reached && behind.primitives.is_empty());
    assert!(
        behind.reason.as_deref().unwrap().contains("behind"),
        "{:?}",
        behind.reason
    );
    assert!((behind.final_distance_m - 2.0).abs() < 1e-12);
    let far = run(&s, start_x(&s) + 40.0, 1);
    assert!(!far.reached && far.hops == 1, "{:?}", far.primitives);
    assert!(
        far.reason.as_deref().unwrap().contains("--max-hops"),
        "{:?}",
        far.reason
    );
    check_chain(&s, &far);
}

#[test]
fn traverse_flags_out_of_range_name_the_flag() {
    let s = load(FLAT, &[]);
    let cases = [
        (f64::NAN, None, 10, "--goal"),
        (1.0, Some(-1.0), 10, "--tolerance"),
        (1.0, Some(0.0), 10, "--tolerance"),
        (1.0, None, 0, "--max-hops"),
    ];
    for (goal, tolerance, max_hops, flag) in cases {
        let options = TraverseOptions {
            goal,
            tolerance,
            max_hops,
            aim: Aim::Predicted,
        };
        match traverse(&s, &options) {
            Err(Error::Scene(SceneError::Invalid { fields, .. })) => assert_eq!(fields[0], flag),
            other => panic!("{flag}: {other:?}"),
        }
    }
}

#[test]
fn traverse_cli_prints_the_contract_keys_and_fails_on_a_bad_flag() {
    let out = hopsim(&["traverse", FLAT, "--goal", "0.2", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "reached",
        "hops",
        "tumbles",
        "self_rights",
        "time_s",
        "motor_energy_J",
        "final_x_m",
        "final_distance_m",
        "primitives",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    let p = &v["primitives"][0];
    for key in [
        "kind",
        "start_s",
        "end_s",
        "x_start_m",
        "x_end_m",
        "flywheel_rpm",
    ] {
        assert!(p.get(key).is_some(), "{key}");
    }
    let bad = hopsim(&["traverse", FLAT, "--goal", "1", "--tolerance", "-1"]);
    assert!(!bad.status.success() && bad.stdout.is_empty());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--tolerance"));
}

#[test]
fn a_landing_on_a_wide_pair_is_self_righted_before_the_next_hop() {
    // α = 30°: the Rhombus's pairs alternate 60° (hop stances) and 120°; the first hop to
    // rest (measured 15.5 m at 1111 rpm) lands on a wide pair.
    let s = load(FLAT, &["hopper.spike_angle_deg=30.0"]);
    let t = run(&s, start_x(&s) + 20.0, 10);
    assert!(
        t.reached && t.self_rights >= 1,
        "{:?} {:?}",
        t.reason,
        t.primitives
    );
    let p = s.params();
    let (l, a) = (p.spike_length, p.spike_angle);
    // One roll off the wide pair onto a hop stance: the centre of mass, over each pair's
    // middle at rest, moves by the half-chords l sin(90° − α) + l sin α = 0.2295 m. Measured
    // 0.22883 m (−6.6e-4: the landing's rest is not quite centred); 2e-3 m bounds it.
    let half_chords = l * ((0.5 * std::f64::consts::PI - a).sin() + a.sin());
    for r in t
        .primitives
        .iter()
        .filter(|p| p.kind == PrimitiveKind::SelfRight)
    {
        let moved = r.x_end_m - r.x_start_m;
        assert!(
            (moved - half_chords).abs() < 2e-3,
            "{moved} vs {half_chords}"
        );
        assert!(r.motor_energy_J > 0.0 && r.flywheel_rpm == 0.0);
    }
    check_chain(&s, &t);
}

#[test]
fn a_self_right_the_motor_cannot_do_ends_the_traverse_not_reached() {
    // α = 30°: the first hop rests on a wide pair (above). A motor of 1.5e-3 N·m cannot tip
    // the body off it: that takes m g × lever, the centre of mass over the pair's middle
    // l sin(90° − α) from the forward tip, = 1.94e-3 N·m.
    let s = load(
        FLAT,
        &[
            "hopper.spike_angle_deg=30.0",
            "maneuver.motor.max_torque=1.5e-3",
        ],
    );
    let t = run(&s, start_x(&s) + 20.0, 10);
    let reason = t.reason.as_deref().unwrap_or_default();
    assert!(
        !t.reached && reason.contains("self-right after hop 1"),
        "{reason}"
    );
    let p = s.params();
    let needed =
        p.mass * p.gravity * p.spike_length * (0.5 * std::f64::consts::PI - p.spike_angle).sin();
    assert!(needed > 1.5e-3, "{needed}");
    assert!(reason.contains("cannot tip"), "{reason}");
    // The hop is booked, the failed self-right is not: the rover ends where the hop rested.
    assert_eq!((t.hops, t.self_rights), (1, 0), "{:?}", t.primitives);
    assert_eq!(t.final_x_m, t.primitives[0].x_end_m);
    check_chain(&s, &t);
}

#[test]
fn the_dispersion_aim_plans_the_first_touchdown_short_by_the_travel_ratio() {
    let s = load(FLAT, &[]);
    let goal = start_x(&s) + 35.0;
    let first_rpm = |aim: Aim| {
        let options = TraverseOptions {
            goal,
            tolerance: None,
            max_hops: 1,
            aim,
        };
        let t = traverse(&s, &options).expect("traverse");
        assert_eq!(t.hops, 1, "{:?}", t.primitives);
        t.primitives[0].flywheel_rpm
    };
    let ballistic = first_rpm(Aim::Ballistic);
    // R = 0 is the ballistic aim itself.
    let none = first_rpm(Aim::Dispersion { travel_ratio: 0.0 });
    assert_eq!(none, ballistic);
    // R = 1 aims half the distance: ω_f ∝ √d (Eq 30), so 1/√2 of the ballistic aim's speed.
    // Measured 0.70668, 0.06 % under (the engine's constant-brake launch is not quite Eq 30's);
    // 1 % leaves room for a changed contact.
    let half = first_rpm(Aim::Dispersion { travel_ratio: 1.0 });
    let ratio = half / ballistic;
    assert!(
        (ratio - 0.5_f64.sqrt()).abs() < 0.01 * 0.5_f64.sqrt(),
        "{ratio}"
    );
}

#[test]
fn tumbles_alternating_across_a_goal_nearer_than_half_a_pitch_end_within_three_tumbles() {
    // `--goal 0.02 --tolerance 0.05` never ended: from x0 = −0.1188 m the tumbles alternate
    // between x0 and x0 + 2 l sin α = 0.1188 m, 0.139 m and 0.099 m from the goal, and each
    // nearer one reset the give-up counter. Counted against the nearest distance yet, the
    // first tumble gains, the next two do not: three tumbles, the rover one pitch ahead.
    let s = load(FLAT, &[]);
    let t = run_within(&s, 0.02, Some(0.05), 10);
    assert!(!t.reached, "{t:?}");
    assert_eq!((t.hops, t.tumbles), (0, 3), "{:?}", t.reason);
    let ahead = start_x(&s) + pitch(&s);
    // 5e-4 m: the landing's rebound on the next pair, as above.
    assert!((t.final_x_m - ahead).abs() < 5e-4, "{}", t.final_x_m);
    let reason = t.reason.as_deref().unwrap();
    assert!(
        reason.contains("no longer bring the rover nearer"),
        "{reason}"
    );
    assert!(t.tumbles <= hopsim::study::MAX_TUMBLES);
    check_chain(&s, &t);
}
