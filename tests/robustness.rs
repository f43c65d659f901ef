//! Hostile input and random valid scenes (issue 12): the parsers and `--set` never panic, and
//! every result of a valid scene satisfies what physics requires of any result.
//!
//! Every runner has a fixed seed and case budget, so a CI run is repeatable and bounded.

use hopsim::scene::{Override, Scene};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::path::Path;

const SCENES: [&str; 4] = [
    "scenes/hedgehog_phobos.ron",
    "scenes/landing_flat.ron",
    "scenes/hop_boulders.ron",
    "scenes/paper/fig5_8.ron",
];

/// A runner with a fixed seed and case budget, so a CI run is repeatable.
fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]))
}

/// A shipped file's text with one edit: bytes replaced, removed, or a token inserted.
fn mutated() -> impl Strategy<Value = String> {
    let tokens = prop::sample::select(vec![
        "NaN",
        "inf",
        "-inf",
        "-0.0",
        "1e308",
        "1e-308",
        "1e999",
        "Some(",
        ")",
        "(",
        ",",
        ":",
        "\"",
        "Some(Some(1e-4))",
        "Foo(3)",
        "[",
        "]",
        "//",
        "/*",
        "\u{feff}",
        "é",
        "0x10",
        "--",
        "",
    ]);
    (
        prop::sample::select(SCENES.to_vec()),
        any::<prop::sample::Index>(),
        0usize..12,
        tokens,
    )
        .prop_map(|(file, at, cut, token)| {
            let text = std::fs::read_to_string(file).expect("shipped file");
            let mut i = at.index(text.len().max(1));
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            let mut j = (i + cut).min(text.len());
            while !text.is_char_boundary(j) {
                j -= 1;
            }
            format!("{}{}{}", &text[..i], token, &text[j..])
        })
}

#[test]
fn scene_parser_never_panics_on_edited_files() {
    runner(400)
        .run(&mutated(), |text| {
            if let Ok(scene) = Scene::from_ron(&text, "<fuzz>") {
                let _ = scene.prepare(&[], "<fuzz>");
            }
            Ok(())
        })
        .expect("no panic");
}

#[test]
fn scene_parser_never_panics_on_random_text() {
    runner(400)
        .run(&".{0,200}", |text| {
            let _ = Scene::from_ron(&text, "<fuzz>");
            Ok(())
        })
        .expect("no panic");
}

#[test]
fn set_overrides_never_panic() {
    let base = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[]).expect("loads");
    let paths = prop::sample::select(vec![
        "hopper.mass",
        "hopper.spikes",
        "maneuver.brake",
        "maneuver.brake.torque",
        "maneuver.spin_up",
        "environment.terrain",
        "environment.contact.restitution",
        "simulation.stop",
        "simulation.initial_penetration",
        "name",
        "hopper",
        "",
        ".",
        "hopper..mass",
        "nope.nope",
    ]);
    let values = prop_oneof![
        prop::sample::select(vec![
            "NaN",
            "1e308",
            "-0.0",
            "Some(3)",
            "Foo(3)",
            "Some(Some(1e-4))",
            "None",
            "Rest",
            "Time(1e6)",
            "\"x\"",
            "(",
            "[1,2",
            "Constant(torque: -1)",
            "Custom([])",
            "Impulsive",
            "Heightfield(file: \"/nonexistent\", spacing: 0.1)",
        ])
        .prop_map(String::from),
        ".{0,40}",
    ];
    runner(600)
        .run(&(paths, values), |(path, value)| {
            if let Ok(o) = Override::parse(&format!("{path}={value}")) {
                let _ = base.clone().prepare(&[o], "<fuzz>");
            }
            Ok(())
        })
        .expect("no panic");
}

/// A valid scene's physics as `--set` overrides: every value inside the documented ranges.
fn valid_scene() -> impl Strategy<Value = Vec<(String, f64)>> {
    (
        (0.5f64..10.0, 0.2f64..0.9, 0.01f64..0.5), // mass, I_f/I_r, l
        (10.0f64..80.0, -30.0f64..30.0),           // α, β
        (-5.0f64..-1.0, 0.0f64..10000.0),          // log10 g, rpm
        (3.0f64..6.0, 0.0f64..1.0, 0.1f64..10.0),  // log10 K, ζ, μ
        (-2.0f64..2.0, any::<bool>()),             // log10 torque, impulsive
    )
        .prop_filter("θ(0) = α + β in (0°, 90°)", |(_, (a, b), ..)| {
            a + b > 1.0 && a + b < 89.0
        })
        .prop_map(
            |((m, ratio, l), (a, b), (lg, rpm), (lk, zeta, mu), (lt, imp))| {
                let inertia = 0.5 * m * l * l;
                let k = 10f64.powf(lk);
                let mut v = vec![
                    ("hopper.mass".to_string(), m),
                    ("hopper.inertia".into(), inertia),
                    ("hopper.flywheel_inertia".into(), ratio * inertia),
                    ("hopper.spike_length".into(), l),
                    ("hopper.spike_angle_deg".into(), a),
                    ("environment.slope_deg".into(), b),
                    ("environment.gravity".into(), 10f64.powf(lg)),
                    ("maneuver.flywheel_rpm".into(), rpm),
                    ("environment.contact.stiffness".into(), k),
                    (
                        "environment.contact.damping".into(),
                        2.0 * zeta * (k * m).sqrt(),
                    ),
                    ("environment.contact.friction".into(), mu),
                ];
                if !imp {
                    v.push(("maneuver.brake.torque".into(), 10f64.powf(lt)));
                }
                v
            },
        )
}

fn run_cli(model: &str, set: &[(String, f64)], impulsive: bool) -> std::process::Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_hopsim"));
    cmd.args([
        "run",
        "scenes/hedgehog_phobos.ron",
        "--json",
        "--model",
        model,
    ]);
    if impulsive {
        cmd.args(["--set", "maneuver.brake=Impulsive"]);
    }
    cmd.args(["--set", "simulation.stop=Liftoff"]);
    for (path, value) in set {
        cmd.args(["--set", &format!("{path}={value:?}")]);
    }
    cmd.output().expect("hopsim runs")
}

/// What every result of a valid scene must satisfy: exit code and stdout agree; every number is
/// finite; the hop speed is ≥ 0; the launch takes no more energy than the flywheel held; Eq 20
/// holds between the reported speed, angle and range.
fn check_result(model: &str, set: &[(String, f64)]) -> Result<(), TestCaseError> {
    let impulsive = !set.iter().any(|(p, _)| p == "maneuver.brake.torque");
    let out = run_cli(model, set, impulsive);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        prop_assert!(out.stdout.is_empty(), "stdout on failure: {stderr}");
        prop_assert!(!stderr.trim().is_empty(), "a failure says why");
        return Ok(());
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| TestCaseError::fail(format!("stdout is not JSON: {e}")))?;
    for (key, x) in v.as_object().expect("an object") {
        prop_assert!(!x.is_null(), "{key} is null: {set:?}");
        if let Some(x) = x.as_f64() {
            prop_assert!(x.is_finite(), "{key} = {x}");
        }
    }
    let get = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let val = |k: &str| {
        set.iter()
            .find(|(p, _)| p == k)
            .map(|(_, x)| *x)
            .unwrap_or(f64::NAN)
    };
    let speed = get("hop_speed_mps");
    prop_assert!(speed >= 0.0, "hop speed {speed}");
    let w = val("maneuver.flywheel_rpm") * std::f64::consts::PI / 30.0;
    let stored = 0.5 * val("hopper.flywheel_inertia") * w * w;
    let m = val("hopper.mass");
    // The preload of static equilibrium stores m g δ / 2 ≪ the flywheel's energy; allow it.
    let g = val("environment.gravity");
    let preload = m * g * m * g / val("environment.contact.stiffness");
    prop_assert!(
        0.5 * m * speed * speed <= stored * (1.0 + 1e-9) + preload,
        "½ m v² = {} > flywheel {stored} J: {set:?}",
        0.5 * m * speed * speed
    );
    let gamma = get("hop_angle_deg").to_radians();
    let range = get("range_flat_m");
    let eq20 = speed * speed * (2.0 * gamma).sin() / g;
    prop_assert!(
        (range - eq20).abs() <= 1e-9 * eq20.abs().max(1e-12),
        "range {range} against Eq 20 {eq20}"
    );
    Ok(())
}

#[test]
fn random_valid_scenes_give_physical_analytic_and_reduced_results() {
    runner(60)
        .run(&valid_scene(), |set| {
            check_result("analytic", &set)?;
            check_result("reduced", &set)
        })
        .expect("physical results");
}

#[test]
fn random_valid_scenes_give_physical_engine_results() {
    runner(8)
        .run(&valid_scene(), |set| check_result("engine", &set))
        .expect("physical results");
}

/// Edge cases of the engine inside the documented ranges: gravity from the smallest body to
/// Earth and past it, no flywheel speed, speeds that cannot or barely can hop, and constant
/// brakes just below and above τ_min (Eq 6), whose stance either tips or never does.
fn engine_edge_scene() -> impl Strategy<Value = Vec<(String, f64)>> {
    (
        prop::sample::select(vec![1e-5, 5.8e-3, 1.62, 9.81, 100.0]),
        prop::sample::select(vec![0.0, 50.0, 1500.0, 20000.0]),
        prop::sample::select(vec![None, Some(0.5), Some(0.99), Some(1.01), Some(3.0)]),
    )
        .prop_map(|(g, rpm, factor)| {
            let gravity = Override::parse(&format!("environment.gravity={g:?}")).expect("parses");
            // Impulsive for τ_min's sake: the scene's 6 N·m brake is below τ_min at g = 100.
            let impulsive = Override::parse("maneuver.brake=Impulsive").expect("parses");
            let base = Scene::load(
                Path::new("scenes/hedgehog_phobos.ron"),
                &[gravity, impulsive],
            )
            .expect("loads");
            let p = base.params();
            let mut v = vec![
                ("hopper.mass".to_string(), base.hopper.mass),
                (
                    "hopper.flywheel_inertia".into(),
                    base.hopper.flywheel_inertia,
                ),
                (
                    "environment.contact.stiffness".into(),
                    base.environment.contact.stiffness,
                ),
                ("environment.gravity".into(), g),
                ("maneuver.flywheel_rpm".into(), rpm),
            ];
            if let Some(f) = factor {
                let tau_min = hopsim::analytic::tipping_torque(&p);
                v.push(("maneuver.brake.torque".into(), f * tau_min));
            }
            v
        })
}

#[test]
fn engine_edge_cases_end_promptly_with_a_physical_result_or_a_reason() {
    runner(10)
        .run(&engine_edge_scene(), |set| {
            let start = std::time::Instant::now();
            check_result("engine", &set)?;
            // A run that cannot progress stops within seconds (1 s of rest, or the step limit);
            // a hop to its liftoff takes well under a second in release. 120 s leaves room for
            // the dev profile on a loaded machine; a stance held for max_time took minutes.
            let wall = start.elapsed().as_secs_f64();
            prop_assert!(wall < 120.0, "{wall} s: {set:?}");
            Ok(())
        })
        .expect("physical results, promptly");
}
