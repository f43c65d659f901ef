//! Monte Carlo statistics against closed forms and published values, and the analytic study
//! whose mean is known exactly.

use hopsim::montecarlo::{
    self as mc, McOptions, Study, key_stats, median_rank, sample_rng, wilson95,
};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn run_in_memory(study: &Study, opts: &McOptions) -> mc::McOutput {
    mc::run_montecarlo(study, opts, None, &|_, _| {}, &AtomicBool::new(false)).unwrap()
}

#[test]
fn wilson_interval_matches_newcombes_table() {
    // Newcombe (1998), Stat. Med. 17:857, Table I, method 3 (score), to the 4 decimals printed.
    for (hits, n, lo, hi) in [
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ] {
        let [a, b] = wilson95(hits, n).unwrap();
        assert!(
            (a - lo).abs() < 6e-5 && (b - hi).abs() < 6e-5,
            "{hits}/{n}: [{a}, {b}]"
        );
    }
}

/// At no hits the score interval's lower end is 0 (its centre and half-width are both
/// z² / (2 (n + z²))) and the upper z² / (n + z²); at all hits the mirror. Round-off had put
/// the lower end at 6.9e-18 for 0 of 30.
#[test]
fn wilson_interval_at_no_hits_starts_at_exactly_zero() {
    let z2 = mc::z975().powi(2);
    for n in [1, 20, 30, 200, 1000] {
        let [a, b] = wilson95(0, n).unwrap();
        let upper = z2 / (n as f64 + z2);
        assert_eq!(a, 0.0, "0/{n}");
        assert!((b - upper).abs() < 1e-15, "0/{n}: {b} vs {upper}");
        let [a, b] = wilson95(n, n).unwrap();
        assert_eq!(b, 1.0, "{n}/{n}");
        assert!((a - (1.0 - upper)).abs() < 1e-15, "{n}/{n}: {a}");
    }
}

#[test]
fn median_ranks_match_the_binomial_tables() {
    // n = 10: P(B ≤ 1) = 11/1024 ≤ 0.025 < P(B ≤ 2) = 56/1024, so [x(2), x(9)];
    // n = 100: the textbook [x(40), x(61)]; n < 6 has no 95 % interval.
    assert_eq!(median_rank(10), Some(2));
    assert_eq!(median_rank(100), Some(40));
    assert_eq!(median_rank(6), Some(1));
    assert_eq!(median_rank(5), None);
    // Every n to 400 and some large ones against the definition, the largest l with
    // P(B ≤ l − 1) ≤ 0.025, summed here from the binomial terms (the library bisects).
    let ns = (1..=400).chain([1001, 4096]);
    for n in ns {
        let (mut l, mut below) = (0, 0.0);
        while l < n / 2 {
            below += binomial_half(n, l);
            // 1e-12: the summed terms' rounding, far below the gaps between ranks.
            if below > 0.025 + 1e-12 {
                break;
            }
            l += 1;
        }
        assert_eq!(median_rank(n), (l >= 1).then_some(l), "n = {n}");
    }
}

#[test]
fn median_interval_covers_at_its_binomial_rate() {
    // Distribution-free: for n = 41 and any continuous law the interval [x(l), x(n+1-l)]
    // holds the median with probability 1 − 2 P(B ≤ l − 1), B ~ Bin(41, ½).
    let n = 41;
    let l = median_rank(n).unwrap();
    let below: f64 = (0..l).map(|k| binomial_half(n, k)).sum();
    let coverage = 1.0 - 2.0 * below;
    let trials = 4000;
    let mut covered = 0;
    for t in 0..trials {
        let (_, mut rng) = sample_rng(99, t);
        // Exponential(1) draws: skewed, median ln 2.
        let x: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
        let [a, b] = key_stats(&x).unwrap().p50_ci95.unwrap();
        covered += usize::from(a <= 2f64.ln() && 2f64.ln() <= b);
    }
    let rate = covered as f64 / trials as f64;
    // 4 binomial standard errors of the rate over 4000 trials.
    let tol = 4.0 * (coverage * (1.0 - coverage) / trials as f64).sqrt();
    assert!(
        (rate - coverage).abs() < tol,
        "coverage {rate} vs {coverage} ± {tol}"
    );
}

fn binomial_half(n: usize, k: usize) -> f64 {
    let ln_choose: f64 = (1..=k).map(|i| ((n - k + i) as f64 / i as f64).ln()).sum();
    (ln_choose - n as f64 * 2f64.ln()).exp()
}

#[test]
fn mean_interval_covers_95_percent_of_normal_samples() {
    // Student t is exact for normal data: coverage 0.95 at any n.
    let (n, trials) = (12, 4000);
    let mut covered = 0;
    for t in 0..trials {
        let (_, mut rng) = sample_rng(5, t);
        let x: Vec<f64> = (0..n)
            .map(|_| 3.0 + 2.0 * Distribution::<f64>::sample(&StandardNormal, &mut rng))
            .collect();
        let [a, b] = key_stats(&x).unwrap().mean_ci95.unwrap();
        covered += usize::from(a <= 3.0 && 3.0 <= b);
    }
    let rate = covered as f64 / trials as f64;
    let tol = 4.0 * (0.95 * 0.05 / trials as f64).sqrt();
    assert!((rate - 0.95).abs() < tol, "coverage {rate}");
}

#[test]
fn quantiles_of_a_known_list() {
    // Type-7 quantiles of 1..=11 are 1 + 10 q; the sd of 1..=11 is √11.
    let x: Vec<f64> = (1..=11).rev().map(f64::from).collect();
    let s = key_stats(&x).unwrap();
    assert_eq!(
        (s.p05, s.p25, s.p50, s.p75, s.p95),
        (1.5, 3.5, 6.0, 8.5, 10.5)
    );
    assert!((s.sd - 11f64.sqrt()).abs() < 1e-12);
    assert_eq!((s.min, s.max, s.mean), (1.0, 11.0, 6.0));
}

/// c of range = c ω_f² (rpm) for the impulsive hop of landing_flat (Eqs 13, 20, 29):
/// v = l η ω_f with η = I_f / (I_r + m l²), range = v² sin 2α / g.
pub fn range_per_rpm_squared() -> f64 {
    let (m, ir, i_f, l, alpha, g) = (2.3, 0.013, 9.5e-4, 0.168, 45f64.to_radians(), 5.8e-3);
    let eta = i_f / (ir + m * l * l);
    let w = std::f64::consts::PI / 30.0;
    (l * eta * w).powi(2) * (2.0 * alpha).sin() / g
}

#[test]
fn analytic_study_mean_range_is_c_times_mu2_plus_sigma2() {
    let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[]).unwrap();
    let out = run_in_memory(&study, &McOptions::default());
    let (mu, sigma) = (1500.0, 150.0);
    let c = range_per_rpm_squared();
    let exact = c * (mu * mu + sigma * sigma);
    let (_, s) = out
        .statistics
        .keys
        .iter()
        .find(|(k, _)| k == "range_flat_m")
        .unwrap();
    assert_eq!((s.n, out.statistics.failed), (10_000, 0));
    let [lo, hi] = s.mean_ci95.unwrap();
    assert!(
        lo <= exact && exact <= hi,
        "E = {exact} not in [{lo}, {hi}]"
    );
    // sd of c ω² for normal ω: c √(4 μ² σ² + 2 σ⁴); the sample sd's error at n = 10⁴ is
    // about 1 %, so 4 % is 4 standard errors.
    let sd = c * (4.0 * mu * mu * sigma * sigma + 2.0 * sigma.powi(4)).sqrt();
    assert!((s.sd / sd - 1.0).abs() < 0.04, "sd {} vs {sd}", s.sd);
    // The site [15, 20] m: P = P(√(15/c) ≤ ω ≤ √(20/c)) for normal ω, within its Wilson CI.
    let p = phi(((20.0 / c).sqrt() - mu) / sigma) - phi(((15.0 / c).sqrt() - mu) / sigma);
    let [a, b] = out.statistics.targets[0].ci95.unwrap();
    assert!(a <= p && p <= b, "P = {p} not in [{a}, {b}]");
}

/// The standard normal CDF through erf by Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7),
/// independent of statrs.
pub fn phi(x: f64) -> f64 {
    0.5 * (1.0 + erf(x / 2f64.sqrt()))
}

fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.3275911 * x.abs());
    let poly = t
        * (0.254829592
            + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    (1.0 - poly * (-x * x).exp()).copysign(x)
}

#[test]
fn samples_are_the_same_bytes_whatever_the_jobs() {
    let study = Study::load(Path::new("scenes/studies/reduced_stride.ron"), &[]).unwrap();
    let opts = |jobs| McOptions {
        samples: Some(60),
        jobs: Some(jobs),
        ..Default::default()
    };
    let one = run_in_memory(&study, &opts(1));
    let two = run_in_memory(&study, &opts(2));
    assert_eq!(one.samples_csv, two.samples_csv);
    assert_eq!(one.statistics_json, two.statistics_json);
    // A sample's draws depend on (seed, index) only: the first 30 of 60 are those of a run of 30.
    let short = run_in_memory(
        &study,
        &McOptions {
            samples: Some(30),
            ..opts(2)
        },
    );
    assert_eq!(short.rows[..], one.rows[..30]);
}

#[test]
fn draws_follow_their_distributions() {
    // Uniform(0.6, 1.2) friction and a 3:1 weighted brake choice over 4000 samples: the
    // mean 0.9 (sd 0.6/√12 ≈ 0.173, standard error 0.0027) and the share 0.75 (standard
    // error 0.0068), each to 4 standard errors.
    let study = Study::load(Path::new("scenes/studies/landing_flat.ron"), &[]).unwrap();
    let (mut sum, mut constant, n) = (0.0, 0, 4000);
    for i in 0..n {
        let (_, mut rng) = sample_rng(study.file.seed, i);
        let draws: Vec<_> = study
            .file
            .vary
            .iter()
            .map(|v| v.dist.draw(&mut rng))
            .collect();
        let mc::Draw::Number(mu) = draws[1] else {
            panic!("friction is a number")
        };
        assert!((0.6..1.2).contains(&mu));
        sum += mu;
        constant += usize::from(draws[2] == mc::Draw::Choice(0));
        let mc::Draw::Number(x0) = draws[4] else {
            panic!("start_x is a number")
        };
        assert!((-0.3..=0.3).contains(&x0));
    }
    assert!((sum / n as f64 - 0.9).abs() < 4.0 * 0.0027);
    assert!((constant as f64 / n as f64 - 0.75).abs() < 4.0 * 0.0068);
}

/// A study file's own `set` path that does not apply was reported as `--set PATH`: now
/// located at the path in the study file.
#[test]
fn a_study_files_own_bad_set_path_is_located_in_the_file_not_called_a_set() {
    let tmp = tempfile::tempdir().expect("tmp");
    let base = std::fs::canonicalize("scenes/hedgehog_phobos.ron").expect("scene");
    let file = tmp.path().join("st.ron");
    let text = format!(
        "MonteCarlo(\n    name: \"st\",\n    base: {:?},\n    model: Analytic,\n    samples: 10,\n    \
         seed: 1,\n    set: [(\"maneuver.nope\", \"Impulsive\")],\n    \
         vary: [(path: \"maneuver.flywheel_rpm\", dist: Normal(mean: 1500.0, sd: 150.0))],\n)\n",
        base.display().to_string()
    );
    std::fs::write(&file, text).expect("write");
    let err = Study::load(&file, &[])
        .expect_err("a bad set path")
        .to_string();
    assert!(err.contains("st.ron:7:12: `maneuver.nope`"), "{err}");
    assert!(!err.contains("--set"), "{err}");
}

/// `--samples` had no upper bound: rows for every sample are held in memory, so 1e9 samples
/// would allocate until the process aborted. Past the limit the study is refused at once.
#[test]
fn a_sample_count_past_the_limit_is_refused_before_any_sample_runs() {
    let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[]).unwrap();
    let opts = McOptions {
        samples: Some(mc::MAX_SAMPLES + 1),
        ..Default::default()
    };
    let progress = std::cell::Cell::new(0);
    let err = mc::run_montecarlo(
        &study,
        &opts,
        None,
        &|done, _| progress.set(progress.get().max(done)),
        &AtomicBool::new(false),
    )
    .expect_err("too many samples");
    assert!(err.to_string().contains("1000001 is out of range"), "{err}");
    assert_eq!(progress.get(), 0, "no sample ran");
}

/// An engine study's `rest_pose` column holds each sample's own run's pose, and
/// `rest_poses` counts them with their Wilson intervals.
#[test]
fn an_engine_studys_rest_poses_are_its_samples_own_runs_poses() {
    let sets = [
        "hopper.body_radius=Some(0.0924)",
        "hopper.spike_angle_deg=30.0",
    ]
    .map(|s| hopsim::scene::Override::parse(s).unwrap());
    let study = Study::load(Path::new("scenes/studies/landing_drop_flat.ron"), &sets).unwrap();
    let opts = McOptions {
        samples: Some(6),
        jobs: Some(2),
        ..Default::default()
    };
    let out = run_in_memory(&study, &opts);
    let header: Vec<&str> = out.samples_csv.lines().next().unwrap().split(',').collect();
    let at = header.iter().position(|c| *c == "rest_pose").unwrap() - 2;
    let mut counts = std::collections::BTreeMap::new();
    for row in &out.rows {
        let scene = mc::sample_scene(&study, study.file.seed, row.sample).unwrap();
        let own = hopsim::study::summary(&scene, hopsim::Model::Engine).unwrap();
        let pose = own.rest_pose.map_or("", hopsim::RestPose::name);
        assert_eq!(row.cells[at], pose, "sample {}", row.sample);
        *counts.entry(pose).or_insert(0) += 1;
    }
    let stats: serde_json::Value = serde_json::from_str(&out.statistics_json).unwrap();
    let shares = stats["rest_poses"].as_array().unwrap();
    assert_eq!(shares.len(), 4);
    for s in shares {
        let (pose, hits) = (s["pose"].as_str().unwrap(), s["hits"].as_u64().unwrap());
        assert_eq!(hits, counts.get(pose).copied().unwrap_or(0), "{pose}");
        assert_eq!(s["n"].as_u64().unwrap(), 6);
        let ci = wilson95(hits as usize, 6).unwrap();
        assert_eq!(s["ci95"][0].as_f64().unwrap(), ci[0]);
    }
}
