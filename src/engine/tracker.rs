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
//! *landing*, the liftoffs after it *bounces*. *Rest* ([`StillWatch`]): in contact, with no
//! brake torque that could still tip the body, for 1 s in which, over every 0.1 s window, the
//! centre of mass stays within a box of 1e-4 m/s × the window and the attitude within 1e-3 rad/s
//! × the window. The step-end velocity is not read: a body standing on stiff springs shows a
//! step-end velocity that is the integrator's, not its motion (g dt / 8 from gravity's half
//! kicks on rigid spikes; 4e-4 m/s on suspended spikes at g = 1 m/s², with the centre still to
//! 2e-7 m), while a creep or a rocking above the thresholds spans the box in a window.

use super::contact::ContactSummary;
use super::hopper::HopperState;
use crate::{ContactPart, ContactsByPart, Event, EventKind};
use rapier2d_f64::math::Vector;

/// A flight carries the hop (is the launch) once the brake has stopped and every tip rises this
/// many spike lengths above the ground ...
const LAUNCH_CLEARANCE: f64 = 0.5;
/// ... or once it has lasted this long (s).
const LAUNCH_DURATION: f64 = 2.0;
/// Rest: the centre's speed (m/s) and the attitude's rate (rad/s) below these, as the span of
/// the step-end positions over each [`REST_WINDOW`] shows them, in contact, for
/// `REST_DURATION` s.
pub(super) const REST_SPEED: f64 = 1e-4;
pub(super) const REST_RATE: f64 = 1e-3;
pub(super) const REST_DURATION: f64 = 1.0;
/// s, the window over which the motion is read: longer than a stiff spring's period (a few ms
/// on the ground's K, 0.1–0.7 s on a suspension's k: its oscillation about the sag, if any,
/// spans the box), a tenth of the rest's duration.
const REST_WINDOW: f64 = 0.1;
/// s, the longest stretch of one contact that counts as an impact (the recorder samples it
/// densely up to the liftoff or the rest): an impact lasts tens of ms, and a contact that has
/// not ended nor come to rest after this long is a body rocking or sliding, whose rows at the
/// impact spacing could fill the recorder in an hour.
pub(super) const IMPACT_SPAN: f64 = 10.0;

/// The positions of the step ends since a window's start: their bounding box and the
/// attitude's range (rad, from the window's first angle).
#[derive(Debug, Clone, Copy)]
struct Window {
    start: f64,
    angle: f64,
    low: [f64; 3],
    high: [f64; 3],
}

impl Window {
    fn new(time: f64, s: &HopperState) -> Window {
        let p = [s.position.x, s.position.y, 0.0];
        Window {
            start: time,
            angle: s.angle,
            low: p,
            high: p,
        }
    }

    fn include(&mut self, s: &HopperState) {
        // The angle's difference wrapped to (−π, π]: a pose near ±π stays one range.
        let turn = (s.angle - self.angle + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        for (i, v) in [s.position.x, s.position.y, turn].into_iter().enumerate() {
            self.low[i] = self.low[i].min(v);
            self.high[i] = self.high[i].max(v);
        }
    }

    /// Whether the span over the window's `span` s stays below the rest speed and rate.
    fn still(&self, span: f64) -> bool {
        let box_diagonal = (self.high[0] - self.low[0]).hypot(self.high[1] - self.low[1]);
        box_diagonal < REST_SPEED * span && self.high[2] - self.low[2] < REST_RATE * span
    }
}

/// The rest rule read from step-end states, window by window (the module's *Rest*): shared by
/// the tracker's rest and the program's wait for rest.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StillWatch {
    window: Option<Window>,
    since: Option<f64>,
}

impl StillWatch {
    /// Reads the state `s` at the step end `time`; `steady` is false where rest cannot be (no
    /// contact, a tipping torque), which restarts the watch. Returns since when (s) every
    /// window has been still, if the last one was.
    pub fn observe(&mut self, time: f64, s: &HopperState, steady: bool) -> Option<f64> {
        if !steady {
            *self = StillWatch::default();
            return None;
        }
        let window = self.window.get_or_insert_with(|| Window::new(time, s));
        window.include(s);
        let span = time - window.start;
        if span + 1e-12 >= REST_WINDOW {
            if window.still(span) {
                self.since.get_or_insert(window.start);
            } else {
                self.since = None;
            }
            // The next window starts at this sample: the windows cover the contact unbroken.
            self.window = Some(Window::new(time, s));
        }
        self.since
    }

    /// Whether the watch has been still for the rest's duration at `time`.
    pub fn rested(&self, time: f64) -> bool {
        self.since
            .is_some_and(|since| time - since + 1e-12 >= REST_DURATION)
    }

    /// Restarts the watch (a state put by hand, a new phase).
    pub fn reset(&mut self) {
        *self = StillWatch::default();
    }
}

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
    clearance: f64,
    airborne: bool,
    stage: Stage,
    pub first_liftoff: Option<f64>,
    pub launch: Option<LiftoffRecord>,
    pub skips: usize,
    pub touchdowns: Vec<TouchdownRecord>,
    pub bounces: usize,
    still: StillWatch,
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
    /// launch.
    pub fn new(origin: Vector, spike_length: f64) -> Tracker {
        Tracker {
            origin,
            clearance: LAUNCH_CLEARANCE * spike_length,
            airborne: false,
            stage: Stage::Stance,
            first_liftoff: None,
            launch: None,
            skips: 0,
            touchdowns: Vec::new(),
            bounces: 0,
            still: StillWatch::default(),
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
        let steady = !airborne && braked && !v.braking;
        if let Some(since) = self.still.observe(v.time, s, steady)
            && self.rest.is_none()
            && self.still.rested(v.time)
        {
            self.rest = Some((since, s.position - self.origin));
            if let Some(last) = self.touchdowns.last_mut()
                && last.energy_after.is_none()
            {
                last.energy_after = Some(v.energy);
            }
            push(events, since, EventKind::Rest);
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
        let mut tracker = Tracker::new(Vector::ZERO, LENGTH);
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
        // Rest: the centre holds the landing step's end position from there on, so the first
        // window (from that step's end) is still; announced REST_DURATION later.
        let rest = times(&events, |k| matches!(k, EventKind::Rest));
        let first_still = landed.expect("landed");
        assert_eq!(rest.len(), 1);
        assert!(
            (rest[0] - first_still).abs() < 1e-9,
            "rest at {} s",
            rest[0]
        );
        let (since, _) = tracker.rest.expect("at rest");
        // The windows close at step ends: to the rounding of the summed steps.
        assert!(t - since > REST_DURATION - 1e-9 && t - since < REST_DURATION + 2.0 * H);
    }

    /// When a `StillWatch` fed `state(t)` at steps of `H` over `span` s first says rested.
    fn rested_at(state: impl Fn(f64) -> HopperState, span: f64) -> Option<f64> {
        let mut watch = StillWatch::default();
        (1..=(span / H).round() as usize)
            .map(|i| i as f64 * H)
            .find(|&t| {
                watch.observe(t, &state(t), true);
                watch.rested(t)
            })
    }

    #[test]
    fn a_still_body_whose_step_ends_chatter_rests_and_a_creep_or_a_rocking_above_the_thresholds_does_not()
     {
        let at = |x: f64, y: f64, angle: f64| HopperState {
            angle,
            ..still(Vector::new(x, y))
        };
        // The chatter of a stiff spring seen at step ends: ±2e-7 m and ±2e-5 rad, alternating
        // every step (a step-end speed of 4e-4 m/s, four times the threshold): at rest from the
        // first sample, announced once 1 s of windows is still.
        let sign = |t: f64| {
            if ((t / H).round() as i64) % 2 == 0 {
                1.0
            } else {
                -1.0
            }
        };
        let chatter = |t: f64| at(2e-7 * sign(t), LENGTH, 2e-5 * sign(t));
        let first = rested_at(chatter, 3.0).expect("the chattering body rests");
        assert!(
            (first - (H + REST_DURATION)).abs() < 1e-9,
            "rested at {first} s"
        );
        // A creep along x at 0.8 and 1.25 times the speed threshold, and a turn at those rates.
        for (factor, rests) in [(0.8, true), (1.25, false)] {
            let v = factor * REST_SPEED;
            let w = factor * REST_RATE;
            let creep = rested_at(|t| at(v * t, LENGTH, 0.0), 10.0);
            let turn = rested_at(|t| at(0.0, LENGTH, w * t), 10.0);
            assert_eq!(
                (creep.is_some(), turn.is_some()),
                (rests, rests),
                "× {factor}"
            );
        }
        // Rockings given as (period, amplitude over the rest rate's span in a window): at 2 s,
        // peak rates 3 and 0.3 times REST_RATE; at the window's own period, whose mean over
        // every window is zero, a swing 3 times the window's span. Only the slow one rests.
        let window_span = REST_RATE * REST_WINDOW;
        let slow = |peak: f64| peak * REST_RATE / (std::f64::consts::TAU / 2.0) / window_span;
        for (period, amplitude, rests) in [
            (2.0, slow(3.0), false),
            (REST_WINDOW, 1.5, false),
            (2.0, slow(0.3), true),
        ] {
            let omega = std::f64::consts::TAU / period;
            let wave = |t: f64| amplitude * (omega * t).sin();
            let rock = |t: f64| at(0.0, LENGTH, window_span * wave(t));
            let label = format!("period {period} s, amplitude {amplitude} spans");
            assert_eq!(rested_at(rock, 10.0).is_some(), rests, "rocking, {label}");
            // The centre swinging along x the same way against the speed threshold.
            let swing = |t: f64| at(REST_SPEED * REST_WINDOW * wave(t), LENGTH, 0.0);
            assert_eq!(rested_at(swing, 10.0).is_some(), rests, "swing, {label}");
        }
    }

    #[test]
    fn a_push_that_drops_out_with_a_tip_still_in_the_ground_is_neither_a_liftoff_nor_a_skip() {
        let mut tracker = Tracker::new(Vector::ZERO, LENGTH);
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
        let mut tracker = Tracker::new(Vector::ZERO, LENGTH);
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
