//! A stance start on damped spikes (`hopper.spike_suspension` without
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
        // Measured: 1.7e-18 m off (round-off); bound 1e-12 m.
        assert!(
            (travel - x).abs() < 1e-12,
            "tip {i}: {travel} m, closed form {x} m"
        );
    }
    // The centre sits x cos α lower than on rigid spikes, level (the ground's sag m g / 2K is
    // the same under each tip either way). Measured: 1.2e-17 m off, 0 rad; bounds 1e-12.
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
    // Over 3 s (30,000 steps) from the start, measured: the speed at most 1.25e-5 m/s and
    // the height within 1.25e-6 m, as on rigid spikes from the same start (the step's offset
    // from the continuous equilibrium: gravity's half kicks against the ground's damper), the
    // travel within 1.2e-10 m of x, the rate 3.5e-13 rad/s. A start that left out the springs'
    // sag would fall x cos α = 10 mm, at up to x cos α √(2 k cos² α / m) = 4.7e-2 m/s
    // undamped. Bounds 2.5e-5 m/s, 2.5e-6 m, 5e-10 m, 1e-10 rad/s (margins ×2, ×2, ×4, ×280).
    assert!(speed < 2.5e-5, "speed {speed} m/s");
    assert!(rise < 2.5e-6, "height moved {rise} m");
    assert!(drift < 5e-10, "travel off x by {drift} m");
    assert!(rate < 1e-10, "rate {rate} rad/s");
}

/// The hop of `scene` to its first touchdown: its summary, the largest spike travel (m) and
/// the ledger's largest drift from its start (J).
fn hop(scene: &Scene) -> (hopsim::Summary, f64, f64) {
    let mut engine = Engine::new(scene).unwrap();
    let start = engine.ledger().total();
    let (mut most, mut drift) = (0.0_f64, 0.0_f64);
    engine.set_step_limit(10_000_000);
    while engine.summary().touchdowns.is_none_or(|t| t.is_empty()) {
        engine.step().unwrap();
        most = engine.spike_travel().iter().cloned().fold(most, f64::max);
        drift = drift.max((engine.ledger().total() - start).abs());
    }
    (engine.summary(), most, drift)
}

/// `hopper.spike_suspension` set to `law` (RON) on the Table 1 hop, with `sets`.
fn suspended(law: &str, sets: &[&str]) -> Scene {
    let law = format!("hopper.spike_suspension={law}");
    let mut all = sets.to_vec();
    all.push(&law);
    load(HOP, &all)
}

#[test]
fn a_hop_from_stiff_spike_springs_is_the_rigid_hop_and_a_soft_one_differs() {
    let (rigid, _, _) = hop(&load(HOP, &[]));
    let off = |s: &hopsim::Summary| {
        (
            (s.hop_angle_deg - rigid.hop_angle_deg).abs(),
            (s.hop_speed_mps / rigid.hop_speed_mps - 1.0).abs(),
        )
    };
    // A preload above every axial load of the stride: the spikes never leave full extension.
    let law = "Some((stiffness: 1.0e6, damping: 10.0, stroke: 0.04, preload: 100.0))";
    let (held, most, _) = hop(&suspended(law, &[]));
    assert_eq!(most, 0.0, "the held spikes moved {most} m");
    let (angle, speed) = off(&held);
    // Measured: 0.0096° and 5.7e-5 of the rigid hop's 44.98° and 0.9895 m/s (the series
    // row's ground spring read at the step's middle, the rigid one's at its start); 0.0010° at
    // dt = 1e-5 s. Bounds 0.03° and 2e-4 (margins ×3, ×3.5).
    assert!(angle < 0.03 && speed < 2e-4, "off by {angle}° and {speed}");
    // With the preload at 0.1 N the springs give: the hop tends to the rigid one as k grows.
    // Measured: 4.97° (k = 200 N/m), 4.82°, 3.52°, 0.77°, 0.047° (k = 1e6 N/m); the ground's
    // K = 1e4 N/m in series stiffens the tip only when k is well above it.
    let mut last = f64::INFINITY;
    for k in [200.0, 1e3, 1e4, 1e5, 1e6] {
        let law = format!("Some((stiffness: {k:?}, damping: 10.0, stroke: 0.04, preload: 0.1))");
        let (s, _, _) = hop(&suspended(&law, &[]));
        let (angle, _) = off(&s);
        assert!(
            angle < last,
            "k = {k} N/m: {angle}° off, {last}° at the softer k"
        );
        last = angle;
        if k == 200.0 {
            // The soft spike stays in the ground longer as its spring extends after the
            // brake: the body turns further before it lets go.
            assert!(angle > 2.0, "soft spikes only {angle}° off the rigid hop");
        }
    }
    assert!(last < 0.1, "k = 1e6 N/m: {last}° off the rigid hop");
}

#[test]
fn a_hop_from_a_sagging_stance_keeps_its_ledger_to_the_step_error() {
    // The heavy stance (x = 14.3 mm, the springs holding 2 (P x + ½ k x²) = 0.013 J at the
    // start) hopping at 5000 rpm under a 6 N·m brake, at two steps.
    let law = "Some((stiffness: 50.0, damping: 5.0, stroke: 0.04, preload: 0.1))";
    let drift = |dt: &str| {
        let sets = ["environment.gravity=1.0", dt];
        let scene = suspended(law, &sets);
        let (s, most, drift) = hop(&scene);
        (s, most, drift)
    };
    let heavy = heavy_stance();
    let (h, g) = (&heavy.hopper, heavy.environment.gravity);
    let s = h.spike_suspension.unwrap();
    let x = (0.5 * h.mass * g * h.spike_angle_deg.to_radians().cos() - s.preload) / s.stiffness;
    let stored = 2.0 * (s.preload * x + 0.5 * s.stiffness * x * x);
    let (hop1, most, coarse) = drift("simulation.dt=1e-4");
    let (_, _, fine) = drift("simulation.dt=3e-5");
    assert!(
        hop1.hop_speed_mps > 0.5 && most > x,
        "{} m/s, travel {most} m",
        hop1.hop_speed_mps
    );
    // Measured: 2.67e-4 J at dt = 1e-4 s (2.0 % of the springs' start energy; 8.4e-5 J on
    // rigid spikes), 8.0e-5 J at 3e-5 s: first order in the step (ratio 3.3 for 3.33), the
    // step's error, where an energy the ledger left out would stay. Bounds 3 % of it (margin
    // ×1.5) and a ratio above 2.5.
    assert!(coarse < 0.03 * stored, "drift {coarse} J of {stored} J");
    assert!(
        coarse / fine > 2.5,
        "drift {coarse} J, then {fine} J at 0.3 the step"
    );
}

#[test]
fn the_stance_start_on_a_suspension_is_accepted_and_the_rigid_models_say_theirs_are_rigid() {
    use hopsim::Model;
    // Refused before (a start in flight was required); now a scene like any other.
    let scene = suspended(
        "Some((stiffness: 200.0, damping: 10.0, stroke: 0.04, preload: 0.1))",
        &[],
    );
    for model in [Model::Analytic, Model::Reduced] {
        let notes = hopsim::study::run(&scene, model).unwrap().summary.notes;
        assert!(
            notes
                .iter()
                .any(|n| n.contains("rigid") && n.contains("hopper.spike_suspension")),
            "{model:?}: {notes:?}"
        );
    }
    let engine = hopsim::study::run(&scene, Model::Engine).unwrap().summary;
    assert!(
        engine.notes.iter().all(|n| !n.contains("rigid")),
        "{:?}",
        engine.notes
    );
    let comparison = hopsim::study::compare(&scene).unwrap();
    for (label, assumptions) in &comparison.assumptions {
        assert!(
            assumptions
                .iter()
                .any(|a| a.starts_with("rigid spikes vs suspension")),
            "{label}: {assumptions:?}"
        );
    }
    // Rigid spikes: no such note or assumption.
    let rigid = hopsim::study::compare(&load(HOP, &[])).unwrap();
    for (label, assumptions) in &rigid.assumptions {
        assert!(
            assumptions.iter().all(|a| !a.contains("suspension")),
            "{label}"
        );
    }
}
