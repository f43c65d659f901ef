//! Skips: after the first liftoff of a stride below τ* the brake still spins the body and its
//! spikes may strike the ground again before the launch (DESIGN.md §2). The engine's skip count
//! and launch are checked against tip heights computed here from the trajectory's pose columns
//! and the Rhombus geometry alone.

use hopsim::scene::{Override, Scene};
use hopsim::{RunOutput, Trajectory};
use std::path::Path;

/// Table 1 on flat ground at μ = 10 with the given brake torque (N·m), gravity (m/s²) and α (°),
/// a trajectory row every step, to the first touchdown after the launch.
fn run(torque: f64, gravity: f64, alpha: f64) -> RunOutput {
    let sets = [
        format!("maneuver.brake.torque={torque}"),
        format!("environment.gravity={gravity}"),
        format!("hopper.spike_angle_deg={alpha}"),
        "environment.contact.friction=10.0".to_string(),
        "simulation.output_interval=Some(1e-4)".to_string(),
        "simulation.stop=FirstTouchdown".to_string(),
    ];
    let sets: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &sets).unwrap();
    hopsim::engine::simulate(&scene).unwrap()
}

/// Per row: time (s) and each tip's height above the flat ground (m), from the centre of mass
/// (x_m, y_m), the rotation angle_deg and the spikes at ±α about the down and the up axis.
fn tip_heights(tr: &Trajectory, alpha_deg: f64, l: f64) -> Vec<(f64, [f64; 4])> {
    let (t, y, a) = (
        tr.column("t_s").unwrap(),
        tr.column("y_m").unwrap(),
        tr.column("angle_deg").unwrap(),
    );
    let alpha = alpha_deg.to_radians();
    let down = [
        alpha,
        -alpha,
        std::f64::consts::PI - alpha,
        std::f64::consts::PI + alpha,
    ];
    tr.rows
        .iter()
        .map(|r| {
            let theta = r[a].to_radians();
            // Spike at φ from the down axis, body turned by θ: its tip lies −l cos(φ + θ) below
            // the centre.
            (r[t], down.map(|phi| r[y] - l * (phi + theta).cos()))
        })
        .collect()
}

/// Times at which some tip passes from above the ground to on or in it.
fn strikes(heights: &[(f64, [f64; 4])]) -> Vec<f64> {
    heights
        .windows(2)
        .filter(|w| (0..4).any(|i| w[0].1[i] > 0.0 && w[1].1[i] <= 0.0))
        .map(|w| w[1].0)
        .collect()
}

#[test]
fn tip_strikes_between_first_liftoff_and_launch_are_counted_as_skips() {
    // τ̄ = 0.5 N·m at 0.3 m/s², α = 30°: the brake still spins the body when a spike strikes
    // (the case once taken for a launch and a landing, its tips having cleared l/2 for an
    // instant); τ̄ = 2 N·m at 1 m/s², α = 30°: the locked body, still turning, strikes
    // once after the brake stopped.
    for (torque, gravity, alpha) in [(0.5, 0.3, 30.0), (2.0, 1.0, 30.0)] {
        let out = run(torque, gravity, alpha);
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
        // The launch's flight ends at the landing: no strike in between, and the first one after
        // the launch is the landing, to a step.
        let landing = sum.touchdowns.as_ref().unwrap()[0].time_s;
        let next = strikes.iter().copied().find(|&t| t > launch).unwrap();
        assert!((next - landing).abs() <= 2e-4, "{case}");
    }
}
