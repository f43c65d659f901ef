//! Skips: after the first liftoff of a stride below τ* the brake still spins the body and its
//! spikes may strike the ground again before the launch (the book's models chapter). The engine's liftoff,
//! skip count and launch are checked against tip heights computed here from the trajectory's
//! pose columns and the Rhombus geometry alone.

use hopsim::scene::{Override, Scene};
use hopsim::{RunOutput, Trajectory};
use std::path::Path;

/// Table 1 on flat ground at μ = 10 with the given brake torque (N·m), flywheel speed (rpm),
/// gravity (m/s²) and α (°), a trajectory row every step, for 2 s.
fn run(torque: f64, rpm: f64, gravity: f64, alpha: f64) -> RunOutput {
    let sets = [
        format!("maneuver.brake.torque={torque}"),
        format!("maneuver.flywheel_rpm={rpm}"),
        format!("environment.gravity={gravity}"),
        format!("hopper.spike_angle_deg={alpha}"),
        "environment.contact.friction=10.0".to_string(),
        "simulation.output_interval=Some(1e-4)".to_string(),
        "simulation.stop=Time(2.0)".to_string(),
    ];
    let sets: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &sets).unwrap();
    hopsim::engine::simulate(&scene).unwrap()
}

/// Per row: time (s) and each tip's height above the flat ground (m), from the centre of mass
/// (y_m), the rotation angle_deg and the spikes at ±α about the down and the up axis.
fn tip_heights(tr: &Trajectory, alpha_deg: f64, l: f64) -> Vec<(f64, [f64; 4])> {
    let alpha = alpha_deg.to_radians();
    let pi = std::f64::consts::PI;
    let down = [alpha, -alpha, pi - alpha, pi + alpha];
    let t = tr.column("t_s").unwrap();
    let y = tr.column("y_m").unwrap();
    let a = tr.column("angle_deg").unwrap();
    t.zip(y)
        .zip(a)
        .map(|((t, y), a)| {
            let theta = a.to_radians();
            // Spike at φ from the down axis, body turned by θ: its tip lies l cos(φ + θ) below
            // the centre.
            (t, down.map(|phi| y - l * (phi + theta).cos()))
        })
        .collect()
}

fn clear(h: &[f64; 4]) -> bool {
    h.iter().all(|&z| z > 0.0)
}

/// Times at which a tip reaches the ground after a flight: some row since the previous strike
/// (or since t = 0) had every tip above the ground.
fn strikes(heights: &[(f64, [f64; 4])]) -> Vec<f64> {
    let mut free = false;
    let mut out = Vec::new();
    for w in heights.windows(2) {
        if free && w[0].0 > 0.0 && (0..4).any(|i| w[0].1[i] > 0.0 && w[1].1[i] <= 0.0) {
            out.push(w[1].0);
            free = false;
        }
        free |= w[1].0 > 0.0 && clear(&w[1].1);
    }
    out
}

#[test]
fn tip_strikes_between_first_liftoff_and_launch_are_counted_as_skips() {
    // τ̄ = 0.5 N·m at 0.3 m/s², α = 30°: a spike strikes while the brake still spins the body
    // (once taken for a launch and a landing, the tips having cleared l/2 for an instant);
    // τ̄ = 2 N·m at 1 m/s², α = 30°: the locked body, still turning, strikes once after the
    // brake stopped.
    for (torque, gravity, alpha) in [(0.5, 0.3, 30.0), (2.0, 1.0, 30.0)] {
        let out = run(torque, 5000.0, gravity, alpha);
        let sum = &out.summary;
        let heights = tip_heights(&out.trajectory, alpha, 0.168);
        let first = sum.first_liftoff_s.unwrap();
        let launch = sum.stride_duration_s;
        let strikes = strikes(&heights);
        let skips: Vec<f64> = strikes
            .iter()
            .copied()
            .filter(|&t| t > first && t < launch)
            .collect();
        let case = format!("τ̄ {torque}, g {gravity}, α {alpha}: strikes {strikes:?}, {sum:?}");
        assert!(!skips.is_empty(), "{case}");
        assert!(first < launch, "{case}");
        assert_eq!(sum.skips, Some(skips.len()), "{case}");
        // The first liftoff (the push's zero crossing) precedes the first row with all tips out.
        let out_at = heights
            .iter()
            .find(|(t, h)| *t > 0.0 && clear(h))
            .unwrap()
            .0;
        assert!(first <= out_at, "{case}");
        // The launch's flight ends at the landing: the first strike after the launch, to a step.
        let landing = sum.touchdowns.as_ref().unwrap()[0].time_s;
        let next = strikes.iter().copied().find(|&t| t > launch).unwrap();
        assert!((next - landing).abs() <= 2e-4, "{case}");
    }
}

#[test]
fn a_push_dropout_with_a_tip_still_in_the_ground_is_no_liftoff_and_no_skip() {
    // 2 N·m at 2000 rpm under 1 m/s²: the body rocks on its stance without a tip ever leaving
    // the ground, but the damper's cut-off zeroes the push for a step (once a liftoff and a skip).
    let out = run(2.0, 2000.0, 1.0, 45.0);
    let heights = tip_heights(&out.trajectory, 45.0, 0.168);
    let dropout = out
        .trajectory
        .column("contacts")
        .unwrap()
        .zip(&heights)
        .any(|(contacts, (t, h))| *t > 0.0 && contacts == 0.0 && !clear(h));
    assert!(dropout, "the scene no longer has a push dropout");
    assert!(heights.iter().all(|(t, h)| *t <= 0.0 || !clear(h)));
    assert_eq!(out.summary.first_liftoff_s, None, "{:?}", out.summary);
    assert_eq!(out.summary.skips, Some(0), "{:?}", out.summary);
}
