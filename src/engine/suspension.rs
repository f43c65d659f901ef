//! Retractable damped spikes (`hopper.spike_suspension`, issue 9): each spike a massless
//! spring–damper along its own axis in series with its tip's ground contact.
//!
//! The tip sits x behind its full extension (0 ≤ x ≤ stroke) along the spike's outward axis u;
//! massless, it carries the axial force P + k x + c ẋ (P the preload) equal to the ground's
//! normal force's axial part F_n a, a = −u·n. The ground's law reads the tip's own velocity,
//! the body point's v_b (along n) plus a ẋ: F_n = K δ − C (v_b + a ẋ). Over a step of h both
//! springs are taken implicitly (x⁺ = x + h ẋ, δ⁺ = δ − h (v_b + a ẋ), v_b at the step's
//! end as the contact solve takes it: the tip has no inertia to bound an explicit step, and a
//! soft spike spring against a stiff ground would otherwise pull the tip out of the ground in
//! a step); read at the step's middle ([`THETA`]), with C' = C + θ K h and c' = c + θ k h
//! the two laws give
//! ẋ = (a (K δ − C' v_b) − P − k x) / D, D = c' + a² C', and
//! F_n = e − d v_b, e = (c' K δ + C' a (P + k x)) / D, d = c' C' / D:
//! the solve's normal row with e and d in place of the rigid K δ and C. At full extension
//! (F_n a ≤ P) and at the stop (F_n a ≥ P + k stroke) the spike is rigid at that x (an active
//! set, as the cut and the slip). The friction's axial part is not fed to the spring (the
//! spike's guide carries it): exact for a drop along the spike, the ledger's error otherwise.

use super::contact::TipForce;
use crate::scene::SpikeSuspension;
use rapier2d_f64::math::Vector;

/// Where in the step both springs are read, x + θ h ẋ and δ − θ h v_n: θ = ½, the implicit
/// midpoint, conserves their energy (backward Euler's θ = 1 took ½ k (h ẋ)² a step, 2 % of a
/// drop's energy at the engine's contact step).
const THETA: f64 = 0.5;

/// A tip's travel in the step's solve.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Travel {
    /// Between its ends, the series law.
    Free,
    /// Held rigid at this x (m): full extension, the stop, or a spike the ground pushes
    /// outward (a ≤ 0).
    Held(f64),
}

/// The spikes' suspension state: each tip's rest point and axis (body frame) and its x.
pub(crate) struct Suspension {
    law: SpikeSuspension,
    rest: Vec<Vector>,
    axis: Vec<Vector>,
    /// m, each tip's x.
    travel: Vec<f64>,
    status: Vec<Travel>,
}

/// A suspended tip's row in the solve: the ground's K, its normal (world), the spike's outward
/// axis (world) and the step.
pub(crate) struct Row {
    pub stiffness: f64,
    pub axis: Vector,
    pub h: f64,
}

impl Suspension {
    /// Every spike at full extension; `tips` their rest points (body frame, from the centre).
    pub fn new(law: SpikeSuspension, tips: &[Vector]) -> Suspension {
        Suspension {
            law,
            rest: tips.to_vec(),
            axis: tips.iter().map(|t| t.normalize()).collect(),
            travel: vec![0.0; tips.len()],
            status: vec![Travel::Free; tips.len()],
        }
    }

    /// Tips with a suspension (the first points of the contacts).
    pub fn tips(&self) -> usize {
        self.rest.len()
    }

    /// m, each tip's x.
    pub fn travel(&self) -> &[f64] {
        &self.travel
    }

    /// Tip `i`'s point in the body frame now.
    pub fn point(&self, i: usize) -> Vector {
        self.rest[i] - self.travel[i] * self.axis[i]
    }

    /// Tip `i`'s body-frame axis.
    pub fn axis(&self, i: usize) -> Vector {
        self.axis[i]
    }

    /// J, the springs' energy above full extension: P x + ½ k x².
    pub fn energy(&self) -> f64 {
        let (p, k) = (self.law.preload, self.law.stiffness);
        self.travel.iter().map(|x| p * x + 0.5 * k * x * x).sum()
    }

    /// Before a step's solve: a tip at an end starts held there.
    pub fn begin(&mut self) {
        let stroke = self.law.stroke;
        for (s, &x) in self.status.iter_mut().zip(&self.travel) {
            *s = if x <= 0.0 || x >= stroke {
                Travel::Held(x.clamp(0.0, stroke))
            } else {
                Travel::Free
            };
        }
    }

    fn factor(f: &TipForce, row: &Row) -> f64 {
        -row.axis.dot(f.direction)
    }

    /// Tip `i`'s normal row (e, d): F_n = e − d v_b (see the module notes).
    pub fn row(&self, i: usize, f: &TipForce, row: &Row) -> (f64, f64) {
        let (k_g, c_g, h) = (row.stiffness, f.damping, row.h);
        let (k, c, p) = (self.law.stiffness, self.law.damping, self.law.preload);
        let (a, x) = (Self::factor(f, row), self.travel[i]);
        match self.status[i] {
            Travel::Free if a > 0.0 => {
                let (c_g, c) = (c_g + THETA * k_g * h, c + THETA * k * h);
                let d_all = c + a * a * c_g;
                let e = (c * k_g * f.depth + c_g * a * (p + k * x)) / d_all;
                (e, c * c_g / d_all)
            }
            Travel::Free => (k_g * f.depth, c_g + THETA * k_g * h),
            Travel::Held(target) => {
                let y = target - x;
                (
                    k_g * (f.depth - THETA * a * y) - c_g * a * y / h,
                    c_g + THETA * k_g * h,
                )
            }
        }
    }

    /// ẋ (m/s) over the step of tip `i` under the normal impulse `p_n` (N·s) and the body
    /// point's normal velocity `v_b` (m/s) at the step's end.
    fn rate(&self, i: usize, f: &TipForce, row: &Row, p_n: f64, v_b: f64) -> f64 {
        let (k_g, c_g, h) = (row.stiffness, f.damping, row.h);
        let (k, c, p) = (self.law.stiffness, self.law.damping, self.law.preload);
        let (a, x) = (Self::factor(f, row), self.travel[i]);
        let (c_g, c) = (c_g + THETA * k_g * h, c + THETA * k * h);
        match self.status[i] {
            // Unloaded, it extends, but not past the ground: δ⁺ ≤ 0 (δ the signed depth).
            _ if p_n <= 0.0 => {
                let relax = -(p + k * x) / c;
                let depth = if f.depth > 0.0 {
                    f.depth
                } else {
                    f.raw_normal / k_g
                };
                if a > 0.0 {
                    relax.max(((depth / h - v_b) / a).min(0.0))
                } else {
                    relax
                }
            }
            Travel::Free if a > 0.0 => {
                let d_all = c + a * a * c_g;
                (a * (k_g * f.depth - c_g * v_b) - p - k * x) / d_all
            }
            Travel::Free => 0.0,
            Travel::Held(target) => (target - x) / h,
        }
    }

    /// After a pass of the solve: frees a held tip the axial force moves off its end, holds a
    /// free one that would pass an end. Whether any changed.
    pub fn update(&mut self, i: usize, f: &TipForce, row: &Row, p_n: f64, v_b: f64) -> bool {
        if p_n <= 0.0 {
            return false;
        }
        let (k, c, p, stroke) = (
            self.law.stiffness,
            self.law.damping,
            self.law.preload,
            self.law.stroke,
        );
        let x = self.travel[i];
        let next = match self.status[i] {
            Travel::Free => {
                let x1 = x + row.h * self.rate(i, f, row, p_n, v_b);
                (x1 < 0.0 || x1 > stroke).then(|| Travel::Held(x1.clamp(0.0, stroke)))
            }
            Travel::Held(target) => {
                let a = Self::factor(f, row);
                let axial = a * p_n / row.h;
                let spring = p + k * (x + THETA * (target - x)) + c * (target - x) / row.h;
                let off = (target <= 0.0 && axial > spring) || (target >= stroke && axial < spring);
                (a > 0.0 && off).then_some(Travel::Free)
            }
        };
        match next {
            Some(s) => {
                self.status[i] = s;
                true
            }
            None => false,
        }
    }

    /// Moves tip `i` over the step; returns its velocity relative to the body (world, m/s) and
    /// the suspension's loss (J): the work of the axial force on the travel less the springs'
    /// gain (the damper's, the stop's and backward Euler's ½ k h² ẋ²).
    pub fn finish(
        &mut self,
        i: usize,
        f: &TipForce,
        row: &Row,
        p_n: f64,
        v_b: f64,
    ) -> (Vector, f64) {
        let before = self.energy_of(self.travel[i]);
        let rate = self.rate(i, f, row, p_n, v_b);
        let x = self.travel[i];
        let x1 = (x + row.h * rate).clamp(0.0, self.law.stroke);
        let rate = (x1 - x) / row.h;
        self.travel[i] = x1;
        let work = Self::factor(f, row) * p_n.max(0.0) * rate;
        (-rate * row.axis, work - (self.energy_of(x1) - before))
    }

    fn energy_of(&self, x: f64) -> f64 {
        self.law.preload * x + 0.5 * self.law.stiffness * x * x
    }
}
