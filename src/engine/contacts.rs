//! Contacts: each tip's contact force from the engine's law at the current state, and the
//! per-step contact summary the other stages read.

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

/// The tips' contact state (stick anchors, impact damping) and their latest forces, stance
/// pair first.
pub(crate) struct Contacts {
    pub model: ContactModel,
    tips: Vec<TipContact>,
    forces: Vec<TipForce>,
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
            summary: ContactSummary {
                lowest: 0.0,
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
    }

    /// Each tip's force at the hopper's current state; updates the anchors.
    pub fn evaluate(&mut self, hopper: &HopperBody, ground: &Ground) -> ContactSummary {
        let s = hopper.state();
        let mut lowest = f64::INFINITY;
        for i in 0..self.tips.len() {
            let p = hopper.world_point(hopper.tips()[i]);
            let q = ground.query(p);
            lowest = lowest.min(q.distance);
            let v = s.velocity + s.rate * (p - s.position).perp();
            self.forces[i] = self.tips[i].force(&self.model, -q.distance, q.point, q.normal, v);
        }
        let pushed = || self.forces.iter().filter(|f| f.normal > 0.0);
        self.summary = ContactSummary {
            lowest,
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

    /// J, lost to sliding in the latest evaluation.
    pub fn slip_loss(&self) -> f64 {
        self.forces.iter().map(|f| f.slip_loss).sum::<f64>()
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

    /// Applies each tip's force at its point for the next step; returns the tips' lever arms
    /// (tip − centre of mass, m) into `levers`.
    pub fn apply(&self, hopper: &mut HopperBody, levers: &mut Vec<Vector>) {
        let centre = hopper.state().position;
        levers.clear();
        for (i, f) in self.forces.iter().enumerate() {
            let p = hopper.world_point(hopper.tips()[i]);
            levers.push(p - centre);
            if f.normal > 0.0 || f.tangential != 0.0 {
                hopper.add_force_at_point(f.force, p);
            }
        }
    }
}
