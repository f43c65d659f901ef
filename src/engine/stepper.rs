//! Stepper: the step-size policy and the rapier step with gravity in two half kicks.
//!
//! `simulation.dt` while a tip touches or a torque acts; in free flight the longest step in
//! which no tip can reach the ground (bounds from the tips' and the body's speeds), up to
//! `simulation.flight_dt`, shrinking to `dt` on the approach, so that the touchdown falls
//! within a contact step and is interpolated there. Gravity is not rapier's: a half kick
//! before and after each rapier step makes a ballistic flight exact at any step (semi-implicit
//! Euler alone would be off by ½ g dt t).

use super::hopper::{HopperBody, HopperState};
use super::terrain::Ground;
use rapier2d_f64::math::Vector;

/// How a step was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// At `simulation.dt`: a tip touches or can touch the ground, or a torque acts.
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
    pub steps: usize,
    pub flight_steps: usize,
}

impl Stepper {
    /// No steps yet.
    pub fn new(dt: f64, flight_dt: f64) -> Stepper {
        Stepper {
            dt,
            flight_dt,
            steps: 0,
            flight_steps: 0,
        }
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
        let reach = |d: f64, u: f64, a: f64| {
            if d <= 0.0 {
                0.0
            } else {
                2.0 * d / (u + (u * u + 2.0 * a * d).sqrt())
            }
        };
        let speed = s.velocity.length();
        let w = s.rate.abs();
        let by_tips = reach(lowest, speed + w * l, g + w * w * l);
        let centre = ground.query(s.position).distance - l;
        let by_body = reach(centre, speed, g);
        by_tips.max(by_body).clamp(self.dt, self.flight_dt)
    }

    /// The next step from `time` (s): its length and kind. A flight step only in `flight`
    /// (free of contact and torque); every step lands exactly on the `marks` (s) it would
    /// cross: the brake's engagement and a `Time` stop.
    pub fn next(
        &self,
        (time, marks): (f64, [Option<f64>; 2]),
        flight: Option<(&HopperState, f64)>,
        ground: &Ground,
        gravity_length: (f64, f64),
    ) -> (f64, StepKind) {
        let mut h = match flight {
            Some((s, lowest)) => self.flight_step(s, lowest, ground, gravity_length),
            None => self.dt,
        };
        let mut kind = if h > self.dt {
            StepKind::Flight
        } else {
            StepKind::Contact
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

    /// One rapier step of `h` s from `s` under the forces already applied, with gravity
    /// `g` (m/s²) in two half kicks around it; returns the state after it.
    pub fn advance(
        &mut self,
        hopper: &mut HopperBody,
        s: &HopperState,
        h: f64,
        g: f64,
    ) -> HopperState {
        let kick = Vector::new(0.0, -0.5 * g * h);
        hopper.set_velocities(s.velocity + kick, s.rate, s.flywheel_rate);
        hopper.step(h);
        let mid = hopper.state();
        hopper.set_velocities(mid.velocity + kick, mid.rate, mid.flywheel_rate);
        self.steps += 1;
        hopper.state()
    }
}
