//! `convergence.csv`: each statistic with an interval against the number of samples. Its last
//! row of each statistic is `statistics.json`'s, and its row at n is the `statistics.json` of
//! the study run with n samples (sample i draws from (seed, i) only, so that study's samples
//! are the first n).

use hopsim::montecarlo::{self as mc, McOptions, Study};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn run(study: &Study, samples: usize) -> mc::McOutput {
    let opts = McOptions {
        samples: Some(samples),
        jobs: Some(2),
        ..Default::default()
    };
    mc::run_montecarlo(study, &opts, None, &|_, _| {}, &AtomicBool::new(false)).expect("runs")
}

/// An estimate and its interval's ends.
type Estimate = (f64, Option<f64>, Option<f64>);
/// `convergence.csv` as (output, statistic, n) → (estimate, low, high), the numbers parsed.
type Table = BTreeMap<(String, String, usize), Estimate>;
/// The statistics at one n: (output, statistic) → (estimate, low, high).
type AtN = BTreeMap<(String, String), Estimate>;

fn table(csv: &str) -> Table {
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(str::to_string)
        .collect();
    assert_eq!(
        header,
        ["output", "statistic", "n", "estimate", "low", "high"]
    );
    let number = |s: &str| (!s.is_empty()).then(|| s.parse::<f64>().expect("a number"));
    reader
        .records()
        .map(|r| {
            let r = r.expect("record");
            (
                (r[0].to_string(), r[1].to_string(), r[2].parse().expect("n")),
                (
                    number(&r[3]).expect("estimate"),
                    number(&r[4]),
                    number(&r[5]),
                ),
            )
        })
        .collect()
}

/// Every statistic with an interval in `statistics.json`, as `convergence.csv` names it:
/// (output, statistic) → (estimate, low, high). (From the typed statistics that
/// `statistics.json` serialises: serde_json's default float parsing may miss by an ulp.)
fn reported(s: &mc::Statistics) -> AtN {
    let split = |ci: Option<[f64; 2]>| (ci.map(|c| c[0]), ci.map(|c| c[1]));
    let mut out = BTreeMap::new();
    let mut put = |output: String, statistic: &str, estimate: f64, ci: Option<[f64; 2]>| {
        let (lo, hi) = split(ci);
        out.insert((output, statistic.to_string()), (estimate, lo, hi));
    };
    for (key, k) in &s.keys {
        put(key.clone(), "mean", k.mean, k.mean_ci95);
        put(key.clone(), "p50", k.p50, k.p50_ci95);
    }
    for t in &s.targets {
        if let Some(p) = t.probability {
            put(format!("target:{}", t.name), "probability", p, t.ci95);
        }
    }
    for r in s.rest_poses.iter().flatten() {
        if let Some(p) = r.probability {
            put(format!("rest_pose:{}", r.pose), "probability", p, r.ci95);
        }
    }
    for r in s.reach_within_hops.iter().flatten() {
        if let Some(p) = r.probability {
            put(
                format!("reach_within_hops:{}", r.hops),
                "probability",
                p,
                r.ci95,
            );
        }
    }
    out
}

/// The table's rows at `n`, as [`reported`] gives them.
fn at(table: &Table, n: usize) -> AtN {
    table
        .iter()
        .filter(|((_, _, m), _)| *m == n)
        .map(|((o, s, _), v)| ((o.clone(), s.clone()), *v))
        .collect()
}

fn check_study(path: &str, samples: usize, part: usize) {
    let study = Study::load(Path::new(path), &[]).expect("loads");
    let whole = run(&study, samples);
    let t = table(&whole.convergence_csv);
    let want = reported(&whole.statistics);
    assert!(!want.is_empty());
    // Every statistic is in the table at n = N, with statistics.json's value exactly.
    assert_eq!(at(&t, samples), want, "{path}: at n = N");
    // At n = `part` the statistics of the study run with that many samples.
    assert!(mc::ladder(samples).contains(&part));
    let first = run(&study, part);
    assert_eq!(
        at(&t, part),
        reported(&first.statistics),
        "{path}: at n = {part}"
    );
}

#[test]
fn the_last_row_of_each_statistic_is_statistics_json_and_each_row_the_study_of_that_many_samples() {
    // Targets and keys (analytic), failed samples among them, rest poses (engine).
    check_study("scenes/studies/analytic_range.ron", 400, 37);
    check_study("scenes/studies/failing_analytic.ron", 120, 61);
    check_study("scenes/studies/landing_flat.ron", 24, 13);
}

#[test]
fn the_ladder_is_every_n_to_50_then_grows_by_a_tenth_and_ends_at_n() {
    assert_eq!(mc::ladder(7), (1..=7).collect::<Vec<_>>());
    let l = mc::ladder(1000);
    assert_eq!(&l[..50], (1..=50).collect::<Vec<_>>().as_slice());
    assert_eq!(&l[50..53], [55, 61, 68]);
    assert_eq!(l.last(), Some(&1000));
    for w in l[50..].windows(2) {
        // Each step a tenth of n (rounded up), the last one cut at N.
        assert!(w[1] <= w[0] + w[0].div_ceil(10) && w[1] > w[0], "{w:?}");
    }
    // About 8 points an octave above 50: 50 + log(N / 50) / log(1.1) + 1.
    let expected = 50.0 + (1000.0f64 / 50.0).ln() / 1.1f64.ln();
    assert!((l.len() as f64 - expected).abs() <= 2.0, "{}", l.len());
}

#[test]
fn the_convergence_files_are_written_and_no_plot_may_take_their_names() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[]).expect("loads");
    let out = tmp.path().join("run");
    let opts = McOptions {
        samples: Some(60),
        ..Default::default()
    };
    mc::run_montecarlo(
        &study,
        &opts,
        Some(&out),
        &|_, _| {},
        &AtomicBool::new(false),
    )
    .expect("runs");
    let csv = std::fs::read_to_string(out.join(mc::CONVERGENCE_CSV)).expect("reads");
    let svg = std::fs::read_to_string(out.join(mc::CONVERGENCE_SVG)).expect("reads");
    assert!(csv.starts_with("output,statistic,n,estimate,low,high\n"));
    // One panel per output that varies: the range, the range's other keys that follow the
    // speed, and the target; not tau_min_Nm, which no draw changes.
    assert!(svg.contains("range_flat_m: mean (blue), median (red), 95 %"));
    assert!(svg.contains("target:site: probability, Wilson 95 %"));
    assert!(!svg.contains("tau_min_Nm:"));
    for name in [mc::CONVERGENCE_CSV, mc::CONVERGENCE_SVG] {
        let text = format!(
            "MonteCarlo(name: \"x\", base: \"../landing_flat.ron\", model: Analytic, samples: 10, \
             seed: 1, vary: [(path: \"maneuver.flywheel_rpm\", dist: Normal(mean: 1500.0, sd: 1.0))], \
             plots: [(file: \"{name}\", kind: Cdf(key: \"range_flat_m\"))])"
        );
        let path = tmp.path().join("studies").join("x.ron");
        std::fs::create_dir_all(path.parent().expect("dir")).expect("dir");
        std::fs::write(
            tmp.path().join("landing_flat.ron"),
            std::fs::read("scenes/landing_flat.ron").expect("reads"),
        )
        .expect("writes");
        std::fs::write(&path, text).expect("writes");
        let e = Study::load(&path, &[]).expect_err("refused").to_string();
        assert!(
            e.contains(&format!("plots `{name}`")) && e.contains("writes itself"),
            "{e}"
        );
    }
}
