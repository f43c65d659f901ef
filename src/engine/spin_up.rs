//! Spin-up: the motor's torque on the flywheel with its reaction on the body, stepped until the
//! body is quasi-static, then the rest of the build-up advanced in closed form (ω̇_f = τ / I_f
//! with the body held by its stance springs, checked against friction).

use super::contacts::Contacts;
use super::hopper::{HopperBody, HopperState};
use super::ledger::Ledger;
use super::recorder::{Pace, Recorder};
use super::spike::Spikes;
use crate::scene::{Params, Scene};
use crate::{Event, EventKind};

/// The body counts as quasi-static below these speeds (m/s, rad/s) ...
const QUASI_STATIC_SPEED: f64 = 1e-7;
const QUASI_STATIC_RATE: f64 = 1e-6;
/// ... after at least this long of stepped transient (s).
const QUASI_STATIC_SETTLE: f64 = 0.5;
/// The closed-form build-up records at most this many rows (the quiet spacing, widened), so
/// that its memory does not grow with its duration.
const QUASI_STATIC_ROWS: f64 = 10_000.0;

/// What the closed-form build-up writes: the motor's work and the kinetic energy into the
/// ledger, its rows, and its event.
pub(crate) struct Books<'a> {
    pub ledger: &'a mut Ledger,
    pub recorder: &'a mut Recorder,
    pub events: &'a mut Vec<Event>,
}

/// A simulated build-up of the flywheel's speed.
pub(crate) struct SpinUp {
    /// N·m, the motor's torque.
    pub torque: f64,
    /// rad/s, ω_f to reach.
    flywheel_speed: f64,
    /// rpm, the same (for the events).
    flywheel_rpm: f64,
    /// kg·m², I_r.
    inertia: f64,
    /// s, no closed form before this.
    settle_until: f64,
}

impl SpinUp {
    /// The scene's spin-up, if it has one, and its start time (s, negative: it ends
    /// `maneuver.hold_s` before the brake). Its torque is below τ_min (Eq 6): a validated scene
    /// keeps `Params::spin_up_allowed`.
    pub fn from_scene(scene: &Scene, p: &Params) -> Option<(SpinUp, f64)> {
        let tau = scene.maneuver.spin_up?;
        let duration = p.flywheel_inertia * p.flywheel_speed / tau + scene.maneuver.hold_s;
        let start = -duration;
        let spin_up = SpinUp {
            torque: tau,
            flywheel_speed: p.flywheel_speed,
            flywheel_rpm: scene.maneuver.flywheel_rpm,
            inertia: p.inertia,
            settle_until: start + QUASI_STATIC_SETTLE,
        };
        Some((spin_up, start))
    }

    /// The event of its start at `time`.
    pub fn start_event(&self, time: f64) -> Event {
        Event {
            time_s: time,
            kind: EventKind::SpinUp {
                torque: self.torque,
                flywheel_rpm: self.flywheel_rpm,
            },
        }
    }

    /// Whether the rest can be advanced in closed form at `time`: settled, at rest on the
    /// springs (whose step-end velocity reads −½ g dt, gravity's half kick) and holding.
    pub fn quasi_static(&self, time: f64, s: &HopperState, contacts: &Contacts, g_dt: f64) -> bool {
        let speed = QUASI_STATIC_SPEED + g_dt;
        time >= self.settle_until
            && contacts.summary().in_contact
            && s.velocity.length() < speed
            && s.rate.abs() < QUASI_STATIC_RATE
            && contacts.holding()
    }

    /// Whether the flywheel has reached its speed.
    pub fn reached(&self, s: &HopperState) -> bool {
        s.flywheel_rate.abs() >= self.flywheel_speed
    }

    /// The quasi-static build-up from `time` in closed form: the body held in static
    /// equilibrium by its stance springs against the motor's reaction, the flywheel
    /// accelerating at τ / I_f, rows at the quiet spacing (widened to keep at most
    /// `QUASI_STATIC_ROWS`). Returns the time it ends.
    pub fn advance(
        &self,
        time: f64,
        s: &HopperState,
        hopper: &mut HopperBody,
        contacts: &Contacts,
        spikes: &Spikes,
        books: Books,
    ) -> f64 {
        let Books {
            ledger,
            recorder,
            events,
        } = books;
        let tau = self.torque;
        let i_f = hopper.flywheel_inertia();
        let duration = (self.flywheel_speed - s.flywheel_rate.abs()) * i_f / tau;
        let start = time;
        let spacing = recorder.quiet_spacing().max(duration / QUASI_STATIC_ROWS);
        let (forces, spikes) = (contacts.row_forces(), contacts.spike_rows(spikes));
        let mut t = recorder.next().max(start);
        while t < start + duration && !recorder.full() {
            let w = s.flywheel_rate.abs() + tau * (t - start) / i_f;
            let state = HopperState {
                flywheel_rate: -w,
                ..*s
            };
            let before = hopper.kinetic_energy(s);
            let now = hopper.kinetic_energy(&state);
            let row = Ledger {
                kinetic: now,
                motor_work: ledger.motor_work + (now - before),
                ..*ledger
            };
            recorder.record(t, state, row, forces, &spikes, Pace::Quiet);
            t += spacing;
        }
        let before = hopper.kinetic_energy(s);
        hopper.set_velocities(s.velocity, s.rate, -self.flywheel_speed);
        let after = hopper.kinetic_energy(&hopper.state());
        ledger.motor_work += after - before;
        ledger.kinetic = after;
        events.push(Event {
            time_s: start,
            kind: EventKind::QuasiStatic {
                friction_ratio: contacts.summary().friction_ratio,
                duration,
            },
        });
        start + duration
    }

    /// Lands the flywheel exactly on the commanded speed at `time`, keeping the spin momentum;
    /// the event of the hold that follows.
    pub fn finish(
        &self,
        time: f64,
        s: &HopperState,
        hopper: &mut HopperBody,
        ledger: &mut Ledger,
    ) -> Event {
        let extra = s.flywheel_rate.abs() - self.flywheel_speed;
        if extra != 0.0 {
            let before = hopper.kinetic_energy(s);
            let rel = -self.flywheel_speed;
            let rate = s.rate - hopper.flywheel_inertia() * (rel - s.flywheel_rate) / self.inertia;
            hopper.set_velocities(s.velocity, rate, rel);
            let after = hopper.kinetic_energy(&hopper.state());
            ledger.motor_work += after - before;
            ledger.kinetic = after;
        }
        Event {
            time_s: time,
            kind: EventKind::Hold {
                flywheel_rpm: self.flywheel_rpm,
                torque: self.torque,
                motor_work: ledger.motor_work,
                hold: -time,
            },
        }
    }
}
