//! Retractable damped spikes (`hopper.spike_suspension`; the book's landing-gear chapter): each spike a massless
//! spring–damper along its own axis in series with its tip's ground contact.
//!
//! The tip sits x behind its full extension (0 ≤ x ≤ stroke) along the spike's outward axis u,
//! on a frictionless guide: massless, it carries in its spring the axial part of the whole
//! ground force, P + k x + c ẋ = −(F_n n + F_t t)·u = a F_n + b F_t (P the preload,
//! w = (a, b) = (−u·n, −u·t)), and it moves with the body point's velocity v_b plus −ẋ u, so
//! the ground's normal law and its friction both read v_b + w ẋ. Over a step of h the solve
//! takes the tip's ground laws as it takes a rigid tip's, F = E − G (v_b + w ẋ) along (n, t)
//! with E = (K δ, −k_t s) and G = diag(C', k_t h + c_t) in stick, and in slip Coulomb's
//! F_t = σ μ F_n tied to the tip's own normal force (G's tangential row σ μ its normal one; a
//! friction fixed at the state's normal force would push the tip along its spike after the
//! normal force has gone); C' = C + θ K h and c' = c + θ k h read the ground spring and the
//! spike's at the step's middle ([`THETA`]; the tip has no inertia to bound an explicit step,
//! and a soft spike spring against a stiff ground would otherwise pull the tip out of the
//! ground in a step). The balance then gives ẋ = (w·(E − G v_b) − P − k x) / D with
//! D = c' + w·G w, and F = e − d v_b with e = E − G w (w·E − P − k x) / D and
//! d = G − (G w)(Gᵀ w)ᵀ / D (symmetric in stick): the solve's normal and tangential rows,
//! coupled, in place of a rigid tip's. At full extension (a F_n + b F_t ≤ P) and at the stop
//! (≥ P + k stroke) the spike is rigid at that x (an active set, as the cut and the slip). The closed form was chosen over an outer loop on
//! x: the laws are linear in v_b, so the block is exact within the step, in the same 3 × 3
//! solve. The travel over the step follows the balance of the impulses the solve applies, so
//! the ledger books the axial force's work on it exactly, whatever the active set's last pass.

use super::contact::TipForce;
use crate::scene::SpikeSuspension;
use glam::{DMat2, DVec2};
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
    /// Held rigid at this x (m): full extension or the stop.
    Held(f64),
}

/// One spike's suspension: its law, its axis (body frame) and its travel x.
pub(crate) struct Suspension {
    law: SpikeSuspension,
    axis: Vector,
    /// m, the tip's x behind full extension.
    travel: f64,
    status: Travel,
}

/// A suspended tip's row in the solve: the ground's K, the spike's outward axis (world) and
/// the step.
pub(crate) struct Row {
    pub stiffness: f64,
    pub axis: Vector,
    pub h: f64,
}

/// A tip's laws along its ground's (normal, tangent), F = e − d v with v the velocity there
/// (N, N·s/m; d's column j the rates' j-th): a rigid tip's ground laws at its own velocity,
/// or a suspended tip's series rows at the body point's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Laws {
    pub e: DVec2,
    pub d: DMat2,
}

impl Laws {
    /// The laws of a tip whose spike's base moves at `ext` (world, its (n, t) components
    /// `u_n`, `u_t`) with the body point: e less d (u_n, u_t) (unchanged for no motion).
    pub fn moving(self, ext: Vector, (u_n, u_t): (f64, f64)) -> Laws {
        if ext == Vector::ZERO {
            return self;
        }
        Laws {
            e: self.e - self.d * DVec2::new(u_n, u_t),
            d: self.d,
        }
    }
}

/// The friction a tip's solve takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Friction {
    /// The stick spring's F_t = e − d v_t (N, N·s/m).
    Stick(f64, f64),
    /// Sliding, σ μ: F_t = σ μ F_n, Coulomb's tied to the normal force.
    Slide(f64),
    /// A given force (N): the explicit law's.
    Given(f64),
}

impl Suspension {
    /// A spike on `law` whose tip at full extension is `full` (body frame, from the centre),
    /// its tip `travel` m behind it (a stance start's static compression).
    pub fn new(law: SpikeSuspension, full: Vector, travel: f64) -> Suspension {
        Suspension {
            law,
            axis: full.normalize(),
            travel,
            status: Travel::Free,
        }
    }

    /// m, the tip's x.
    pub fn travel(&self) -> f64 {
        self.travel
    }

    /// The spike's body-frame outward axis.
    pub fn axis(&self) -> Vector {
        self.axis
    }

    /// J, the spring's energy above full extension: P x + ½ k x².
    pub fn energy(&self) -> f64 {
        self.energy_of(self.travel)
    }

    /// Before a step's solve: a tip at an end starts held there.
    pub fn begin(&mut self) {
        let (stroke, x) = (self.law.stroke, self.travel);
        self.status = if x <= 0.0 || x >= stroke {
            Travel::Held(x.clamp(0.0, stroke))
        } else {
            Travel::Free
        };
    }

    /// N, the spring's force at the step's start, P + k x.
    fn spring(&self) -> f64 {
        self.law.preload + self.law.stiffness * self.travel
    }

    /// N·s/m, the damper with the spring's midpoint, c' = c + θ k h.
    fn damper(&self, h: f64) -> f64 {
        self.law.damping + THETA * self.law.stiffness * h
    }

    /// The tip's rows in the solve under `friction` (see the module notes): F = E − G v_tip
    /// at the tip, with v_tip = v_b + w ẋ and the balance P + k x + c' ẋ = w·F, is
    /// F = e − d v_b ([`series`]); held, the tip moves with the body and its travel's rate.
    pub fn laws(&self, f: &TipForce, row: &Row, friction: Friction) -> Laws {
        let w = factors(f, row);
        let (e, g) = ground_rows(f, row, friction);
        match self.status {
            Travel::Free => series((e, g), w, self.spring(), self.damper(row.h)),
            Travel::Held(target) => Laws {
                e: e - (g * w) * ((target - self.travel) / row.h),
                d: g,
            },
        }
    }

    /// ẋ (m/s) over the step under the impulses `p` (N·s, normal and tangential) and the
    /// body point's normal velocity `v_b` (m/s) at the step's end.
    fn rate(&self, f: &TipForce, row: &Row, p: DVec2, v_b: f64) -> f64 {
        let (k_g, h) = (row.stiffness, row.h);
        let c = self.damper(h);
        match self.status {
            // Unloaded, it extends, but not past the ground: δ⁺ ≤ 0 (δ the signed depth).
            _ if p.x <= 0.0 => {
                let relax = -self.spring() / c;
                let depth = if f.depth > 0.0 {
                    f.depth
                } else {
                    f.raw_normal / k_g
                };
                let a = factors(f, row).x;
                if a > 0.0 {
                    relax.max(((depth / h - v_b) / a).min(0.0))
                } else {
                    relax
                }
            }
            // The balance P + k x + c' ẋ = a F_n + b F_t.
            Travel::Free => (factors(f, row).dot(p) / h - self.spring()) / c,
            Travel::Held(target) => (target - self.travel) / h,
        }
    }

    /// After a pass of the solve under the impulses `p` (N·s, normal and tangential): frees a
    /// held tip the axial force moves off its end, holds a free one that would pass an end.
    /// Whether it changed.
    pub fn update(&mut self, f: &TipForce, row: &Row, p: DVec2) -> bool {
        if p.x <= 0.0 {
            return false;
        }
        let stroke = self.law.stroke;
        let x = self.travel;
        let next = match self.status {
            Travel::Free => {
                let x1 = x + row.h * self.rate(f, row, p, 0.0);
                (x1 < 0.0 || x1 > stroke).then(|| Travel::Held(x1.clamp(0.0, stroke)))
            }
            Travel::Held(target) => {
                let axial = factors(f, row).dot(p) / row.h;
                let spring = self.spring() + self.damper(row.h) * (target - x) / row.h;
                let off = (target <= 0.0 && axial > spring) || (target >= stroke && axial < spring);
                off.then_some(Travel::Free)
            }
        };
        match next {
            Some(s) => {
                self.status = s;
                true
            }
            None => false,
        }
    }

    /// Moves the tip over the step under the impulses `p` (N·s, normal and tangential) and
    /// the body point's normal velocity `v_b` (m/s, the step's end); returns its velocity
    /// relative to the body (world, m/s) and the suspension's loss (J): the work of the axial
    /// force a F_n + b F_t on the travel less the springs' gain (the damper's and the stop's).
    pub fn finish(&mut self, f: &TipForce, row: &Row, p: DVec2, v_b: f64) -> (Vector, f64) {
        let x = self.travel;
        let before = self.energy_of(x);
        let rate = self.rate(f, row, p, v_b);
        let x1 = (x + row.h * rate).clamp(0.0, self.law.stroke);
        let rate = (x1 - x) / row.h;
        self.travel = x1;
        let work = factors(f, row).dot(p) * rate;
        (-rate * row.axis, work - (self.energy_of(x1) - before))
    }

    fn energy_of(&self, x: f64) -> f64 {
        self.law.preload * x + 0.5 * self.law.stiffness * x * x
    }
}

/// w = (a, b): the axial force per unit normal and tangential force, −u·n and −u·t.
pub(crate) fn factors(f: &TipForce, row: &Row) -> DVec2 {
    let (n, t) = (f.direction, Vector::new(f.direction.y, -f.direction.x));
    DVec2::new(-row.axis.dot(n), -row.axis.dot(t))
}

/// A massless tip's ground laws F = E − G v_tip along (n, t) under `friction`, the ground
/// spring read at the step's middle: E = (K δ, −k_t s) and G = diag(C', k_t h + c_t) in
/// stick, G's tangential row σ μ its normal one in slip (see the module notes).
pub(crate) fn ground_rows(f: &TipForce, row: &Row, friction: Friction) -> (DVec2, DMat2) {
    let c_g = f.damping + THETA * row.stiffness * row.h;
    let normal = row.stiffness * f.depth;
    match friction {
        Friction::Stick(e_t, g_t) => (
            DVec2::new(normal, e_t),
            DMat2::from_diagonal(DVec2::new(c_g, g_t)),
        ),
        Friction::Slide(sm) => (
            DVec2::new(normal, sm * normal),
            DMat2::from_cols(DVec2::new(c_g, sm * c_g), DVec2::ZERO),
        ),
        Friction::Given(f_t) => (
            DVec2::new(normal, f_t),
            DMat2::from_diagonal(DVec2::new(c_g, 0.0)),
        ),
    }
}

/// The series block of a massless tip on the ground laws (E, G) whose axial force w·F is
/// `spring` + `damper` ẋ: F = e − d v_b with e = E − G w (w·E − spring) / D,
/// d = G − (G w)(Gᵀ w)ᵀ / D and D = damper + w·G w; in slip D = damper + a a' C'
/// (a' = a + σ μ b), floored at the damper where the friction's pull outward beats the
/// normal's push in (a a' < 0: the tip only extends; the balance still gives its travel).
pub(crate) fn series((e, g): (DVec2, DMat2), w: DVec2, spring: f64, damper: f64) -> Laws {
    let gw = g * w;
    let d_all = (damper + w.dot(gw)).max(damper);
    let gtw = g.transpose() * w;
    Laws {
        e: e - gw * ((w.dot(e) - spring) / d_all),
        d: g - DMat2::from_cols(gw * gtw.x, gw * gtw.y) * (1.0 / d_all),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One spike pointing straight down (its outward axis −y) with the `law`, its body point
    /// held still with full extension `depth` m into flat ground (K `k_g` N/m, C `c_g`
    /// N·s/m), stepped `steps` times at `h` s through the suspension's own laws, update and
    /// finish: the travel x and the tip's normal force at the end.
    fn pressed(
        law: SpikeSuspension,
        k_g: f64,
        c_g: f64,
        depth: f64,
        h: f64,
        steps: usize,
    ) -> (f64, f64) {
        let down = Vector::new(0.0, -1.0);
        let mut suspension = Suspension::new(law, 0.2 * down, 0.0);
        let row = Row {
            stiffness: k_g,
            axis: down,
            h,
        };
        let mut force = 0.0;
        for _ in 0..steps {
            suspension.begin();
            // The tip rises x above its full extension's point.
            let f = TipForce {
                depth: depth - suspension.travel(),
                damping: c_g,
                direction: Vector::Y,
                ..TipForce::default()
            };
            let impulse = |s: &Suspension| s.laws(&f, &row, Friction::Given(0.0)).e * h;
            let mut p = impulse(&suspension);
            while suspension.update(&f, &row, p) {
                p = impulse(&suspension);
            }
            force = p.x / h;
            suspension.finish(&f, &row, p, 0.0);
        }
        (suspension.travel(), force)
    }

    #[test]
    fn a_pressed_spike_settles_at_its_two_springs_in_series() {
        // K δ = P + k x with δ + x = d: x = (K d − P) / (K + k), the force K (P + k d) / (K + k).
        let law = SpikeSuspension {
            stiffness: 2e3,
            damping: 50.0,
            stroke: 0.05,
            preload: 3.0,
        };
        let (k_g, c_g, depth) = (1e4, 100.0, 2e-3);
        // Relaxation time (c + C) / (K + k) ≈ 12.5 ms: 2000 steps of 1 ms settle it.
        let (x, force) = pressed(law, k_g, c_g, depth, 1e-3, 2000);
        let closed = (k_g * depth - law.preload) / (k_g + law.stiffness);
        let closed_force = k_g * (law.preload + law.stiffness * depth) / (k_g + law.stiffness);
        // Settled to rounding: measured 9e-16 and 5e-16 relative; 1e-14 is ten times that.
        assert!(
            (x - closed).abs() < 1e-14 * closed,
            "x = {x} m, not {closed} m"
        );
        let miss = (force - closed_force).abs();
        assert!(
            miss < 1e-14 * closed_force,
            "{force} N, not {closed_force} N"
        );
        // Below the preload (K d < P) the spike stays at full extension, rigid.
        let (x, force) = pressed(law, k_g, c_g, 2e-4, 1e-3, 200);
        assert_eq!(x, 0.0);
        assert!((force - k_g * 2e-4).abs() < 1e-14 * k_g * 2e-4, "{force} N");
        // Pressed past its stroke it rests on the stop, the ground taking K (d − stroke)
        // (measured exact).
        let (x, force) = pressed(law, k_g, c_g, 0.08, 1e-3, 2000);
        assert_eq!(x, law.stroke);
        let on_stop = k_g * (0.08 - law.stroke);
        assert!((force - on_stop).abs() < 1e-14 * on_stop, "{force} N");
    }
}
