//! Sensitivity: Spearman's ρ against its closed form for a bivariate normal and its interval's
//! coverage, and the variance-based indices of the Saltelli design against the Ishigami
//! function's and a linear model's closed forms, within the estimator's sampling error.

use hopsim::montecarlo::{self as mc, Dist, Draw, McOptions, Study};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::PI;

/// n pairs of a bivariate standard normal with correlation r.
fn binormal(rng: &mut ChaCha8Rng, n: usize, r: f64) -> (Vec<f64>, Vec<f64>) {
    (0..n)
        .map(|_| {
            let (a, b): (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
            (a, r * a + (1.0 - r * r).sqrt() * b)
        })
        .unzip()
}

#[test]
fn spearman_of_a_bivariate_normal_is_six_over_pi_asin_half_r() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let r: f64 = 0.6;
    let want = 6.0 / PI * (r / 2.0).asin();
    let (x, y) = binormal(&mut rng, 20_000, r);
    let got = mc::spearman(&x, &y);
    // Its standard error at n = 20,000: about √((1 + ρ²/2)/n) (1 − ρ²) = 0.0053.
    let se = ((1.0 + want * want / 2.0) / 20_000.0).sqrt() * (1.0 - want * want);
    let rho = got.rho.expect("a correlation");
    assert!((rho - want).abs() < 4.0 * se, "{rho} vs {want} (se {se})");
    // Ties take their average rank: x and its rounding have ρ = 1 only when no order breaks.
    assert_eq!(mc::ranks(&[3.0, 1.0, 3.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
}

#[test]
fn the_rank_correlation_interval_covers_at_its_rate() {
    // 2,000 samples of 40 pairs: the count of covers is Binomial(2000, 0.95), sd 9.7; the
    // Fisher-z interval with the rank variance is approximate, so the bounds allow ±4 sd
    // around 1,900.
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let r: f64 = 0.5;
    let truth = 6.0 / PI * (r / 2.0).asin();
    let covers = (0..2000)
        .filter(|_| {
            let (x, y) = binormal(&mut rng, 40, r);
            let [lo, hi] = mc::spearman(&x, &y).ci95.expect("an interval");
            lo <= truth && truth <= hi
        })
        .count();
    assert!((1861..=1939).contains(&covers), "{covers} of 2000");
}

/// Draws of a design over `dists` with `n` base samples: the outputs of `f` for A, B and
/// each A_B^i, laid out as [`mc::sobol_indices`] takes them.
fn design(
    dists: &[Dist],
    n: usize,
    f: impl Fn(&[f64]) -> f64,
) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let k = dists.len();
    let (mut fa, mut fb, mut fab) = (Vec::new(), Vec::new(), vec![Vec::new(); k]);
    for s in 0..n * (k + 2) {
        let (_, draws) = mc::sample_draws(dists, 9, s, true);
        let x: Vec<f64> = draws
            .iter()
            .map(|d| match d {
                Draw::Number(x) => *x,
                d => panic!("{d:?}"),
            })
            .collect();
        match mc::DesignRow::of(s, k) {
            mc::DesignRow::A(_) => fa.push(f(&x)),
            mc::DesignRow::B(_) => fb.push(f(&x)),
            mc::DesignRow::AB(_, i) => fab[i].push(f(&x)),
        }
    }
    (fa, fb, fab)
}

/// Each index's standard error from its estimator's terms: sd(term) / (√N V).
fn standard_errors(fa: &[f64], fb: &[f64], fab: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let n = fa.len() as f64;
    let pooled: Vec<f64> = fa.iter().chain(fb).copied().collect();
    let mean = pooled.iter().sum::<f64>() / (2.0 * n);
    let var = pooled.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (2.0 * n - 1.0);
    let sd = |t: &[f64]| {
        let m = t.iter().sum::<f64>() / n;
        (t.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    };
    fab.iter()
        .map(|ab| {
            let first: Vec<f64> = (0..fa.len())
                .map(|j| (fb[j] - mean) * (ab[j] - fa[j]))
                .collect();
            let total: Vec<f64> = (0..fa.len())
                .map(|j| (fa[j] - ab[j]).powi(2) / 2.0)
                .collect();
            (sd(&first) / n.sqrt() / var, sd(&total) / n.sqrt() / var)
        })
        .collect()
}

fn check(found: &[mc::SobolIndex], want: &[(f64, f64)], se: &[(f64, f64)]) {
    for (i, ((f, w), e)) in found.iter().zip(want).zip(se).enumerate() {
        // 4 standard errors: a miss has probability 6e-5 per index at a fixed seed.
        assert!(
            (f.first_order - w.0).abs() < 4.0 * e.0,
            "S{}: {} vs {} (se {})",
            i + 1,
            f.first_order,
            w.0,
            e.0
        );
        assert!(
            (f.total - w.1).abs() < 4.0 * e.1.max(1e-12),
            "ST{}: {} vs {} (se {})",
            i + 1,
            f.total,
            w.1,
            e.1
        );
        // The bootstrap interval is about ±1.96 se wide (within a factor 1.5 either way).
        for (ci, e) in [(f.first_order_ci95, e.0), (f.total_ci95, e.1)] {
            let half = (ci[1] - ci[0]) / 2.0;
            assert!(
                half > 1.96 * e / 1.5 && half < 1.96 * e * 1.5,
                "index {}: {ci:?} vs se {e}",
                i + 1
            );
        }
    }
}

#[test]
fn sobol_indices_of_the_ishigami_function_match_its_closed_forms() {
    let (a, b) = (7.0, 0.1);
    let pi4 = PI.powi(4);
    let pi8 = pi4 * pi4;
    let v1 = b * pi4 / 5.0 + b * b * pi8 / 50.0 + 0.5;
    let v2 = a * a / 8.0;
    let v13 = 8.0 * b * b * pi8 / 225.0;
    let v = v1 + v2 + v13;
    let want = [(v1 / v, (v1 + v13) / v), (v2 / v, v2 / v), (0.0, v13 / v)];
    // The figures of the literature, to the digits given there.
    let rounded: Vec<f64> = want
        .iter()
        .flat_map(|w| [w.0, w.1])
        .map(|x| (x * 1e4).round() / 1e4)
        .collect();
    assert_eq!(rounded, [0.3139, 0.5576, 0.4424, 0.4424, 0.0, 0.2437]);
    let u = Dist::Uniform { from: -PI, to: PI };
    let n = 20_000;
    let (fa, fb, fab) = design(&[u.clone(), u.clone(), u], n, |x| {
        x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
    });
    let found = mc::sobol_indices(&fa, &fb, &fab, 300, 4).expect("indices");
    check(&found, &want, &standard_errors(&fa, &fb, &fab));
}

#[test]
fn sobol_indices_of_a_linear_model_are_its_shares_of_the_variance() {
    // Y = 2 X1 + X2 + 0.5 X3, X_i ~ Normal(0, σ_i): S_i = S_Ti = c_i² σ_i² / Σ c_j² σ_j².
    let (c, sd) = ([2.0, 1.0, 0.5], [1.0, 2.0, 1.0]);
    let parts: Vec<f64> = c.iter().zip(sd).map(|(c, s)| (c * s) * (c * s)).collect();
    let total: f64 = parts.iter().sum();
    let want: Vec<(f64, f64)> = parts.iter().map(|p| (p / total, p / total)).collect();
    let dists: Vec<Dist> = sd
        .iter()
        .map(|&s| Dist::Normal { mean: 1.0, sd: s })
        .collect();
    let (fa, fb, fab) = design(&dists, 5_000, |x| c.iter().zip(x).map(|(c, x)| c * x).sum());
    let found = mc::sobol_indices(&fa, &fb, &fab, 300, 4).expect("indices");
    check(&found, &want, &standard_errors(&fa, &fb, &fab));
}

#[test]
fn a_sobol_study_runs_its_blocks_and_an_input_the_output_ignores_has_zero_indices() {
    let tmp = tempfile::tempdir().expect("tmp");
    let base = std::path::absolute("scenes/landing_flat.ron").expect("absolute");
    let path = tmp.path().join("sobol.ron");
    std::fs::write(
        &path,
        format!(
            r#"MonteCarlo(name: "sobol", base: {base:?}, model: Analytic, samples: 800, seed: 3,
    design: Sobol(bootstrap: 100),
    vary: [(path: "maneuver.flywheel_rpm", dist: Normal(mean: 1500.0, sd: 150.0)),
           (path: "environment.start_x", dist: Uniform(from: -1.0, to: 1.0))])"#
        ),
    )
    .expect("writes");
    let study = Study::load(&path, &[]).expect("loads");
    let run = |opts: &McOptions| {
        mc::run_montecarlo(
            &study,
            opts,
            None,
            &|_, _| {},
            &std::sync::atomic::AtomicBool::new(false),
        )
        .expect("runs")
    };
    let out = run(&McOptions {
        jobs: Some(2),
        ..Default::default()
    });
    let sobol = out.statistics.sensitivity.sobol.as_ref().expect("indices");
    assert_eq!(sobol.base_samples, 200);
    let range = &sobol
        .indices
        .0
        .iter()
        .find(|(k, _)| k == "range_flat_m")
        .expect("range")
        .1
        .0;
    // The flat range does not read the start: A_B^start repeats A's output exactly.
    let start = &range[1].1;
    assert_eq!((start.first_order, start.total), (0.0, 0.0));
    // The speed is then the only input: S = S_T = 1 within the bootstrap's interval.
    let rpm = &range[0].1;
    assert!(
        rpm.first_order_ci95[0] <= 1.0 && 1.0 <= rpm.first_order_ci95[1],
        "{rpm:?}"
    );
    assert!(
        rpm.total_ci95[0] <= 1.0 && 1.0 <= rpm.total_ci95[1],
        "{rpm:?}"
    );
    // The statistics read the A and B rows only: 400 independent draws.
    assert_eq!(out.statistics.keys[0].1.n, 400);
    // A size that is no whole number of blocks is refused.
    let e = mc::run_montecarlo(
        &study,
        &McOptions {
            samples: Some(801),
            ..Default::default()
        },
        None,
        &|_, _| {},
        &std::sync::atomic::AtomicBool::new(false),
    )
    .expect_err("refused");
    assert!(e.to_string().contains("N × 4"), "{e}");
}
