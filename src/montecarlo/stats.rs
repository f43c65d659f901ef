//! The statistics of `statistics.json`: moments with a Student-t interval for the mean,
//! quantiles, the median's distribution-free interval from order statistics, and the Wilson
//! score interval of a target's probability.

use serde::Serialize;
use statrs::distribution::{Binomial, ContinuousCDF, DiscreteCDF, Normal, StudentsT};

/// Summary statistics of one numeric column over the successful samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyStats {
    /// Number of values.
    pub n: usize,
    /// The sample mean.
    pub mean: f64,
    /// Student-t 95 % interval of the mean, mean ± t₀.₉₇₅,ₙ₋₁ sd/√n (None for n < 2).
    pub mean_ci95: Option<[f64; 2]>,
    /// The sample standard deviation (n − 1 in the denominator; 0 for n = 1).
    pub sd: f64,
    /// 5th percentile (linear interpolation between order statistics, "type 7").
    pub p05: f64,
    /// 25th percentile.
    pub p25: f64,
    /// The median.
    pub p50: f64,
    /// 75th percentile.
    pub p75: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Order-statistic interval [x₍ₗ₎, x₍ₙ₊₁₋ₗ₎] holding the median with probability ≥ 95 %
    /// (None for n < 6, where even [min, max] holds less).
    pub p50_ci95: Option<[f64; 2]>,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

/// z₀.₉₇₅ of the standard normal.
pub fn z975() -> f64 {
    Normal::standard().inverse_cdf(0.975)
}

/// t₀.₉₇₅ with `dof` degrees of freedom.
pub fn t975(dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof as f64)
        .map(|t| t.inverse_cdf(0.975))
        .unwrap_or(f64::NAN)
}

/// The q-quantile of sorted values by linear interpolation: h = (n − 1) q (Hyndman–Fan type 7).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// 1-based rank l of the median's interval [x₍ₗ₎, x₍ₙ₊₁₋ₗ₎]: the largest l with
/// P(B ≤ l − 1) ≤ 0.025 for B ~ Binomial(n, ½), the count of values below the median; its
/// coverage is 1 − 2 P(B ≤ l − 1) ≥ 95 %. None when n < 6.
pub fn median_rank(n: usize) -> Option<usize> {
    let b = Binomial::new(0.5, n as u64).ok()?;
    // The CDF increases with l: bisect for the first l < n/2 with P(B ≤ l) > 0.025 (a scan
    // took 50,000 CDF evaluations at n = 100,000).
    let (mut lo, mut hi) = (0, n / 2);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if b.cdf(mid as u64) <= 0.025 {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    (lo >= 1).then_some(lo)
}

/// The statistics of `values` (any order, all finite); None when empty.
pub fn key_stats(values: &[f64]) -> Option<KeyStats> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    Some(sorted_stats(values, &sorted))
}

/// The statistics of `values` (non-empty, all finite) given them `sorted` too: what
/// [`key_stats`] computes, for callers that keep a sorted copy as values arrive.
pub(crate) fn sorted_stats(values: &[f64], sorted: &[f64]) -> KeyStats {
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    let mean_ci95 = (n > 1).then(|| {
        let half = t975(n - 1) * sd / (n as f64).sqrt();
        [mean - half, mean + half]
    });
    let p50_ci95 = median_rank(n).map(|l| [sorted[l - 1], sorted[n - l]]);
    KeyStats {
        n,
        mean,
        mean_ci95,
        sd,
        p05: quantile(sorted, 0.05),
        p25: quantile(sorted, 0.25),
        p50: quantile(sorted, 0.5),
        p75: quantile(sorted, 0.75),
        p95: quantile(sorted, 0.95),
        p50_ci95,
        min: sorted[0],
        max: sorted[n - 1],
    }
}

/// The Wilson score 95 % interval of a proportion of `hits` in `n` trials:
/// (p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n).
pub fn wilson95(hits: usize, n: usize) -> Option<[f64; 2]> {
    if n == 0 {
        return None;
    }
    let (z, n) = (z975(), n as f64);
    let p = hits as f64 / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    // At no hits (all hits) the bound is 0 (1) exactly: centre and half cancel but for
    // round-off.
    let lower = if hits == 0 { 0.0 } else { centre - half };
    let upper = if p == 1.0 { 1.0 } else { centre + half };
    Some([lower.max(0.0), upper.min(1.0)])
}

/// Running mean and its Student-t 95 % band after n values, in the values' order, at about
/// `points` values of n spaced evenly in log (and always at the last n).
pub fn running_mean(values: &[f64], points: usize) -> Vec<(usize, f64, Option<[f64; 2]>)> {
    let total = values.len();
    let step = (total.max(2) as f64).ln() / points.max(1) as f64;
    let (mut mean, mut m2, mut next) = (0.0, 0.0, 1.0_f64);
    let mut out = Vec::new();
    for (i, &x) in values.iter().enumerate() {
        // Welford's update: stable for long runs.
        let n = (i + 1) as f64;
        let d = x - mean;
        mean += d / n;
        m2 += d * (x - mean);
        if n >= next || i + 1 == total {
            let band = (i > 0).then(|| {
                let half = t975(i) * (m2 / (n - 1.0)).sqrt() / n.sqrt();
                [mean - half, mean + half]
            });
            out.push((i + 1, mean, band));
            while next <= n {
                next = (next.ln() + step).exp().max(next + 1.0);
            }
        }
    }
    out
}
