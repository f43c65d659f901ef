//! The command line as a user meets it: exit codes, stdout/stderr, nothing written on error.

use crate::util::hopsim;
use std::path::PathBuf;
use std::process::Output;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hopsim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn analytic_run_prints_the_contract_keys_as_json() {
    let out = hopsim(&[
        "run",
        "scenes/hedgehog_phobos_impulsive.ron",
        "--model",
        "analytic",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "model",
        "tau_min_Nm",
        "efficiency",
        "stride_duration_s",
        "hop_angle_deg",
        "hop_speed_mps",
        "body_rate_radps",
        "range_flat_m",
        "range_slope_m",
        "flywheel_stopped_before_liftoff",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // Eq 29: the impulsive hop leaves at α + β = 45° with l I_f ω_f / I_p.
    let ip = 0.013 + 2.3 * 0.168f64.powi(2);
    let speed = 0.168 * 9.5e-4 * 5000.0 * std::f64::consts::PI / 30.0 / ip;
    assert!((v["hop_angle_deg"].as_f64().unwrap() - 45.0).abs() < 1e-9);
    assert!((v["hop_speed_mps"].as_f64().unwrap() / speed - 1.0).abs() < 1e-12);
}

#[test]
fn bad_value_fails_with_the_field_and_writes_nothing() {
    let dir = scratch("bad-value");
    let out = hopsim(&[
        "run",
        "scenes/hedgehog_phobos.ron",
        "--set",
        "hopper.mass=-1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("hopper.mass") && err.contains("> 0"), "{err}");
    assert!(!dir.exists(), "an output folder was created on error");
}

#[test]
fn malformed_scene_reports_file_line_and_column() {
    let dir = scratch("malformed");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("scenes/hedgehog_phobos.ron").unwrap();
    let bad = dir.join("bad.ron");
    std::fs::write(
        &bad,
        text.replacen("gravity: 5.8e-3,", "gravity: 5.8e-3", 1),
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = hopsim(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let line = text
        .lines()
        .position(|l| l.contains("gravity: 5.8e-3"))
        .unwrap()
        + 1;
    let located = [line, line + 1]
        .iter()
        .any(|n| err.contains(&format!("bad.ron:{n}:")));
    assert!(located, "{err}");
    assert!(!out_dir.exists());
}

#[test]
fn check_accepts_every_shipped_scene() {
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let out = hopsim(&["check", path.to_str().unwrap()]);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

#[test]
fn unknown_override_path_says_which_part_is_missing() {
    let out = hopsim(&[
        "check",
        "scenes/hedgehog_phobos.ron",
        "--set",
        "maneuver.brakes=1",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no field `brakes`"), "{err}");
}

fn ok_json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

#[test]
fn compare_out_creates_a_new_folder_regression() {
    // `compare --out NEWDIR` once failed with "comparison.json: No such file or directory".
    let dir = scratch("compare-new").join("nested");
    let out = hopsim(&[
        "compare",
        "scenes/hedgehog_phobos_impulsive.ron",
        "--set",
        "simulation.stop=Liftoff",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let v = ok_json(&out);
    let labels: Vec<&str> = v["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels.first(), Some(&"analytic"));
    assert_eq!(labels.last(), Some(&"engine"));
    assert!(v["assumptions"]["analytic"].is_array());
    for file in [
        "comparison.json",
        "summary.json",
        "events.csv",
        "trajectory.csv",
    ] {
        assert!(dir.join(file).is_file(), "{file} not written");
    }
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("comparison.json")).unwrap()).unwrap();
    assert_eq!(written, v, "comparison.json differs from stdout");
}

#[test]
fn plan_json_gives_the_speed_and_a_bad_distance_fails() {
    let v = ok_json(&hopsim(&[
        "plan",
        "scenes/hedgehog_phobos_impulsive.ron",
        "--distance",
        "50",
        "--json",
    ]));
    // Eq 30 by hand: ω_f = √(d g / (η² l² sin 2α)), η = I_f / (I_r + m l²).
    let eta = 9.5e-4 / (0.013 + 2.3 * 0.168f64.powi(2));
    let w = (50.0 * 5.8e-3 / (eta * eta * 0.168f64.powi(2))).sqrt();
    let rpm = w * 30.0 / std::f64::consts::PI;
    assert!((v["flywheel_rpm"].as_f64().unwrap() / rpm - 1.0).abs() < 1e-12);
    assert!((v["range_flat_m"].as_f64().unwrap() - 50.0).abs() < 1e-9);
    let out = hopsim(&[
        "plan",
        "scenes/hedgehog_phobos_impulsive.ron",
        "--distance",
        "-3",
    ]);
    assert!(!out.status.success() && out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--distance"));
}

#[test]
fn sweep_writes_results_and_plots_whatever_the_job_count() {
    let dir = scratch("sweep");
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::canonicalize("scenes/hedgehog_phobos.ron").unwrap();
    let file = dir.join("s.ron");
    std::fs::write(
        &file,
        format!(
            "Sweep(name: \"t\", base: {:?}, models: [Analytic, Reduced],\n\
             vary: [(path: \"maneuver.brake.torque\", values: Log(from: 1.0, to: 100.0, n: 5))],\n\
             plots: [(file: \"range.svg\", x: \"maneuver.brake.torque\", y: \"range_flat_m\")])",
            base.display()
        ),
    )
    .unwrap();
    let mut csv = Vec::new();
    for jobs in ["1", "2"] {
        let out_dir = dir.join(format!("out{jobs}"));
        let out = hopsim(&[
            "sweep",
            file.to_str().unwrap(),
            "--jobs",
            jobs,
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains("results.csv") && stdout.contains("range.svg"),
            "{stdout}"
        );
        assert!(out_dir.join("range.svg").is_file());
        csv.push(std::fs::read(out_dir.join("results.csv")).unwrap());
    }
    // 5 cases × 2 models and a header; the same bytes on one thread and on two.
    assert_eq!(String::from_utf8_lossy(&csv[0]).lines().count(), 11);
    assert!(csv[0] == csv[1], "results.csv depends on --jobs");
}

#[test]
fn check_prints_ok_and_fails_on_an_invalid_scene() {
    let out = hopsim(&["check", "scenes/hedgehog_phobos.ron"]);
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "scenes/hedgehog_phobos.ron: ok\n"
    );
    let out = hopsim(&[
        "check",
        "scenes/hedgehog_phobos.ron",
        "--set",
        "hopper.flywheel_inertia=0.02",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("hopper.flywheel_inertia") && err.contains("hopper.inertia"),
        "{err}"
    );
}
