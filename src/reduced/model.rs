//! The stance equations: Eq 27 corrected on slopes (the book's *Conventions and corrected equations*), with the flywheel's
//! relative speed as a fifth state.
//!
//! State y = (y_c, θ, ẏ_c, θ̇, s): the tip's position along the surface normal (m, < 0 inside),
//! the stance angle (rad), their rates, and s (rad/s) the flywheel's speed relative to the body
//! in the sense that drives the hop (s > 0 spins the flywheel clockwise relative to the body,
//! so the brake turns the body clockwise, θ decreasing).

use super::integrator::System;

/// (sin x, cos x) for the moderate angles of a stance (|x| ≤ 100 rad), to about 1 ulp: the
/// argument is reduced by π/2 to |r| ≤ π/4 (Cody–Waite: the leading part of π/2 has 33
/// significant bits, so q · PIO2_HI is exact), where Taylor polynomials of degree 17 and 16
/// are exact to below 1e-18. Cheaper than the general library call, which was a quarter of the
/// stride's cost.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    const PIO2_HI: f64 = 1.570_796_326_734_125_6;
    const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
    // 1.5 · 2^52: adding it rounds to an integer held in the low bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    if x.is_nan() || x.abs() > 100.0 {
        return x.sin_cos();
    }
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUND;
    let quadrant = shifted.to_bits() & 3;
    let q = shifted - ROUND;
    let r = (x - q * PIO2_HI) - q * PIO2_LO;
    let r2 = r * r;
    // sin r = r (1 − r²/3! + r⁴/5! − …), cos r = 1 − r²/2! + r⁴/4! − …
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0
                        + r2 * (1.0 / 362_880.0
                            + r2 * (-1.0 / 39_916_800.0
                                + r2 * (1.0 / 6_227_020_800.0
                                    + r2 * (-1.0 / 1_307_674_368_000.0
                                        + r2 * (1.0 / 355_687_428_096_000.0)))))))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0
                                    + r2 * (1.0 / 20_922_789_888_000.0))))))));
    match quadrant {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Index of y_c in the state.
pub const YC: usize = 0;
/// Index of θ.
pub const TH: usize = 1;
/// Index of ẏ_c.
pub const VC: usize = 2;
/// Index of θ̇.
pub const W: usize = 3;
/// Index of the flywheel's relative speed s.
pub const S: usize = 4;

/// Eq 27 on a slope for one phase of the stride (brake on, or flywheel locked):
///
/// m (ÿ_c − l sin φ θ̈ − l cos φ θ̇²) + C ẏ_c + K y_c + m g cos β = 0
/// I θ̈ − m l sin φ ÿ_c − m g l sin θ = −τ
/// ṡ = −τ / I_f + κ θ̈
///
/// with φ = θ − β. `Paper`: I = I_p throughout, κ = 0 (the brake lasts exactly Eq 14's Δt).
/// `Coupled` while braking: I = I_p − I_f (the platform alone about the tip), κ = 1 (the brake
/// acts on the relative speed). Locked: I = I_p, τ = 0, ṡ = 0.
#[derive(Debug, Clone, Copy)]
pub struct Stance {
    m: f64,
    l: f64,
    k: f64,
    c: f64,
    mg_cos_beta: f64,
    mgl: f64,
    sin_beta: f64,
    cos_beta: f64,
    beta: f64,
    inertia: f64,
    torque: f64,
    s_rate: f64,
    kappa: f64,
}

/// The physical constants the stance equations need, in SI units.
#[derive(Debug, Clone, Copy)]
pub struct Constants {
    /// kg.
    pub mass: f64,
    /// m.
    pub spike_length: f64,
    /// N/m.
    pub stiffness: f64,
    /// N·s/m.
    pub damping: f64,
    /// m/s².
    pub gravity: f64,
    /// rad.
    pub slope: f64,
    /// kg·m², I_f.
    pub flywheel_inertia: f64,
}

impl Stance {
    /// A phase with body inertia about the tip `inertia` (kg·m²), brake torque `torque` on the
    /// body (N·m, clockwise), and `coupled` whether the brake acts on the relative speed.
    pub fn new(k: &Constants, inertia: f64, torque: f64, coupled: bool) -> Stance {
        let (sin_beta, cos_beta) = k.slope.sin_cos();
        Stance {
            m: k.mass,
            l: k.spike_length,
            k: k.stiffness,
            c: k.damping,
            mg_cos_beta: k.mass * k.gravity * cos_beta,
            mgl: k.mass * k.gravity * k.spike_length,
            sin_beta,
            cos_beta,
            beta: k.slope,
            inertia,
            torque,
            s_rate: if torque == 0.0 {
                0.0
            } else {
                -torque / k.flywheel_inertia
            },
            kappa: if coupled && torque != 0.0 { 1.0 } else { 0.0 },
        }
    }

    /// (ÿ_c, θ̈) from Eq 27's mass matrix, and the pieces the Jacobian reuses.
    #[inline(always)]
    fn accelerations(&self, y: &[f64; 5]) -> Accel {
        let (sp, cp) = sin_cos(y[TH] - self.beta);
        let sin_th = sp * self.cos_beta + cp * self.sin_beta;
        let cos_th = cp * self.cos_beta - sp * self.sin_beta;
        let (m, l, inertia) = (self.m, self.l, self.inertia);
        let w = y[W];
        let mls = m * l * sp;
        let f1 = m * l * cp * w * w - self.c * y[VC] - self.k * y[YC] - self.mg_cos_beta;
        let f2 = self.mgl * sin_th - self.torque;
        let inv_det = 1.0 / (m * inertia - mls * mls);
        Accel {
            a: (inertia * f1 + mls * f2) * inv_det,
            b: (mls * f1 + m * f2) * inv_det,
            sp,
            cp,
            cos_th,
            f1,
            mls,
            inv_det,
        }
    }

    /// The normal contact force F_n = −K y_c − C ẏ_c (N, Eq 21; negative: the spring would pull).
    pub fn normal_force(&self, y: &[f64; 5]) -> f64 {
        -self.k * y[YC] - self.c * y[VC]
    }

    /// (ÿ_c, θ̈) at the state (m/s², rad/s²).
    pub fn acceleration(&self, y: &[f64; 5]) -> (f64, f64) {
        let a = self.accelerations(y);
        (a.a, a.b)
    }
}

struct Accel {
    a: f64,
    b: f64,
    sp: f64,
    cp: f64,
    cos_th: f64,
    f1: f64,
    mls: f64,
    inv_det: f64,
}

/// W = d I − J for the stance equations, reduced to a 2×2 solve: the first two rows of J are
/// the kinematics (ẏ_c, θ̇), and the flywheel row only feeds back through θ̈.
#[derive(Debug, Clone, Copy)]
pub struct StanceFactors {
    d: f64,
    /// Inverse of the 2×2 Schur complement in (x_v, x_w).
    inv: [[f64; 2]; 2],
    /// (∂ÿ_c/∂y_c, ∂ÿ_c/∂θ, ∂θ̈/∂y_c, ∂θ̈/∂θ).
    position: [f64; 4],
    /// The flywheel row of J (its last entry is zero).
    flywheel: [f64; 4],
}

impl System<5> for Stance {
    type Factors = StanceFactors;

    fn factor(&self, j: &[[f64; 5]; 5], d: f64) -> Option<StanceFactors> {
        // Rows 0, 1: x_y = (x_v + r_0) / d, x_θ = (x_w + r_1) / d; substituted into rows 2, 3
        // (the Schur complement on the d I block, well conditioned for large d).
        let (ay, ath, av, aw) = (j[2][0], j[2][1], j[2][2], j[2][3]);
        let (by, bth, bv, bw) = (j[3][0], j[3][1], j[3][2], j[3][3]);
        let inv_d = 1.0 / d;
        let m00 = d - av - ay * inv_d;
        let m01 = -aw - ath * inv_d;
        let m10 = -bv - by * inv_d;
        let m11 = d - bw - bth * inv_d;
        let det = m00 * m11 - m01 * m10;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv_det = 1.0 / det;
        Some(StanceFactors {
            d,
            inv: [
                [m11 * inv_det, -m01 * inv_det],
                [-m10 * inv_det, m00 * inv_det],
            ],
            position: [ay, ath, by, bth],
            flywheel: [j[4][0], j[4][1], j[4][2], j[4][3]],
        })
    }

    #[inline]
    fn solve(&self, w: &StanceFactors, r: &[f64; 5]) -> [f64; 5] {
        let inv_d = 1.0 / w.d;
        let [ay, ath, by, bth] = w.position;
        let q0 = r[2] + (ay * r[0] + ath * r[1]) * inv_d;
        let q1 = r[3] + (by * r[0] + bth * r[1]) * inv_d;
        let x2 = w.inv[0][0] * q0 + w.inv[0][1] * q1;
        let x3 = w.inv[1][0] * q0 + w.inv[1][1] * q1;
        let x0 = (x2 + r[0]) * inv_d;
        let x1 = (x3 + r[1]) * inv_d;
        let f = &w.flywheel;
        let x4 = (r[4] + f[0] * x0 + f[1] * x1 + f[2] * x2 + f[3] * x3) * inv_d;
        [x0, x1, x2, x3, x4]
    }

    #[inline]
    fn rhs(&self, y: &[f64; 5]) -> [f64; 5] {
        let acc = self.accelerations(y);
        [y[VC], y[W], acc.a, acc.b, self.s_rate + self.kappa * acc.b]
    }

    fn rhs_jacobian(&self, y: &[f64; 5]) -> ([f64; 5], [[f64; 5]; 5]) {
        let acc = self.accelerations(y);
        let f = [y[VC], y[W], acc.a, acc.b, self.s_rate + self.kappa * acc.b];
        (f, self.jacobian_from(y, acc))
    }

    fn jacobian(&self, y: &[f64; 5]) -> [[f64; 5]; 5] {
        self.jacobian_from(y, self.accelerations(y))
    }
}

impl Stance {
    /// ∂f/∂y at `y`, given the accelerations there.
    #[inline(always)]
    fn jacobian_from(&self, y: &[f64; 5], acc: Accel) -> [[f64; 5]; 5] {
        let Accel {
            a,
            b,
            sp,
            cp,
            cos_th,
            f1,
            mls,
            inv_det,
        } = acc;
        let (m, l, inertia) = (self.m, self.l, self.inertia);
        let w = y[W];
        let f2 = self.mgl * (sp * self.cos_beta + cp * self.sin_beta) - self.torque;
        // Partial derivatives of f1, f2 and det = m I − (m l sin φ)².
        let f1_y = -self.k;
        let f1_v = -self.c;
        let f1_w = 2.0 * m * l * cp * w;
        let f1_th = -m * l * sp * w * w;
        let f2_th = self.mgl * cos_th;
        let mlc = m * l * cp;
        let det_th = -2.0 * mls * mlc;
        let na_th = inertia * f1_th + mlc * f2 + mls * f2_th;
        let nb_th = mlc * f1 + mls * f1_th + m * f2_th;
        let a_th = (na_th - a * det_th) * inv_det;
        let b_th = (nb_th - b * det_th) * inv_det;
        let ia = inertia * inv_det;
        let ib = mls * inv_det;
        let row_a = [ia * f1_y, a_th, ia * f1_v, ia * f1_w, 0.0];
        let row_b = [ib * f1_y, b_th, ib * f1_v, ib * f1_w, 0.0];
        let k = self.kappa;
        [
            [0.0, 0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0, 0.0],
            row_a,
            row_b,
            [k * row_b[0], k * row_b[1], k * row_b[2], k * row_b[3], 0.0],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constants() -> Constants {
        Constants {
            mass: 2.3,
            spike_length: 0.168,
            stiffness: 1e4,
            damping: 1e3,
            gravity: 5.8e-3,
            slope: 0.26,
            flywheel_inertia: 9.5e-4,
        }
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let k = constants();
        let i_p = 0.013 + 2.3 * 0.168 * 0.168;
        let sys = Stance::new(&k, i_p - 9.5e-4, 3.0, true);
        let y = [-3e-5, 0.9, 2e-4, -1.7, 100.0];
        let j = sys.jacobian(&y);
        for col in 0..5 {
            let h = 1e-6 * y[col].abs().max(1e-3);
            let (mut yp, mut ym) = (y, y);
            yp[col] += h;
            ym[col] -= h;
            let (fp, fm) = (sys.rhs(&yp), sys.rhs(&ym));
            for row in 0..5 {
                let fd = (fp[row] - fm[row]) / (2.0 * h);
                let scale = fd.abs().max(j[row][col].abs()).max(1e-6);
                assert!(
                    (fd - j[row][col]).abs() / scale < 1e-6,
                    "J[{row}][{col}] = {} vs {fd}",
                    j[row][col]
                );
            }
        }
    }

    #[test]
    fn sin_cos_matches_the_library_to_round_off() {
        let mut worst: f64 = 0.0;
        for i in 0..200_001 {
            let x = -20.0 + 40.0 * i as f64 / 200_000.0;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 5e-16, "{worst}");
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn structured_solve_matches_dense_lu() {
        use crate::reduced::integrator::DenseLu;
        let k = constants();
        let sys = Stance::new(&k, 0.077, 3.0, true);
        let y = [-3e-5, 0.9, 2e-4, -1.7, 100.0];
        let j = sys.jacobian(&y);
        let r = [0.3, -1.2, 7.0, 0.01, -4.0];
        // d = 1 / (γ h) for steps h from 1 s down to 1e-7 s.
        for d in [4.0, 1e2, 1e4, 1e7] {
            let x = sys.solve(&sys.factor(&j, d).expect("regular"), &r);
            let xd = DenseLu::new(&j, d).expect("regular").solve(&r);
            // Residuals of (d I − J) x = r, on the scale of the terms summed.
            let residual = |x: &[f64; 5]| {
                let mut worst: f64 = 0.0;
                for i in 0..5 {
                    let (mut s, mut scale) = (d * x[i] - r[i], (d * x[i]).abs() + r[i].abs());
                    for c in 0..5 {
                        s -= j[i][c] * x[c];
                        scale += (j[i][c] * x[c]).abs();
                    }
                    worst = worst.max(s.abs() / scale);
                }
                worst
            };
            assert!(residual(&x) < 1e-14, "{}", residual(&x));
            assert!(residual(&xd) < 1e-14);
        }
    }

    #[test]
    fn equations_satisfy_eq27_residuals() {
        // Put the accelerations back into both lines of Eq 27 (corrected).
        let k = constants();
        let inertia = 0.078;
        let sys = Stance::new(&k, inertia, 2.0, false);
        let y = [-1e-4, 1.0, -3e-4, -2.0, 50.0];
        let (a, b) = sys.acceleration(&y);
        let (m, l, g, beta) = (k.mass, k.spike_length, k.gravity, k.slope);
        let phi = y[TH] - beta;
        let r1 = m * (a - l * phi.sin() * b - l * phi.cos() * y[W] * y[W])
            + k.damping * y[VC]
            + k.stiffness * y[YC]
            + m * g * beta.cos();
        let r2 = inertia * b - m * l * phi.sin() * a - m * g * l * y[TH].sin() + 2.0;
        assert!(r1.abs() < 1e-12 && r2.abs() < 1e-12, "{r1} {r2}");
    }
}
