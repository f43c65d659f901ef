//! The command line as a user meets it: exit codes, stdout/stderr, nothing written on error.

use std::path::PathBuf;
use std::process::{Command, Output};

fn hopsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args(args)
        .output()
        .expect("hopsim runs")
}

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
