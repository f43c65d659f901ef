//! Failed samples: their kinds from the error variants the runs end with, the test of whether
//! the failures select on an input, the study's failed-share rule, `--fail-fast`, and shards
//! of a failing study merged into the unsharded bytes.

use crate::util::hopsim;
use hopsim::montecarlo::{self as mc, McOptions, Study};
use hopsim::{Error, Model, SimError, scene::SceneError};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// An analytic study whose low flywheel speeds do not hop (Eq 19), whose brake torques below
/// τ_min = 1.58e-3 N·m are refused at validation (Eq 6), and whose start has nothing to do
/// with either.
fn failing_study(dir: &Path, max_failed_share: Option<f64>) -> PathBuf {
    let base = std::path::absolute("scenes/landing_flat.ron").expect("absolute");
    let share = max_failed_share.map_or(String::new(), |s| format!("max_failed_share: {s:?},"));
    let text = format!(
        r#"MonteCarlo(
    name: "failing", base: {base:?}, model: Analytic, samples: 120, seed: 5, {share}
    vary: [
        (path: "maneuver.flywheel_rpm", dist: Uniform(from: 0.0, to: 1500.0)),
        (path: "maneuver.brake.torque", dist: Uniform(from: 0.0012, to: 0.02)),
        (path: "environment.start_x", dist: Uniform(from: -1.0, to: 1.0)),
    ],
    plots: [(file: "rest.svg", kind: Histogram(key: "range_flat_m", bins: 10))],
)"#
    );
    std::fs::create_dir_all(dir).expect("creates");
    let path = dir.join("failing.ron");
    std::fs::write(&path, text).expect("writes");
    path
}

fn run(study: &Study, opts: &McOptions, out: Option<&Path>) -> Result<mc::McOutput, mc::Error> {
    mc::run_montecarlo(study, opts, out, &|_, _| {}, &AtomicBool::new(false))
}

fn opts() -> McOptions {
    McOptions {
        jobs: Some(2),
        ..Default::default()
    }
}

/// D = sup |F_a − F_b| over every value of either sample, each ECDF counted directly.
fn brute_ks(a: &[f64], b: &[f64]) -> f64 {
    let ecdf = |v: &[f64], x: f64| v.iter().filter(|&&y| y <= x).count() as f64 / v.len() as f64;
    a.iter()
        .chain(b)
        .map(|&x| (ecdf(a, x) - ecdf(b, x)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn failures_are_counted_by_the_kind_of_error_each_samples_own_run_gives() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = Study::load(&failing_study(tmp.path(), Some(1.0)), &[]).expect("loads");
    let out = run(&study, &opts(), None).expect("runs");
    // Each sample's scene built and run again, its error told apart by its variant here.
    let (mut invalid, mut no_hop, mut ok) = (0, 0, 0);
    let mut by_field = std::collections::BTreeMap::<String, usize>::new();
    for row in &out.rows {
        match mc::sample_scene(&study, 5, row.sample).map_err(Error::from) {
            Err(Error::Scene(SceneError::Invalid { fields, .. })) => {
                assert!(
                    fields.iter().any(|f| f == "maneuver.brake.torque"),
                    "sample {}: {fields:?}",
                    row.sample
                );
                *by_field.entry(fields.join(", ")).or_default() += 1;
                invalid += 1;
            }
            Err(e) => panic!("sample {}: {e}", row.sample),
            Ok(scene) => match hopsim::study::run(&scene, Model::Analytic) {
                Err(Error::Sim(SimError::NoHop { .. })) => no_hop += 1,
                Err(e) => panic!("sample {}: {e}", row.sample),
                Ok(_) => ok += 1,
            },
        }
    }
    assert!(
        invalid > 0 && no_hop > 0 && ok > 0,
        "{invalid} {no_hop} {ok}"
    );
    let f = &out.statistics.failures;
    assert_eq!(f.failed, invalid + no_hop);
    assert_eq!(out.statistics.failed, invalid + no_hop);
    let kinds: Vec<(&str, Option<&str>, usize)> = f
        .by_kind
        .iter()
        .map(|k| (k.kind, k.field.as_deref(), k.count))
        .collect();
    let mut want: Vec<(&str, Option<&str>, usize)> = by_field
        .iter()
        .map(|(field, &n)| ("invalid", Some(field.as_str()), n))
        .collect();
    want.push(("no_hop", None, no_hop));
    assert_eq!(kinds, want);
    assert_eq!(f.share, (invalid + no_hop) as f64 / 120.0);
    assert!(!f.exceeded);
    // The drawn torque and speed select the failures, the start does not.
    let column = |i: usize, failed: bool| -> Vec<f64> {
        out.rows
            .iter()
            .filter(|r| r.failed() == failed)
            .map(|r| r.cells[i].parse().expect("a number"))
            .collect()
    };
    for (i, t) in f.inputs.iter().enumerate() {
        assert_eq!(t.test, "ks");
        let d = brute_ks(&column(i, true), &column(i, false));
        assert!(
            (t.statistic - d).abs() < 1e-12,
            "{}: {} vs {d}",
            t.path,
            t.statistic
        );
    }
    let differs: Vec<(&str, bool)> = f
        .inputs
        .iter()
        .map(|t| (t.path.as_str(), t.differs))
        .collect();
    assert_eq!(
        differs,
        [
            ("maneuver.flywheel_rpm", true),
            ("maneuver.brake.torque", true),
            ("environment.start_x", false)
        ]
    );
    assert_eq!(f.notes.len(), 2, "{:?}", f.notes);
    assert!(f.notes[0].contains("`maneuver.flywheel_rpm`") && f.notes[0].contains("biased"));
    // The kinds are in samples.csv, so a table read back has them.
    let header = out.samples_csv.lines().next().expect("header");
    assert!(
        header.ends_with(",error,error_kind,error_field"),
        "{header}"
    );
}

#[test]
fn a_study_past_its_failed_share_exits_non_zero_after_writing_everything() {
    let tmp = tempfile::tempdir().expect("tmp");
    let strict = failing_study(tmp.path(), None);
    let out = tmp.path().join("out");
    let args = [
        "montecarlo",
        strict.to_str().expect("utf-8"),
        "--jobs",
        "2",
        "--out",
    ];
    let r = hopsim(&[&args[..], &[out.to_str().expect("utf-8")]].concat());
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        stderr.contains("more than max_failed_share = 0.05"),
        "{stderr}"
    );
    let stats: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("statistics.json")).expect("written"))
            .expect("json");
    assert_eq!(stats["failures"]["exceeded"], true);
    assert_eq!(stats["failures"]["max_failed_share"], 0.05);
    assert!(out.join("rest.svg").exists() && out.join("manifest.json").exists());
    // The same samples under a study that accepts them all exit 0.
    let lenient = failing_study(&tmp.path().join("x"), Some(1.0));
    let r = hopsim(&[
        "montecarlo",
        lenient.to_str().expect("utf-8"),
        "--jobs",
        "2",
        "--out",
        tmp.path().join("out2").to_str().expect("utf-8"),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

#[test]
fn fail_fast_stops_at_a_failure_and_a_resume_finishes_the_uninterrupted_bytes() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = Study::load(&failing_study(tmp.path(), Some(1.0)), &[]).expect("loads");
    let whole = run(&study, &opts(), None).expect("runs");
    let first = whole
        .rows
        .iter()
        .find(|r| r.failed())
        .expect("a failure")
        .sample;
    let out = tmp.path().join("out");
    let fast = McOptions {
        jobs: Some(1),
        fail_fast: true,
        ..Default::default()
    };
    match run(&study, &fast, Some(&out)) {
        Err(mc::Error::FailFast {
            sample,
            done,
            total,
            ..
        }) => {
            // One worker runs the samples in order: it stops right after the first failure.
            assert_eq!((sample, done, total), (first, first + 1, 120));
        }
        other => panic!("{:?}", other.map(|o| o.statistics)),
    }
    assert!(!out.exists(), "nothing is written into the folder");
    // A resume with --fail-fast stops at once on the journalled failure, one without it
    // finishes the study.
    let again = McOptions {
        resume: true,
        ..fast.clone()
    };
    assert!(matches!(
        run(&study, &again, Some(&out)),
        Err(mc::Error::FailFast { .. })
    ));
    let resumed = McOptions {
        resume: true,
        ..opts()
    };
    let done = run(&study, &resumed, Some(&out)).expect("finishes");
    assert_eq!(done.samples_csv, whole.samples_csv);
    assert_eq!(done.statistics_json, whole.statistics_json);
    assert_eq!(done.convergence_csv, whole.convergence_csv);
}

#[test]
fn shards_of_a_failing_study_merge_into_the_unsharded_bytes() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = Study::load(&failing_study(tmp.path(), None), &[]).expect("loads");
    let whole = run(&study, &opts(), Some(&tmp.path().join("whole"))).expect("runs");
    let mut dirs = Vec::new();
    for k in 1..=3 {
        let dir = tmp.path().join(format!("shard{k}"));
        let shard = McOptions {
            shard: Some((k, 3)),
            ..opts()
        };
        let out = run(&study, &shard, Some(&dir)).expect("runs");
        assert_eq!(out.study_failure(), None, "a shard is judged by its merge");
        dirs.push(dir);
    }
    let merged = mc::merge(&tmp.path().join("merged"), &dirs).expect("merges");
    assert_eq!(merged.samples_csv, whole.samples_csv);
    assert_eq!(merged.statistics_json, whole.statistics_json);
    assert_eq!(merged.convergence_csv, whole.convergence_csv);
    assert!(merged.study_failure().is_some());
}
