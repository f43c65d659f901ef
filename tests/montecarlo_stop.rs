//! A study's stop rule: it stops at the first batch whose interval is narrower than the width
//! (recomputed here from `samples.csv`), near the n that the closed-form spread predicts,
//! with the bytes of a study of that many samples; a resume finishes it into the same bytes;
//! a bad rule is refused naming its field.

use hopsim::montecarlo::{self as mc, McOptions, Study};
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The analytic range study (ω_f ~ Normal(1500, 150) rpm) with `stop` and `samples` (its
/// cap), written beside a copy of its base scene.
fn study_with(dir: &Path, samples: usize, stop: &str) -> PathBuf {
    let text = std::fs::read_to_string("scenes/studies/analytic_range.ron").expect("reads");
    let text = text
        .replace(
            "samples: 10000,",
            &format!("samples: {samples},\n    stop: {stop},"),
        )
        .replace("\"../landing_flat.ron\"", "\"landing_flat.ron\"");
    std::fs::copy("scenes/landing_flat.ron", dir.join("landing_flat.ron")).expect("copies");
    let path = dir.join("stop.ron");
    std::fs::write(&path, text).expect("writes");
    path
}

fn run(study: &Study, samples: Option<usize>, out: Option<&Path>) -> mc::McOutput {
    let opts = McOptions {
        samples,
        jobs: Some(2),
        ..Default::default()
    };
    mc::run_montecarlo(study, &opts, out, &|_, _| {}, &AtomicBool::new(false)).expect("runs")
}

/// The `range_flat_m` and `maneuver.flywheel_rpm` columns of `samples.csv`.
fn columns(csv: &str) -> (Vec<f64>, Vec<f64>) {
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header = reader.headers().expect("header").clone();
    let at = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (r, w) = (at("range_flat_m"), at("maneuver.flywheel_rpm"));
    reader
        .records()
        .map(|rec| {
            let rec = rec.expect("record");
            (
                rec[r].parse::<f64>().expect("range"),
                rec[w].parse::<f64>().expect("rpm"),
            )
        })
        .unzip()
}

/// The width of the Student-t 95 % interval of the mean of `v`, computed here.
fn mean_width(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let t = StudentsT::new(0.0, 1.0, n - 1.0)
        .expect("t")
        .inverse_cdf(0.975);
    2.0 * t * sd / n.sqrt()
}

#[test]
fn a_width_rule_stops_at_the_first_narrow_batch_near_the_n_the_spread_predicts() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (width, batch) = (0.4, 100);
    let rule = format!(
        "Some(Width(output: \"range_flat_m\", statistic: \"mean\", width: {width}, batch: {batch}))"
    );
    let study = Study::load(&study_with(tmp.path(), 5000, &rule), &[]).expect("loads");
    let stopped = run(&study, None, None);
    let n = stopped.statistics.samples;
    let outcome = stopped.statistics.stop.clone().expect("a stop outcome");
    assert_eq!((outcome.stopped_by, outcome.samples), ("width", n));
    assert!(n.is_multiple_of(batch) && n < 5000, "{n}");

    // The rule recomputed from the table: narrow at n, not at n − batch.
    let (range, rpm) = columns(&stopped.samples_csv);
    assert_eq!(range.len(), n);
    let reached = mean_width(&range);
    assert!(reached < width, "{reached}");
    assert!((outcome.width_reached.expect("a width") - reached).abs() < 1e-12 * reached);
    assert!(mean_width(&range[..n - batch]) >= width);

    // The closed form: R = c ω² with ω ~ Normal(μ, σ) has Var R = c² (4 μ² σ² + 2 σ⁴), so
    // the interval is narrower than w from n* = (2 z sd / w)² on. The sample sd's relative
    // error is about 1/√(2n), n*'s twice that: the stop lies within a batch of n* ± 4 of
    // those.
    let c = range[0] / rpm[0].powi(2);
    let (mu, sigma) = (1500.0f64, 150.0f64);
    let sd = c * (4.0 * mu * mu * sigma * sigma + 2.0 * sigma.powi(4)).sqrt();
    let z = 1.959_963_984_540_054;
    let predicted = (2.0 * z * sd / width).powi(2);
    let noise = 4.0 * predicted * 2.0 / (2.0 * predicted).sqrt();
    assert!(
        (n as f64) > predicted - noise && (n as f64) < predicted + noise + batch as f64,
        "stopped at {n}, predicted {predicted:.0} ± {noise:.0} (+ a batch)"
    );

    // The same bytes as the study of n samples: the table, the convergence, the statistics
    // but for the stop's outcome.
    let plain = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[]).expect("loads");
    let fixed = run(&plain, Some(n), None);
    assert_eq!(stopped.samples_csv, fixed.samples_csv);
    assert_eq!(stopped.convergence_csv, fixed.convergence_csv);
    let mut without: serde_json::Value =
        serde_json::from_str(&stopped.statistics_json).expect("json");
    without.as_object_mut().expect("object").remove("stop");
    let fixed_json: serde_json::Value = serde_json::from_str(&fixed.statistics_json).expect("json");
    assert_eq!(without, fixed_json);
    assert_eq!(
        stopped.statistics_json,
        fixed.statistics_json.replacen(
            "\n}\n",
            &format!(
                ",\n  \"stop\": {}\n}}\n",
                serde_json::to_string_pretty(&outcome)
                    .expect("json")
                    .replace('\n', "\n  ")
            ),
            1
        ),
        "only the stop's outcome is added, at the end"
    );
}

#[test]
fn a_width_rule_that_is_never_met_runs_the_cap_and_says_so() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rule =
        "Some(Width(output: \"target:site\", statistic: \"probability\", width: 0.01, batch: 64))";
    let study = Study::load(&study_with(tmp.path(), 300, rule), &[]).expect("loads");
    let out = run(&study, None, None);
    let outcome = out.statistics.stop.expect("an outcome");
    assert_eq!((outcome.stopped_by, outcome.samples), ("max_samples", 300));
    // The Wilson interval of the target's share over 300 samples, here.
    let t = &out.statistics.targets[0];
    let [lo, hi] = t.ci95.expect("an interval");
    assert_eq!(outcome.width_reached, Some(hi - lo));
    assert!(hi - lo > 0.01);
}

#[test]
fn an_interrupted_study_with_a_stop_rule_resumes_into_the_uninterrupted_bytes() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rule = "Some(Width(output: \"range_flat_m\", statistic: \"p50\", width: 0.9, batch: 50))";
    let study = Study::load(&study_with(tmp.path(), 3000, rule), &[]).expect("loads");
    let whole = tmp.path().join("whole");
    run(&study, None, Some(&whole));
    let out = tmp.path().join("cut");
    let cancel = AtomicBool::new(false);
    let opts = McOptions {
        jobs: Some(1),
        ..Default::default()
    };
    let stop_at = |done: usize, total: usize| {
        if total >= 150 && done >= 120 {
            cancel.store(true, Ordering::Relaxed);
        }
    };
    let e =
        mc::run_montecarlo(&study, &opts, Some(&out), &stop_at, &cancel).expect_err("interrupted");
    assert!(matches!(e, mc::Error::Interrupted { .. }), "{e}");
    let resume = McOptions {
        resume: true,
        ..opts.clone()
    };
    let resume_run = || {
        mc::run_montecarlo(
            &study,
            &resume,
            Some(&out),
            &|_, _| {},
            &AtomicBool::new(false),
        )
        .expect("resumes")
    };
    let resumed = resume_run();
    assert_eq!(
        resumed.statistics.stop.expect("outcome").stopped_by,
        "width"
    );
    for f in [
        "samples.csv",
        "statistics.json",
        "convergence.csv",
        "journal.jsonl",
    ] {
        let read = |d: &Path| std::fs::read(d.join(f)).expect("reads");
        assert_eq!(read(&out), read(&whole), "{f}");
    }
    // A resume of the finished folder runs nothing and writes the same files.
    resume_run();
    assert_eq!(
        std::fs::read(out.join("samples.csv")).expect("reads"),
        std::fs::read(whole.join("samples.csv")).expect("reads")
    );
}

#[test]
fn a_bad_stop_rule_is_refused_naming_its_field_value_and_range() {
    let tmp = tempfile::tempdir().expect("tmp");
    let cases = [
        (
            "output: \"rest_x\", statistic: \"mean\", width: 1.0, batch: 10",
            "stop.output",
            "`rest_x`",
        ),
        (
            "output: \"range_flat_m\", statistic: \"p95\", width: 1.0, batch: 10",
            "stop.statistic",
            "mean, p50",
        ),
        (
            "output: \"target:site\", statistic: \"mean\", width: 1.0, batch: 10",
            "stop.statistic",
            "probability",
        ),
        (
            "output: \"range_flat_m\", statistic: \"mean\", width: 0.0, batch: 10",
            "stop.width",
            "> 0",
        ),
        (
            "output: \"range_flat_m\", statistic: \"mean\", width: inf, batch: 10",
            "stop.width",
            "finite",
        ),
        (
            "output: \"range_flat_m\", statistic: \"mean\", width: 1.0, batch: 0",
            "stop.batch",
            "1 … 200",
        ),
        (
            "output: \"range_flat_m\", statistic: \"mean\", width: 1.0, batch: 201",
            "stop.batch",
            "1 … 200",
        ),
    ];
    for (fields, field, range) in cases {
        let path = study_with(tmp.path(), 200, &format!("Some(Width({fields}))"));
        let e = Study::load(&path, &[]).expect_err("refused").to_string();
        assert!(
            e.contains("stop.ron") && e.contains(field) && e.contains(range),
            "{e}"
        );
    }
    let rule = "Some(Width(output: \"range_flat_m\", statistic: \"mean\", width: 1.0, batch: 10))";
    let study = Study::load(&study_with(tmp.path(), 200, rule), &[]).expect("loads");
    let sharded = McOptions {
        shard: Some((1, 2)),
        ..Default::default()
    };
    let e = mc::run_montecarlo(&study, &sharded, None, &|_, _| {}, &AtomicBool::new(false))
        .expect_err("refused")
        .to_string();
    assert!(e.contains("--shard 1/2") && e.contains("stop rule"), "{e}");
    let fewer = McOptions {
        samples: Some(5),
        ..Default::default()
    };
    let e = mc::run_montecarlo(&study, &fewer, None, &|_, _| {}, &AtomicBool::new(false))
        .expect_err("refused")
        .to_string();
    assert!(e.contains("stop.batch") && e.contains("1 … 5"), "{e}");
}
