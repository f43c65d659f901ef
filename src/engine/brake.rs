//! Brake controller: hold, brake (`Impulsive`: the relative speed zeroed at once keeping the
//! spin momentum; `Constant`: the joint's dry friction at τ̄ until the relative speed is zero),
//! then locked (a friction far beyond any torque).

use super::hopper::{HopperBody, HopperState};
use super::ledger::Ledger;
use crate::scene::Brake;
use crate::{BrakeEngagement, Event, EventKind, FlywheelStop};

/// Joint friction (N·m) that holds the flywheel locked to the platform.
const LOCK_TORQUE: f64 = 1e9;

/// The brake controller's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrakePhase {
    /// The motor accelerates the flywheel with this torque (N·m), reaction on the body.
    SpinUp(f64),
    /// The flywheel spins freely at speed; the brake engages at t = 0.
    Hold,
    /// A constant brake torque (N·m) opposes the relative speed until it is zero.
    Braking(f64),
    /// Flywheel and platform locked together.
    Locked,
    /// A maneuver program's motor torque (N·m, on the flywheel; reaction on the body), the
    /// joint free.
    Motor(f64),
    /// The joint free and no torque: the flywheel keeps its own spin (a program's coast).
    Free,
}

/// The brake's phase and when the flywheel stopped.
pub(crate) struct BrakeController {
    brake: Brake,
    /// rad/s, ω_f.
    flywheel_speed: f64,
    /// kg·m², I_r.
    inertia: f64,
    pub phase: BrakePhase,
    /// s, when the flywheel stopped relative to the body.
    pub stop: Option<f64>,
}

impl BrakeController {
    /// In `phase`, applied to `hopper`'s joint.
    pub fn new(
        brake: Brake,
        flywheel_speed: f64,
        inertia: f64,
        phase: BrakePhase,
        hopper: &mut HopperBody,
    ) -> BrakeController {
        let controller = BrakeController {
            brake,
            flywheel_speed,
            inertia,
            phase,
            stop: None,
        };
        controller.apply(hopper);
        controller
    }

    /// Whether the brake is due to engage at `time` (s).
    pub fn due(&self, time: f64) -> bool {
        self.phase == BrakePhase::Hold && time >= -1e-12
    }

    /// Whether no torque acts between flywheel and platform but the lock's.
    pub fn torque_free(&self) -> bool {
        matches!(self.phase, BrakePhase::Locked | BrakePhase::Free)
    }

    /// N·m on the flywheel: the spin-up's or a program's motor torque.
    pub fn motor_torque(&self) -> f64 {
        match self.phase {
            BrakePhase::SpinUp(tau) => -tau,
            BrakePhase::Motor(tau) => tau,
            _ => 0.0,
        }
    }

    /// N·m, the brake's torque on the platform at relative speed `relative` (rad/s): the
    /// reaction of the joint friction that opposes the flywheel's relative turn.
    pub fn platform_torque(&self, relative: f64) -> f64 {
        match self.phase {
            BrakePhase::Braking(t) => t * relative.signum(),
            BrakePhase::Motor(tau) => -tau,
            _ => 0.0,
        }
    }

    /// Moves to `phase` and sets the joint's friction for it.
    pub fn set(&mut self, phase: BrakePhase, hopper: &mut HopperBody) {
        self.phase = phase;
        self.apply(hopper);
    }

    fn apply(&self, hopper: &mut HopperBody) {
        let torque = match self.phase {
            BrakePhase::SpinUp(_) | BrakePhase::Hold | BrakePhase::Motor(_) | BrakePhase::Free => {
                0.0
            }
            BrakePhase::Braking(t) => t,
            BrakePhase::Locked => LOCK_TORQUE,
        };
        hopper.set_joint_friction(torque);
    }

    /// Engages the scene's brake at `time` with the hopper in `s`.
    pub fn engage(
        &mut self,
        time: f64,
        s: &HopperState,
        hopper: &mut HopperBody,
        ledger: &mut Ledger,
    ) -> Event {
        self.engage_with(self.brake, time, (s, hopper), ledger)
    }

    /// Engages `brake` at `time` with the hopper in `s` (the scene's, or a program's).
    pub fn engage_with(
        &mut self,
        brake: Brake,
        time: f64,
        (s, hopper): (&HopperState, &mut HopperBody),
        ledger: &mut Ledger,
    ) -> Event {
        let engagement = match brake {
            Brake::Impulsive => {
                // Zero the relative speed at once, keeping the spin momentum about the centre of
                // mass (an internal impulse: the compliant ground gives none in zero time).
                let before = hopper.kinetic_energy(s);
                let rate = s.rate + hopper.flywheel_inertia() * s.flywheel_rate / self.inertia;
                hopper.set_velocities(s.velocity, rate, 0.0);
                let after = hopper.kinetic_energy(&hopper.state());
                ledger.brake_loss += before - after;
                ledger.kinetic = after;
                self.phase = BrakePhase::Locked;
                self.stop = Some(time);
                BrakeEngagement::Impulsive {
                    body_rate: rate,
                    brake_loss: before - after,
                }
            }
            Brake::Constant { torque } => {
                self.phase = if s.flywheel_rate == 0.0 {
                    self.stop = Some(time);
                    BrakePhase::Locked
                } else {
                    BrakePhase::Braking(torque)
                };
                BrakeEngagement::Constant { torque }
            }
        };
        self.apply(hopper);
        Event {
            time_s: time,
            kind: EventKind::Brake(engagement),
        }
    }

    /// After a step of `h` s ending at `time` from `before` to `s`: locks the flywheel once a
    /// constant brake has stopped it.
    pub fn after_step(
        &mut self,
        (time, h): (f64, f64),
        (before, s): (&HopperState, &HopperState),
        hopper: &mut HopperBody,
        ledger: &Ledger,
    ) -> Option<Event> {
        let BrakePhase::Braking(torque) = self.phase else {
            return None;
        };
        let stopped = s.flywheel_rate.abs() <= 1e-9 * self.flywheel_speed.max(1.0);
        if !stopped {
            return None;
        }
        // The stop instant within the step, at the full torque's deceleration of the relative
        // speed (platform free: the upper bound of the rate).
        let i_f = hopper.flywheel_inertia();
        let decel = torque * (1.0 / i_f + 1.0 / hopper.platform_inertia());
        let frac = (before.flywheel_rate.abs() / (decel * h)).min(1.0);
        self.stop = Some(time - h + frac * h);
        self.set(BrakePhase::Locked, hopper);
        Some(Event {
            time_s: time - h + frac * h,
            kind: EventKind::FlywheelStopped(FlywheelStop::Locked {
                brake_loss: ledger.brake_loss,
            }),
        })
    }
}
