//! The contacts' setters for the spike drive and the read-outs the other stages take.

use super::{Contacts, TipImpulse};
use crate::ContactPart;
use crate::engine::contact::{ContactSummary, RowForces, TipForce};
use crate::engine::hopper::HopperBody;
use crate::engine::spike_drive::MotorStep;
use crate::engine::suspension::Suspension;
use rapier2d_f64::math::Vector;

impl Contacts {
    /// The spikes at full extension at `tips` (body frame, `spike_drive.rs`): a rigid tip
    /// there, a suspended one's spring base, the shafts to them.
    pub fn set_tips(&mut self, tips: &[Vector]) {
        match &mut self.suspension {
            Some(s) => {
                s.set_rest(tips);
                for (i, local) in self.local[..tips.len()].iter_mut().enumerate() {
                    *local = s.point(i);
                }
            }
            None => self.local[..tips.len()].copy_from_slice(tips),
        }
        if let Some(body) = &mut self.body {
            body.set_tips(tips);
        }
    }

    /// The spikes' length motors over the next step.
    pub fn set_drive(&mut self, motors: &[MotorStep]) {
        self.motors.copy_from_slice(motors);
    }

    /// m/s and N, each spike's l̇ over the last step and its axial load (`spike_drive.rs`).
    pub fn drive(&self) -> (&[f64], &[f64]) {
        (&self.rates, &self.loads)
    }

    /// Tip `i`'s spike's outward unit axis (world).
    pub(super) fn spike_axis(&self, hopper: &HopperBody, i: usize) -> Vector {
        hopper.world_point(self.local[i].normalize()) - hopper.world_point(Vector::ZERO)
    }

    /// m/s, tip `i`'s velocity along its spike (world) from its length motor over the last
    /// step.
    pub(super) fn extending(&self, hopper: &HopperBody, i: usize) -> Vector {
        match self.rates.get(i) {
            Some(&rate) if rate != 0.0 => rate * self.spike_axis(hopper, i),
            _ => Vector::ZERO,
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

    /// Each point's distance to the ground (m; a body part's is at least the prediction when
    /// beyond it) and its world position (a body part's deepest point), in the order of
    /// [`Contacts::forces`].
    pub fn gaps(&self) -> &[(f64, Vector)] {
        &self.gaps
    }

    /// Each point's part, in the order of [`Contacts::forces`].
    pub fn parts(&self) -> &[ContactPart] {
        &self.parts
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

    /// J, the contact springs' energy and the spikes' suspension springs'.
    pub fn spring_energy(&self) -> f64 {
        let suspension = self.suspension.as_ref().map_or(0.0, Suspension::energy);
        self.forces.iter().map(|f| f.spring_energy).sum::<f64>() + suspension
    }

    /// m, each suspended tip's travel x from full extension (empty with rigid spikes).
    pub fn spike_travel(&self) -> &[f64] {
        self.suspension.as_ref().map_or(&[], Suspension::travel)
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
