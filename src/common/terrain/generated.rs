//! Generated terrain: one seeded realization of a self-affine rough surface plus a
//! power-law boulder field, as heights at a fixed spacing. Pure: the same fields and seed give
//! the same heights, bit for bit, on every machine (ChaCha20 streams, the scalar FFT).
//!
//! Rough surface: a stationary Gaussian process with the one-dimensional von Kármán (Matérn)
//! spectrum P(q) ∝ (1 + q² a²)^−(H + ½), whose autocorrelation is
//! ρ(r) = 2^(1−H) / Γ(H) · (r/a)^H K_H(r/a). Its correlation length ξ is defined as the lag where
//! ρ falls to 1/e, so a = ξ / z_H with ρ(z_H a) = 1/e (z_½ = 1: ρ = e^(−r/ξ)). Synthesised by
//! spectral filtering of white noise with an FFT over the profile (periodic, zero mean) and
//! scaled so the expected mean square is rms².
//!
//! Boulders: a Poisson count of mean density · length, positions uniform on the profile,
//! diameters by inverse-CDF sampling of the truncated power law N(>D) ∝ D^−b on [d_min, d_max];
//! each is a half-disk of radius D/2 centred on the rough surface, taken as the upper envelope
//! (max) of surface and boulders.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha20Rng;
use rand_distr::{Distribution, Poisson, StandardNormal};
use rustfft::FftPlannerScalar;
use rustfft::num_complex::Complex;
use serde::{Deserialize, Serialize};

/// A self-affine (von Kármán) rough surface: Gaussian heights with power spectrum
/// P(q) ∝ (1 + q² a²)^−(H + ½), whose structure function grows as r^2H below the correlation
/// length and saturates above it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Roughness {
    /// m, RMS height (the process's standard deviation), > 0.
    pub rms: f64,
    /// m, correlation length: the lag at which the autocorrelation falls to 1/e; > spacing.
    pub correlation: f64,
    /// Hurst exponent H in (0, 1]: the structure function ∝ r^2H at lags ≪ the correlation
    /// length (0.5: exponential autocorrelation; 1: smoothest).
    #[serde(default = "default_hurst")]
    pub hurst: f64,
}

fn default_hurst() -> f64 {
    0.8
}

/// Boulders whose diameters follow the truncated cumulative power law N(>D) ∝ D^−b on
/// [d_min, d_max] (b ≈ 2.5–3.5 on Itokawa, Ryugu and Bennu), at uniform positions, each a
/// half-disk of radius D/2 centred on the rough surface (height D/2 above it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Boulders {
    /// 1/m, mean number of boulders per metre of profile (all have d_min ≤ D ≤ d_max), ≥ 0.
    pub density: f64,
    /// m, smallest diameter, > 0.
    pub d_min: f64,
    /// m, largest diameter, > d_min.
    pub d_max: f64,
    /// b, the cumulative power law's exponent, > 0.
    #[serde(default = "default_boulder_exponent")]
    pub exponent: f64,
}

fn default_boulder_exponent() -> f64 {
    3.0
}

/// Most intervals (samples − 1) a generated profile may have: 4 M keeps the FFT's buffer
/// within 64 MB.
pub const MAX_INTERVALS: f64 = 4.0e6;

/// Most boulders a field may expect (density · length): bounds the time to draw them.
pub const MAX_BOULDERS: f64 = 1.0e6;

/// ChaCha20 stream of the rough surface; the boulders draw from their own, so adding or
/// removing one part leaves the other unchanged.
const ROUGHNESS_STREAM: u64 = 0;
const BOULDER_STREAM: u64 = 1;

/// One boulder of a realization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boulder {
    /// m, centre along the profile.
    pub x: f64,
    /// m, diameter D.
    pub diameter: f64,
}

/// A realized profile: heights at x_i = i · spacing, and the boulders placed on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Realization {
    /// m, heights, the first at x = 0.
    pub heights: Vec<f64>,
    /// The boulders, in the order drawn.
    pub boulders: Vec<Boulder>,
}

/// Number of samples of a profile of `length` m at `spacing` m: the nearest whole number of
/// intervals, at least one, plus one.
pub fn sample_count(length: f64, spacing: f64) -> usize {
    (length / spacing).round().max(1.0) as usize + 1
}

/// The realization of the fields of `Terrain::Generated` (checked by scene validation).
pub fn generate(
    length: f64,
    spacing: f64,
    seed: u64,
    roughness: Option<&Roughness>,
    boulders: Option<&Boulders>,
) -> Realization {
    let n = sample_count(length, spacing);
    let stream = |s: u64| {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        rng.set_stream(s);
        rng
    };
    let mut heights = match roughness {
        Some(r) => rough_surface(r, spacing, n, &mut stream(ROUGHNESS_STREAM)),
        None => vec![0.0; n],
    };
    let field = match boulders {
        Some(b) => boulder_field(b, (n - 1) as f64 * spacing, &mut stream(BOULDER_STREAM)),
        None => Vec::new(),
    };
    place_boulders(&mut heights, spacing, &field);
    Realization {
        heights,
        boulders: field,
    }
}

/// `n` heights (m) every `spacing` m of the von Kármán surface `r`: white Gaussian noise
/// filtered by √P(q) in the frequency domain, the real part of its inverse FFT.
pub fn rough_surface(r: &Roughness, spacing: f64, n: usize, rng: &mut ChaCha20Rng) -> Vec<f64> {
    let a = von_karman_scale(r.correlation, r.hurst);
    let period = n as f64 * spacing;
    // ln(1 + (q a)²) without overflow: a grows without bound as H → 0.
    let ln_spectrum = |f: f64| {
        let qa = (std::f64::consts::TAU * f / period * a).abs();
        if qa > 1.0 {
            2.0 * qa.ln() + (1.0 / (qa * qa)).ln_1p()
        } else {
            (qa * qa).ln_1p()
        }
    };
    let lowest = ln_spectrum(1.0);
    let weights: Vec<f64> = (0..n)
        .map(|j| {
            // Signed frequency index: j above n/2 stands for the negative frequency j − n.
            let f = if 2 * j <= n {
                j as f64
            } else {
                j as f64 - n as f64
            };
            if j == 0 {
                0.0
            } else {
                // P(q) / P(q_1): the lowest frequency has weight 1.
                (-(r.hurst + 0.5) * (ln_spectrum(f) - lowest)).exp()
            }
        })
        .collect();
    let total: f64 = weights.iter().sum();
    // E[Re(c e^iφ)²] = |amplitude|² for c with independent standard normal parts, so
    // amplitudes rms·√(w/Σw) make the expected mean square rms².
    let mut spectrum: Vec<Complex<f64>> = weights
        .iter()
        .map(|w| {
            let amp = r.rms * (w / total).sqrt();
            let re: f64 = StandardNormal.sample(rng);
            let im: f64 = StandardNormal.sample(rng);
            Complex::new(amp * re, amp * im)
        })
        .collect();
    FftPlannerScalar::new()
        .plan_fft_inverse(n)
        .process(&mut spectrum);
    spectrum.iter().map(|c| c.re).collect()
}

/// m, the von Kármán scale a of a surface whose autocorrelation falls to 1/e at `correlation`
/// m: a = ξ / z_H with ρ_H(z_H) = 1/e, found by bisection in ln z (ρ_H decreases
/// monotonically; z_H falls like 2 (1 − 1/e)^(1/2H) as H → 0, hence the wide bracket).
pub fn von_karman_scale(correlation: f64, hurst: f64) -> f64 {
    let target = (-1.0f64).exp();
    let (mut lo, mut hi) = (1e-300f64.ln(), 50f64.ln());
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if von_karman_autocorrelation(mid.exp(), hurst) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    correlation / (0.5 * (lo + hi)).exp()
}

/// ρ_H(z) = 2^(1−H) / Γ(H) · z^H K_H(z): the von Kármán autocorrelation at lag z = r / a,
/// 1 at z = 0 and e^(−z) for H = ½.
pub fn von_karman_autocorrelation(z: f64, hurst: f64) -> f64 {
    if z <= 0.0 {
        return 1.0;
    }
    2f64.powf(1.0 - hurst) / libm::tgamma(hurst) * z.powf(hurst) * bessel_k(hurst, z)
}

/// The modified Bessel function K_ν(z), z > 0, from K_ν(z) = ∫₀^∞ e^(−z cosh t) cosh(ν t) dt by
/// the trapezoidal rule, which converges geometrically for this doubly exponential decay; the
/// integrand is cut where it has fallen by e^−40.
fn bessel_k(nu: f64, z: f64) -> f64 {
    let t_max = (1.0 + 40.0 / z).acosh() + 1.0;
    let steps = ((t_max / 0.005).ceil() as usize).max(1000);
    let h = t_max / steps as f64;
    let f = |t: f64| (-z * t.cosh()).exp() * (nu * t).cosh();
    let inner: f64 = (1..steps).map(|i| f(i as f64 * h)).sum();
    h * (0.5 * (f(0.0) + f(t_max)) + inner)
}

/// The boulders of field `b` on [0, `length`] m: a Poisson count of mean density · length, then
/// for each a uniform position and a diameter from [`boulder_diameter`].
pub fn boulder_field(b: &Boulders, length: f64, rng: &mut ChaCha20Rng) -> Vec<Boulder> {
    let mean = b.density * length;
    let count = match Poisson::new(mean) {
        Ok(p) => p.sample(rng) as usize,
        Err(_) => 0, // mean 0: no boulders
    };
    (0..count)
        .map(|_| {
            let x = rng.random_range(0.0..length);
            let u: f64 = rng.random();
            Boulder {
                x,
                diameter: boulder_diameter(b, u),
            }
        })
        .collect()
}

/// m, the diameter at quantile `u` ∈ [0, 1] of the truncated power law: the inverse of
/// P(> D) = (D^−b − d_max^−b) / (d_min^−b − d_max^−b), so u = 0 gives d_min and u = 1 d_max.
pub fn boulder_diameter(b: &Boulders, u: f64) -> f64 {
    let lo = b.d_min.powf(-b.exponent);
    let hi = b.d_max.powf(-b.exponent);
    (lo - u * (lo - hi))
        .powf(-1.0 / b.exponent)
        .clamp(b.d_min, b.d_max)
}

/// Raises `heights` to the half-disks of `boulders`: each of radius R = D/2, its centre on the
/// surface below it (linearly interpolated), height √(R² − (x − x_c)²) above that.
fn place_boulders(heights: &mut [f64], spacing: f64, boulders: &[Boulder]) {
    let ground = heights.to_vec();
    let last = ground.len() - 1;
    let at = |x: f64| {
        let s = (x / spacing).clamp(0.0, last as f64);
        let i = (s.floor() as usize).min(last.saturating_sub(1));
        let f = s - i as f64;
        ground[i] * (1.0 - f) + ground[(i + 1).min(last)] * f
    };
    for b in boulders {
        let r = 0.5 * b.diameter;
        let base = at(b.x);
        let first = ((b.x - r) / spacing).ceil().max(0.0) as usize;
        let end = (((b.x + r) / spacing).floor().max(-1.0) + 1.0) as usize;
        for (i, h) in heights.iter_mut().enumerate().take(end).skip(first) {
            let d = i as f64 * spacing - b.x;
            let top = base + (r * r - d * d).max(0.0).sqrt();
            *h = h.max(top);
        }
    }
}
