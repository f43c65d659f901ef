//! A stance start on damped spikes (issue 9, `hopper.spike_suspension` without
//! `environment.start_height`): the static sag against its closed form, the start held as an
//! equilibrium, the hop's stiff limit against rigid spikes and the ledger of a soft one.

use crate::util::load;
use hopsim::engine::Engine;
use hopsim::scene::Scene;

const HOP: &str = "scenes/hedgehog_phobos.ron";

/// The Table 1 Hedgehog on flat ground under g = 1 m/s² (each stance tip carries m g / 2 =
/// 1.15 N, 0.81 N along its spike, eight times the preload), flywheel at rest, on springs of
/// k = 50 N/m, c = 5 N·s/m, 40 mm stroke, P = 0.1 N: the closed form's x is 14.3 mm.
fn heavy_stance() -> Scene {
    load(
        HOP,
        &[
            "environment.gravity=1.0",
            "maneuver.flywheel_rpm=0",
            "simulation.stop=Time(3.0)",
            "hopper.spike_suspension=Some((stiffness: 50.0, damping: 5.0, stroke: 0.04, \
             preload: 0.1))",
        ],
    )
}

#[test]
fn a_stance_on_springs_sags_by_the_closed_form_and_holds_still() {
    let scene = heavy_stance();
    let rigid = {
        let mut file = scene.file().clone();
        file.hopper.spike_suspension = None;
        scene.revise(file, "rigid").unwrap()
    };
    let (h, e) = (&scene.hopper, &scene.environment);
    let law = h.spike_suspension.unwrap();
    let alpha = h.spike_angle_deg.to_radians();
    // Each tip's vertical ground force m g / 2 has the part m g cos α / 2 along the spike
    // (the guide takes the rest); the spring carries it above the preload.
    let x = (0.5 * h.mass * e.gravity * alpha.cos() - law.preload) / law.stiffness;
    assert!(x > 0.01 && x < law.stroke, "x = {x} m");
    let mut engine = Engine::new(&scene).unwrap();
    let base = Engine::new(&rigid).unwrap().state();
    let start = engine.state();
    for (i, travel) in engine.spike_travel()[..2].iter().enumerate() {
        // Measured: equal to 1e-17 m (round-off); bound 1e-12 m.
        assert!(
            (travel - x).abs() < 1e-12,
            "tip {i}: {travel} m, closed form {x} m"
        );
    }
    // The centre sits x cos α lower than on rigid spikes, level, above the same point (the
    // ground's sag m g / 2K is the same under each tip either way). Measured: 1e-17 m,
    // 0 rad; bounds 1e-12.
    let sag = base.position.y - start.position.y;
    assert!((sag - x * alpha.cos()).abs() < 1e-12, "sag {sag} m");
    assert!(start.angle.abs() < 1e-12, "tilt {} rad", start.angle);
    let (mut speed, mut rate, mut drift, mut rise) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    while engine.time() < 3.0 {
        engine.step().unwrap();
        let s = engine.state();
        speed = speed.max(s.velocity.length());
        rate = rate.max(s.rate.abs());
        rise = rise.max((s.position.y - start.position.y).abs());
        for travel in &engine.spike_travel()[..2] {
            drift = drift.max((travel - x).abs());
        }
    }
    // Over 3 s (30,000 steps) from the start, measured: the speed at most 5.2e-5 m/s, the
    // height within 6.3e-6 m, the travel within 2.7e-8 m of x, the rate 3.5e-13 rad/s: the
    // step's own offset from the continuous equilibrium (gravity's half kicks against the
    // dampers; on rigid spikes the same start shows 1.25e-5 m/s and 1.25e-6 m). A start that
    // left out the springs' sag would fall x cos α = 10 mm, at up to x cos α √(2 k cos² α / m)
    // = 4.7e-2 m/s undamped. Bounds 1e-4 m/s,
    // 1e-5 m, 1e-7 m, 1e-10 rad/s (margins ×1.9, ×1.6, ×3.7, ×280).
    assert!(speed < 1e-4, "speed {speed} m/s");
    assert!(rise < 1e-5, "height moved {rise} m");
    assert!(drift < 1e-7, "travel off x by {drift} m");
    assert!(rate < 1e-10, "rate {rate} rad/s");
}
