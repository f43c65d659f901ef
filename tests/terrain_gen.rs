//! Generated terrain against its definitions, measured on long realizations.

use hopsim::common::terrain::generated::generate;
use hopsim::scene::{Boulders, Override, Roughness, Scene, SceneError, Terrain};
use std::path::Path;
use std::process::Command;

const SCENE: &str = "scenes/landing_generated.ron";

fn load(sets: &[&str]) -> Result<Scene, SceneError> {
    let sets: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Scene::load(Path::new(SCENE), &sets)
}

fn heights(scene: &Scene) -> Vec<f64> {
    assert!(matches!(
        scene.environment.terrain,
        Terrain::Generated { .. }
    ));
    scene
        .profile()
        .heightfield_samples()
        .expect("a generated profile")
        .1
}

fn mean(h: &[f64]) -> f64 {
    h.iter().sum::<f64>() / h.len() as f64
}

fn rms(h: &[f64]) -> f64 {
    let m = mean(h);
    (h.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / h.len() as f64).sqrt()
}

/// Empirical autocorrelation at lag `k` samples (mean removed, normalised by the variance).
fn acf(h: &[f64], k: usize) -> f64 {
    let m = mean(h);
    let var = rms(h).powi(2);
    let n = h.len() - k;
    (0..n).map(|i| (h[i] - m) * (h[i + k] - m)).sum::<f64>() / (n as f64 * var)
}

/// m, the first lag where the empirical autocorrelation falls to 1/e, linearly interpolated.
fn e_folding_lag(h: &[f64], spacing: f64) -> f64 {
    let target = (-1.0f64).exp();
    let mut prev = 1.0;
    for k in 1..h.len() {
        let r = acf(h, k);
        if r <= target {
            return spacing * ((k - 1) as f64 + (prev - target) / (prev - r));
        }
        prev = r;
    }
    panic!("autocorrelation never falls to 1/e");
}

/// Mean squared height difference at lag `k` samples.
fn structure(h: &[f64], k: usize) -> f64 {
    let n = h.len() - k;
    (0..n).map(|i| (h[i + k] - h[i]).powi(2)).sum::<f64>() / n as f64
}

/// Least-squares slope of y against x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let (mx, my) = (mean(x), mean(y));
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// The von Kármán autocorrelation ρ_ν(z) = 2^(1−ν)/Γ(ν) z^ν K_ν(z), 0 < ν < 1, from the
/// power series of K_ν = π (I_−ν − I_ν) / (2 sin νπ), written apart from the generator's
/// quadrature: ρ = Γ(1−ν) Σ_k (z/2)^2k / k! [1/Γ(k+1−ν) − (z/2)^2ν / Γ(k+1+ν)].
fn series_autocorrelation(z: f64, nu: f64) -> f64 {
    let g = libm::tgamma;
    let w = (z / 2.0).powi(2);
    let mut sum = 0.0;
    let mut term = 1.0; // (z/2)^2k / k!
    for k in 0..60 {
        let kf = k as f64;
        sum += term * (1.0 / g(kf + 1.0 - nu) - (z / 2.0).powf(2.0 * nu) / g(kf + 1.0 + nu));
        term *= w / (kf + 1.0);
    }
    g(1.0 - nu) * sum
}

/// z_ν where the series autocorrelation falls to 1/e, by bisection in ln z.
fn series_e_folding(nu: f64) -> f64 {
    let (mut lo, mut hi) = (-60.0f64, 3.0f64);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if series_autocorrelation(mid.exp(), nu) > (-1.0f64).exp() {
            lo = mid
        } else {
            hi = mid
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// Sample standard deviation.
fn sd(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

fn rough(correlation: f64, hurst: f64) -> Roughness {
    Roughness {
        rms: 0.01,
        correlation,
        hurst,
    }
}

#[test]
fn rough_profile_rms_matches_the_requested_rms() {
    // 200 001 samples, 4000 correlation lengths. Over seeds 0–7 the ratio was 1.0040 with a
    // sample sd of 0.0086; the bound is 4 sd.
    let h = generate(2000.0, 0.01, 11, Some(&rough(0.5, 0.8)), None).heights;
    let ratio = rms(&h) / 0.01;
    assert!((ratio - 1.0).abs() < 0.035, "rms ratio {ratio}");
}

#[test]
fn rough_profile_autocorrelation_falls_to_1_over_e_at_the_correlation_length() {
    // One 2000 m realization gave ξ_measured/ξ with a sd of 0.031 (H = 0.8) and 0.037
    // (H = 0.5) over seeds 0–7; the mean of four seeds has a sd below 0.019: bound 0.075 (4 sd).
    for hurst in [0.5, 0.8] {
        let ratios: Vec<f64> = (20..24)
            .map(|seed| {
                let h = generate(2000.0, 0.01, seed, Some(&rough(0.5, hurst)), None).heights;
                e_folding_lag(&h, 0.01) / 0.5
            })
            .collect();
        let m = mean(&ratios);
        assert!((m - 1.0).abs() < 0.075, "H = {hurst}: ξ ratios {ratios:?}");
    }
}

#[test]
fn exponential_autocorrelation_for_hurst_one_half() {
    // H = ½ is the exponential ρ(r) = e^(−r/ξ) in closed form. Each lag's estimate from one
    // 2000 m realization scatters by ≈ 0.02 (the spread of the 1/e lag above, times ρ); the
    // bound 0.06 is 3 of those on one seed, which must hold at every lag.
    let h = generate(2000.0, 0.01, 5, Some(&rough(0.5, 0.5)), None).heights;
    for k in [10, 25, 50, 100] {
        let r = k as f64 * 0.01;
        let (got, want) = (acf(&h, k), (-r / 0.5).exp());
        assert!(
            (got - want).abs() < 0.06,
            "ρ({r} m) = {got}, e^(−r/ξ) = {want}"
        );
    }
}

#[test]
fn structure_function_slope_gives_the_hurst_exponent() {
    // Lags of 4–16 samples (0.04–0.16 m) on ξ = 5 m: r/ξ ≤ 0.03. There the von Kármán
    // structure function 2σ²(1 − ρ) ∝ r^2H only approximately (the z² term of the series):
    // the series itself gives the slope expected at these lags, which must be within 0.045 of
    // H. Measured over seeds 0–5: H = 0.8 came 0.0014 above the series' 0.7585 (sd 0.0010),
    // H = 0.5 0.0125 above its 0.4957 (sd 0.0012; the profile lacks the spectrum beyond
    // Nyquist, which steepens short lags the more, the rougher the surface). Bounds: the
    // measured offset plus 5 sd, rounded up.
    let lags = [4usize, 6, 8, 11, 16];
    let lx: Vec<f64> = lags.iter().map(|&k| (k as f64).ln()).collect();
    for (hurst, bound) in [(0.8, 0.008), (0.5, 0.02)] {
        let a = 5.0 / series_e_folding(hurst);
        let ey: Vec<f64> = lags
            .iter()
            .map(|&k| (1.0 - series_autocorrelation(k as f64 * 0.01 / a, hurst)).ln())
            .collect();
        let expected = slope(&lx, &ey) / 2.0;
        assert!((expected - hurst).abs() < 0.045, "series slope {expected}");
        let h = generate(4000.0, 0.01, 3, Some(&rough(5.0, hurst)), None).heights;
        let ly: Vec<f64> = lags.iter().map(|&k| structure(&h, k).ln()).collect();
        let got = slope(&lx, &ly) / 2.0;
        assert!(
            (got - expected).abs() < bound,
            "H = {hurst}: measured {got}, expected {expected}"
        );
    }
}

#[test]
fn von_karman_scale_matches_the_series_e_folding() {
    // The generator's quadrature of K_ν against the power series, for the scale a = ξ / z_H.
    for hurst in [0.05, 0.2, 0.5, 0.8, 0.95] {
        let got = hopsim::common::terrain::generated::von_karman_scale(1.0, hurst);
        let want = 1.0 / series_e_folding(hurst);
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "H = {hurst}: {got} vs {want}"
        );
    }
}

fn field(density: f64) -> Boulders {
    Boulders {
        density,
        d_min: 0.05,
        d_max: 1.0,
        exponent: 2.8,
    }
}

#[test]
fn boulder_sizes_follow_the_cumulative_power_law() {
    // 10⁵ boulders; N(>D) at 12 log-spaced D in [d_min, d_max / 5], where the truncation at
    // d_max bends N(>D) by under 2 %. Over seeds 0–4 the fitted slope was −2.804 with a sd of
    // 0.018; the bound is 4 sd.
    let real = generate(2000.0, 0.5, 9, None, Some(&field(50.0)));
    let d: Vec<f64> = real.boulders.iter().map(|b| b.diameter).collect();
    assert!(d.iter().all(|&x| (0.05..=1.0).contains(&x)));
    let pts: Vec<f64> = (0..12).map(|i| 0.05 * 4f64.powf(i as f64 / 11.0)).collect();
    let lx: Vec<f64> = pts.iter().map(|p| p.ln()).collect();
    let ly: Vec<f64> = pts
        .iter()
        .map(|&p| (d.iter().filter(|&&x| x > p).count() as f64).ln())
        .collect();
    let b = slope(&lx, &ly);
    assert!((b + 2.8).abs() < 0.075, "log–log slope {b}");
}

#[test]
fn boulder_count_is_poisson_with_the_density() {
    // 0.2 per metre over 400 m: mean 80. Fifty seeds: the total is Poisson(4000), sd 63, bound
    // 4 sd; the sample variance of a Poisson count equals its mean, with a relative sd of
    // √(2/49) = 0.20 over 50 counts: the variance/mean ratio must be within 4 of those of 1.
    let counts: Vec<f64> = (0..50)
        .map(|seed| {
            generate(400.0, 0.02, seed, None, Some(&field(0.2)))
                .boulders
                .len() as f64
        })
        .collect();
    let total: f64 = counts.iter().sum();
    assert!(
        (total - 4000.0).abs() < 4.0 * 4000f64.sqrt(),
        "total {total}"
    );
    let dispersion = sd(&counts).powi(2) / mean(&counts);
    assert!(
        (dispersion - 1.0).abs() < 0.8,
        "variance / mean {dispersion}"
    );
}

#[test]
fn boulders_are_half_disks_of_radius_d_over_2_on_the_surface() {
    let dx = 0.01;
    let b = Boulders {
        density: 0.05,
        d_min: 0.2,
        d_max: 1.0,
        exponent: 2.8,
    };
    let real = generate(400.0, dx, 4, None, Some(&b));
    let mut checked = 0;
    for (i, bo) in real.boulders.iter().enumerate() {
        let r = bo.diameter / 2.0;
        let alone = real
            .boulders
            .iter()
            .enumerate()
            .all(|(j, o)| j == i || (o.x - bo.x).abs() > r + o.diameter / 2.0);
        if !alone || bo.x < r || bo.x > 400.0 - r {
            continue;
        }
        // At every sample under it the height is the circle √(R² − d²) over the flat ground;
        // just outside its footprint, the ground.
        let first = ((bo.x - r) / dx).ceil() as usize;
        let last = ((bo.x + r) / dx).floor() as usize;
        for k in first..=last {
            let d = k as f64 * dx - bo.x;
            let want = (r * r - d * d).max(0.0).sqrt();
            assert!(
                (real.heights[k] - want).abs() < 1e-12,
                "x {}",
                k as f64 * dx
            );
        }
        assert_eq!(real.heights[first - 1], 0.0);
        assert_eq!(real.heights[last + 1], 0.0);
        let top = real.heights[first..=last]
            .iter()
            .cloned()
            .fold(0.0, f64::max);
        assert!(top <= r && top > (r * r - dx * dx / 4.0).sqrt() - 1e-12);
        checked += 1;
    }
    assert!(checked >= 5, "{checked} isolated boulders");
}

#[test]
fn same_seed_gives_the_same_bytes_another_seed_another_profile() {
    let a = load(&[]).unwrap();
    let b = load(&[]).unwrap();
    let bits = |s: &Scene| heights(s).iter().map(|h| h.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(heights(&a).len(), 5001);
    let c = load(&["environment.terrain.seed=2"]).unwrap();
    let differ = heights(&a)
        .iter()
        .zip(heights(&c).iter())
        .filter(|(x, y)| x != y)
        .count();
    assert!(differ > 4900, "{differ} of 5001 samples differ");
    // A 64-bit seed above 2^53 reaches the generator exactly: its neighbour differs.
    let big = load(&["environment.terrain.seed=18446744073709551557"]).unwrap();
    let next = load(&["environment.terrain.seed=18446744073709551556"]).unwrap();
    assert_ne!(bits(&big), bits(&next));
}

#[test]
fn generated_fields_out_of_range_are_named_with_their_range() {
    let cases = [
        (
            "environment.terrain.spacing=0",
            "environment.terrain.spacing",
        ),
        (
            "environment.terrain.length=1e6",
            "environment.terrain.length",
        ),
        (
            "environment.terrain.roughness=Some((rms: 0.01, correlation: 0.5, hurst: 1.5))",
            "environment.terrain.roughness.hurst",
        ),
        (
            "environment.terrain.roughness=Some((rms: 0.01, correlation: 0.01, hurst: 0.8))",
            "environment.terrain.roughness.correlation",
        ),
        (
            "environment.terrain.boulders=Some((density: 0.2, d_min: 1.0, d_max: 0.5))",
            "environment.terrain.boulders.d_max",
        ),
        (
            "environment.terrain.boulders=Some((density: 0.2, d_min: 0.05, d_max: 1.0, exponent: 0))",
            "environment.terrain.boulders.exponent",
        ),
    ];
    for (set, field) in cases {
        match load(&[set]) {
            Err(SceneError::Invalid { fields, .. }) => {
                assert!(fields.iter().any(|f| f == field), "{set}: {fields:?}")
            }
            other => panic!("{set}: {other:?}"),
        }
    }
}

#[test]
fn landing_on_a_generated_field_comes_to_rest_and_out_writes_the_profile() {
    let dir = std::env::temp_dir().join(format!("hopsim-terrain-gen-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args(["run", SCENE, "--model", "engine", "--json", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rest = v["rest_x_m"].as_f64().expect("comes to rest");
    // The hop carries 17.8 m on flat ground (Eqs 16–20) from x = 10 m; bounces add to it.
    assert!(rest > 20.0 && rest < 100.0, "rest at {rest} m");
    let csv = std::fs::read_to_string(dir.join("terrain.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("x_m,y_m"));
    let scene = load(&[]).unwrap();
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (x, y) = l.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), heights(&scene).len());
    for (i, ((x, y), h)) in rows.iter().zip(heights(&scene).iter()).enumerate() {
        assert_eq!((*x, y.to_bits()), (i as f64 * 0.02, h.to_bits()));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
