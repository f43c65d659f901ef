//! The stable-step check (`contact_step_limit`) under each contact law: Hunt–Crossley's C is
//! per metre of penetration, read at the deepest penetration the stride can reach, against the
//! engine's measured loads and a separately written explicit integration of the tip's law; and
//! a sub-sample of the whole-body stress study, whose instabilities name what set them.

use crate::util::load;
use hopsim::scene::{Override, Scene, contact_damping, contact_step_limit, stride_penetration};
use std::path::Path;

const FLAT: &str = "scenes/landing_flat.ron";

fn hunt_crossley(c: &str, more: &[&str]) -> Scene {
    let mut sets = vec![
        "environment.contact.law=HuntCrossley".to_string(),
        "environment.contact.restitution=None".to_string(),
        format!("environment.contact.damping={c}"),
    ];
    sets.extend(more.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
    load(FLAT, &refs)
}

/// The tip's law as the engine's stride takes it: m ẍ = F − K x − C x ẋ (cut at zero force),
/// spring and damper at the step's start, semi-implicit Euler, from its equilibrium x = F/K
/// nudged at 1 µm/s. The largest |x − F/K| / (F/K) over the last tenth of `steps`: a step
/// error's size when stable, of order one when the nudge grows into a bouncing tip.
fn explicit_tip(m: f64, k: f64, c: f64, load: f64, dt: f64, steps: usize) -> f64 {
    let rest = load / k;
    let (mut x, mut v, mut worst) = (rest, 1e-6f64, 0.0f64);
    for i in 0..steps {
        let ground = if x > 0.0 {
            (k * x + c * x * v).max(0.0)
        } else {
            0.0
        };
        v += dt * (load - ground) / m;
        x += dt * v;
        if !x.is_finite() {
            return f64::INFINITY;
        }
        if i >= steps - steps / 10 {
            worst = worst.max((x - rest).abs() / rest);
        }
    }
    worst
}

#[test]
fn hunt_crossley_damping_is_per_metre_of_penetration_so_a_damped_stride_is_not_refused() {
    // C = 1e4 N·s/m² was read as 1e4 N·s/m: dt ≤ 3.6e-5 s. At the stride's deepest
    // penetration the damper is C δ, about 60 N·s/m, and dt = 1e-4 s runs.
    let s = hunt_crossley("1e4", &["simulation.stop=Liftoff"]);
    let limit = contact_step_limit(&s).unwrap();
    assert!(limit > 1e-3, "limit {limit:e} s");
    let out = hopsim::engine::simulate(&s).unwrap();
    // The bound on the penetration holds: the engine's largest normal force over K (which,
    // with the damper pushing while the tip sinks, is at least the deepest δ) stays under it.
    let p = s.params();
    let deepest = out
        .trajectory
        .column("normal_force_N")
        .unwrap()
        .fold(0.0f64, f64::max)
        / p.stiffness;
    let bound = stride_penetration(&s);
    // Measured: 3.0 mm against the 6.0 mm bound (a load applied at once may overshoot 2×).
    assert!(deepest <= bound, "{deepest:e} m > bound {bound:e} m");
    assert!(
        deepest > 0.3 * bound,
        "bound {bound:e} m far above {deepest:e} m"
    );
    let damping = contact_damping(&s);
    assert_eq!(damping.depth, Some(bound));
    assert!((damping.damping - 1e4 * bound).abs() < 1e-9 * damping.damping);
}

#[test]
fn the_hunt_crossley_limit_is_stable_just_below_it_and_unstable_well_above_it() {
    // A damper-dominated case: C = 1e7 N·s/m², so C δ ≈ 6e4 N·s/m and the limit is ≈ m_eff / (C δ).
    // The explicit law at the scene's deepest load settles just below the limit and does not
    // well above it (the exact bound of 2 dt c / m + dt² k / m < 4 is twice the limit here).
    let s = hunt_crossley("1e7", &["simulation.dt=1e-6", "simulation.stop=Liftoff"]);
    let p = s.params();
    let limit = contact_step_limit(&s).unwrap();
    let m = p.tip_effective_mass();
    let k = p.stiffness;
    let depth = stride_penetration(&s);
    // At the deepest penetration the check reads, the damper is C δ.
    let load = k * depth;
    let below = explicit_tip(m, k, 1e7, load, 0.9 * limit, 20_000);
    let above = explicit_tip(m, k, 1e7, load, 4.0 * limit, 20_000);
    // Measured: 1e-10 just below (the nudge), 0.11 at 4× (a tip bouncing on the cut).
    assert!(below < 1e-6, "just below: {below:e} of F/K");
    assert!(above > 1e-2, "well above: {above:e} of F/K");
    // The engine's stride just below the limit launches with its ledger closed.
    let inside = hunt_crossley(
        "1e7",
        &[
            &format!("simulation.dt={:e}", 0.9 * limit),
            "simulation.stop=Liftoff",
        ],
    );
    let out = hopsim::engine::simulate(&inside).unwrap();
    assert!(out.summary.hop_speed_mps > 0.0);
    // Above it the scene is refused, and the error names the law's figures and the mass.
    let sets: Vec<Override> = [
        "environment.contact.law=HuntCrossley",
        "environment.contact.restitution=None",
        "environment.contact.damping=1e7",
        format!("simulation.dt={:e}", 1.5 * limit).as_str(),
    ]
    .iter()
    .map(|o| Override::parse(o).unwrap())
    .collect();
    let err = Scene::load(Path::new(FLAT), &sets).unwrap_err().to_string();
    for part in ["simulation.dt", "hopper.mass", "C δ", "K = 1e4 N/m"] {
        assert!(err.contains(part), "{part} not in {err}");
    }
}

#[test]
fn stress_drops_that_stop_as_unstable_name_k_c_the_mass_and_the_part() {
    // A sub-sample of the whole-body stress study (2–100 kg at 0.05–1 m/s on dense boulders,
    // both laws, dt = 1e-4 s): samples 0–3, and sample 201 (93 kg, Kelvin–Voigt), which
    // stops as unstable at t = 1.756 s at dt = 1e-4 s and at t = 1.752 s at 1e-5 s (the
    // same growth: not the step's stability). Each sample rests, or its error says what set
    // the step: its kind, dt, K, C, the mass and the deepest part.
    let study = hopsim::montecarlo::Study::load(
        Path::new("scenes/studies/stress_drop_whole_body.ron"),
        &[],
    )
    .unwrap();
    for i in [0, 1, 2, 3, 201] {
        let row = hopsim::montecarlo::run_sample(&study, study.file.seed, i);
        let error = row.cells.last().unwrap();
        if error.is_empty() {
            continue;
        }
        assert!(error.contains("unstable"), "sample {i}: {error}");
        for part in [
            " step (",
            "simulation.dt = 1e-4 s",
            "K = 1e4 N/m",
            "C = ",
            "m = ",
            "deepest part: ",
        ] {
            assert!(error.contains(part), "sample {i}: {part} not in {error}");
        }
    }
}
