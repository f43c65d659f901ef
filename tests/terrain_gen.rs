//! Generated terrain against its definitions, measured on long realizations.

use hopsim::scene::{Boulders, Roughness};
use hopsim::terrain_gen::generate;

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

/// z_ν where the series autocorrelation falls to 1/e, by bisection.
fn series_e_folding(nu: f64) -> f64 {
    let (mut lo, mut hi) = (1e-3, 10.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if series_autocorrelation(mid, nu) > (-1.0f64).exp() { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn explore() {
    for hurst in [0.3, 0.5, 0.8] {
        let xi = 5.0;
        let r = Roughness { rms: 0.01, correlation: xi, hurst };
        let a = xi / series_e_folding(hurst);
        let lags: Vec<usize> = vec![4, 6, 8, 11, 16];
        let lx: Vec<f64> = lags.iter().map(|&k| (k as f64).ln()).collect();
        let ey: Vec<f64> = lags.iter().map(|&k| (1.0 - series_autocorrelation(k as f64 * 0.01 / a, hurst)).ln()).collect();
        let expect = slope(&lx, &ey) / 2.0;
        let mut hs = vec![];
        for seed in 0..6 {
            let h = generate(4000.0, 0.01, seed, Some(&r), None).heights;
            let ly: Vec<f64> = lags.iter().map(|&k| structure(&h, k).ln()).collect();
            hs.push(slope(&lx, &ly) / 2.0);
        }
        let sd = |v: &[f64]| { let m = mean(v); (v.iter().map(|x| (x-m)*(x-m)).sum::<f64>()/(v.len()-1) as f64).sqrt() };
        println!("H={hurst}: z_e {:.4} expected slope/2 {:.4}; H est mean {:.4} sd {:.4}", series_e_folding(hurst), expect, mean(&hs), sd(&hs));
    }
}
