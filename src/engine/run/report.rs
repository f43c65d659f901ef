//! Report: what the engine tells: its state, the run loop to the stop condition, the summary
//! from the tracker's records and the run's output.

use super::Engine;
use crate::engine::brake::BrakePhase;
use crate::engine::contact::TipForce;
use crate::engine::hopper::{HopperBody, HopperState};
use crate::engine::ledger::Ledger;
use crate::engine::neighbours::BodyContact;
use crate::engine::terrain::Ground;
use crate::engine::tracker::Tracker;
use crate::scene::{Brake, Params, Stop};
use crate::{Event, EventKind, Launch, Model, RunOutput, SimError, Summary, Touchdown, analytic};
use rapier2d_f64::math::Vector;

/// The most steps one engine run may take (about a minute of wall time at dt = 1e-4 s: 1000 s
/// of contact); a run that needs more stops with [`SimError::Limit`].
pub const MAX_STEPS: usize = 10_000_000;

/// What the motor and the program report: J of motor work, s of attitude saturation, rad of
/// landing attitude error.
pub(crate) struct ControlReport {
    pub motor_work: f64,
    pub saturated_s: Option<f64>,
    pub landing_error: Option<f64>,
}

/// The summary of a run whose flywheel stopped at `brake_stop` (s) with the hop `tracker`
/// has seen so far; `in_flight`: the run started in flight (no launch keys, no skips).
pub(crate) fn summary(
    p: &Params,
    brake_stop: Option<f64>,
    tracker: &Tracker,
    in_flight: bool,
    control: &ControlReport,
) -> Summary {
    let mut notes = Vec::new();
    let (v, rate, stride) = match tracker.launch {
        Some(l) => (l.state.velocity, -l.state.rate, l.time),
        None => {
            notes.push("the hopper did not launch".to_string());
            (Vector::ZERO, 0.0, 0.0)
        }
    };
    let launched = tracker.launch.is_some();
    let hop = Launch::from_velocity(v.x, v.y, p.gravity, p.slope);
    let fly = 0.5 * p.flywheel_inertia * p.flywheel_speed * p.flywheel_speed;
    let efficiency = if fly > 0.0 {
        (0.5 * p.mass * v.length_squared() + 0.5 * p.inertia * rate * rate) / fly
    } else {
        0.0
    };
    let stopped = match (brake_stop, tracker.first_liftoff) {
        (Some(stop), Some(lift)) => stop <= lift,
        (Some(_), None) => true,
        _ => false,
    };
    if tracker.skips > 0 {
        notes.push(format!(
            "{} skip(s) between the first liftoff and the launch",
            tracker.skips
        ));
    }
    let touchdowns = tracker
        .touchdowns
        .iter()
        .map(|t| Touchdown {
            time_s: t.time,
            x_m: t.position.x,
            y_m: t.position.y,
            speed_mps: t.speed,
            part: t.part,
            energy_lost_J: t.energy_after.map(|e| t.energy - e),
        })
        .collect();
    let if_launched = |x: f64| if launched { x } else { 0.0 };
    Summary {
        model: Model::Engine,
        tau_min_Nm: analytic::tipping_torque(p),
        efficiency,
        stride_duration_s: stride,
        hop_angle_deg: if_launched(hop.hop_angle_deg),
        hop_speed_mps: hop.hop_speed_mps,
        body_rate_radps: rate,
        range_flat_m: if_launched(hop.range_flat_m),
        range_slope_m: if_launched(hop.range_slope_m),
        flywheel_stopped_before_liftoff: stopped,
        first_liftoff_s: tracker.first_liftoff.filter(|_| !in_flight),
        skips: (!in_flight).then_some(tracker.skips),
        touchdowns: Some(touchdowns),
        bounces: Some(tracker.bounces),
        rest_time_s: tracker.rest.map(|r| r.0),
        rest_x_m: tracker.rest.map(|r| r.1.x),
        rest_pose: None,
        max_friction_ratio: Some(tracker.max_friction_ratio),
        stance_slipped: (!in_flight).then_some(tracker.stance_slipped),
        contacts_by_part: Some(tracker.contacts_by_part),
        start_in_flight: in_flight,
        motor_energy_J: Some(control.motor_work),
        attitude_saturated_s: control.saturated_s,
        landing_attitude_error_deg: control.landing_error.map(f64::to_degrees),
        peak_deceleration_mps2: (!tracker.touchdowns.is_empty())
            .then_some(tracker.peak_deceleration),
        travel_after_landing_m: match (tracker.rest, tracker.touchdowns.first()) {
            (Some((_, rest)), Some(first)) => Some(rest.x - first.position.x),
            _ => None,
        },
        notes,
    }
}

impl Engine {
    /// s since the brake's engagement (negative during a simulated build-up).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The hopper's state in world axes (the terrain frame rotated by the slope).
    pub fn state(&self) -> HopperState {
        self.hopper.state()
    }

    /// The brake controller's phase.
    pub fn phase(&self) -> BrakePhase {
        self.brake.phase
    }

    /// The energy ledger at the current time.
    pub fn ledger(&self) -> Ledger {
        self.ledger
    }

    /// Each contact point's force from the latest evaluation: the tips (stance pair first),
    /// then with `hopper.body_radius` the disk and each spike's shaft ([`Engine::contact_parts`]).
    pub fn tip_forces(&self) -> &[TipForce] {
        self.contacts.forces()
    }

    /// What the rover touches the ground with now, named as a rest pose (None: nothing
    /// within a thousandth of a spike length).
    pub fn resting_on(&self) -> Option<crate::RestPose> {
        let points = crate::engine::righting::Points {
            parts: self.contacts.parts(),
            gaps: self.contacts.gaps(),
        };
        let spikes = self.scene.spike_directions();
        points.rest_pose(&spikes, self.p.spike_angle, self.p.spike_length)
    }

    /// The part of each point of [`Engine::tip_forces`].
    pub fn contact_parts(&self) -> &[crate::ContactPart] {
        self.contacts.parts()
    }

    /// m, each spike's travel x behind its full extension (`hopper.spike_suspension`; empty
    /// with rigid spikes).
    pub fn spike_travel(&self) -> Vec<f64> {
        self.spikes.travel()
    }

    /// m, each spike's tip at full extension (body frame): its commanded length along its
    /// direction, the stance pair first (forward, rear).
    pub fn full_extension_tips(&self) -> Vec<Vector> {
        self.spikes.full_extension().collect()
    }

    /// The ground.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// The hopper's links, their handles in the world's sets and their state.
    pub fn hopper(&self) -> &HopperBody {
        &self.hopper
    }

    /// The contacts with the world's other bodies at the last step's start.
    pub fn body_contacts(&self) -> &[BodyContact] {
        self.neighbours.contacts()
    }

    /// World point of the forward stance tip's initial contact: the trajectory's origin.
    pub fn origin(&self) -> Vector {
        self.origin
    }

    /// Steps taken so far (all kinds; a closed-form spin-up counts as one).
    pub fn steps(&self) -> usize {
        self.stepper.steps
    }

    /// Of [`Engine::steps`], those taken in free flight (longer than `simulation.dt`).
    pub fn flight_steps(&self) -> usize {
        self.stepper.flight_steps
    }

    /// The transitions so far, in the order they were found.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Whether the scene's stop condition (`simulation.stop`, or the program's end) is met.
    pub fn done(&self) -> bool {
        if self.program.is_active() {
            let window =
                matches!(self.scene.simulation.stop, Stop::Time(t) if self.time >= t - 1e-12);
            return self.program.finished() || window;
        }
        match self.scene.simulation.stop {
            Stop::Liftoff => self.tracker.launch.is_some(),
            Stop::FirstTouchdown => !self.tracker.touchdowns.is_empty(),
            Stop::Rest => self.tracker.rest.is_some(),
            Stop::Time(t) => self.time >= t - 1e-12,
        }
    }

    /// Runs to the stop condition (`simulation.stop`) and reports the hop; a rover that comes
    /// to rest without launching is [`SimError::NoHop`] at every stop but `Time`, a window
    /// that reports what happened in it (a stance on a slope, say).
    pub fn run(mut self) -> Result<RunOutput, SimError> {
        self.run_to_stop()?;
        Ok(self.into_output())
    }

    /// Lowers (or raises) the most steps [`Engine::run_to_stop`] may take from [`MAX_STEPS`].
    pub fn set_step_limit(&mut self, steps: usize) {
        self.step_limit = steps;
    }

    /// Steps until the stop condition (see [`Engine::run`]); `simulation.max_time` and the
    /// step limit ([`MAX_STEPS`] unless set) guard it.
    pub fn run_to_stop(&mut self) -> Result<(), SimError> {
        let max_time = self.scene.simulation.max_time;
        let stop = self.scene.simulation.stop;
        let window = matches!(stop, Stop::Time(_)) || self.program.is_active();
        loop {
            if let (Some((since, _)), None, false) =
                (self.tracker.rest, self.tracker.launch, window)
            {
                return Err(SimError::NoHop {
                    reason: self.no_hop_reason(since),
                });
            }
            if self.done() {
                return Ok(());
            }
            if self.time > max_time {
                let what = match stop {
                    Stop::Liftoff => "launch",
                    Stop::FirstTouchdown => "touchdown after the launch",
                    Stop::Rest => "rest",
                    Stop::Time(_) => "end time",
                };
                return Err(SimError::Timeout {
                    what: what.into(),
                    time_s: max_time,
                });
            }
            if self.stepper.steps >= self.step_limit {
                return Err(SimError::Limit {
                    time_s: self.time,
                    reason: format!(
                        "{} engine steps (the limit per run) without reaching the stop \
                         condition; raise simulation.dt or lower simulation.max_time",
                        self.step_limit
                    ),
                });
            }
            self.step()?;
        }
    }

    /// Why a rover at rest since `since` (s) without a launch did not hop.
    fn no_hop_reason(&self, since: f64) -> String {
        let tau_min = self.tau_min;
        let cause = match self.scene.maneuver.brake {
            Brake::Constant { torque } if torque < tau_min => format!(
                ": maneuver.brake.torque = {torque:.3e} N·m is below τ_min = {tau_min:.3e} N·m \
                 (Eq 6)"
            ),
            _ => String::new(),
        };
        let lifted = match self.tracker.first_liftoff {
            Some(t) => format!(
                ", after a liftoff at t = {t:.6} s and {} skip(s)",
                self.tracker.skips
            ),
            None => String::new(),
        };
        format!("it came to rest on the ground at t = {since:.6} s without a launch{lifted}{cause}")
    }

    /// The summary of the run so far.
    pub fn summary(&self) -> Summary {
        let control = ControlReport {
            motor_work: self.ledger.motor_work,
            saturated_s: self.program.saturated_s,
            landing_error: self.program.landing_error,
        };
        let in_flight = self.scene.environment.start_height.is_some();
        let mut summary = summary(&self.p, self.brake.stop, &self.tracker, in_flight, &control);
        summary.rest_pose = self.rest_pose;
        summary
    }

    /// The run's output: summary, trajectory (with a last row at the current time) and events
    /// in time order.
    pub fn into_output(mut self) -> RunOutput {
        let s = self.hopper.state();
        if self.recorder.last_time() != Some(self.time) {
            self.record(&s);
        }
        let stop = EventKind::Stop(self.scene.simulation.stop);
        self.events.push(Event {
            time_s: self.time,
            kind: stop,
        });
        let summary = self.summary();
        self.events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        RunOutput {
            summary,
            trajectory: self.recorder.into_trajectory(),
            events: self.events,
        }
    }
}
