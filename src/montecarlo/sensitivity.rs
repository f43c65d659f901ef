//! Which uncertain input drives an outcome: Spearman's rank correlation of each output with
//! each numeric input, with its Fisher-z interval, and, from a variance-based design
//! ([`super::DesignRow`]), first-order and total indices with bootstrap intervals. Computed once,
//! from the finished rows.

use super::stats::z975;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// 1-based ranks of `v`, ties given their average rank.
pub fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
            j += 1;
        }
        let average = (i + j) as f64 / 2.0 + 1.0;
        for &o in &order[i..=j] {
            r[o] = average;
        }
        i = j + 1;
    }
    r
}

/// Pearson's correlation of `x` and `y`; None when either has no spread.
fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    (sxx > 0.0 && syy > 0.0).then(|| (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// Spearman's rank correlation of one output with one input.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankCorrelation {
    /// Samples with both values.
    pub n: usize,
    /// ρ_s, None when either column has no spread.
    pub rho: Option<f64>,
    /// 95 % interval: tanh(atanh ρ_s ± z₀.₉₇₅ √((1 + ρ_s²/2)/(n − 3))), Fisher's z with
    /// Bonett and Wright's variance for a rank correlation (None for n < 4).
    pub ci95: Option<[f64; 2]>,
}

/// Spearman's ρ_s of the pairs (`x`, `y`) with its interval.
pub fn spearman(x: &[f64], y: &[f64]) -> RankCorrelation {
    let n = x.len().min(y.len());
    let rho = (n >= 2)
        .then(|| pearson(&ranks(&x[..n]), &ranks(&y[..n])))
        .flatten();
    let ci95 = rho.filter(|_| n >= 4).map(|r| {
        if r.abs() == 1.0 {
            return [r, r];
        }
        let half = z975() * ((1.0 + r * r / 2.0) / (n as f64 - 3.0)).sqrt();
        let z = r.atanh();
        [(z - half).tanh(), (z + half).tanh()]
    });
    RankCorrelation { n, rho, ci95 }
}

/// One input's variance-based indices for one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolIndex {
    /// Base samples whose whole block (A, B and every A_B^i) has the output.
    pub n: usize,
    /// First-order index S_i, Saltelli (2010): (1/N) Σ (f(B) − f̄)(f(A_B^i) − f(A)) / V,
    /// f̄ and V the mean and variance of the pooled f(A) and f(B).
    pub first_order: f64,
    /// Bootstrap 95 % percentile interval of S_i.
    pub first_order_ci95: [f64; 2],
    /// Total index S_Ti, Jansen (1999): (1/2N) Σ (f(A) − f(A_B^i))² / V.
    pub total: f64,
    /// Bootstrap 95 % percentile interval of S_Ti.
    pub total_ci95: [f64; 2],
}

/// (S_i, S_Ti) of each input from the blocks `picks` (indices into the base samples).
fn estimate(f_a: &[f64], f_b: &[f64], f_ab: &[Vec<f64>], picks: &[usize]) -> Vec<(f64, f64)> {
    let n = picks.len() as f64;
    // V over the pooled A and B outputs, as Saltelli (2010) takes it.
    let mean = picks.iter().map(|&j| f_a[j] + f_b[j]).sum::<f64>() / (2.0 * n);
    let var = picks
        .iter()
        .map(|&j| (f_a[j] - mean).powi(2) + (f_b[j] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n - 1.0);
    f_ab.iter()
        .map(|ab| {
            let (mut first, mut total) = (0.0, 0.0);
            for &j in picks {
                // f(B) centred: the same expectation (E[f(A_B^i) − f(A)] = 0) with a variance
                // that does not grow with the output's mean squared.
                first += (f_b[j] - mean) * (ab[j] - f_a[j]);
                total += (f_a[j] - ab[j]).powi(2);
            }
            (first / n / var, total / (2.0 * n) / var)
        })
        .collect()
}

/// The indices of each input from the outputs of a design's blocks: `f_a[j]`, `f_b[j]` and
/// `f_ab[i][j]` of base sample j, input i. The intervals are the 2.5 and 97.5 % percentiles
/// (type 7) over `bootstrap` resamples of the base samples, drawn from ChaCha8 seeded `seed`.
/// None when the outputs have no spread or fewer than 2 base samples.
pub fn sobol_indices(
    f_a: &[f64],
    f_b: &[f64],
    f_ab: &[Vec<f64>],
    bootstrap: usize,
    seed: u64,
) -> Option<Vec<SobolIndex>> {
    use rand::RngExt;
    let n = f_a.len();
    let all: Vec<usize> = (0..n).collect();
    let spread = f_a
        .iter()
        .chain(f_b)
        .any(|&x| x != f_a.first().copied().unwrap_or(x));
    if n < 2 || !spread {
        return None;
    }
    let point = estimate(f_a, f_b, f_ab, &all);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draws: Vec<Vec<(f64, f64)>> = vec![Vec::with_capacity(bootstrap); f_ab.len()];
    let mut picks = vec![0; n];
    for _ in 0..bootstrap {
        for p in &mut picks {
            *p = rng.random_range(0..n);
        }
        for (i, e) in estimate(f_a, f_b, f_ab, &picks).into_iter().enumerate() {
            // A resample of equal outputs has no variance: it says nothing of the spread.
            if e.0.is_finite() && e.1.is_finite() {
                draws[i].push(e);
            }
        }
    }
    let interval = |mut v: Vec<f64>, at: f64| -> [f64; 2] {
        if v.is_empty() {
            return [at, at];
        }
        v.sort_by(f64::total_cmp);
        [
            super::stats::quantile(&v, 0.025),
            super::stats::quantile(&v, 0.975),
        ]
    };
    Some(
        point
            .into_iter()
            .zip(draws)
            .map(|((s, st), d)| SobolIndex {
                n,
                first_order: s,
                first_order_ci95: interval(d.iter().map(|e| e.0).collect(), s),
                total: st,
                total_ci95: interval(d.iter().map(|e| e.1).collect(), st),
            })
            .collect(),
    )
}
