//! Recorder: trajectory rows from values (time, state, ledger, forces) it is handed, never
//! from the engine itself, at a spacing that follows the phase of the run.

use super::contact::{RowForces, SpikeRow};
use super::hopper::HopperState;
use super::ledger::Ledger;
use crate::Trajectory;
use rapier2d_f64::math::Vector;

/// Trajectory columns the engine adds to the contract's base columns (whose `flywheel_rpm` is
/// the flywheel's speed relative to the body, positive in its spin sense: clockwise, the sense
/// whose braking hops the rover to +x): summed contact forces,
/// whether any tip slides, how many tips touch, and the energy ledger (J), whose sum
/// `energy_total_J` = kinetic + potential + spring + damping + friction + brake losses − motor
/// work stays constant.
pub const TRAJECTORY_COLUMNS: [&str; 12] = [
    "normal_force_N",
    "tangential_force_N",
    "slipping",
    "contacts",
    "kinetic_J",
    "potential_J",
    "spring_J",
    "damping_loss_J",
    "friction_loss_J",
    "brake_loss_J",
    "motor_work_J",
    "energy_total_J",
];

/// The engine's columns per spike after [`TRAJECTORY_COLUMNS`], for spike i = 0, 1, … in the
/// order of the scene's spikes (the stance pair first): its length (centre of mass to tip, m),
/// its suspension's travel (m) and its tip's contact force (N, world x and y).
pub const SPIKE_COLUMNS: [&str; 4] = ["length_m", "travel_m", "fx_N", "fy_N"];

/// Default output spacing (s) while a tip can touch the ground: in the stride and inside an
/// impact (ten times longer in a settled contact after the launch), and in flight or
/// quasi-static.
const OUTPUT_CONTACT: f64 = 1e-3;
const OUTPUT_FLIGHT: f64 = 0.1;

/// The most trajectory rows one run may hold (about 200 MB); a run that would record more
/// stops with [`crate::SimError::Limit`] instead of growing without bound.
pub const MAX_ROWS: usize = 1_000_000;

/// How densely the run is sampled after a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pace {
    /// In flight (nothing touches and no torque acts) or in the spin-up.
    Quiet,
    /// A tip can touch or a torque acts, before the launch.
    Stride,
    /// In contact after the launch, after the rest or past [`super::tracker::IMPACT_SPAN`]
    /// into one contact (settling, which may last minutes).
    Landing,
    /// In contact after the launch, from a touchdown until the liftoff or the rest: an impact,
    /// sampled at the contact spacing whatever `output_interval` is above it.
    Impact,
}

/// A flight step's ballistic arc: from the `start` state over `h` s ending at `end` s, under
/// `gravity` (m/s²).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FlightArc {
    pub start: HopperState,
    pub end: f64,
    pub h: f64,
    pub gravity: f64,
}

/// The sampled trajectory and when the next row is due.
pub(crate) struct Recorder {
    trajectory: Trajectory,
    /// s: contact spacing, quiet spacing.
    spacing: (f64, f64),
    /// s, the spacing inside an impact: the contact spacing, or less if `output_interval` is.
    impact: f64,
    given: bool,
    /// Whether a row was refused at [`MAX_ROWS`].
    full: bool,
    next: f64,
    origin: Vector,
    start_angle: f64,
}

impl Recorder {
    /// No rows yet, the first due at `time`; positions from `origin`, angles from
    /// `start_angle` (rad), each of `spikes` spikes in its own columns; `interval` is
    /// `simulation.output_interval`.
    pub fn new(
        interval: Option<f64>,
        time: f64,
        origin: Vector,
        start_angle: f64,
        spikes: usize,
    ) -> Recorder {
        let per_spike: Vec<String> = (0..spikes)
            .flat_map(|i| SPIKE_COLUMNS.map(|c| format!("spike{i}_{c}")))
            .collect();
        let mut columns: Vec<&str> = Vec::new();
        columns.extend(TRAJECTORY_COLUMNS);
        columns.extend(per_spike.iter().map(String::as_str));
        Recorder {
            trajectory: Trajectory::new(&columns),
            spacing: interval.map_or((OUTPUT_CONTACT, OUTPUT_FLIGHT), |dt| (dt, dt)),
            impact: interval.map_or(OUTPUT_CONTACT, |dt| dt.min(OUTPUT_CONTACT)),
            given: interval.is_some(),
            full: false,
            next: time,
            origin,
            start_angle,
        }
    }

    /// s, when the next row is due.
    pub fn next(&self) -> f64 {
        self.next
    }

    /// Whether a row is due at `time` with the run at `pace`: at the time set by the last
    /// row's pace, or sooner if `pace` is denser (a touchdown after a flight row must not wait
    /// for the flight spacing).
    pub fn due(&self, time: f64, pace: Pace) -> bool {
        let sooner = self
            .last_time()
            .map_or(self.next, |last| last + self.interval(pace));
        time + 1e-12 >= self.next.min(sooner)
    }

    /// s, the spacing after a row at `pace`.
    fn interval(&self, pace: Pace) -> f64 {
        match (pace, self.given) {
            (Pace::Quiet, _) => self.spacing.1,
            (Pace::Impact, _) => self.impact,
            (Pace::Landing, false) => 10.0 * self.spacing.0,
            _ => self.spacing.0,
        }
    }

    /// s, the spacing in flight and in the quasi-static spin-up.
    pub fn quiet_spacing(&self) -> f64 {
        self.spacing.1
    }

    /// s, the time of the last row.
    pub fn last_time(&self) -> Option<f64> {
        self.trajectory.rows.last().map(|r| r[0])
    }

    /// Drops every row (a state put by hand starts the trajectory afresh).
    pub fn clear(&mut self) {
        self.trajectory.rows.clear();
        self.full = false;
    }

    /// Whether a row was refused at [`MAX_ROWS`]: the run must stop.
    pub fn full(&self) -> bool {
        self.full
    }

    /// Appends the row of `s` at `time` with its `spikes`; the next is due after the spacing
    /// of `pace`. Past [`MAX_ROWS`] no row is kept and [`Recorder::full`] turns true.
    pub fn record(
        &mut self,
        time: f64,
        s: HopperState,
        ledger: Ledger,
        forces: RowForces,
        spikes: &[SpikeRow],
        pace: Pace,
    ) {
        if self.trajectory.rows.len() >= MAX_ROWS {
            self.full = true;
            return;
        }
        let rel = s.position - self.origin;
        let mut row = vec![
            time,
            rel.x,
            rel.y,
            (s.angle - self.start_angle).to_degrees(),
            s.velocity.x,
            s.velocity.y,
            s.rate,
            crate::scene::radps_to_rpm(-s.flywheel_rate),
            forces.normal,
            forces.tangential,
            if forces.slipping { 1.0 } else { 0.0 },
            forces.touching as f64,
            ledger.kinetic,
            ledger.potential,
            ledger.spring,
            ledger.damping_loss,
            ledger.friction_loss,
            ledger.brake_loss,
            ledger.motor_work,
            ledger.total(),
        ];
        for spike in spikes {
            row.extend([spike.length, spike.travel, spike.force.x, spike.force.y]);
        }
        self.trajectory.rows.push(row);
        self.next = time + self.interval(pace);
    }

    /// The rows due inside a flight step along its exact ballistic `arc`; `energies` gives a
    /// state's kinetic and potential energy (J), the rest of the ledger is `ledger`'s, the
    /// spikes' `spikes` (a flight step touches nothing).
    pub fn record_flight(
        &mut self,
        arc: &FlightArc,
        ledger: Ledger,
        energies: impl Fn(&HopperState) -> (f64, f64),
        spikes: &[SpikeRow],
        pace: Pace,
    ) {
        let FlightArc {
            start: s,
            end,
            h,
            gravity,
        } = *arc;
        let start = end - h;
        while self.next <= end && !self.full {
            let tau = self.next - start;
            let state = HopperState {
                position: s.position + s.velocity * tau
                    - Vector::new(0.0, 0.5 * gravity * tau * tau),
                angle: s.angle + s.rate * tau,
                velocity: s.velocity - Vector::new(0.0, gravity * tau),
                ..s
            };
            let (kinetic, potential) = energies(&state);
            let row = Ledger {
                kinetic,
                potential,
                ..ledger
            };
            self.record(self.next, state, row, RowForces::default(), spikes, pace);
        }
    }

    /// The trajectory.
    pub fn into_trajectory(self) -> Trajectory {
        self.trajectory
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_inside_a_flight_step_lie_on_the_ballistic_arc_at_the_quiet_spacing() {
        let (m, i, g) = (2.3, 0.013, 5.8e-3);
        let origin = Vector::new(1.0, 0.5);
        let start = HopperState {
            position: Vector::new(1.2, 0.6),
            angle: 0.3,
            velocity: Vector::new(0.3, 0.4),
            rate: 0.1,
            flywheel_rate: 0.0,
        };
        let mut recorder = Recorder::new(None, 0.0, origin, 0.3, 0);
        // One flight step of 20 s from t = 0 (the row at t = 0 included).
        let arc = FlightArc {
            start,
            end: 20.0,
            h: 20.0,
            gravity: g,
        };
        let energies = |s: &HopperState| {
            let kinetic = 0.5 * m * s.velocity.length_squared() + 0.5 * i * s.rate * s.rate;
            (kinetic, m * g * s.position.y)
        };
        recorder.record_flight(&arc, Ledger::default(), energies, &[], Pace::Quiet);
        let trajectory = recorder.into_trajectory();
        // At the quiet spacing, 0.1 s: rows at 0, 0.1, …, 19.9 s, 200 of them (measured) or
        // 201 if the accumulated spacing puts the one due at 20 s on the step's end, not a
        // rounding past it.
        assert!(
            (200..=201).contains(&trajectory.rows.len()),
            "{} rows",
            trajectory.rows.len()
        );
        let energy = energies(&start);
        let energy = energy.0 + energy.1;
        // No force acts in flight: the mechanical energy at every row is the start's (measured
        // 1.9e-16 relative; bounded at 1e-13), and the apex where v_y = 0 is the closed form's,
        // y₀ + v_y² / 2g above the origin's frame.
        let apex = start.position.y + 0.4 * 0.4 / (2.0 * g) - origin.y;
        for row in &trajectory.rows {
            let (t, x, y, vx, vy) = (row[0], row[1], row[2], row[4], row[5]);
            assert!((t / 0.1 - (t / 0.1).round()).abs() < 1e-9, "a row at {t} s");
            let kinetic = 0.5 * m * (vx * vx + vy * vy) + 0.5 * i * row[6] * row[6];
            let now = kinetic + m * g * (y + origin.y);
            assert!(
                (now - energy).abs() < 1e-13 * energy,
                "{now} J at {t} s, {energy} J at 0"
            );
            assert!(y <= apex + 1e-12, "{y} m above the apex {apex} m");
            assert!((x - (start.position.x - origin.x + 0.3 * t)).abs() < 1e-12);
        }
    }
}
