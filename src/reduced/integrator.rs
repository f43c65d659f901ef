//! Adaptive one-step integrators for small autonomous systems y' = f(y) of fixed size N, with
//! dense output and located events: the explicit Dormand–Prince 5(4) baseline and the stiffly
//! accurate Rosenbrock method Rodas5P (Steinebach) for the stiff contact. Everything lives on the stack: no allocation in a step.

// Index loops mirror the formulas; coefficients are kept as published.
#![allow(clippy::needless_range_loop, clippy::excessive_precision)]

use crate::SimError;
use crate::common::roots;

/// An autonomous system y' = f(y) of N states.
pub trait System<const N: usize> {
    /// A factorization of the Rosenbrock iteration matrix W = d I − J.
    type Factors;
    /// The right-hand side f(y).
    fn rhs(&self, y: &[f64; N]) -> [f64; N];
    /// The Jacobian ∂f/∂y, row i = ∂f_i/∂y (only the implicit methods call it).
    fn jacobian(&self, y: &[f64; N]) -> [[f64; N]; N];
    /// f(y) and ∂f/∂y together (a system may share their work).
    fn rhs_jacobian(&self, y: &[f64; N]) -> ([f64; N], [[f64; N]; N]) {
        (self.rhs(y), self.jacobian(y))
    }
    /// Factors W = d I − J, or None when it is singular. A dense LU does it for any system;
    /// a system may exploit its structure.
    fn factor(&self, jac: &[[f64; N]; N], d: f64) -> Option<Self::Factors>;
    /// Solves W x = r with the factors.
    fn solve(&self, w: &Self::Factors, r: &[f64; N]) -> [f64; N];
}

/// Work counters of an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Evaluations of the right-hand side.
    pub rhs: u64,
    /// Evaluations of the Jacobian.
    pub jacobians: u64,
    /// LU decompositions of the iteration matrix.
    pub decompositions: u64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected: u64,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.rhs += o.rhs;
        self.jacobians += o.jacobians;
        self.decompositions += o.decompositions;
        self.steps += o.steps;
        self.rejected += o.rejected;
    }
}

/// Error tolerances per step: component i may err by atol + rtol |y_i|.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (the states' SI units).
    pub atol: f64,
}

/// One adaptive method: trial steps with an error estimate, and dense output of the last
/// accepted step.
pub trait Method<const N: usize> {
    /// The exponent of the error estimate: err ∝ h^ERROR_ORDER.
    const ERROR_ORDER: f64;
    /// Forgets the cached state (after the system changes at a switching event).
    fn reset(&mut self);
    /// Tries a step of `h` from `y`; returns the new state and the scaled RMS error (≤ 1: accept).
    fn attempt<S: System<N>>(
        &mut self,
        sys: &S,
        y: &[f64; N],
        h: f64,
        tol: &Tolerance,
        stats: &mut Stats,
    ) -> ([f64; N], f64);
    /// Marks the last attempt accepted.
    fn accept(&mut self, y0: &[f64; N], y1: &[f64; N], h: f64);
    /// Prepares the dense output of the accepted step (before `dense`, before the next attempt).
    fn build_dense(&mut self);
    /// The state at fraction `theta` ∈ [0, 1] of the last accepted step.
    fn dense(&self, theta: f64) -> [f64; N];
}

fn axpy<const N: usize>(y: &mut [f64; N], a: f64, x: &[f64; N]) {
    for i in 0..N {
        y[i] += a * x[i];
    }
}

fn error_norm<const N: usize>(e: &[f64; N], y0: &[f64; N], y1: &[f64; N], tol: &Tolerance) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        let sk = tol.atol + tol.rtol * y0[i].abs().max(y1[i].abs());
        let r = e[i] / sk;
        sum += r * r;
    }
    (sum / N as f64).sqrt()
}

/// Dormand–Prince 5(4) with FSAL and Hairer's fourth-order dense output.
#[derive(Debug, Clone)]
pub struct DormandPrince<const N: usize> {
    k: [[f64; N]; 7],
    first_valid: bool,
    /// The last stage becomes the next first stage at the next attempt (FSAL).
    fsal_pending: bool,
    step: ([f64; N], [f64; N], f64),
    cont: [[f64; N]; 5],
}

impl<const N: usize> Default for DormandPrince<N> {
    fn default() -> Self {
        DormandPrince {
            k: [[0.0; N]; 7],
            first_valid: false,
            fsal_pending: false,
            step: ([0.0; N], [0.0; N], 0.0),
            cont: [[0.0; N]; 5],
        }
    }
}

mod dp {
    pub const A: [[f64; 6]; 6] = [
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    /// Fifth-order minus fourth-order weights.
    pub const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    /// Dense output weights (Hairer, Nørsett & Wanner, DOPRI5).
    pub const D: [f64; 7] = [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ];
}

impl<const N: usize> Method<N> for DormandPrince<N> {
    const ERROR_ORDER: f64 = 5.0;

    fn reset(&mut self) {
        self.first_valid = false;
        self.fsal_pending = false;
    }

    fn attempt<S: System<N>>(
        &mut self,
        sys: &S,
        y: &[f64; N],
        h: f64,
        tol: &Tolerance,
        stats: &mut Stats,
    ) -> ([f64; N], f64) {
        if self.fsal_pending {
            self.k[0] = self.k[6];
            self.fsal_pending = false;
        } else if !self.first_valid {
            self.k[0] = sys.rhs(y);
            stats.rhs += 1;
            self.first_valid = true;
        }
        let mut yi = *y;
        for s in 1..7 {
            yi = *y;
            for j in 0..s {
                let a = dp::A[s - 1][j];
                if a != 0.0 {
                    axpy(&mut yi, h * a, &self.k[j]);
                }
            }
            self.k[s] = sys.rhs(&yi);
            stats.rhs += 1;
        }
        // Stage 7 is at the fifth-order solution (FSAL).
        let y1 = yi;
        let mut e = [0.0; N];
        for (j, ej) in dp::E.iter().enumerate() {
            axpy(&mut e, h * ej, &self.k[j]);
        }
        (y1, error_norm(&e, y, &y1, tol))
    }

    fn accept(&mut self, y0: &[f64; N], y1: &[f64; N], h: f64) {
        self.step = (*y0, *y1, h);
        self.fsal_pending = true;
    }

    fn build_dense(&mut self) {
        let (y0, y1, h) = (&self.step.0, &self.step.1, self.step.2);
        let k = &self.k;
        for i in 0..N {
            let dy = y1[i] - y0[i];
            let bspl = h * k[0][i] - dy;
            self.cont[0][i] = y0[i];
            self.cont[1][i] = dy;
            self.cont[2][i] = bspl;
            self.cont[3][i] = dy - h * k[6][i] - bspl;
            let mut d = 0.0;
            for (j, dj) in dp::D.iter().enumerate() {
                d += dj * k[j][i];
            }
            self.cont[4][i] = h * d;
        }
    }

    fn dense(&self, theta: f64) -> [f64; N] {
        let t1 = 1.0 - theta;
        let c = &self.cont;
        let mut y = [0.0; N];
        for i in 0..N {
            y[i] = c[0][i] + theta * (c[1][i] + t1 * (c[2][i] + theta * (c[3][i] + t1 * c[4][i])));
        }
        y
    }
}

/// The coefficients of a stiffly accurate Rosenbrock method in Hairer's transformed form:
/// stage i solves W k_i = f(y_i) + Σ_j (C_ij / h) k_j with W = I / (h γ) − J; the first stages
/// take y_i = y + Σ_j A_ij k_j, the later ones y_i = y_(i−1) + k_(i−1), and the solution is
/// y_s + k_s, with k_s the error estimate. The dense output is
/// (1 − θ) y₀ + θ (y₁ + (1 − θ) (H₁ + θ (H₂ + θ (…)))) with H_r = Σ_j H_rj k_j.
pub trait Tableau {
    /// γ, the diagonal.
    const GAMMA: f64;
    /// The exponent of the error estimate.
    const ERROR_ORDER: f64;
    /// The number of stages s (at most 8).
    const STAGES: usize;
    /// The number of stages after the first that use A (the others add the previous k).
    const A_ROWS: usize;
    /// The number of dense output rows (at most 3).
    const H_ROWS: usize;
    /// A rows for stages 2, 3, … (zero-padded).
    const A: [[f64; 7]; 7];
    /// C / h rows for stages 2, …, s (zero-padded).
    const C: [[f64; 7]; 7];
    /// Dense output rows (zero-padded).
    const H: [[f64; 8]; 3];
}

/// Pads a coefficient row to a fixed length.
const fn pad<const M: usize>(row: &[f64]) -> [f64; M] {
    let mut out = [0.0; M];
    let mut i = 0;
    while i < row.len() {
        out[i] = row[i];
        i += 1;
    }
    out
}

/// Rodas5P (Steinebach 2023): order 5 (embedded 4), eight stages, L-stable, with a
/// fourth-order dense output.
#[derive(Debug, Clone, Copy, Default)]
pub struct Rodas5PTableau;

/// A stiffly accurate Rosenbrock method with the analytic Jacobian of the system and the
/// system's own factorization of W.
#[derive(Debug, Clone)]
pub struct Rosenbrock<T, const N: usize> {
    f0: [f64; N],
    jac: [[f64; N]; N],
    jac_valid: bool,
    k: [[f64; N]; 8],
    y0: [f64; N],
    y1: [f64; N],
    dense: [[f64; N]; 3],
    tableau: std::marker::PhantomData<T>,
}

/// Rodas5P on N states.
pub type Rodas5P<const N: usize> = Rosenbrock<Rodas5PTableau, N>;

impl<T, const N: usize> Default for Rosenbrock<T, N> {
    fn default() -> Self {
        Rosenbrock {
            f0: [0.0; N],
            jac: [[0.0; N]; N],
            jac_valid: false,
            k: [[0.0; N]; 8],
            y0: [0.0; N],
            y1: [0.0; N],
            dense: [[0.0; N]; 3],
            tableau: std::marker::PhantomData,
        }
    }
}

impl Tableau for Rodas5PTableau {
    const GAMMA: f64 = 0.21193756319429014;
    const ERROR_ORDER: f64 = 5.0;
    const STAGES: usize = 8;
    const A_ROWS: usize = 5;
    const H_ROWS: usize = 3;
    const A: [[f64; 7]; 7] = [
        pad(&[3.0]),
        pad(&[2.849394379747939, 0.45842242204463923]),
        pad(&[-6.954028509809101, 2.489845061869568, -10.358996098473584]),
        pad(&[
            2.8029986275628964,
            0.5072464736228206,
            -0.3988312541770524,
            -0.04721187230404641,
        ]),
        pad(&[
            -7.502846399306121,
            2.561846144803919,
            -11.627539656261098,
            -0.18268767659942256,
            0.030198172008377946,
        ]),
        [0.0; 7],
        [0.0; 7],
    ];
    const C: [[f64; 7]; 7] = [
        pad(&[-14.155112264123755]),
        pad(&[-17.97296035885952, -2.859693295451294]),
        pad(&[147.12150275711716, -1.41221402718213, 71.68940251302358]),
        pad(&[
            165.43517024871676,
            -0.4592823456491126,
            42.90938336958603,
            -5.961986721573306,
        ]),
        pad(&[
            24.854864614690072,
            -3.0009227002832186,
            47.4931110020768,
            5.5814197821558125,
            -0.6610691825249471,
        ]),
        pad(&[
            30.91273214028599,
            -3.1208243349937974,
            77.79954646070892,
            34.28646028294783,
            -19.097331116725623,
            -28.087943162872662,
        ]),
        pad(&[
            37.80277123390563,
            -3.2571969029072276,
            112.26918849496327,
            66.9347231244047,
            -40.06618937091002,
            -54.66780262877968,
            -9.48861652309627,
        ]),
    ];
    const H: [[f64; 8]; 3] = [
        pad(&[
            25.948786856663858,
            -2.5579724845846235,
            10.433815404888879,
            -2.3679251022685204,
            0.524948541321073,
            1.1241088310450404,
            0.4272876194431874,
            -0.17202221070155493,
        ]),
        pad(&[
            -9.91568850695171,
            -0.9689944594115154,
            3.0438037242978453,
            -24.495224566215796,
            20.176138334709044,
            15.98066361424651,
            -6.789040303419874,
            -6.710236069923372,
        ]),
        pad(&[
            11.419903575922262,
            2.8879645146136994,
            72.92137995996029,
            80.12511834622643,
            -52.072871366152654,
            -59.78993625266729,
            -0.15582684282751913,
            4.883087185713722,
        ]),
    ];
}

/// W = d I − J by LU decomposition with partial pivoting: the generic factorization, the
/// tests' reference for the systems' own (the stride model factors its W by hand).
#[cfg(test)]
#[derive(Debug, Clone, Copy)]
pub(crate) struct DenseLu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
}

#[cfg(test)]
impl<const N: usize> DenseLu<N> {
    /// Factors d I − `jac`; None when singular.
    pub fn new(jac: &[[f64; N]; N], d: f64) -> Option<Self> {
        let mut a = *jac;
        for (i, row) in a.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v = -*v;
            }
            row[i] += d;
        }
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        for col in 0..N {
            let mut piv = col;
            let mut best = a[col][col].abs();
            for r in col + 1..N {
                let v = a[r][col].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            if piv != col {
                a.swap(piv, col);
                perm.swap(piv, col);
            }
            let inv = 1.0 / a[col][col];
            for r in col + 1..N {
                let f = a[r][col] * inv;
                a[r][col] = f;
                for c in col + 1..N {
                    a[r][c] -= f * a[col][c];
                }
            }
        }
        Some(DenseLu { lu: a, perm })
    }

    /// Solves (d I − J) x = b.
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let a = &self.lu;
        let mut x = [0.0; N];
        for i in 0..N {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= a[i][j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for j in i + 1..N {
                s -= a[i][j] * x[j];
            }
            x[i] = s / a[i][i];
        }
        x
    }
}

impl<T: Tableau, const N: usize> Method<N> for Rosenbrock<T, N> {
    const ERROR_ORDER: f64 = T::ERROR_ORDER;

    fn reset(&mut self) {
        self.jac_valid = false;
    }

    fn attempt<S: System<N>>(
        &mut self,
        sys: &S,
        y: &[f64; N],
        h: f64,
        tol: &Tolerance,
        stats: &mut Stats,
    ) -> ([f64; N], f64) {
        if !self.jac_valid {
            (self.f0, self.jac) = sys.rhs_jacobian(y);
            stats.rhs += 1;
            stats.jacobians += 1;
            self.jac_valid = true;
        }
        stats.decompositions += 1;
        let Some(w) = sys.factor(&self.jac, 1.0 / (h * T::GAMMA)) else {
            return ([f64::NAN; N], f64::INFINITY);
        };
        let inv_h = 1.0 / h;
        self.k[0] = sys.solve(&w, &self.f0);
        let mut yi = *y;
        for s in 1..T::STAGES {
            if s <= T::A_ROWS {
                yi = *y;
                for j in 0..s {
                    axpy(&mut yi, T::A[s - 1][j], &self.k[j]);
                }
            } else {
                let prev = self.k[s - 1];
                axpy(&mut yi, 1.0, &prev);
            }
            let mut r = sys.rhs(&yi);
            stats.rhs += 1;
            for j in 0..s {
                axpy(&mut r, T::C[s - 1][j] * inv_h, &self.k[j]);
            }
            self.k[s] = sys.solve(&w, &r);
        }
        let err = self.k[T::STAGES - 1];
        axpy(&mut yi, 1.0, &err);
        (yi, error_norm(&err, y, &yi, tol))
    }

    fn accept(&mut self, y0: &[f64; N], y1: &[f64; N], _h: f64) {
        self.y0 = *y0;
        self.y1 = *y1;
        self.jac_valid = false;
    }

    fn build_dense(&mut self) {
        for r in 0..T::H_ROWS {
            let mut d = [0.0; N];
            for j in 0..T::STAGES {
                axpy(&mut d, T::H[r][j], &self.k[j]);
            }
            self.dense[r] = d;
        }
    }

    fn dense(&self, theta: f64) -> [f64; N] {
        let t1 = 1.0 - theta;
        let rows = T::H_ROWS;
        let mut y = [0.0; N];
        for i in 0..N {
            let mut inner = self.dense[rows - 1][i];
            for r in (0..rows - 1).rev() {
                inner = self.dense[r][i] + theta * inner;
            }
            y[i] = t1 * self.y0[i] + theta * (self.y1[i] + t1 * inner);
        }
        y
    }
}

/// Which sign change of an event function counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// From > 0 to ≤ 0.
    Falling,
    /// From < 0 to ≥ 0.
    Rising,
}

/// An affine event function g(y) = coef · y + offset and the crossing that triggers it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventFn<const N: usize> {
    /// Coefficients of the states.
    pub coef: [f64; N],
    /// Constant term.
    pub offset: f64,
    /// The crossing that counts.
    pub crossing: Crossing,
}

impl<const N: usize> EventFn<N> {
    fn value(&self, y: &[f64; N]) -> f64 {
        let mut g = self.offset;
        for i in 0..N {
            g += self.coef[i] * y[i];
        }
        g
    }
    fn triggered(&self, g0: f64, g1: f64) -> bool {
        match self.crossing {
            Crossing::Falling => g0 > 0.0 && g1 <= 0.0,
            Crossing::Rising => g0 < 0.0 && g1 >= 0.0,
        }
    }
}

/// How an integration segment ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome<const N: usize> {
    /// Event `index` occurred at time `t` in state `y`.
    Event {
        /// Index into the event list.
        index: usize,
        /// s.
        t: f64,
        /// The state at the event.
        y: [f64; N],
    },
    /// No event before `t_end`.
    End {
        /// s.
        t: f64,
        /// The state at `t_end`.
        y: [f64; N],
    },
}

/// An adaptive integrator: a method, its tolerances, the step size it carries between
/// segments, and the work counters.
#[derive(Debug, Clone)]
pub struct Integrator<M, const N: usize> {
    method: M,
    tol: Tolerance,
    h: f64,
    /// Work so far.
    pub stats: Stats,
}

/// The largest factor by which a step may grow.
const GROW: f64 = 6.0;
/// The largest factor by which a step may shrink.
const SHRINK: f64 = 0.2;
const SAFETY: f64 = 0.9;

impl<M: Method<N> + Default, const N: usize> Integrator<M, N> {
    /// A new integrator with the given tolerances.
    pub fn new(tol: Tolerance) -> Self {
        Integrator {
            method: M::default(),
            tol,
            h: 0.0,
            stats: Stats::default(),
        }
    }

    /// A first step size (Hairer's starting-step heuristic), bounded by `h_max`.
    fn initial_step<S: System<N>>(&mut self, sys: &S, y: &[f64; N], h_max: f64) -> f64 {
        let f0 = sys.rhs(y);
        self.stats.rhs += 1;
        let sk = |i: usize| self.tol.atol + self.tol.rtol * y[i].abs();
        let (mut d0, mut d1) = (0.0, 0.0);
        for i in 0..N {
            d0 += (y[i] / sk(i)).powi(2);
            d1 += (f0[i] / sk(i)).powi(2);
        }
        let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(h_max);
        let mut y1 = *y;
        axpy(&mut y1, h0, &f0);
        let f1 = sys.rhs(&y1);
        self.stats.rhs += 1;
        let mut d2 = 0.0;
        for i in 0..N {
            d2 += ((f1[i] - f0[i]) / sk(i)).powi(2);
        }
        let d2 = (d2 / N as f64).sqrt() / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / M::ERROR_ORDER)
        };
        (100.0 * h0).min(h1).min(h_max)
    }

    /// Integrates `sys` from `start` = (t0, y0) until the first of `events` or `t_end`. With `sample`,
    /// after each accepted step `observe(t_a, t_b, dense)` may sample the step's dense output
    /// on [t_a, t_b] (the last step is cut at the event); without, `observe` is not called. The state at an event comes from a
    /// true step to the event time, which Newton iterations on the event function refine.
    pub fn integrate<S, F>(
        &mut self,
        sys: &S,
        start: (f64, [f64; N]),
        t_end: f64,
        events: &[EventFn<N>],
        sample: bool,
        mut observe: F,
    ) -> Result<Outcome<N>, SimError>
    where
        S: System<N>,
        F: FnMut(f64, f64, &dyn Fn(f64) -> [f64; N]),
    {
        let (t0, y0) = start;
        self.method.reset();
        let span = t_end - t0;
        if self.h <= 0.0 {
            self.h = self.initial_step(sys, &y0, span);
        }
        let (mut t, mut y) = (t0, y0);
        // One value per event, however many: a Vec, allocated once per segment.
        let mut g: Vec<f64> = events.iter().map(|e| e.value(&y)).collect();
        let mut rejected_last = false;
        loop {
            let last = t + self.h >= t_end;
            let h = if last { t_end - t } else { self.h };
            if h.is_nan() || h <= 1e-15 * t.abs().max(1.0) {
                return Err(SimError::StepSize {
                    time_s: t,
                    step_s: h,
                });
            }
            let (y1, err) = self.method.attempt(sys, &y, h, &self.tol, &mut self.stats);
            if !err.is_finite() || y1.iter().any(|v| !v.is_finite()) {
                if h < 1e-12 {
                    return Err(SimError::Unstable {
                        time_s: t,
                        reason: "the state became NaN or infinite".into(),
                    });
                }
                self.stats.rejected += 1;
                self.h = h * SHRINK;
                rejected_last = true;
                continue;
            }
            if err > 1.0 {
                self.stats.rejected += 1;
                let fac = (SAFETY * err.powf(-1.0 / M::ERROR_ORDER)).max(SHRINK);
                self.h = h * fac;
                rejected_last = true;
                continue;
            }
            self.stats.steps += 1;
            self.method.accept(&y, &y1, h);
            if sample {
                self.method.build_dense();
            }
            let mut fac = if err == 0.0 {
                GROW
            } else {
                (SAFETY * err.powf(-1.0 / M::ERROR_ORDER)).clamp(SHRINK, GROW)
            };
            if rejected_last {
                fac = fac.min(1.0);
            }
            rejected_last = false;
            let t1 = t + h;
            // The earliest triggered event in this step.
            let mut first: Option<(usize, f64)> = None;
            for (i, e) in events.iter().enumerate() {
                let g1 = e.value(&y1);
                if e.triggered(g[i], g1) {
                    if first.is_none() && !sample {
                        self.method.build_dense();
                    }
                    let theta = self.root(e, g[i], g1);
                    if first.is_none_or(|(_, th)| theta < th) {
                        first = Some((i, theta));
                    }
                }
                g[i] = g1;
            }
            if let Some((index, theta)) = first {
                let (te, ye) = self.polish(sys, &events[index], t, &y, theta * h);
                let method = &self.method;
                if sample {
                    observe(t, te, &|s| method.dense((s - t) / h));
                }
                if !last {
                    self.h = h * fac;
                }
                return Ok(Outcome::Event {
                    index,
                    t: te,
                    y: ye,
                });
            }
            if sample {
                let method = &self.method;
                observe(t, t1, &|s| method.dense((s - t) / h));
            }
            if last {
                return Ok(Outcome::End { t: t_end, y: y1 });
            }
            self.h = h * fac;
            t = t1;
            y = y1;
        }
    }

    /// The root of an event function on the dense output of the last step, as a fraction of
    /// the step: Illinois regula falsi, bracketing, with a bisection where rounding puts the
    /// iterate on an end. Returns the end of the final bracket where the event has happened.
    fn root(&self, e: &EventFn<N>, g0: f64, g1: f64) -> f64 {
        let tol = roots::Tolerance {
            method: roots::Method::Illinois,
            x_tol: 1e-15,
            f_tol: 0.0,
            max_evaluations: 200,
        };
        let g = |c: f64| e.value(&self.method.dense(c));
        roots::refine_pure(g, (0.0, g0), (1.0, g1), |gc| e.triggered(g0, gc), tol).after
    }

    /// A true step of `dt` from (t, y) to the event, with Newton corrections of `dt` from the
    /// event function's rate ġ = coef · f(y).
    fn polish<S: System<N>>(
        &mut self,
        sys: &S,
        e: &EventFn<N>,
        t: f64,
        y: &[f64; N],
        mut dt: f64,
    ) -> (f64, [f64; N]) {
        let tol = self.tol;
        let mut best = (dt, self.method.dense(1.0));
        for _ in 0..3 {
            if dt <= 0.0 {
                return (t, *y);
            }
            // The method's dense data stays that of the accepted step.
            let mut m = M::default();
            let (ye, _) = m.attempt(sys, y, dt, &tol, &mut self.stats);
            best = (dt, ye);
            let f = sys.rhs(&ye);
            self.stats.rhs += 1;
            let (gv, mut rate) = (e.value(&ye), 0.0);
            for i in 0..N {
                rate += e.coef[i] * f[i];
            }
            if rate == 0.0 {
                break;
            }
            let step = gv / rate;
            dt -= step;
            if step.abs() <= 1e-14 * (t + dt).abs().max(1e-3) {
                break;
            }
        }
        (t + best.0, best.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −ω² y as a first-order system, y(0) = 1, y'(0) = 0: y = cos ω t.
    struct Oscillator(f64);
    impl System<2> for Oscillator {
        type Factors = DenseLu<2>;
        fn factor(&self, jac: &[[f64; 2]; 2], d: f64) -> Option<DenseLu<2>> {
            DenseLu::new(jac, d)
        }
        fn solve(&self, w: &DenseLu<2>, r: &[f64; 2]) -> [f64; 2] {
            w.solve(r)
        }
        fn rhs(&self, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -self.0 * self.0 * y[0]]
        }
        fn jacobian(&self, _: &[f64; 2]) -> [[f64; 2]; 2] {
            [[0.0, 1.0], [-self.0 * self.0, 0.0]]
        }
    }

    /// y' = −λ (y − cos t): stiff, tracking cos t after a transient.
    struct Stiff(f64);
    impl System<2> for Stiff {
        type Factors = DenseLu<2>;
        fn factor(&self, jac: &[[f64; 2]; 2], d: f64) -> Option<DenseLu<2>> {
            DenseLu::new(jac, d)
        }
        fn solve(&self, w: &DenseLu<2>, r: &[f64; 2]) -> [f64; 2] {
            w.solve(r)
        }
        fn rhs(&self, y: &[f64; 2]) -> [f64; 2] {
            // y[1] is time.
            [-self.0 * (y[0] - y[1].cos()), 1.0]
        }
        fn jacobian(&self, y: &[f64; 2]) -> [[f64; 2]; 2] {
            [[-self.0, -self.0 * y[1].sin()], [0.0, 0.0]]
        }
    }

    const TOL: Tolerance = Tolerance {
        rtol: 1e-10,
        atol: 1e-12,
    };

    fn check_oscillator<M: Method<2> + Default>() {
        let w = 3.0;
        let sys = Oscillator(w);
        let mut integ = Integrator::<M, 2>::new(TOL);
        let mut worst_dense: f64 = 0.0;
        let falling = EventFn {
            coef: [1.0, 0.0],
            offset: 0.0,
            crossing: Crossing::Falling,
        };
        let out = integ
            .integrate(
                &sys,
                (0.0, [1.0, 0.0]),
                10.0,
                &[falling],
                true,
                |a, b, d| {
                    for i in 0..8 {
                        let t = a + (b - a) * (i as f64 + 0.5) / 8.0;
                        worst_dense = worst_dense.max((d(t)[0] - (w * t).cos()).abs());
                    }
                },
            )
            .expect("integrate");
        let Outcome::Event { t, y, index } = out else {
            panic!("no event")
        };
        assert_eq!(index, 0);
        let exact = std::f64::consts::PI / (2.0 * w);
        // The root of the numerical solution, to round-off; its time as exact as the solution.
        assert!(y[0].abs() < 1e-13, "g = {} at the event", y[0]);
        assert!((t - exact).abs() < 1e-10, "event at {t}, exact {exact}");
        assert!(worst_dense < 1e-7, "dense output error {worst_dense}");
        // Through to the end without events.
        let out = integ
            .integrate(&sys, (0.0, [1.0, 0.0]), 10.0, &[], false, |_, _, _| {})
            .expect("integrate");
        let Outcome::End { y, .. } = out else {
            panic!("unexpected event")
        };
        assert!((y[0] - (30.0f64).cos()).abs() < 1e-7, "{}", y[0]);
    }

    #[test]
    fn dormand_prince_solves_the_oscillator_and_locates_its_zero() {
        check_oscillator::<DormandPrince<2>>();
    }

    /// a' = −1, b' = −0.5: linear, solved exactly by every method in one long step.
    struct Ramps;
    impl System<2> for Ramps {
        type Factors = DenseLu<2>;
        fn rhs(&self, _: &[f64; 2]) -> [f64; 2] {
            [-1.0, -0.5]
        }
        fn jacobian(&self, _: &[f64; 2]) -> [[f64; 2]; 2] {
            [[0.0; 2]; 2]
        }
        fn factor(&self, jac: &[[f64; 2]; 2], d: f64) -> Option<DenseLu<2>> {
            DenseLu::new(jac, d)
        }
        fn solve(&self, w: &DenseLu<2>, r: &[f64; 2]) -> [f64; 2] {
            w.solve(r)
        }
    }

    fn earliest_of_two_events_in_one_step<M: Method<2> + Default>() {
        let falling = |i: usize| {
            let mut coef = [0.0; 2];
            coef[i] = 1.0;
            EventFn {
                coef,
                offset: 0.0,
                crossing: Crossing::Falling,
            }
        };
        let mut integ = Integrator::<M, 2>::new(TOL);
        // b reaches zero at 0.6, a at 0.3: a must win although listed second.
        let out = integ
            .integrate(
                &Ramps,
                (0.0, [0.3, 0.3]),
                1.0,
                &[falling(1), falling(0)],
                false,
                |_, _, _| {},
            )
            .expect("integrate");
        let Outcome::Event { index, t, .. } = out else {
            panic!("no event")
        };
        assert_eq!(index, 1);
        assert!((t - 0.3).abs() < 1e-13, "{t}");
    }

    #[test]
    fn events_in_one_step_come_in_time_order_regression() {
        // Regula falsi landing exactly on a linear root once returned the step's end.
        earliest_of_two_events_in_one_step::<DormandPrince<2>>();
        earliest_of_two_events_in_one_step::<Rodas5P<2>>();
    }

    #[test]
    fn rodas5p_solves_the_oscillator_and_locates_its_zero() {
        check_oscillator::<Rodas5P<2>>();
    }

    #[test]
    fn rodas5p_steps_over_a_stiff_transient_where_dp5_is_stability_limited() {
        let lambda = 1e5;
        let sys = Stiff(lambda);
        let tol = Tolerance {
            rtol: 1e-6,
            atol: 1e-8,
        };
        let mut ro = Integrator::<Rodas5P<2>, 2>::new(tol);
        let Outcome::End { y, .. } = ro
            .integrate(&sys, (0.0, [0.0, 0.0]), 1.0, &[], false, |_, _, _| {})
            .expect("rodas")
        else {
            panic!()
        };
        // y ≈ cos t + sin t / λ after the transient.
        assert!((y[0] - (1f64.cos() + 1f64.sin() / lambda)).abs() < 1e-6);
        let mut dp = Integrator::<DormandPrince<2>, 2>::new(tol);
        dp.integrate(&sys, (0.0, [0.0, 0.0]), 1.0, &[], false, |_, _, _| {})
            .expect("dp5");
        // DP5's stability bound is |λ h| ≈ 3.3.
        assert!(
            dp.stats.steps as f64 > 0.9 * lambda / 3.3,
            "{}",
            dp.stats.steps
        );
        assert!(ro.stats.steps < 200, "{}", ro.stats.steps);
    }
}
