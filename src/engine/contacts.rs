//! Contacts: each tip's contact law at the current state, the per-step contact summary the
//! other stages read, and the step's contact impulses, solved linearly implicitly.
//!
//! Over a step of h the tips' impulses P = F h follow from the velocities at the step's end
//! v⁺ = v* + W P (v*: the free motion under gravity; W: the body's mobility at the tips, from
//! m and the platform's inertia, I_r − I_f while the flywheel turns freely, I_r once locked;
//! v* includes gravity and the brake's torque on the platform):
//! normal F_n = K δ − c v_n⁺ cut at zero (the spring at the step's start, the damper at its
//! end: semi-implicit Euler on the spring, backward Euler on the damper, so no bound on c h / m);
//! tangential F_t = −k_t (s + h v_t⁺) − c_t v_t⁺ (the stick anchor's spring and damper both
//! implicit), clamped to μ F_n: a slip, after which the anchor slides to where the spring
//! carries the friction force. Projected Gauss–Seidel over the tips' components on the exact
//! 3 × 3 mobility; each component's update is the closed form of its own implicit law.

use super::contact::{ContactModel, TipContact, TipForce};
use super::hopper::HopperBody;
use super::terrain::Ground;
use rapier2d_f64::math::Vector;

/// What one evaluation found, over all tips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactSummary {
    /// m, the smallest tip distance to the ground (negative inside).
    pub lowest: f64,
    /// N, the largest uncut normal force (> 0 in contact): its zero crossing is the liftoff.
    pub measure: f64,
    /// Whether the ground pushes on any tip (the stride ends when this falls to zero, as in
    /// the reduced model; a tip inside the ground whose force is cut at zero is leaving it).
    pub in_contact: bool,
    /// m, the smallest distance of a tip out of the ground (∞ if every tip is in).
    pub lowest_free: f64,
    /// Tips in the ground.
    pub inside: usize,
    /// The largest |F_t| / F_n of the tips the ground pushes (0 if none).
    pub friction_ratio: f64,
    /// Whether any tip slides.
    pub slipping: bool,
}

/// The summed forces a trajectory row shows.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct RowForces {
    /// N, summed normal force.
    pub normal: f64,
    /// N, summed tangential force.
    pub tangential: f64,
    /// Whether any tip slides.
    pub slipping: bool,
    /// Tips the ground pushes.
    pub touching: usize,
}

/// One tip's share of a step: the force applied over it (N, world axes) and its spring part.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct TipImpulse {
    /// N, the whole force, P / h.
    pub force: Vector,
    /// N, the normal spring's part, K δ n at the step's start.
    pub elastic: Vector,
    /// N, along the tangent.
    pub tangential: f64,
    /// N, along the normal.
    pub normal: f64,
    /// Whether the tangential impulse reached μ P_n.
    pub slipping: bool,
}

/// The hopper's motion at a step's start as the impulse solve reads it.
pub(crate) struct Motion {
    /// m, the centre of mass.
    pub centre: Vector,
    /// m/s and rad/s at the step's end without contact (gravity and the brake applied).
    pub velocity: Vector,
    pub rate: f64,
    /// kg and kg·m²: the mass and the inertia an external torque turns (the platform's alone
    /// while the flywheel turns freely, I_r once locked).
    pub mass: f64,
    pub inertia: f64,
}

/// Projected Gauss–Seidel sweeps at most, and the relative change that ends them.
const SOLVE_SWEEPS: usize = 60;
const SOLVE_TOLERANCE: f64 = 1e-12;

/// The tips' contact state (stick anchors, impact damping), their latest forces and the last
/// step's impulses, stance pair first.
pub(crate) struct Contacts {
    pub model: ContactModel,
    tips: Vec<TipContact>,
    forces: Vec<TipForce>,
    impulses: Vec<TipImpulse>,
    /// J, each tip's stick-spring energy at the last step's start.
    stick_before: Vec<f64>,
    summary: ContactSummary,
}

impl Contacts {
    /// No tip in contact yet; the stance pair's stick anchors at `anchors` (forward, rear).
    pub fn new(model: ContactModel, tips: usize, anchors: [Vector; 2]) -> Contacts {
        let mut state = vec![TipContact::default(); tips];
        for (tip, anchor) in state.iter_mut().zip(anchors) {
            tip.anchor = Some(anchor);
        }
        Contacts {
            model,
            tips: state,
            forces: vec![TipForce::default(); tips],
            impulses: vec![TipImpulse::default(); tips],
            stick_before: vec![0.0; tips],
            summary: ContactSummary {
                lowest: 0.0,
                lowest_free: f64::INFINITY,
                inside: 0,
                measure: 0.0,
                in_contact: false,
                friction_ratio: 0.0,
                slipping: false,
            },
        }
    }

    /// Forgets every tip's contact (anchors, impact damping).
    pub fn clear(&mut self) {
        for tip in &mut self.tips {
            *tip = TipContact::default();
        }
        self.impulses.fill(TipImpulse::default());
    }

    /// Each tip's law at the hopper's current state; ties new anchors, forgets those out of
    /// contact, and slides those of the tips that slipped over the last step.
    pub fn evaluate(&mut self, hopper: &HopperBody, ground: &Ground) -> ContactSummary {
        let s = hopper.state();
        let (mut lowest, mut lowest_free, mut inside) = (f64::INFINITY, f64::INFINITY, 0);
        for i in 0..self.tips.len() {
            let p = hopper.world_point(hopper.tips()[i]);
            let q = ground.query(p);
            lowest = lowest.min(q.distance);
            if q.distance > 0.0 {
                lowest_free = lowest_free.min(q.distance);
            } else {
                inside += 1;
            }
            let v = s.velocity + s.rate * (p - s.position).perp();
            let slid = self.impulses[i];
            if slid.slipping {
                self.tips[i].slide(&self.model, q.point, q.normal, slid.tangential);
            }
            self.forces[i] = self.tips[i].force(&self.model, -q.distance, q.point, q.normal, v);
            self.forces[i].slipping = slid.slipping && self.forces[i].depth > 0.0;
        }
        let pushed = || self.forces.iter().filter(|f| f.normal > 0.0);
        self.summary = ContactSummary {
            lowest,
            lowest_free,
            inside,
            measure: self
                .forces
                .iter()
                .map(|f| f.raw_normal)
                .fold(f64::NEG_INFINITY, f64::max),
            in_contact: pushed().next().is_some(),
            friction_ratio: pushed()
                .map(|f| f.tangential.abs() / f.normal)
                .fold(0.0, f64::max),
            slipping: self.forces.iter().any(|f| f.slipping),
        };
        self.summary
    }

    /// Solves the step's impulses over `h` s from `motion` (see the module notes) and applies
    /// them as forces at the tips; returns the tips' lever arms (tip − centre of mass, m) into
    /// `levers`.
    pub fn solve(
        &mut self,
        h: f64,
        motion: &Motion,
        hopper: &mut HopperBody,
        levers: &mut Vec<Vector>,
    ) {
        levers.clear();
        for (i, f) in self.forces.iter().enumerate() {
            levers.push(hopper.world_point(hopper.tips()[i]) - motion.centre);
            self.stick_before[i] = f.stick_energy;
        }
        let m = &self.model;
        let (k, k_t, c_t) = (m.stiffness, m.tangential_stiffness, m.tangential_damping);
        let (inv_m, inv_i) = (1.0 / motion.mass, 1.0 / motion.inertia);
        let mut impulse = vec![(0.0_f64, 0.0_f64); self.forces.len()];
        let (mut dv, mut dw) = (Vector::ZERO, 0.0);
        let tip_velocity =
            |r: Vector, dv: Vector, dw: f64| motion.velocity + dv + (motion.rate + dw) * r.perp();
        let d_t = k_t * h + c_t;
        for _ in 0..SOLVE_SWEEPS {
            let mut change: f64 = 0.0;
            let mut scale: f64 = 0.0;
            for (i, f) in self.forces.iter().enumerate() {
                if f.depth <= 0.0 {
                    continue;
                }
                let (n, r) = (f.direction, levers[i]);
                let t = Vector::new(n.y, -n.x);
                let (p_n, p_t) = impulse[i];
                // Normal: P = h (K δ − c v⁺), v⁺ = v + W (P − P_old), solved for P, cut at 0.
                let w_n = inv_m + inv_i * r.perp_dot(n).powi(2);
                let v_n = tip_velocity(r, dv, dw).dot(n) - w_n * p_n;
                let new_n =
                    (h * (k * f.depth - f.damping * v_n) / (1.0 + h * f.damping * w_n)).max(0.0);
                dv += (new_n - p_n) * inv_m * n;
                dw += (new_n - p_n) * inv_i * r.perp_dot(n);
                // Tangential: P = h (−k_t s − (k_t h + c_t) v⁺), within ±μ P_n.
                let w_t = inv_m + inv_i * r.perp_dot(t).powi(2);
                let v_t = tip_velocity(r, dv, dw).dot(t) - w_t * p_t;
                let limit = m.friction * new_n;
                let new_t = (h * (-k_t * f.stretch - d_t * v_t) / (1.0 + h * d_t * w_t))
                    .clamp(-limit, limit);
                dv += (new_t - p_t) * inv_m * t;
                dw += (new_t - p_t) * inv_i * r.perp_dot(t);
                change = change.max((new_n - p_n).abs()).max((new_t - p_t).abs());
                scale = scale.max(new_n.abs()).max(new_t.abs());
                impulse[i] = (new_n, new_t);
            }
            if change <= SOLVE_TOLERANCE * scale {
                break;
            }
        }
        for (i, f) in self.forces.iter().enumerate() {
            let (p_n, p_t) = impulse[i];
            let (n, t) = (f.direction, Vector::new(f.direction.y, -f.direction.x));
            let limit = m.friction * p_n;
            let applied = TipImpulse {
                force: (p_n * n + p_t * t) / h,
                elastic: k * f.depth * n,
                tangential: p_t / h,
                normal: p_n / h,
                slipping: f.depth > 0.0 && limit > 0.0 && p_t.abs() >= limit * (1.0 - 1e-12),
            };
            if applied.force != Vector::ZERO {
                hopper.add_force_at_point(applied.force, levers[i] + motion.centre);
            }
            self.impulses[i] = applied;
        }
    }

    /// The last step's impulses (as forces).
    pub fn impulses(&self) -> &[TipImpulse] {
        &self.impulses
    }

    /// J, each tip's change of stick-spring energy over the last step (from before its solve
    /// to the latest evaluation).
    pub fn stick_change(&self) -> impl Iterator<Item = f64> + '_ {
        self.forces
            .iter()
            .zip(&self.stick_before)
            .map(|(f, before)| f.stick_energy - before)
    }

    /// The latest evaluation's summary.
    pub fn summary(&self) -> ContactSummary {
        self.summary
    }

    /// The latest evaluation's forces.
    pub fn forces(&self) -> &[TipForce] {
        &self.forces
    }

    /// The forces a trajectory row shows.
    pub fn row_forces(&self) -> RowForces {
        RowForces {
            normal: self.forces.iter().map(|f| f.normal).sum(),
            tangential: self.forces.iter().map(|f| f.tangential).sum(),
            slipping: self.summary.slipping,
            touching: self.forces.iter().filter(|f| f.normal > 0.0).count(),
        }
    }

    /// J, the contact springs' energy.
    pub fn spring_energy(&self) -> f64 {
        self.forces.iter().map(|f| f.spring_energy).sum()
    }

    /// Whether every tip holds (none slides, each below 0.99 μ F_n): the body can stay at
    /// rest under the spin-up motor's reaction.
    pub fn holding(&self) -> bool {
        self.forces.iter().all(|f| !f.slipping)
            && self
                .forces
                .iter()
                .all(|f| f.tangential.abs() <= 0.99 * self.model.friction * f.normal)
    }
}
