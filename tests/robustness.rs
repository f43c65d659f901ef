//! Hostile input and random valid scenes: the scene, sweep and study parsers and
//! `--set` never panic, every numeric field at its extremes gives an error or a finite result,
//! the analytic and reduced models agree on whether the rover hops, and
//! every result of a valid scene satisfies what physics requires of any result.
//!
//! Every runner has a fixed seed and case budget, so a CI run is repeatable and bounded.

use crate::util;
use hopsim::output::json::summary_json;
use hopsim::prelude::{Error, Model, SimError, Stop, run};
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

/// Every numeric leaf of the scene file as a `--set` path (enum variants are stepped over,
/// as `--set` does), plus the optional fields as `Some(x)` and the `Time` stop.
fn numeric_paths(scene: &Scene) -> Vec<(String, &'static str)> {
    fn walk(v: &serde_json::Value, path: &str, out: &mut Vec<(String, &'static str)>) {
        match v {
            serde_json::Value::Number(_) => out.push((path.to_string(), "{}")),
            serde_json::Value::Object(map) => {
                let variant = map.len() == 1
                    && map
                        .keys()
                        .all(|k| k.starts_with(|c: char| c.is_ascii_uppercase()));
                for (k, child) in map {
                    let p = match (variant, path.is_empty()) {
                        (true, _) => path.to_string(),
                        (false, true) => k.clone(),
                        (false, false) => format!("{path}.{k}"),
                    };
                    walk(child, &p, out);
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(&serde_json::to_value(scene.file()).unwrap(), "", &mut out);
    for p in [
        "maneuver.spin_up",
        "simulation.initial_penetration",
        "simulation.output_interval",
        "environment.contact.restitution",
    ] {
        out.push((p.to_string(), "Some({})"));
    }
    out.push(("simulation.stop".into(), "Time({})"));
    out
}

/// Each numeric field at NaN, ±inf, −0, 1e308 and 1e-308: a clear error (never a panic), or a
/// result whose every number is finite in the JSON the CLI prints, from the analytic and
/// reduced models on two scenes and the engine to its liftoff (bounded by max_time = 1 s).
#[test]
fn every_numeric_field_at_extreme_values_gives_a_clear_error_or_a_finite_result() {
    let values = ["NaN", "inf", "-inf", "-0.0", "1e308", "1e-308"];
    let mut outcomes = [0usize; 3]; // refused at load, run error, finite result
    for base in [
        "scenes/hedgehog_phobos.ron",
        "scenes/landing_heightfield.ron",
    ] {
        let scene = util::load(base, &[]);
        let paths = numeric_paths(&scene);
        assert!(paths.len() >= 20, "{} paths in {base}", paths.len());
        for (path, shape) in &paths {
            for v in values {
                let set = format!("{path}={}", shape.replace("{}", v));
                let Ok(o) = Override::parse(&set) else {
                    outcomes[0] += 1;
                    continue;
                };
                let Ok(s) = scene.with_overrides(&[o], "test") else {
                    outcomes[0] += 1;
                    continue;
                };
                for model in [Model::Analytic, Model::Reduced, Model::Engine] {
                    let s = match model {
                        // A valid step of 1e-308 s would run to the step limit (a minute).
                        Model::Engine if s.simulation.dt < 1e-6 => continue,
                        Model::Engine => {
                            let mut f = s.file().clone();
                            f.simulation.stop = Stop::Liftoff;
                            f.simulation.max_time = 1.0;
                            f.simulation.output_interval = None;
                            match s.revise(f, "test") {
                                Ok(s) => s,
                                Err(_) => continue,
                            }
                        }
                        _ => s.clone(),
                    };
                    match run(&s, model) {
                        Err(e) => {
                            assert!(!e.to_string().trim().is_empty(), "{set}");
                            outcomes[1] += 1;
                        }
                        Ok(out) => match summary_json(&out.summary) {
                            Ok(json) => {
                                assert!(!json.contains("null"), "{set} {model}: {json}");
                                outcomes[2] += 1;
                            }
                            Err(e) => {
                                assert!(e.to_string().contains("not a finite"), "{e}");
                                outcomes[1] += 1;
                            }
                        },
                    }
                }
            }
        }
    }
    // Most extreme values are refused at load; some (−0, 1e-308 in a tolerance-free field,
    // 1e308 in max_time) are valid and run.
    assert!(outcomes[0] > 0 && outcomes[2] > 0, "{outcomes:?}");
}

/// A shipped file's text with one edit at a random place: bytes removed, or a token put in.
fn edited(files: Vec<String>) -> impl Strategy<Value = String> {
    let tokens = prop::sample::select(vec![
        "NaN",
        "-inf",
        "1e308",
        "1e-308",
        "-0.0",
        "0",
        "-1",
        "99999999999",
        "Some(",
        ")",
        "(",
        ",",
        ":",
        "\"",
        "[",
        "]",
        "//",
        "\u{feff}",
        "é",
        "Log",
        "n: 0",
        "List([])",
        "Ron([\"(\"])",
        "",
    ]);
    (
        prop::sample::select(files),
        any::<prop::sample::Index>(),
        0usize..12,
        tokens,
    )
        .prop_map(|(text, at, cut, token)| {
            let floor = |mut i: usize| {
                while !text.is_char_boundary(i) {
                    i -= 1;
                }
                i
            };
            let i = floor(at.index(text.len().max(1)));
            let j = floor((i + cut).min(text.len()));
            format!("{}{}{}", &text[..i], token, &text[j..])
        })
}

/// The shipped files under `dir` with their relative `base` made absolute, so that an edited
/// copy loads from a temporary folder.
fn shipped(dir: &str) -> Vec<String> {
    let scenes = util::scenes_dir();
    let mut files: Vec<String> = std::fs::read_dir(scenes.join(dir))
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "ron").then(|| std::fs::read_to_string(p).ok())?
        })
        .map(|t| t.replace("base: \"../", &format!("base: \"{}/", scenes.display())))
        .collect();
    files.sort();
    files
}

#[test]
fn sweep_and_study_parsers_never_panic_on_edited_shipped_files() {
    let dir = tempfile::tempdir().unwrap();
    let config = Config {
        cases: 150,
        failure_persistence: None,
        ..Config::default()
    };
    for (folder, sweep) in [("paper", true), ("studies", false)] {
        let mut runner = TestRunner::new_with_rng(
            config.clone(),
            TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]),
        );
        let path = dir.path().join(format!("{folder}.ron"));
        runner
            .run(&edited(shipped(folder)), |text| {
                std::fs::write(&path, &text).unwrap();
                if sweep {
                    if let Ok(s) = hopsim::scene::Sweep::load(&path) {
                        // Build the cases of the small ones only: the case limit is 1e6.
                        if hopsim::study::case_count(&s).is_ok_and(|n| n <= 2000) {
                            let _ = hopsim::study::expand(&s);
                        }
                    }
                } else {
                    let _ = hopsim::montecarlo::Study::load(&path, &[]);
                }
                Ok(())
            })
            .expect("no panic");
    }
}

/// Whether `model` finds a hop (`Ok`) or says it does not hop (`NoHop`); anything else fails.
fn hops(scene: &Scene, model: Model) -> bool {
    match run(scene, model) {
        Ok(_) => true,
        Err(Error::Sim(SimError::NoHop { .. })) => false,
        Err(e) => panic!("{model}: {e}"),
    }
}

/// ω* (rpm) where Eq 19 is first met after an impulsive brake for Table 1 on flat Phobos: at
/// θ = α with θ̇₀ = I_f ω / I_p (Eq 28) and gravity's θ̈ = m g l sin α / I_p,
/// l θ̇₀² cos α + l θ̈ sin α = g, from the table's figures.
fn impulsive_threshold_rpm() -> f64 {
    let (m, i_r, i_f, l, g) = (2.3, 0.013, 9.5e-4, 0.168, 5.8e-3);
    let a = 45f64.to_radians();
    let i_p = i_r + m * l * l;
    let acc = m * g * l * a.sin() / i_p;
    let rate = ((g - l * acc * a.sin()) / (l * a.cos())).sqrt();
    rate * i_p / i_f * 30.0 / std::f64::consts::PI
}

/// Did-not-hop across the analytic and reduced models from 50 to 200 rpm (every 2 rpm).
/// Impulsive brake: both agree with each other and with Eq 19's ω* (132.18 rpm) except within
/// 2 rpm of it (the reduced model's compliant start). Constant 6 N·m brake: the analytic model
/// checks Eq 19 only while the brake acts and at its end, where the body turns at the same
/// I_f ω / I_p, so its threshold is ω* too; the reduced model's Kelvin–Voigt damper
/// (C = 1e3 N·s/m against a weight of 0.013 N) unloads the tip as soon as it rises at
/// m g / C = 1.3e-5 m/s, so it lifts off (at the full body rate, a few cm) from 96 rpm. They
/// disagree there and only there (README, "Analytic"): measured, the reduced model hops from
/// 96 rpm, not at 94.
#[test]
fn did_not_hop_agrees_between_analytic_and_reduced_over_50_to_200_rpm() {
    let star = impulsive_threshold_rpm();
    assert!((star - 132.18).abs() < 0.01, "ω* = {star}");
    for (file, from) in [
        ("scenes/hedgehog_phobos_impulsive.ron", star - 2.0),
        ("scenes/hedgehog_phobos.ron", 95.0),
    ] {
        for rpm in (50..=200).step_by(2).map(f64::from) {
            let scene = util::load(file, &[&format!("maneuver.flywheel_rpm={rpm}")]);
            let (analytic, reduced) = (hops(&scene, Model::Analytic), hops(&scene, Model::Reduced));
            if rpm < from || rpm > star + 2.0 {
                assert_eq!(analytic, rpm > star, "{file} at {rpm} rpm: analytic");
                assert_eq!(reduced, analytic, "{file} at {rpm} rpm: reduced");
            } else if rpm < star - 2.0 {
                assert!(reduced && !analytic, "{file} at {rpm} rpm: the damper band");
            }
        }
    }
}
