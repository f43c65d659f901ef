//! Two samples of an outcome against each other: the two-sample Kolmogorov–Smirnov test and the
//! shift of the medians with its standard error, to check that a change of the engine's
//! integration leaves a landing study's distributions where they were. No maintained
//! crate has the two-sample test (statrs has the distribution, not the test), so it is here.

/// The two-sample Kolmogorov–Smirnov test of two samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KsTest {
    /// D = sup |F_a(x) − F_b(x)| over the empirical distribution functions (ties counted
    /// together, so integer outcomes are handled).
    pub statistic: f64,
    /// The asymptotic p-value Q(λ) = 2 Σ (−1)^(j−1) e^(−2 j² λ²), with Stephens' small-sample
    /// λ = (√n_e + 0.12 + 0.11 / √n_e) D, n_e = n_a n_b / (n_a + n_b) (conservative for
    /// samples with ties).
    pub p_value: f64,
}

/// The test of `a` against `b` (finite values; NaN-free).
pub fn two_sample(a: &[f64], b: &[f64]) -> KsTest {
    let sorted = |x: &[f64]| {
        let mut v = x.to_vec();
        v.sort_by(f64::total_cmp);
        v
    };
    let (a, b) = (sorted(a), sorted(b));
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0, 0, 0.0_f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    let ne = (na * nb / (na + nb)).sqrt();
    let lambda = (ne + 0.12 + 0.11 / ne) * d;
    KsTest {
        statistic: d,
        p_value: kolmogorov_q(lambda),
    }
}

/// Q(λ) = 2 Σ_{j≥1} (−1)^(j−1) e^(−2 j² λ²), the Kolmogorov distribution's upper tail; 1 at
/// λ → 0, where the series converges too slowly to sum.
pub fn kolmogorov_q(lambda: f64) -> f64 {
    if lambda < 0.2 {
        return 1.0;
    }
    let mut sum = 0.0;
    let mut sign = 1.0;
    for j in 1..=100 {
        let term = (-2.0 * (j * j) as f64 * lambda * lambda).exp();
        sum += sign * term;
        if term < 1e-16 {
            break;
        }
        sign = -sign;
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

/// The median of `x` (non-empty) and its standard error from the order statistics: the
/// distribution-free 95 % interval of the median, ranks n/2 ∓ 1.96 √n / 2, divided by 2 × 1.96.
pub fn median_with_error(x: &[f64]) -> (f64, f64) {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    let half = 1.96 * (n as f64).sqrt() / 2.0;
    let rank = |r: f64| v[(r.round().max(0.0) as usize).min(n - 1)];
    let low = rank(n as f64 / 2.0 - half - 1.0);
    let high = rank(n as f64 / 2.0 + half);
    (median, (high - low) / (2.0 * 1.96))
}

/// The medians' difference (b − a) and its standard error √(se_a² + se_b²).
pub fn median_shift(a: &[f64], b: &[f64]) -> (f64, f64) {
    let (ma, sa) = median_with_error(a);
    let (mb, sb) = median_with_error(b);
    (mb - ma, sa.hypot(sb))
}
