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

/// The adaptive contact step's error tolerance on the tips' velocities at a step's end:
/// `absolute` m/s plus `relative` × their speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tolerance {
    pub absolute: f64,
    pub relative: f64,
}

/// The step sizes and the count of steps taken.
pub(crate) struct Stepper {
    /// s, `simulation.dt` and `simulation.flight_dt`.
    pub dt: f64,
    flight_dt: f64,
    /// s, the adaptive contact step's current length and its cap.
    contact: f64,
    cap: f64,
    /// The adaptive step's tolerance.
    pub tolerance: Tolerance,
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
            tolerance: Tolerance {
                absolute: rtol * CONTACT_SPEED_FLOOR,
                relative: rtol,
            },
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
    fn flight_step(&self, s: &HopperState, lowest: f64, ground: &Ground, g: f64, l: f64) -> f64 {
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
        let (mut h, mut kind) = match (flight, settling) {
            (Some((s, lowest)), _) => {
                let h = self.flight_step(s, lowest, ground, gravity, spike_length);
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
                let free = reach(v.state, v.lowest_free, gravity, spike_length);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::terrain::Profile;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rapier2d_f64::math::Vector;
    use std::f64::consts::FRAC_PI_4;

    /// The paper's rover's four spikes (rhombus at α = 45°, l = 0.168 m) from the down axis.
    const SPIKES: [f64; 4] = [FRAC_PI_4, -FRAC_PI_4, 3.0 * FRAC_PI_4, -3.0 * FRAC_PI_4];
    const LENGTH: f64 = 0.168;

    /// m, the lowest tip's height above the plane y = 0 at time `t` of the ballistic motion
    /// from `s` under gravity `g`: centre y₀ + v_y t − ½ g t², each tip −l cos(a + θ + ω t).
    fn lowest_tip(s: &HopperState, g: f64, t: f64) -> f64 {
        let centre = s.position.y + s.velocity.y * t - 0.5 * g * t * t;
        let turn = s.angle + s.rate * t;
        SPIKES
            .iter()
            .map(|a| centre - LENGTH * (a + turn).cos())
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_flight_step_never_lets_a_free_tip_reach_the_ground() {
        let ground = Ground::new(&Profile::plane(), 0.0);
        let stepper = Stepper::new(1e-4, 1e3, 1e-2);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut flights, mut tightest) = (0, f64::INFINITY);
        for _ in 0..2000 {
            let g = [5.8e-3, 1.62, 9.81][rng.random_range(0..3)];
            let speed = 10f64.powf(rng.random_range(-3.0..0.5));
            let heading: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let s = HopperState {
                position: Vector::new(0.0, LENGTH * rng.random_range(1.0..20.0)),
                angle: rng.random_range(0.0..std::f64::consts::TAU),
                velocity: speed * Vector::new(heading.cos(), heading.sin()),
                rate: 10f64.powf(rng.random_range(-3.0..1.5)) * [-1.0, 1.0][rng.random_range(0..2)],
                flywheel_rate: 0.0,
            };
            let lowest = lowest_tip(&s, g, 0.0);
            if lowest <= 0.0 {
                continue;
            }
            let h = stepper.flight_step(&s, lowest, &ground, g, LENGTH);
            if h <= stepper.dt {
                // Not a flight step: the contact step takes it.
                continue;
            }
            flights += 1;
            // The closed-form motion sampled 4000 times over the step, and 4 times beyond it
            // to find the first touch (the step's tightness).
            let samples = 4000;
            let first = (1..=4 * samples)
                .map(|i| i as f64 * h / samples as f64)
                .find(|&t| lowest_tip(&s, g, t) <= 0.0);
            for i in 0..=samples {
                let t = i as f64 * h / samples as f64;
                let y = lowest_tip(&s, g, t);
                assert!(
                    y > 0.0,
                    "{s:?} at g = {g}: a tip at {y} m after {t} s of {h} s"
                );
            }
            if let Some(t) = first {
                tightest = tightest.min(t / h);
            }
        }
        // Every draw is a flight step (measured), and the bound is exact for a fall without
        // turn: the closest step ends within a sample of the touch (measured 1.00025×).
        assert_eq!(flights, 2000, "{flights} flight steps");
        assert!(
            tightest < 1.001,
            "the closest step ends {tightest}× before the touch"
        );
    }

    #[test]
    fn the_adaptive_step_grows_at_most_half_and_shrinks_at_most_to_its_square_root() {
        let (dt, cap) = (1e-4, 6e-3);
        for ratio in [
            0.0, 1e-9, 0.01, 0.36, 0.81, 1.0, 2.0, 4.0, 5.0625, 100.0, 1e9,
        ] {
            let mut stepper = Stepper::new(dt, 1.0, cap);
            // Start mid-range, clear of both clamps.
            stepper.contact = 1e-3;
            let before = stepper.contact;
            stepper.adapt(ratio);
            let factor = stepper.contact / before;
            assert!(
                (1.0 / 2.25 * (1.0 - 1e-15)..=1.5 * (1.0 + 1e-15)).contains(&factor),
                "ratio {ratio}: ×{factor}"
            );
            // Within the clamps the error estimate ∝ h² is brought to 0.81 of its tolerance.
            let free = 0.9 / ratio.sqrt();
            if ratio > 0.0 && (1.0 / 2.25..=1.5).contains(&free) {
                assert!((factor - free).abs() < 1e-14, "ratio {ratio}: ×{factor}");
            }
        }
        // Repeated, it stays within [dt, cap] and hits each clamp.
        let mut stepper = Stepper::new(dt, 1.0, cap);
        let mut last = stepper.contact;
        for _ in 0..40 {
            stepper.adapt(0.0);
            assert!(stepper.contact / last <= 1.5 * (1.0 + 1e-15));
            last = stepper.contact;
        }
        assert_eq!(stepper.contact, cap);
        for _ in 0..40 {
            stepper.adapt(1e12);
            assert!(stepper.contact / last >= 1.0 / 2.25 * (1.0 - 1e-15));
            last = stepper.contact;
        }
        assert_eq!(stepper.contact, dt);
    }

    /// A step's request at `time` with `marks`, in `flight` or not, under a gravity of 1.62.
    fn request<'a>(
        time: f64,
        marks: [Option<f64>; 3],
        flight: Option<(&'a HopperState, f64)>,
    ) -> StepRequest<'a> {
        StepRequest {
            time,
            marks,
            flight,
            settling: None,
            gravity: 1.62,
            spike_length: LENGTH,
        }
    }

    #[test]
    fn a_step_ends_on_each_mark_it_would_cross() {
        let ground = Ground::new(&Profile::plane(), 0.0);
        let mut stepper = Stepper::new(1e-4, 1.0, 1e-2);
        let s = HopperState {
            position: Vector::new(0.0, 10.0),
            angle: 0.0,
            velocity: Vector::ZERO,
            rate: 0.0,
            flywheel_rate: 0.0,
        };
        // A free flight would take the whole flight_dt; a mark 0.25 s on ends it there.
        let flight = Some((&s, 10.0 - LENGTH));
        let (h, kind) = stepper.next(request(0.0, [None, Some(0.25), None], flight), &ground);
        assert_eq!((h, kind), (0.25, StepKind::Flight));
        let (h, _) = stepper.next(request(0.0, [None, None, None], flight), &ground);
        assert_eq!(h, 1.0);
        // A mark closer than dt makes a contact step that lands on it.
        let (h, kind) = stepper.next(request(0.2, [Some(0.20005), None, None], flight), &ground);
        assert!((h - 5e-5).abs() < 1e-15);
        assert_eq!(kind, StepKind::Contact);
        // A contact step of dt that would pass the brake's engagement by less than dt ends
        // on it (a spin-up's last step before t = 0).
        let (h, kind) = stepper.next(request(-3e-5, [Some(0.0), None, None], None), &ground);
        assert_eq!((h, kind), (3e-5, StepKind::Contact));
    }
}
