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
/// s, the longest stretch of one contact that counts as an impact (the recorder samples it
/// densely up to the liftoff or the rest): an impact lasts tens of ms, and a contact that has
/// not ended nor come to rest after this long is a body rocking or sliding, whose rows at the
/// impact spacing could fill the recorder in an hour.
pub(super) const IMPACT_SPAN: f64 = 10.0;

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

    /// Whether the run at `time` is inside an impact: in contact after the launch since a
    /// touchdown at most [`IMPACT_SPAN`] ago, before the rest.
    pub fn impact(&self, time: f64) -> bool {
        self.launch.is_some()
            && !matches!(self.stage, Stage::Flight(_))
            && self.rest.is_none()
            && self
                .touchdowns
                .last()
                .is_some_and(|t| time - t.time <= IMPACT_SPAN)
    }
}

#[cfg(test)]
mod tests {
    //! The tracker fed a hop written here step by step: a stance whose push falls linearly to
    //! zero, a ballistic arc of one tip `LENGTH` below the centre of mass, and a body held
    //! still on the ground; its events against the arc's closed forms.
    use super::*;
    use crate::ContactPart;

    const G: f64 = 0.0057;
    const LENGTH: f64 = 0.2;
    const H: f64 = 1e-3;

    fn summary(lowest: f64, measure: f64) -> ContactSummary {
        ContactSummary {
            lowest,
            measure,
            in_contact: measure > 0.0,
            lowest_free: if lowest > 0.0 { lowest } else { f64::INFINITY },
            inside: usize::from(lowest <= 0.0),
            entered: false,
            friction_ratio: 0.0,
            slipping: false,
            lowest_part: ContactPart::Tip,
            entries: ContactsByPart::default(),
        }
    }

    fn still(position: Vector) -> HopperState {
        HopperState {
            position,
            angle: 0.0,
            velocity: Vector::ZERO,
            rate: 0.0,
            flywheel_rate: 0.0,
        }
    }

    /// Feeds one step from `t` to `t + H` ending in `state` with the contacts `before`, `now`.
    fn feed(
        tracker: &mut Tracker,
        t: f64,
        state: HopperState,
        before: ContactSummary,
        now: ContactSummary,
        events: &mut Vec<Event>,
    ) {
        let view = StepView {
            start: t,
            time: t + H,
            h: H,
            state,
            before,
            now,
            braking: false,
            brake_stop: Some(0.0),
            energy: 0.0,
            landing_deceleration: None,
        };
        tracker.update(&view, events);
    }

    fn times(events: &[Event], wanted: fn(&EventKind) -> bool) -> Vec<f64> {
        events
            .iter()
            .filter(|e| wanted(&e.kind))
            .map(|e| e.time_s)
            .collect()
    }

    #[test]
    fn a_ballistic_hop_lifts_off_at_the_push_zero_lands_where_its_arc_meets_the_ground_and_rests() {
        let start = Vector::new(0.0, LENGTH);
        let u = Vector::new(0.03, 0.04);
        // The push K δ falls linearly to zero at t_c, mid-step.
        let t_c = 0.0105;
        let push = |t: f64| 2.0 * (t_c - t) / t_c;
        let arc = |t: f64| {
            let tau = t - t_c;
            HopperState {
                position: start + u * tau - Vector::new(0.0, 0.5 * G * tau * tau),
                velocity: u - Vector::new(0.0, G * tau),
                ..still(start)
            }
        };
        let mut tracker = Tracker::new(Vector::ZERO, LENGTH, G * H);
        let mut events = Vec::new();
        let mut before = summary(-1e-4, push(0.0));
        let mut t = 0.0;
        let mut landed = None;
        while t < 60.0 {
            let end = t + H;
            let (state, now) = if end < t_c {
                (still(start), summary(-1e-4, push(end)))
            } else if let Some(at) = landed {
                (still(arc(at).position), summary(-1e-4, 1.0))
            } else {
                let s = arc(end);
                (s, summary(s.position.y - LENGTH, push(end)))
            };
            let measure = if end < t_c + H || landed.is_some() {
                // The stance, and the step the push crosses zero in: the law's linear fall.
                now.measure
            } else if now.lowest > 0.0 {
                // In flight the uncut law reads the tip's gap: negative, no push.
                -now.lowest.max(1e-9)
            } else {
                // The arc has reached the ground: the landing's first push.
                landed = Some(end);
                1.0
            };
            let now = ContactSummary {
                measure,
                in_contact: measure > 0.0,
                ..now
            };
            feed(&mut tracker, t, state, before, now, &mut events);
            before = now;
            t = end;
            if tracker.rest.is_some() {
                break;
            }
        }
        // Liftoff at the push's zero: linear within its step, so exact to rounding.
        let liftoffs = times(&events, |k| matches!(k, EventKind::Liftoff(_)));
        assert_eq!(liftoffs.len(), 1, "{events:?}");
        assert!((liftoffs[0] - t_c).abs() < 1e-15, "{} s", liftoffs[0]);
        // The launch reads the state at the end of the liftoff's step: within g h of u.
        let launch = events.iter().find_map(|e| match e.kind {
            EventKind::Launch { hop_speed, .. } => Some(hop_speed),
            _ => None,
        });
        let hop_speed = launch.expect("a launch");
        assert!((hop_speed - u.length()).abs() <= G * H, "{hop_speed} m/s");
        // The landing: the tip meets the ground at T with u_y T − ½ g T² = 0, T = 2 u_y / g.
        let flight = 2.0 * u.y / G;
        let landing = times(&events, |k| matches!(k, EventKind::Landing { .. }));
        assert_eq!(landing.len(), 1, "{events:?}");
        // The gap is quadratic in a step and read linearly between its ends: off by at most
        // g h² / 8 over the tip's speed then, u_y.
        let bound = G * H * H / 8.0 / u.y;
        let miss = (landing[0] - (t_c + flight)).abs();
        assert!(
            miss <= bound,
            "landing {} s, {miss:e} s off (bound {bound:e})",
            landing[0]
        );
        let record = tracker.touchdowns[0];
        assert!(
            (record.position.x - u.x * flight).abs() < 1e-6,
            "{} m",
            record.position.x
        );
        assert_eq!((tracker.bounces, tracker.skips), (0, 0));
        // Rest: still from the first step after the landing, announced REST_DURATION later.
        let rest = times(&events, |k| matches!(k, EventKind::Rest));
        let first_still = landed.expect("landed") + H;
        assert_eq!(rest.len(), 1);
        assert!(
            (rest[0] - first_still).abs() < 1e-9,
            "rest at {} s",
            rest[0]
        );
        let (since, _) = tracker.rest.expect("at rest");
        assert!(t - since >= REST_DURATION && t - since < REST_DURATION + 2.0 * H);
    }

    #[test]
    fn a_push_that_drops_out_with_a_tip_still_in_the_ground_is_neither_a_liftoff_nor_a_skip() {
        let mut tracker = Tracker::new(Vector::ZERO, LENGTH, G * H);
        let mut events = Vec::new();
        let body = still(Vector::new(0.0, LENGTH));
        // The damper's cut zeroes the push for two steps while the tip stays 0.1 mm deep.
        let pushes = [1.0, 0.5, -0.2, -0.1, 0.4, 1.0];
        let mut before = summary(-1e-4, pushes[0]);
        for (i, &p) in pushes.iter().enumerate().skip(1) {
            let now = summary(-1e-4, p);
            feed(&mut tracker, i as f64 * H, body, before, now, &mut events);
            before = now;
        }
        assert!(events.is_empty(), "{events:?}");
        assert_eq!((tracker.first_liftoff, tracker.skips), (None, 0));
    }

    #[test]
    fn a_touchdown_before_the_tips_clear_half_a_spike_is_a_skip_and_one_after_the_launch_a_bounce()
    {
        let mut tracker = Tracker::new(Vector::ZERO, LENGTH, G * H);
        let mut events = Vec::new();
        let body = still(Vector::new(0.0, LENGTH));
        // Gaps (m) step by step: a hop to 0.05 m (below the 0.1 m clearance: a skip), then one
        // to 0.15 m (the launch), its landing, and a rebound to 0.02 m (a bounce).
        let gaps = [
            -1e-4, 0.01, 0.05, 0.01, -1e-4, -1e-4, 0.05, 0.15, 0.05, -1e-4, 0.02, -1e-4,
        ];
        let reading = |gap: f64| summary(gap, if gap > 0.0 { -gap } else { 1.0 });
        let mut before = reading(gaps[0]);
        for (i, &gap) in gaps.iter().enumerate().skip(1) {
            let now = reading(gap);
            feed(&mut tracker, i as f64 * H, body, before, now, &mut events);
            before = now;
        }
        let kinds: Vec<&str> = events
            .iter()
            .map(|e| match e.kind {
                EventKind::Liftoff(_) => "liftoff",
                EventKind::Skip => "skip",
                EventKind::Launch { .. } => "launch",
                EventKind::Landing { .. } => "landing",
                EventKind::Touchdown { .. } => "touchdown",
                _ => "other",
            })
            .collect();
        assert_eq!(
            kinds,
            [
                "liftoff",
                "skip",
                "liftoff",
                "launch",
                "landing",
                "liftoff",
                "touchdown"
            ]
        );
        assert_eq!((tracker.skips, tracker.bounces), (1, 1));
        assert_eq!(tracker.touchdowns.len(), 2);
    }
}
