//! Sweeps: expansion order, log ranges, validation before running, determinism across jobs,
//! and the results against the closed forms computed here by hand.

use crate::util::scenes_dir;
use hopsim::output::csv::results_csv;
use hopsim::scene::{Range, SceneError, Sweep, SweepFile, SweepTask, Vary};
use hopsim::study::{SweepOptions, case_count, expand, run_sweep};
use hopsim::{Error, Model};

fn sweep(vary: Vec<(&str, Range)>, set: &[(&str, &str)], models: Vec<Model>) -> Sweep {
    let file = SweepFile {
        name: "test".into(),
        base: "hedgehog_phobos.ron".into(),
        set: set
            .iter()
            .map(|(p, v)| (p.to_string(), v.to_string()))
            .collect(),
        vary: vary
            .into_iter()
            .map(|(path, values)| Vary {
                path: path.into(),
                values,
            })
            .collect(),
        models,
        task: SweepTask::Run,
        plots: Vec::new(),
    };
    Sweep::new(file, scenes_dir())
}

fn opts(jobs: usize) -> SweepOptions {
    SweepOptions {
        jobs: Some(jobs),
        progress: false,
        ..Default::default()
    }
}

/// Table 1: m, I_r, I_f, l.
const M: f64 = 2.3;
const IR: f64 = 0.013;
const IF: f64 = 9.5e-4;
const L: f64 = 0.168;
const G: f64 = 5.8e-3;

#[test]
fn impulsive_cases_follow_eq_29_and_eq_20_in_case_order() {
    let s = sweep(
        vec![
            ("environment.slope_deg", Range::List(vec![0.0, 10.0, 20.0])),
            ("maneuver.flywheel_rpm", Range::List(vec![1000.0, 5000.0])),
        ],
        &[("maneuver.brake", "Impulsive")],
        vec![Model::Analytic],
    );
    let r = run_sweep(&s, &opts(2)).expect("sweep runs");
    assert_eq!(r.cases.len(), 6);
    let ip = IR + M * L * L;
    for (i, case) in r.cases.iter().enumerate() {
        // The last varied path changes fastest.
        let beta = [0.0, 10.0, 20.0][i / 2];
        let rpm = [1000.0, 5000.0][i % 2];
        assert_eq!(case.values, vec![Some(beta), Some(rpm)]);
        let s = case.outputs[0].as_ref().expect("analytic runs").summary();
        let speed = L * IF * rpm * std::f64::consts::PI / 30.0 / ip;
        let gamma = (45.0f64 + beta).to_radians();
        assert!((s.hop_angle_deg - (45.0 + beta)).abs() < 1e-9);
        assert!((s.hop_speed_mps - speed).abs() < 1e-12);
        let range = speed * speed * (2.0 * gamma).sin() / G;
        assert!((s.range_flat_m - range).abs() < 1e-9 * range.abs());
    }
}

#[test]
fn results_csv_is_the_same_for_one_and_two_jobs() {
    let s = sweep(
        vec![
            ("environment.slope_deg", Range::List(vec![0.0, 15.0])),
            (
                "maneuver.brake.torque",
                Range::Log {
                    from: 1.0,
                    to: 100.0,
                    n: 7,
                },
            ),
        ],
        &[],
        vec![Model::Analytic, Model::Reduced],
    );
    let one = results_csv(&run_sweep(&s, &opts(1)).expect("sweep runs")).expect("csv");
    let two = results_csv(&run_sweep(&s, &opts(2)).expect("sweep runs")).expect("csv");
    assert_eq!(one, two);
    let text = String::from_utf8(one).expect("utf-8");
    assert_eq!(text.lines().count(), 1 + 2 * 7 * 2);
}

#[test]
fn log_range_is_geometric_with_exact_ends() {
    let s = sweep(
        vec![(
            "environment.gravity",
            Range::Log {
                from: 1e-5,
                to: 1e-1,
                n: 9,
            },
        )],
        &[],
        vec![Model::Analytic],
    );
    let scenes = expand(&s).expect("expands");
    let g: Vec<f64> = scenes.iter().map(|s| s.environment.gravity).collect();
    assert_eq!(g.len(), 9);
    assert!((g[0] - 1e-5).abs() < 1e-17 && (g[8] - 1e-1).abs() < 1e-13);
    for w in g.windows(2) {
        assert!((w[1] / w[0] - 10f64.sqrt()).abs() < 1e-12, "{w:?}");
    }
}

#[test]
fn constant_brake_cases_follow_eqs_14_and_18() {
    let s = sweep(
        vec![(
            "maneuver.brake.torque",
            Range::Linear {
                from: 10.0,
                to: 50.0,
                n: 3,
            },
        )],
        &[],
        vec![Model::Analytic],
    );
    let r = run_sweep(&s, &opts(1)).expect("sweep runs");
    let ip = IR + M * L * L;
    let w = 5000.0 * std::f64::consts::PI / 30.0;
    for (case, tau) in r.cases.iter().zip([10.0, 30.0, 50.0]) {
        let s = case.outputs[0].as_ref().expect("runs").summary();
        let dt = IF * w / tau;
        let theta = 45f64.to_radians() - 0.5 * tau * dt * dt / ip;
        assert!((s.stride_duration_s - dt).abs() < 1e-12);
        assert!((s.hop_angle_deg - theta.to_degrees()).abs() < 1e-9);
    }
}

#[test]
fn an_invalid_case_fails_the_sweep_naming_the_case() {
    let s = sweep(
        vec![
            ("maneuver.flywheel_rpm", Range::List(vec![1000.0, 2000.0])),
            ("hopper.mass", Range::List(vec![2.3, -1.0])),
        ],
        &[],
        vec![Model::Analytic],
    );
    assert_eq!(case_count(&s).expect("counts"), 4);
    match run_sweep(&s, &opts(1)) {
        Err(Error::Scene(SceneError::Invalid { origin, fields, .. })) => {
            assert_eq!(fields, vec!["hopper.mass".to_string()]);
            assert!(origin.contains("case 2 of 4"), "{origin}");
            assert!(origin.contains("hopper.mass = -1"), "{origin}");
        }
        other => panic!("expected an invalid-value error, got {other:?}"),
    }
}

#[test]
fn a_path_that_does_not_exist_fails_the_sweep() {
    let s = sweep(
        vec![("hopper.wings", Range::List(vec![1.0]))],
        &[],
        vec![Model::Analytic],
    );
    let e = run_sweep(&s, &opts(1)).expect_err("no such field");
    assert!(e.to_string().contains("wings"), "{e}");
}

#[test]
fn a_failing_run_keeps_its_error_in_its_row() {
    // 0.01 N·m takes Δt = I_f ω_f / τ̄ ≈ 50 s to stop the flywheel: far past max_time.
    let s = sweep(
        vec![("maneuver.brake.torque", Range::List(vec![0.01, 50.0]))],
        &[("simulation.max_time", "1.0")],
        vec![Model::Reduced],
    );
    let r = run_sweep(&s, &opts(2)).expect("the sweep goes on");
    assert!(r.cases[0].outputs[0].is_err());
    assert!(r.cases[1].outputs[0].is_ok(), "{:?}", r.cases[1].outputs[0]);
    assert_eq!(r.failures(), 1);
    let text = String::from_utf8(results_csv(&r).expect("csv")).expect("utf-8");
    let row = text.lines().nth(1).expect("a row");
    let message = r.cases[0].outputs[0].as_ref().expect_err("failed");
    assert!(
        !message.is_empty() && row.contains(message.as_str()),
        "{row}"
    );
}

#[test]
fn sweep_jobs_are_clamped_to_cases_and_cores() {
    // `--jobs 10000` on a 4-case sweep took 78 s starting threads that had no case to run.
    let threads = hopsim::study::worker_threads(10_000, 4);
    assert!((1..=4).contains(&threads), "{threads}");
    assert_eq!(hopsim::study::worker_threads(0, 4), 1);
}

#[test]
fn a_case_count_past_the_limit_is_refused_before_any_case_is_built() {
    // 2 × 1e5 × 1e5 = 2e10 cases: before, 4.3 TB were allocated; usize::MAX values overflowed.
    let big = |n| Range::Linear {
        from: 1.0,
        to: 2.0,
        n,
    };
    for n in [100_000, usize::MAX] {
        let s = sweep(
            vec![
                ("hopper.mass", Range::List(vec![1.0, 2.0])),
                ("maneuver.flywheel_rpm", big(n)),
                ("environment.gravity", big(n)),
            ],
            &[],
            vec![Model::Analytic],
        );
        match hopsim::study::case_count(&s) {
            Err(Error::Scene(SceneError::Invalid { allowed, .. })) => {
                assert!(allowed.contains("1000000"), "{allowed}")
            }
            other => panic!("{n}: {other:?}"),
        }
        assert!(run_sweep(&s, &opts(1)).is_err());
    }
}

#[test]
fn varying_one_path_twice_is_an_error_naming_it() {
    let s = sweep(
        vec![
            ("hopper.mass", Range::List(vec![1.0])),
            ("hopper.mass", Range::List(vec![2.0, 3.0])),
        ],
        &[],
        vec![Model::Analytic],
    );
    match run_sweep(&s, &opts(1)) {
        Err(Error::Scene(SceneError::Invalid { fields, .. })) => {
            assert_eq!(fields, ["vary.hopper.mass"])
        }
        other => panic!("{other:?}"),
    }
}

/// Cases are built lazily and checked in parallel: the error is still the first invalid case
/// in case order, for a sweep small enough to keep its scenes and for one past that.
#[test]
fn the_first_invalid_case_in_order_is_the_error_whatever_the_jobs() {
    // 10100 − i rpm for i = 0 … 10102: the last two cases are negative.
    let large = Range::Linear {
        from: 10100.0,
        to: -2.0,
        n: 10103,
    };
    let small = Range::List(vec![1000.0, 2000.0, -1.0, 3000.0, -2.0]);
    for (values, first) in [(small, "case 3 of 5"), (large, "case 10102 of 10103")] {
        let s = sweep(
            vec![("maneuver.flywheel_rpm", values)],
            &[],
            vec![Model::Analytic],
        );
        for jobs in [1, 2] {
            match run_sweep(&s, &opts(jobs)) {
                Err(Error::Scene(SceneError::Invalid { origin, .. })) => {
                    assert!(origin.contains(first), "{jobs} jobs: {origin}");
                }
                other => panic!("expected an invalid-value error, got {other:?}"),
            }
        }
    }
}

/// A sweep file's own paths (in `set` and `vary`) that do not apply were reported as
/// `--set PATH` with no `--set` given and no file named: now file:line:col of the path.
#[test]
fn a_sweep_files_own_bad_path_is_located_in_the_file_not_called_a_set() {
    let tmp = tempfile::tempdir().expect("tmp");
    let base = scenes_dir().join("hedgehog_phobos.ron");
    let cases = [
        (
            "set: [(\"simulation.nope\", \"1.0\")],\n    vary: [(path: \"maneuver.flywheel_rpm\", values: List([1000.0]))],",
            "simulation.nope",
            (4, 12),
        ),
        (
            "vary: [\n        (path: \"maneuver.flywheel_rpm\", values: List([1000.0])),\n        (path: \"hopper.nope\", values: List([1.0])),\n    ],",
            "hopper.nope",
            (6, 16),
        ),
    ];
    for (body, path, (line, col)) in cases {
        let file = tmp.path().join("bad.ron");
        let text = format!(
            "Sweep(\n    name: \"bad\",\n    base: {:?},\n    {body}\n)\n",
            base.display().to_string()
        );
        std::fs::write(&file, text).expect("write");
        let sweep = Sweep::load(&file).expect("parses");
        match run_sweep(&sweep, &opts(1)) {
            Err(Error::Scene(SceneError::Parse {
                file: f,
                line: l,
                col: c,
                message,
            })) => {
                assert_eq!((l, c), (line, col), "{message}");
                assert!(f.ends_with("bad.ron"), "{f}");
                assert!(message.starts_with(&format!("`{path}`")), "{message}");
                assert!(!message.contains("--set"), "{message}");
            }
            other => panic!("expected a located error, got {other:?}"),
        }
    }
}

#[test]
fn a_case_label_prints_5e_324_short_not_as_324_digits() {
    let s = sweep(
        vec![("hopper.mass", Range::List(vec![5e-324]))],
        &[],
        vec![Model::Analytic],
    );
    match run_sweep(&s, &opts(1)) {
        Err(Error::Scene(SceneError::Invalid { origin, .. })) => {
            assert!(origin.contains("hopper.mass = 5e-324)"), "{origin}");
        }
        other => panic!("expected an invalid-value error, got {other:?}"),
    }
}
