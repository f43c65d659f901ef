//! Ledger: the energy books of a run and the stability check that reads them.

use super::contacts::TipImpulse;
use super::hopper::HopperState;
use crate::SimError;
use rapier2d_f64::math::Vector;

/// Relative energy growth beyond the ledger taken as instability.
const ENERGY_TOLERANCE: f64 = 0.02;

/// The energy ledger (J). Kinetic, potential (m g y, zero at the start) and spring energy are
/// state; the rest accumulate over the run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ledger {
    /// ½ m v² + ½ (I_r − I_f) ω² + ½ I_f (ω + ω_rel)².
    pub kinetic: f64,
    /// m g (y − y₀).
    pub potential: f64,
    /// Normal and tangential contact springs.
    pub spring: f64,
    /// Dissipated by the contact dampers (including the unilateral cut-off).
    pub damping_loss: f64,
    /// Dissipated by sliding tips.
    pub friction_loss: f64,
    /// Dissipated by the brake.
    pub brake_loss: f64,
    /// Done by the spin-up motor.
    pub motor_work: f64,
    /// Done by the spikes' length motors (`Extend`, `spike_drive.rs`): each tip's axial load
    /// −F·u times its spike's rate l̇.
    pub spike_work: f64,
    /// Done on the hopper by the contacts of the world's other bodies (`neighbours.rs`).
    pub external_work: f64,
}

impl Ledger {
    /// The ledger's sum, constant up to the integrator's error.
    pub fn total(&self) -> f64 {
        self.kinetic
            + self.potential
            + self.spring
            + self.damping_loss
            + self.friction_loss
            + self.brake_loss
            - self.motor_work
            - self.spike_work
            - self.external_work
    }
}

/// One rapier step as the ledger books it: the states around it, its length, the motor's
/// torque and each tip's lever arm (tip − centre of mass at the step's start, m).
pub(crate) struct StepWork<'a> {
    pub before: HopperState,
    pub after: HopperState,
    pub h: f64,
    pub motor: f64,
    pub levers: &'a [Vector],
    /// Whether the contact was taken implicitly (its dampers cannot overshoot).
    pub implicit: bool,
}

/// The ledger's guard: its own baseline (the sum at the start, or at the last
/// [`super::Engine::set_state`]), the energy scale that growth is measured against, and the
/// energy the dampers gave back.
pub(crate) struct EnergyCheck {
    baseline: f64,
    scale: f64,
    damping_generated: f64,
}

impl EnergyCheck {
    /// A check whose baseline is `ledger`'s sum now; `scale` (J) is the run's energy.
    pub fn new(ledger: &Ledger, scale: f64) -> EnergyCheck {
        EnergyCheck {
            baseline: ledger.total(),
            scale,
            damping_generated: 0.0,
        }
    }

    /// Restarts the baseline at `ledger`'s sum (a new state), widening the scale to it.
    pub fn restart(&mut self, ledger: &Ledger) {
        self.scale = self.scale.max(ledger.total().abs());
        self.baseline = ledger.total();
    }

    /// Books the step's contact losses, brake and motor work from the impulses the step
    /// applied: each force's work with the mean generalized velocity, which is what
    /// semi-implicit Euler gives the kinetic energy exactly. The normal damper (and the cut at
    /// zero force) takes the work of the force beyond K δ; the tangential impulse's work less
    /// the change of the stick spring's energy (`stick_change`, J per tip) goes to friction
    /// when the tip slid, to the stick damper when it held. What is left unbooked is the
    /// normal spring's own step error (semi-implicit Euler's, O(h) and bounded).
    pub fn book(
        &mut self,
        ledger: &mut Ledger,
        step: &StepWork,
        impulses: &[TipImpulse],
        stick_change: impl Iterator<Item = f64>,
        flywheel_inertia: f64,
    ) {
        let (s, s1, h) = (&step.before, &step.after, step.h);
        let v_mean = 0.5 * (s.velocity + s1.velocity);
        let w_mean = 0.5 * (s.rate + s1.rate);
        for ((f, r), stick) in impulses.iter().zip(step.levers).zip(stick_change) {
            // A tip the cut holds at zero force still books its spring's release (K δ).
            if f.force == Vector::ZERO
                && f.elastic == Vector::ZERO
                && stick == 0.0
                && f.suspension_loss == 0.0
            {
                continue;
            }
            let v_tip = v_mean + w_mean * r.perp() + f.relative;
            let n = f.elastic.normalize_or_zero();
            // A suspended tip's springs moved with the step's end velocity (suspension.rs):
            // their energy took the elastic force's work at it, the dampers and that step's
            // own loss the rest of the normal force's work at the mean.
            let normal_loss = if f.suspended {
                let v_end = s1.velocity + s1.rate * r.perp() + f.relative;
                -h * (f.normal * n).dot(v_tip) + h * f.elastic.dot(v_end)
            } else {
                -h * (f.normal * n - f.elastic).dot(v_tip)
            };
            let tangential_loss = -h * (f.force - f.normal * n).dot(v_tip) - stick;
            // A tip's motion along its spike from its length motor: the motor's work −F·u l̇ h.
            if f.driven != Vector::ZERO {
                ledger.spike_work -= h * f.force.dot(f.driven);
            }
            ledger.damping_loss += normal_loss + f.suspension_loss;
            if f.slipping {
                ledger.friction_loss += tangential_loss;
            } else {
                ledger.damping_loss += tangential_loss;
            }
            // A passive explicit damper only takes energy: a step that gives it back is past
            // its stability bound (an implicit one's small negative steps are its step error).
            if !step.implicit {
                self.damping_generated += (-normal_loss).max(0.0);
            }
        }
        let rel_mean = 0.5 * (s.flywheel_rate + s1.flywheel_rate);
        let flywheel_torque =
            flywheel_inertia * ((s1.rate + s1.flywheel_rate) - (s.rate + s.flywheel_rate)) / h;
        let brake_torque = flywheel_torque - step.motor;
        ledger.brake_loss -= h * brake_torque * rel_mean;
        ledger.motor_work += h * step.motor * rel_mean;
    }

    /// An error if the state is not finite, the dampers gave energy back or the sum grew.
    pub fn check(&self, time: f64, s: &HopperState, ledger: &Ledger) -> Result<(), SimError> {
        let finite = s.position.is_finite()
            && s.velocity.is_finite()
            && s.rate.is_finite()
            && s.flywheel_rate.is_finite();
        if !finite {
            return Err(SimError::Unstable {
                time_s: time,
                reason: "the state is not finite (NaN or infinity)".into(),
            });
        }
        let scale = self
            .scale
            .max(ledger.motor_work.abs())
            .max(ledger.spike_work.abs())
            .max(ledger.external_work.abs());
        if self.damping_generated > ENERGY_TOLERANCE * scale {
            return Err(SimError::Unstable {
                time_s: time,
                reason: format!(
                    "the contact dampers returned {:.3e} J: the explicit contact step is \
                     unstable for this K and C; reduce simulation.dt",
                    self.damping_generated
                ),
            });
        }
        let growth = ledger.total() - self.baseline;
        if growth > ENERGY_TOLERANCE * scale {
            return Err(SimError::Unstable {
                time_s: time,
                reason: format!(
                    "energy grew {growth:.3e} J beyond the ledger ({:.1} % of {scale:.3e} J); \
                     reduce simulation.dt",
                    100.0 * growth / scale
                ),
            });
        }
        Ok(())
    }
}
