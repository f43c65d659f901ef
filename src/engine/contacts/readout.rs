//! What the other stages read of the contacts after a step: the impulses (`TipImpulse`),
//! the forces, the gaps and parts, the springs' energy, the suspension's travel and whether
//! the tips hold.

use super::Contacts;
use crate::ContactPart;
use crate::engine::contact::{ContactSummary, RowForces, TipForce};
use crate::engine::suspension::Suspension;
use rapier2d_f64::math::Vector;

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
    /// Whether the anchor slides after the step (an implicit slip; the explicit law slides it
    /// before).
    pub reanchor: bool,
    /// m/s, a suspended or extending tip's velocity relative to the body (along its spike)
    /// over the step.
    pub relative: Vector,
    /// J, its suspension's loss over the step.
    pub suspension_loss: f64,
    /// Whether the tip is loaded in series over the step: on a suspension, or its length
    /// motor at its force limit (`spike_drive.rs`).
    pub suspended: bool,
    /// m/s, the tip's velocity along its spike from its length motor, u l̇ (world).
    pub driven: Vector,
}

impl Contacts {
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
