//! Tracker: liftoff, skips, launch, landing, touchdowns, bounces and rest, as a state machine
//! fed by each step's contact summary.
//!
//! A *liftoff* is the ground's last push falling to zero (the uncut law's zero crossing, as the
//! reduced model's F_n = 0), counted once every tip is out of the ground: a push the damper's
//! cut-off zeroes for a step while a tip is still in is no flight. A *touchdown* is a tip
//! reaching the ground after a liftoff. The *launch* is the liftoff of the first flight in
//! which, once the brake has stopped, every tip rises half a spike length above the ground, or
//! that lasts over 2 s (a body the brake still spins sweeps its tips clear and strikes again);
//! touchdowns between the first liftoff and the launch are *skips*; after it the first is the
//! *landing*, the liftoffs after it *bounces*. *Rest*: speed < 1e-4 m/s + g dt and rate
//! < 1e-3 rad/s in contact for 1 s, with no brake torque that could still tip the body: a
//! body standing still on its springs reads a step-end speed of g dt / 8 (the gravity half
//! kicks around rapier's substeps, measured), above 1e-4 m/s at g ≳ 8 m/s² for dt = 1e-4 s.

use super::contact::ContactSummary;
use super::hopper::HopperState;
use crate::{ContactPart, ContactsByPart, Event, EventKind};
use rapier2d_f64::math::Vector;

/// A flight carries the hop (is the launch) once the brake has stopped and every tip rises this
/// many spike lengths above the ground ...
const LAUNCH_CLEARANCE: f64 = 0.5;
/// ... or once it has lasted this long (s).
const LAUNCH_DURATION: f64 = 2.0;
/// Rest: speed (m/s, plus g dt: 8× a static body's step-end speed) and rate (rad/s) below
/// these, in contact, for `REST_DURATION` s.
pub(super) const REST_SPEED: f64 = 1e-4;
pub(super) const REST_RATE: f64 = 1e-3;
pub(super) const REST_DURATION: f64 = 1.0;

/// A liftoff: when, and the state then.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LiftoffRecord {
    pub time: f64,
    pub state: HopperState,
}

/// A touchdown after the launch.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TouchdownRecord {
    pub time: f64,
    /// m, centre of mass from the origin.
    pub position: Vector,
    /// m/s.
    pub speed: f64,
    /// J, mechanical energy at the impact and at the next liftoff or rest.
    pub energy: f64,
    pub energy_after: Option<f64>,
    /// The part deepest in the ground at the impact's first step.
    pub part: ContactPart,
}

/// Where the hopper is between the ground and a flight.
#[derive(Debug, Clone, Copy)]
enum Stage {
    /// On the ground (or never lifted off since the brake).
    Stance,
    /// The push has fallen to zero but a tip is still in the ground: a liftoff (with the
    /// mechanical energy then, J) not yet a flight.
    Leaving(LiftoffRecord, f64),
    /// Every tip out of the ground since this liftoff.
    Flight(LiftoffRecord),
}

/// One step as the tracker sees it.
pub(crate) struct StepView {
    /// s, the step's start and end.
    pub start: f64,
    pub time: f64,
    pub h: f64,
    /// The state at the step's end.
    pub state: HopperState,
    /// The contacts at the step's start and end.
    pub before: ContactSummary,
    pub now: ContactSummary,
    /// Whether the brake still acts with a torque that can tip the body (≥ τ_min, Eq 6): a
    /// body held still under a smaller one never launches.
    pub braking: bool,
    /// s, when the flywheel stopped.
    pub brake_stop: Option<f64>,
    /// J, kinetic + potential + spring energy at the step's end.
    pub energy: f64,
    /// m/s², the terrain's contact force the step applied over the mass, in a landing's
    /// adaptive step (None: in the stride or in flight).
    pub landing_deceleration: Option<f64>,
}

/// The hop's events so far.
pub(crate) struct Tracker {
    origin: Vector,
    /// m/s, g dt (`simulation.dt`), the rest test's speed margin.
    gravity_step: f64,
    clearance: f64,
    airborne: bool,
    stage: Stage,
    pub first_liftoff: Option<f64>,
    pub launch: Option<LiftoffRecord>,
    pub skips: usize,
    pub touchdowns: Vec<TouchdownRecord>,
    pub bounces: usize,
    rest_since: Option<f64>,
    /// s, and the centre of mass from the origin (m).
    pub rest: Option<(f64, Vector)>,
    pub max_friction_ratio: f64,
    pub stance_slipped: bool,
    /// Each part's touchdowns since the launch.
    pub contacts_by_part: ContactsByPart,
    /// m/s², the largest contact force over the mass since the launch (what an accelerometer
    /// on the body reads, gravity aside).
    pub peak_deceleration: f64,
}

impl Tracker {
    /// On the ground; positions from `origin`; tips clear by half of `spike_length` (m) for a
    /// launch; `gravity_step` is g dt (m/s, with `simulation.dt`).
    pub fn new(origin: Vector, spike_length: f64, gravity_step: f64) -> Tracker {
        Tracker {
            origin,
            gravity_step,
            clearance: LAUNCH_CLEARANCE * spike_length,
            airborne: false,
            stage: Stage::Stance,
            first_liftoff: None,
            launch: None,
            skips: 0,
            touchdowns: Vec::new(),
            bounces: 0,
            rest_since: None,
            rest: None,
            max_friction_ratio: 0.0,
            stance_slipped: false,
            contacts_by_part: ContactsByPart::default(),
            peak_deceleration: 0.0,
        }
    }

    /// A start in flight at `time` in `state`: that flight is the launch.
    pub fn start_in_flight(&mut self, time: f64, state: &HopperState) {
        let record = LiftoffRecord {
            time,
            state: *state,
        };
        self.airborne = true;
        self.stage = Stage::Flight(record);
        self.launch = Some(record);
    }

    /// Whether no tip touched at the last step: for a state put by hand.
    pub fn set_airborne(&mut self, airborne: bool) {
        self.airborne = airborne;
    }

    /// Reads one step (after the brake controller's transitions) and pushes its events.
    pub fn update(&mut self, v: &StepView, events: &mut Vec<Event>) {
        if let Some(a) = v.landing_deceleration {
            self.peak_deceleration = self.peak_deceleration.max(a);
        }
        let s = &v.state;
        let braked = v.time > 0.0;
        if braked {
            self.max_friction_ratio = self.max_friction_ratio.max(v.now.friction_ratio);
            if v.now.slipping && self.first_liftoff.is_none() {
                self.stance_slipped = true;
            }
        }
        let airborne = !v.now.in_contact;
        let prev_airborne = self.airborne;
        if self.launch.is_some() {
            self.contacts_by_part += v.now.entries;
        }
        // Liftoff at the contact force's zero crossing (but not before a brake stop in the same
        // step: the force drops when the brake torque ends), touchdown at the lowest tip's.
        let cross = |before: f64, now: f64| {
            let span = now - before;
            let frac = if span != 0.0 {
                (-before / span).clamp(0.0, 1.0)
            } else {
                1.0
            };
            v.start + frac * v.h
        };
        let liftoff_time = cross(v.before.measure, v.now.measure)
            .max(v.brake_stop.unwrap_or(f64::NEG_INFINITY).min(v.time));
        let touchdown_time = cross(v.before.lowest, v.now.lowest);
        // The state at the crossing, back along the (ballistic) step.
        let at = |t: f64| s.position - s.velocity * (v.time - t);
        let push = |events: &mut Vec<Event>, time_s, kind| events.push(Event { time_s, kind });
        if airborne && !prev_airborne && braked {
            let record = LiftoffRecord {
                time: liftoff_time,
                state: *s,
            };
            self.stage = Stage::Leaving(record, v.energy);
        }
        // The push can fall to zero while a tip is still in the ground (the damper's cut-off):
        // the liftoff counts once every tip is out, so such a dropout is neither a liftoff nor,
        // when the push returns, a skip.
        if airborne
            && v.now.lowest > 0.0
            && let Stage::Leaving(record, energy) = self.stage
        {
            if self.first_liftoff.is_none() {
                self.first_liftoff = Some(record.time);
            }
            if let Some(last) = self.touchdowns.last_mut()
                && last.energy_after.is_none()
            {
                last.energy_after = Some(energy);
                self.bounces += 1;
            }
            self.stage = Stage::Flight(record);
            push(events, record.time, EventKind::Liftoff(None));
        }
        if !airborne && prev_airborne && braked {
            let dropout = matches!(self.stage, Stage::Leaving(..));
            self.stage = Stage::Stance;
            if !dropout {
                let speed = s.velocity.length();
                if self.launch.is_some() {
                    let first = self.touchdowns.is_empty();
                    self.touchdowns.push(TouchdownRecord {
                        time: touchdown_time,
                        position: at(touchdown_time) - self.origin,
                        speed,
                        energy: v.energy,
                        energy_after: None,
                        part: v.now.lowest_part,
                    });
                    let kind = if first {
                        EventKind::Landing { speed }
                    } else {
                        EventKind::Touchdown { speed }
                    };
                    push(events, touchdown_time, kind);
                } else {
                    self.skips += 1;
                    push(events, touchdown_time, EventKind::Skip);
                }
            }
        }
        // A body still spun by the brake can sweep its tips clear for an instant and strike
        // again: its flight is the launch only once the brake has stopped.
        if airborne
            && self.launch.is_none()
            && !v.braking
            && let Stage::Flight(start) = self.stage
            && (v.now.lowest > self.clearance || v.time - start.time > LAUNCH_DURATION)
        {
            self.launch = Some(start);
            let u = start.state.velocity;
            let kind = EventKind::Launch {
                hop_speed: u.length(),
                hop_angle_deg: u.y.atan2(u.x).to_degrees(),
                skips: self.skips,
            };
            push(events, start.time, kind);
        }
        self.airborne = airborne;
        let still = !airborne
            && braked
            && s.velocity.length() < REST_SPEED + self.gravity_step
            && s.rate.abs() < REST_RATE
            && !v.braking;
        if still {
            let since = *self.rest_since.get_or_insert(v.time);
            if self.rest.is_none() && v.time - since >= REST_DURATION {
                self.rest = Some((since, s.position - self.origin));
                if let Some(last) = self.touchdowns.last_mut()
                    && last.energy_after.is_none()
                {
                    last.energy_after = Some(v.energy);
                }
                push(events, since, EventKind::Rest);
            }
        } else {
            self.rest_since = None;
        }
    }
}
