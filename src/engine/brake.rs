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
        self.engage_with(self.brake, time, s, hopper, ledger)
    }

    /// Engages `brake` at `time` with the hopper in `s` (the scene's, or a program's).
    pub fn engage_with(
        &mut self,
        brake: Brake,
        time: f64,
        s: &HopperState,
        hopper: &mut HopperBody,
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
        time: f64,
        h: f64,
        before: &HopperState,
        s: &HopperState,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::paper_rover;
    use crate::engine::world::World;
    use crate::scene::Scene;
    use rapier2d_f64::math::Vector;

    /// The paper's rover (Table 1) spawned alone in an empty world, far from any ground, its
    /// flywheel at `omega` rad/s relative to a platform at rest.
    fn free_rover(omega: f64) -> (Scene, World, HopperBody) {
        let scene = paper_rover(&[]);
        let mut world = World::new(scene.hopper.spike_length, Vector::ZERO);
        let mut hopper = HopperBody::spawn(&scene, Vector::new(0.0, 10.0), 0.0, &mut world.sets());
        hopper.set_velocities(Vector::ZERO, 0.0, omega);
        (scene, world, hopper)
    }

    /// What a constant brake did: the stop time it reported, the step it reported it at, the
    /// events, and the states at each step's end.
    struct BrakeRun {
        stop: Option<f64>,
        events: Vec<Event>,
        states: Vec<HopperState>,
    }

    /// Engages `torque` at t = 0 and takes `steps` rapier steps of `h` s as `Engine::step`
    /// does in contact (four solver passes), calling the controller after each; once locked,
    /// a couple of `load` N·m turns the platform (as the ground's forces would).
    fn constant_brake(
        omega: f64,
        torque: f64,
        h: f64,
        steps: usize,
        load: f64,
    ) -> (HopperBody, BrakeRun) {
        let (scene, mut world, mut hopper) = free_rover(omega);
        let brake = Brake::Constant { torque };
        let mut controller = BrakeController::new(
            brake,
            omega,
            scene.hopper.inertia,
            BrakePhase::Hold,
            &mut hopper,
        );
        let mut ledger = Ledger::default();
        assert!(controller.due(0.0));
        let s = hopper.state();
        let mut events = vec![controller.engage(0.0, &s, &mut hopper, &mut ledger)];
        assert_eq!(controller.phase, BrakePhase::Braking(torque));
        let mut states = Vec::new();
        let mut time = 0.0;
        for _ in 0..steps {
            let before = hopper.state();
            hopper.reset_forces();
            if controller.phase == BrakePhase::Locked {
                let (centre, arm) = (before.position, Vector::new(0.5, 0.0));
                let force = Vector::new(0.0, load);
                hopper.add_force_at_point(force, centre + arm);
                hopper.add_force_at_point(-force, centre - arm);
            }
            world.step(h, 4, &mut hopper);
            time += h;
            let s = hopper.state();
            if let Some(e) = controller.after_step(time, h, &before, &s, &mut hopper, &ledger) {
                events.push(e);
            }
            states.push(s);
        }
        let run = BrakeRun {
            stop: controller.stop,
            events,
            states,
        };
        (hopper, run)
    }

    #[test]
    fn a_constant_brake_stops_the_flywheel_at_the_closed_form_time() {
        // A torque τ between a free flywheel (I_f) and a free platform (I_p) decelerates their
        // relative speed at τ (1/I_f + 1/I_p): it stops after t = ω₀ / (τ (1/I_f + 1/I_p)).
        for (rpm, torque, h) in [
            (5000.0, 6.0, 1e-4),
            (1500.0, 6.0, 1e-4),
            (3000.0, 0.5, 3e-4),
        ] {
            let omega: f64 = rpm * std::f64::consts::TAU / 60.0;
            let (hopper, run) = constant_brake(omega, torque, h, 0, 0.0);
            let (i_f, i_p) = (hopper.flywheel_inertia(), hopper.platform_inertia());
            let closed = omega / (torque * (1.0 / i_f + 1.0 / i_p));
            assert!(run.stop.is_none());
            let steps = (closed / h).ceil() as usize + 20;
            let (_, run) = constant_brake(omega, torque, h, steps, 0.0);
            let stop = run.stop.expect("the flywheel stops");
            // Measured: within 7e-15 s of the closed form (the joint's friction takes exactly
            // τ h per step, and the stop is placed within its step); 1e-13 s is over ten times
            // that. A stop a step early or late, or at I_f's deceleration alone, fails.
            assert!(
                (stop - closed).abs() < 1e-13,
                "{rpm} rpm, {torque} N·m: stopped at {stop} s, closed form {closed} s"
            );
            let kinds: Vec<_> = run.events.iter().map(|e| &e.kind).collect();
            assert!(
                matches!(
                    kinds[..],
                    [
                        EventKind::Brake(BrakeEngagement::Constant { torque: t }),
                        EventKind::FlywheelStopped(FlywheelStop::Locked { .. })
                    ] if *t == torque
                ),
                "{kinds:?}"
            );
            assert_eq!(run.events[1].time_s, stop);
        }
    }

    #[test]
    fn a_constant_brake_decelerates_linearly_keeps_the_spin_and_then_holds_the_lock() {
        let (omega, torque, h) = (5000.0 * std::f64::consts::TAU / 60.0, 6.0, 1e-4);
        // Locked, a 1 N·m couple on the platform: held, it turns the whole body (I_r); a
        // free joint would let the platform alone (I_p) turn at 83 rad/s² relative to it.
        let load = 1.0;
        let (hopper, run) = constant_brake(omega, torque, h, 2000, load);
        let (i_f, i_p) = (hopper.flywheel_inertia(), hopper.platform_inertia());
        let i_r = i_f + i_p;
        let decel = torque * (1.0 / i_f + 1.0 / i_p);
        let stop = run.stop.expect("the flywheel stops");
        // The spin momentum about the centre of mass is I_f ω₀, then grows by the couple's.
        let mut spin = i_f * omega;
        let mut locked = 0;
        for (n, s) in run.states.iter().enumerate() {
            let t = (n + 1) as f64 * h;
            if t - h > stop {
                spin += load * h;
            }
            let momentum = i_p * s.rate + i_f * (s.rate + s.flywheel_rate);
            // Measured: within 1e-13 of it, relative; 1e-12 is ten times that.
            assert!((momentum - spin).abs() < 1e-12 * spin, "{t} s: {momentum}");
            if t < stop {
                // ω_rel = ω₀ − t τ (1/I_f + 1/I_p) while braking: measured within 5.2e-14 of
                // ω₀; 1e-12 is twenty times that.
                let closed = omega - decel * t;
                assert!(
                    (s.flywheel_rate - closed).abs() < 1e-12 * omega,
                    "{t} s: ω_rel = {} against {closed}",
                    s.flywheel_rate
                );
            } else {
                // Locked: no relative turn, the whole body at the spin over I_r. Measured: a
                // constant slip of 1.6e-10 ω₀ under the couple, the rate within 1.6e-10
                // relative; bounds six times those. A free joint slips 0.02 ω₀ here.
                locked += 1;
                let rel = s.flywheel_rate;
                assert!(rel.abs() < 1e-9 * omega, "{t} s: ω_rel = {rel}");
                let rate = spin / i_r;
                assert!((s.rate - rate).abs() < 1e-9 * rate, "{t} s: ω = {}", s.rate);
            }
        }
        assert!(locked > 1000, "{locked} locked steps");
    }

    #[test]
    fn an_impulsive_brake_keeps_the_spin_momentum_and_takes_the_relative_energy() {
        let omega = 5000.0 * std::f64::consts::TAU / 60.0;
        let (scene, _world, mut hopper) = free_rover(omega);
        let i_r = scene.hopper.inertia;
        let i_f = hopper.flywheel_inertia();
        let mut controller =
            BrakeController::new(Brake::Impulsive, omega, i_r, BrakePhase::Hold, &mut hopper);
        let mut ledger = Ledger::default();
        let s = hopper.state();
        let event = controller.engage(0.0, &s, &mut hopper, &mut ledger);
        // ω = I_f ω₀ / I_r, and the loss ½ I_f ω₀² − ½ (I_f ω₀)² / I_r.
        let rate = i_f * omega / i_r;
        let loss = 0.5 * i_f * omega * omega * (1.0 - i_f / i_r);
        let after = hopper.state();
        // Measured: both exact here; 1e-14 relative allows rounding in another order.
        assert!((after.rate - rate).abs() < 1e-14 * rate);
        assert_eq!(after.flywheel_rate, 0.0);
        assert!((ledger.brake_loss - loss).abs() < 1e-14 * loss);
        assert_eq!(
            (controller.phase, controller.stop),
            (BrakePhase::Locked, Some(0.0))
        );
        let EventKind::Brake(BrakeEngagement::Impulsive {
            body_rate,
            brake_loss,
        }) = event.kind
        else {
            panic!("{event:?}");
        };
        assert_eq!((body_rate, brake_loss), (after.rate, ledger.brake_loss));
    }
}
