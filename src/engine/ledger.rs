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

/// One rapier step as the ledger books it, its one record of the step: the states around it,
/// its length, the motor's torque (N·m), each tip's lever arm (tip − centre of mass at the
/// step's start, m), impulse and change of stick-spring energy (J), the flywheel's inertia,
/// and the energies of the state at its end with the other bodies' work so far.
pub(crate) struct StepWork<'a> {
    pub before: HopperState,
    pub after: HopperState,
    pub h: f64,
    pub motor: f64,
    pub levers: &'a [Vector],
    pub impulses: &'a [TipImpulse],
    pub stick_change: &'a [f64],
    /// kg·m².
    pub flywheel_inertia: f64,
    /// Whether the contact was taken implicitly (its dampers cannot overshoot).
    pub implicit: bool,
    pub state: StateEnergies,
    /// J, the work of the world's other bodies on the hopper so far.
    pub external_work: f64,
}

/// J, the energies of a state: the ledger's terms that are not losses or work.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct StateEnergies {
    pub kinetic: f64,
    pub potential: f64,
    /// The contact springs' and the suspension's.
    pub spring: f64,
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
    /// normal spring's own step error (semi-implicit Euler's, O(h) and bounded). Then the
    /// state's energies and the other bodies' work.
    pub fn book(&mut self, ledger: &mut Ledger, step: &StepWork) {
        let (s, s1, h) = (&step.before, &step.after, step.h);
        let (impulses, flywheel_inertia) = (step.impulses, step.flywheel_inertia);
        let stick_change = step.stick_change.iter().copied();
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
        ledger.external_work = step.external_work;
        ledger.kinetic = step.state.kinetic;
        ledger.potential = step.state.potential;
        ledger.spring = step.state.spring;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::{ContactModel, TipContact};
    use crate::scene::ContactLaw;

    /// A ledger whose terms are distinct dyadic numbers, so that sums of them are exact.
    fn ledger() -> Ledger {
        Ledger {
            kinetic: 3.5,
            potential: -1.25,
            spring: 0.5,
            damping_loss: 2.0,
            friction_loss: 0.75,
            brake_loss: 4.0,
            motor_work: 1.5,
            spike_work: 0.125,
            external_work: 0.0625,
        }
    }

    #[test]
    fn the_total_is_the_energies_and_losses_less_the_works() {
        let base = ledger();
        // Written out: kinetic + potential + spring + losses − works.
        let by_hand = 3.5 - 1.25 + 0.5 + 2.0 + 0.75 + 4.0 - 1.5 - 0.125 - 0.0625;
        assert_eq!(base.total(), by_hand);
        type Term = fn(&mut Ledger) -> &mut f64;
        let terms: [(&str, Term, f64); 9] = [
            ("kinetic", |l| &mut l.kinetic, 1.0),
            ("potential", |l| &mut l.potential, 1.0),
            ("spring", |l| &mut l.spring, 1.0),
            ("damping_loss", |l| &mut l.damping_loss, 1.0),
            ("friction_loss", |l| &mut l.friction_loss, 1.0),
            ("brake_loss", |l| &mut l.brake_loss, 1.0),
            ("motor_work", |l| &mut l.motor_work, -1.0),
            ("spike_work", |l| &mut l.spike_work, -1.0),
            ("external_work", |l| &mut l.external_work, -1.0),
        ];
        // Each term moved alone moves the sum by exactly it (dyadic values: no rounding).
        for (name, term, sign) in terms {
            for d in [0.375, -2.0] {
                let mut moved = base;
                *term(&mut moved) += d;
                assert_eq!(moved.total() - base.total(), sign * d, "{name} by {d}");
            }
        }
    }

    fn state(velocity: Vector) -> HopperState {
        HopperState {
            position: Vector::ZERO,
            angle: 0.0,
            velocity,
            rate: 0.0,
            flywheel_rate: 0.0,
        }
    }

    #[test]
    fn the_check_reports_growth_beyond_its_tolerance_and_not_below_it() {
        let (base, scale) = (ledger(), 10.0);
        let check = EnergyCheck::new(&base, scale);
        let s = state(Vector::ZERO);
        let grown = |growth: f64| Ledger {
            kinetic: base.kinetic + growth,
            ..base
        };
        // 2 % of the scale: just below passes, just above fails, and any loss passes.
        for growth in [-5.0, 0.0, 0.99 * ENERGY_TOLERANCE * scale] {
            assert!(check.check(1.0, &s, &grown(growth)).is_ok(), "{growth} J");
        }
        for growth in [1.01 * ENERGY_TOLERANCE * scale, 3.0] {
            let e = check.check(1.0, &s, &grown(growth));
            assert!(
                matches!(e, Err(SimError::Unstable { time_s: 1.0, .. })),
                "{growth} J: {e:?}"
            );
        }
        // A motor's work widens the scale: the same growth within 2 % of it passes.
        let growth = 0.5 * ENERGY_TOLERANCE * 100.0;
        let worked = Ledger {
            kinetic: base.kinetic + 100.0 + growth,
            motor_work: base.motor_work + 100.0,
            ..base
        };
        assert!(check.check(1.0, &s, &worked).is_ok());
        // A restart moves the baseline: the grown ledger is the new zero.
        let mut restarted = EnergyCheck::new(&base, scale);
        restarted.restart(&grown(3.0));
        assert!(restarted.check(1.0, &s, &grown(3.0)).is_ok());
        // A state that is not finite is reported whatever the books say.
        let nan = state(Vector::new(f64::NAN, 0.0));
        assert!(check.check(1.0, &nan, &base).is_err());
    }

    #[test]
    fn a_constant_brake_books_the_kinetic_energy_it_takes() {
        // Flywheel I_f at ω₀ relative to a platform at rest, total inertia I_r: a torque τ
        // takes the relative speed to zero linearly and keeps the spin momentum, so the loss
        // is ½ I_f ω₀² − ½ (I_f ω₀)² / I_r.
        let (i_f, i_r, omega, torque) = (9.5e-4, 0.013, 523.6, 6.0);
        let i_p = i_r - i_f;
        let decel = torque * (1.0 / i_f + 1.0 / i_p);
        let stop = omega / decel;
        let at = |t: f64| {
            let rel = (omega - decel * t.min(stop)).max(0.0);
            // I_p ω + I_f (ω + ω_rel) = I_f ω₀.
            let rate = i_f * (omega - rel) / i_r;
            HopperState {
                rate,
                flywheel_rate: rel,
                ..state(Vector::ZERO)
            }
        };
        let mut ledger = Ledger::default();
        let mut check = EnergyCheck::new(&ledger, 1.0);
        let h = 1e-4;
        let steps = (stop / h).ceil() as usize;
        for i in 0..steps {
            let (t0, t1) = (i as f64 * h, ((i + 1) as f64 * h).min(stop));
            let work = StepWork {
                before: at(t0),
                after: at(t1),
                h: t1 - t0,
                motor: 0.0,
                levers: &[],
                impulses: &[],
                stick_change: &[],
                flywheel_inertia: i_f,
                implicit: false,
                state: StateEnergies::default(),
                external_work: 0.0,
            };
            check.book(&mut ledger, &work);
        }
        let closed = 0.5 * i_f * omega * omega * (1.0 - i_f / i_r);
        // The rates are linear in time within each step: the mean-rate work is exact, to
        // rounding over 769 steps (measured 1.2e-16 relative; 1e-14 allows a hundred times).
        assert!(
            (ledger.brake_loss - closed).abs() < 1e-14 * closed,
            "booked {} J, closed form {closed} J",
            ledger.brake_loss
        );
        assert_eq!(ledger.motor_work, 0.0);
    }

    #[test]
    fn a_damped_rebound_books_the_kinetic_energy_it_loses_to_the_damper() {
        // A point mass on one explicit Kelvin–Voigt spring (lever 0): the damper's booked
        // work is the kinetic energy lost, ½ m (v₀² − v₁²), once the spring is released.
        let (m, k, c, v0, h) = (2.3, 1e4, 30.0, 0.1, 1e-5);
        let model = ContactModel {
            law: ContactLaw::KelvinVoigt,
            stiffness: k,
            damping: Some(c),
            restitution: None,
            tangential_stiffness: k,
            tangential_damping: 0.0,
            explicit_tangential_damping: 0.0,
            friction: 0.0,
        };
        let mut tip = TipContact::default();
        let (mut y, mut v) = (0.0_f64, -v0);
        let mut ledger = Ledger::default();
        let mut check = EnergyCheck::new(&ledger, 0.5 * m * v0 * v0);
        let mut largest_gap = 0.0_f64;
        loop {
            let f = tip.force(&model, -y, Vector::ZERO, Vector::Y, Vector::new(0.0, v));
            let before = state(Vector::new(0.0, v));
            v += f.normal / m * h;
            y += v * h;
            let impulse = TipImpulse {
                force: f.force,
                elastic: k * f.depth * Vector::Y,
                normal: f.normal,
                ..TipImpulse::default()
            };
            let work = StepWork {
                before,
                after: state(Vector::new(0.0, v)),
                h,
                motor: 0.0,
                levers: &[Vector::ZERO],
                impulses: &[impulse],
                stick_change: &[0.0],
                flywheel_inertia: 0.0,
                implicit: false,
                state: StateEnergies::default(),
                external_work: 0.0,
            };
            check.book(&mut ledger, &work);
            let spring = 0.5 * k * y.min(0.0).powi(2);
            let sum = 0.5 * m * v * v + spring + ledger.damping_loss;
            largest_gap = largest_gap.max((sum - 0.5 * m * v0 * v0).abs());
            if y > 0.0 {
                break;
            }
        }
        let lost = 0.5 * m * (v0 * v0 - v * v);
        // The spring's own step error is all that is unbooked: measured 2.6e-4 of the entry
        // energy (ω h = 6.6e-4) through the impact and 3.7e-8 of it at the exit, the spring
        // released; 5e-4 and 4e-7 hold twice and ten times those.
        let entry = 0.5 * m * v0 * v0;
        assert!(
            largest_gap < 5e-4 * entry,
            "ledger gap {largest_gap} J of {entry} J"
        );
        assert!(
            (ledger.damping_loss - lost).abs() < 4e-7 * entry,
            "booked {} J, lost {lost} J",
            ledger.damping_loss
        );
        assert!(lost > 0.1 * entry, "the damper took a real share: {lost} J");
    }
}
