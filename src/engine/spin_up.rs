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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::paper_rover;
    use crate::engine::world::World;
    use rapier2d_f64::math::Vector;

    /// The paper's rover with a 1 mN·m spin-up (below τ_min, 1.6 mN·m), alone in an empty world, its platform turning
    /// at `rate` rad/s and its flywheel at `flywheel_rate` rad/s relative to it.
    fn spinning(rate: f64, flywheel_rate: f64) -> (Scene, SpinUp, HopperBody, World) {
        let scene = paper_rover(&["maneuver.spin_up=Some(1e-3)"]);
        let p = scene.params();
        let (spin_up, _) = SpinUp::from_scene(&scene, &p).expect("a spin-up");
        let mut world = World::new(p.spike_length, Vector::ZERO);
        let mut hopper = HopperBody::spawn(&scene, Vector::new(0.0, 10.0), 0.0, &mut world.sets());
        hopper.set_velocities(Vector::ZERO, rate, flywheel_rate);
        (scene, spin_up, hopper, world)
    }

    /// rad/s·kg·m²: the links' angular momentum, the platform's (I_r − I_f) ω and the
    /// flywheel's I_f (ω + ω_rel).
    fn spin_momentum(scene: &Scene, s: &HopperState) -> f64 {
        let (i_r, i_f) = (scene.hopper.inertia, scene.hopper.flywheel_inertia);
        (i_r - i_f) * s.rate + i_f * (s.rate + s.flywheel_rate)
    }

    #[test]
    fn landing_the_flywheel_on_its_speed_keeps_the_spin_momentum_and_books_the_motors_work() {
        let p = paper_rover(&["maneuver.spin_up=Some(1e-3)"]).params();
        // A step past the speed by 1 %, the platform turning a little in reaction.
        let (scene, spin_up, mut hopper, _world) = spinning(0.02, -1.01 * p.flywheel_speed);
        let before = hopper.state();
        let mut ledger = Ledger {
            kinetic: hopper.kinetic_energy(&before),
            ..Ledger::default()
        };
        let total = ledger.total();
        spin_up.finish(-1.0, &before, &mut hopper, &mut ledger);
        let after = hopper.state();
        assert_eq!(after.flywheel_rate, -p.flywheel_speed);
        let (l0, l1) = (
            spin_momentum(&scene, &before),
            spin_momentum(&scene, &after),
        );
        // Exact but for rounding (measured 2e-16 relative), bounded at 1e-14.
        assert!((l1 - l0).abs() < 1e-14 * l0.abs(), "{l0} → {l1} N·m·s");
        // The ledger's sum stays: the kinetic energy's change is the motor's work.
        assert!(
            (ledger.total() - total).abs() < 1e-14 * total,
            "{total} → {} J",
            ledger.total()
        );
        assert!(
            ledger.motor_work < 0.0,
            "slowing the flywheel takes energy out"
        );
    }

    #[test]
    fn the_closed_form_build_up_lasts_the_speed_gap_over_the_angular_acceleration() {
        let (scene, spin_up, mut hopper, _world) = spinning(0.0, -100.0);
        let p = scene.params();
        let s = hopper.state();
        let spikes = Spikes::new(
            &crate::engine::spike_angles(&scene),
            p.spike_length,
            None,
            &[],
        );
        let contacts = Contacts::new(
            crate::engine::ContactModel::from_scene(&scene),
            &spikes,
            None,
            &[],
        );
        let mut ledger = Ledger {
            kinetic: hopper.kinetic_energy(&s),
            ..Ledger::default()
        };
        let mut recorder = Recorder::new(None, -30.0, Vector::ZERO, 0.0, spikes.len());
        let mut events = Vec::new();
        let books = Books {
            ledger: &mut ledger,
            recorder: &mut recorder,
            events: &mut events,
        };
        let end = spin_up.advance(-30.0, &s, &mut hopper, &contacts, &spikes, books);
        // τ = I_f ω̇_f with the body held: Δt = I_f Δω / τ.
        let duration = p.flywheel_inertia * (p.flywheel_speed - 100.0) / 1e-3;
        assert!((end + 30.0 - duration).abs() < 1e-12 * duration, "{end} s");
        assert_eq!(hopper.state().flywheel_rate, -p.flywheel_speed);
        // Each row's motor work is the flywheel's kinetic energy gain at its speed then,
        // ½ I_f (ω² − ω₀²) with ω = ω₀ + τ t / I_f (measured 3e-14 relative over 4025 rows;
        // bound 1e-12).
        let trajectory = recorder.into_trajectory();
        let column = |name: &str| {
            trajectory
                .columns
                .iter()
                .position(|c| c == name)
                .expect("a trajectory column")
        };
        let (t, work) = (column("t_s"), column("motor_work_J"));
        assert!(
            trajectory.rows.len() > 100,
            "{} rows",
            trajectory.rows.len()
        );
        for row in &trajectory.rows {
            let w = 100.0 + 1e-3 * (row[t] + 30.0) / p.flywheel_inertia;
            let gain = 0.5 * p.flywheel_inertia * (w * w - 100.0 * 100.0);
            assert!(
                (row[work] - gain).abs() <= 1e-12 * gain.max(1e-9),
                "at {} s: {} J, closed form {gain} J",
                row[t],
                row[work]
            );
        }
        assert!(matches!(
            events[..],
            [Event {
                kind: EventKind::QuasiStatic { .. },
                ..
            }]
        ));
    }
}
