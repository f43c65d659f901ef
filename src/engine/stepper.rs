//! Stepper: the step-size policy (the rapier step between gravity's two half kicks is
//! `Engine::step`'s).
//!
//! `simulation.dt` while a torque acts and through the stride (before the launch); in free
//! flight the longest step in which no tip can reach the ground (bounds from the tips' and the
//! body's speeds), up to `simulation.flight_dt`, shrinking to `dt` on the approach, so that the
//! touchdown falls within a contact step and is interpolated there. In contact after the
//! launch (landings, bounces, rolling, settling) the step adapts between `dt` and
//! [`Stepper::contact_cap`] to an error estimate: the change of each tip's contact force over
//! the last step, which is what a first-order step gets wrong (½ h ΔF on the impulse), as the
//! tip's velocity error ½ h |ΔF| / m_eff against the relative error ½ (ω dt)² that a step of
//! `dt` makes in an impact (ω = √(K / m_eff)) times the tip's speed (floored at the rest
//! speed): an impact is stepped at about `dt`, slow contact far longer, and the error shrinks
//! with `dt` as a fixed step's would. It falls back to `dt` when a tip enters the ground and
//! never lets a free tip reach it within a step. Gravity is not rapier's: a half kick
//! before and after each rapier step makes a ballistic flight exact at any step (semi-implicit
//! Euler alone would be off by ½ g dt t).

use super::hopper::HopperState;
use super::terrain::Ground;

/// m/s, the speed below which a tip's velocity error is measured against it rather than
/// against its speed: the rest test's speed.
const CONTACT_SPEED_FLOOR: f64 = 1e-2;
/// The adaptive step grows by at most this factor per step, and shrinks by at most its square.
const GROWTH: f64 = 1.5;

/// How a step was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// At `simulation.dt`, or adapted between it and the cap in contact after the launch: a
    /// tip touches or can touch the ground, or a torque acts.
    Contact,
    /// Longer, in free flight with no tip able to reach the ground within the step.
    Flight,
    /// The quasi-static part of the spin-up, advanced in closed form.
    QuasiStatic,
}

/// The step sizes and the count of steps taken.
pub(crate) struct Stepper {
    /// s, `simulation.dt` and `simulation.flight_dt`.
    pub dt: f64,
    flight_dt: f64,
    /// s, the adaptive contact step's current length and its cap.
    contact: f64,
    cap: f64,
    /// The adaptive step's tolerance: m/s, relative.
    pub tolerance: (f64, f64),
    pub steps: usize,
    pub flight_steps: usize,
}

/// What the step's choice reads at its start.
pub(crate) struct StepRequest<'a> {
    /// s, now.
    pub time: f64,
    /// s, times a step lands on rather than crosses: the brake's engagement, a `Time` stop, a
    /// spike extension's arrival.
    pub marks: [Option<f64>; 3],
    /// In free flight (no contact, no torque): the state and the lowest tip's height (m).
    pub flight: Option<(&'a HopperState, f64)>,
    /// In contact after the launch, torque free.
    pub settling: Option<Settling<'a>>,
    /// m/s², g.
    pub gravity: f64,
    /// m, the longest spike.
    pub spike_length: f64,
}

/// What the adaptive contact step reads at a step's start: the state, the smallest distance
/// of a tip out of the ground (m) and whether a tip entered the ground at the last step.
pub(crate) struct Settling<'a> {
    pub state: &'a HopperState,
    pub lowest_free: f64,
    pub entered: bool,
}

impl Stepper {
    /// No steps yet; the adaptive contact step capped at `cap` (s, see
    /// [`Stepper::contact_cap`]).
    pub fn new(dt: f64, flight_dt: f64, cap: f64) -> Stepper {
        let rtol = 0.5 * (dt / cap).powi(2);
        Stepper {
            dt,
            flight_dt,
            contact: dt,
            cap: cap.clamp(dt, flight_dt),
            tolerance: (rtol * CONTACT_SPEED_FLOOR, rtol),
            steps: 0,
            flight_steps: 0,
        }
    }

    /// The adaptive contact step capped at `cap` (s) from now on, with its tolerance (a
    /// commanded spike length changes the tips' effective mass).
    pub fn set_cap(&mut self, cap: f64) {
        let built = Stepper::new(self.dt, self.flight_dt, cap);
        self.cap = built.cap;
        self.tolerance = built.tolerance;
        self.contact = self.contact.min(self.cap);
    }

    /// s, the adaptive contact step's cap: 1 / ω with ω = √(K / m_eff), the fastest tip's
    /// spring (m_eff: the tip's smallest effective mass, kg; K in N/m), half the bound ω h < 2
    /// of its semi-implicit Euler step (the implicit dampers add no bound).
    pub fn contact_cap(stiffness: f64, tip_mass: f64) -> f64 {
        (tip_mass / stiffness).sqrt()
    }

    /// After an adaptive contact step whose error estimate was `ratio` × its tolerance: the
    /// next step's length, ∝ 1/√ratio (the estimate is ∝ h²), within [dt, cap].
    pub fn adapt(&mut self, ratio: f64) {
        let factor = if ratio > 0.0 {
            (0.9 / ratio.sqrt()).clamp(1.0 / (GROWTH * GROWTH), GROWTH)
        } else {
            GROWTH
        };
        self.contact = (self.contact * factor).clamp(self.dt, self.cap);
    }

    /// s, the longest step in which no tip can reach the ground from `s` with the lowest tip
    /// `lowest` m above it (bounds from the tips' speed and the body's, both conservative),
    /// clamped to [dt, flight_dt].
    fn flight_step(
        &self,
        s: &HopperState,
        lowest: f64,
        ground: &Ground,
        (g, l): (f64, f64),
    ) -> f64 {
        let by_tips = reach(s, lowest, g, l);
        let centre = ground.query(s.position).distance - l;
        let by_body = time_to_cover(centre, s.velocity.length(), g);
        by_tips.max(by_body).clamp(self.dt, self.flight_dt)
    }

    /// The next step: its length and kind. A flight step only in the request's `flight`, an
    /// adaptive one only in its `settling`; every step lands exactly on the `marks` it would
    /// cross.
    pub fn next(&mut self, request: StepRequest, ground: &Ground) -> (f64, StepKind) {
        let StepRequest {
            time,
            marks,
            flight,
            settling,
            gravity,
            spike_length,
        } = request;
        let gravity_length = (gravity, spike_length);
        let (mut h, mut kind) = match (flight, settling) {
            (Some((s, lowest)), _) => {
                let h = self.flight_step(s, lowest, ground, gravity_length);
                let kind = if h > self.dt {
                    StepKind::Flight
                } else {
                    StepKind::Contact
                };
                self.contact = self.dt;
                (h, kind)
            }
            (None, Some(v)) => {
                if v.entered {
                    self.contact = self.dt;
                }
                let (g, l) = gravity_length;
                let free = reach(v.state, v.lowest_free, g, l);
                (self.contact.min(free.max(self.dt)), StepKind::Contact)
            }
            (None, None) => {
                self.contact = self.dt;
                (self.dt, StepKind::Contact)
            }
        };
        for mark in marks.into_iter().flatten() {
            if time < mark && time + h > mark {
                h = mark - time;
                if h <= self.dt {
                    kind = StepKind::Contact;
                }
            }
        }
        (h, kind)
    }
}

/// s, the shortest time to cover `d` m from speed `u` (m/s) at acceleration `a` (m/s²)
/// (0 for d ≤ 0).
fn time_to_cover(d: f64, u: f64, a: f64) -> f64 {
    if d == f64::INFINITY {
        f64::INFINITY
    } else if d <= 0.0 {
        0.0
    } else {
        2.0 * d / (u + (u * u + 2.0 * a * d).sqrt())
    }
}

/// s, a lower bound on the time a tip of a body in `s` (spikes of `l` m, gravity `g`) needs to
/// cover `d` m: the tips' speed and acceleration bounded by the body's and its turn's.
fn reach(s: &HopperState, d: f64, g: f64, l: f64) -> f64 {
    let w = s.rate.abs();
    time_to_cover(d, s.velocity.length() + w * l, g + w * w * l)
}
