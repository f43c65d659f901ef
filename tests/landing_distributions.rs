//! The engine's landing distributions against those of the engine at commit 2ce6a9d (recorded
//! in tests/data before the engine's rewrite into a rapier plugin): the same 500 samples of the
//! flat, slope and boulder-field landing studies, compared outcome by outcome with the
//! two-sample Kolmogorov–Smirnov test, whose p-value is checked first against the exact
//! distribution of the statistic.

use hopsim::Summary;
use hopsim::montecarlo::ks::two_sample;
use hopsim::montecarlo::{self as mc, McOptions, SampleRow, Study};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// The compared outcomes: the columns of the recorded files after `sample`.
const KEYS: [&str; 3] = ["rest_x_m", "bounces", "rest_time_s"];
/// Samples of each study, recorded and run.
const SAMPLES: usize = 500;
/// The least p-value accepted: under the null, a key is refused once in a hundred.
const P_MIN: f64 = 0.01;

/// P(D ≥ k/n) for two samples of n each, exactly (Gnedenko and Korolyuk 1951):
/// 2 Σ_{j≥1} (−1)^(j−1) C(2n, n − jk) / C(2n, n).
fn exact_two_sample_tail(n: usize, k: usize) -> f64 {
    // C(2n, n − m) / C(2n, n) = Π_{i=1..m} (n − m + i) / (n + i).
    let ratio = |m: usize| -> f64 {
        (1..=m)
            .map(|i| (n - m + i) as f64 / (n + i) as f64)
            .product()
    };
    let mut sum = 0.0;
    let mut sign = 1.0;
    let mut j = 1;
    while j * k <= n {
        sum += sign * ratio(j * k);
        sign = -sign;
        j += 1;
    }
    2.0 * sum
}

#[test]
fn ks_p_value_matches_the_exact_two_sample_distribution_at_500_against_500() {
    // {0..499} against itself shifted by k: D = k/500 exactly. From p = 0.8 down to 0.008 the
    // asymptotic tail with Stephens' correction is measured 1.0 % to 8.0 % (relative) below the
    // exact P(D ≥ k/n), the lattice's step showing near the tail; so p ≥ 0.01 refuses at a true
    // level of about 1.1 %. 10 % bounds the measured gap.
    let n = SAMPLES;
    let a: Vec<f64> = (0..n).map(|i| i as f64).collect();
    for k in [20, 27, 32, 36, 40, 45, 52] {
        let b: Vec<f64> = a.iter().map(|x| x + k as f64).collect();
        let test = two_sample(&a, &b);
        assert!((test.statistic - k as f64 / n as f64).abs() < 1e-12);
        let exact = exact_two_sample_tail(n, k);
        let rel = test.p_value / exact - 1.0;
        assert!(
            (-0.10..0.0).contains(&rel),
            "D = {k}/{n}: p {} against the exact {exact}",
            test.p_value
        );
    }
    // The exact tail itself: n = 2, D = 1 happens for 2 of the C(4, 2) = 6 arrangements.
    assert!((exact_two_sample_tail(2, 2) - 1.0 / 3.0).abs() < 1e-15);
}

/// The outcomes of a study's samples: each key's values over the samples that succeeded, and
/// how many failed.
struct Outcomes {
    values: [Vec<f64>; 3],
    failed: usize,
}

/// The recorded outcomes in `file` (tests/data: sample, the three keys, failed).
fn recorded(file: &str) -> Outcomes {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("sample,rest_x_m,bounces,rest_time_s,failed")
    );
    let mut out = Outcomes {
        values: [Vec::new(), Vec::new(), Vec::new()],
        failed: 0,
    };
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 5, "{file}: {line}");
        assert_eq!(cells[0].parse::<usize>().unwrap(), i, "{file}: {line}");
        if cells[4] == "1" {
            out.failed += 1;
            continue;
        }
        for (col, cell) in out.values.iter_mut().zip(&cells[1..4]) {
            col.push(cell.parse().unwrap());
        }
    }
    assert_eq!(out.values[0].len() + out.failed, SAMPLES, "{file}");
    out
}

/// The first [`SAMPLES`] samples of the study at `path`, run in parallel by the Monte Carlo
/// API.
fn run(path: &str) -> Outcomes {
    let study = Study::load(Path::new(path), &[]).unwrap();
    let opts = McOptions {
        samples: Some(SAMPLES),
        ..McOptions::default()
    };
    let out = mc::run_montecarlo(&study, &opts, None, &|_, _| {}, &AtomicBool::new(false)).unwrap();
    let first = study.file.vary.len();
    let at = |key: &str| first + Summary::CSV_KEYS.iter().position(|k| *k == key).unwrap();
    let mut new = Outcomes {
        values: [Vec::new(), Vec::new(), Vec::new()],
        failed: 0,
    };
    for row in &out.rows {
        if row.failed() {
            new.failed += 1;
            continue;
        }
        for (col, key) in new.values.iter_mut().zip(KEYS) {
            col.push(number(row, at(key)));
        }
    }
    new
}

fn number(row: &SampleRow, i: usize) -> f64 {
    row.number(i)
        .unwrap_or_else(|| panic!("sample {}: cell {i} = {:?}", row.sample, row.cells[i]))
}

/// Two-sided p of `b` failures against `a` when both studies fail at the same rate: given
/// a + b failures, b is Binomial(a + b, 1/2) (the exact conditional test of two Poisson
/// counts), so p = 2 P(X ≤ min(a, b)), at most 1.
fn failures_p(a: usize, b: usize) -> f64 {
    let n = a + b;
    // C(n, k) / 2^n through logarithms: n may be in the hundreds if a change breaks a study.
    let pmf = |k: usize| -> f64 {
        let ln_choose: f64 = (1..=k).map(|i| ((n - k + i) as f64 / i as f64).ln()).sum();
        (ln_choose - n as f64 * std::f64::consts::LN_2).exp()
    };
    (2.0 * (0..=a.min(b)).map(pmf).sum::<f64>()).min(1.0)
}

#[test]
fn failure_count_test_is_the_binomial_tail() {
    // 0 against 7: 2 / 2^7; 1 against 1: the whole law; 0 against 0: nothing to refuse.
    assert!((failures_p(0, 7) - 2.0 / 128.0).abs() < 1e-12);
    assert!((failures_p(7, 0) - 2.0 / 128.0).abs() < 1e-12);
    // 1 against 9: 2 (1 + 10) / 2^10.
    assert!((failures_p(1, 9) - 22.0 / 1024.0).abs() < 1e-12);
    assert_eq!(failures_p(1, 1), 1.0);
    assert_eq!(failures_p(0, 0), 1.0);
}

/// The p-values of `new` against `reference`, key by key, and of their failure counts.
fn p_values(reference: &Outcomes, new: &Outcomes) -> ([f64; 3], f64) {
    let ks = std::array::from_fn(|k| two_sample(&reference.values[k], &new.values[k]).p_value);
    (ks, failures_p(reference.failed, new.failed))
}

/// `path`'s 500 samples by the code under test against the 2ce6a9d engine's in `reference`.
fn same_as_recorded(path: &str, reference: &str) {
    let reference = recorded(reference);
    let new = run(path);
    let (ks, failures) = p_values(&reference, &new);
    for (key, p) in KEYS.iter().zip(ks) {
        assert!(p >= P_MIN, "{path}: {key}: KS p = {p} < {P_MIN}");
    }
    assert!(
        failures >= P_MIN,
        "{path}: {} failed samples against {} recorded: p = {failures}",
        new.failed,
        reference.failed
    );
}

#[test]
fn flat_landing_distribution_matches_the_engine_of_2ce6a9d() {
    same_as_recorded(
        "scenes/studies/landing_flat.ron",
        "tests/data/landing_flat_2ce6a9d.csv",
    );
}

#[test]
fn slope_landing_distribution_matches_the_engine_of_2ce6a9d() {
    same_as_recorded(
        "scenes/studies/landing_slope.ron",
        "tests/data/landing_slope_2ce6a9d.csv",
    );
}

#[test]
fn boulder_field_landing_distribution_matches_the_engine_of_2ce6a9d() {
    same_as_recorded(
        "scenes/studies/landing_boulders.ron",
        "tests/data/landing_boulders_2ce6a9d.csv",
    );
}
