//! Events: one enum of what can happen in a run, shared by the models, with its CSV/JSON names.

use crate::common::short;
use serde::Serialize;

/// One transition of a run, at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// s since the brake engaged (negative during a simulated build-up).
    pub time_s: f64,
    /// What happened, with its data.
    pub kind: EventKind,
}

/// What happened at an [`Event`]: one variant per transition, shared by the reduced model and
/// the engine (rapier's `CollisionEvent` is the model). Its name in CSV and JSON is
/// [`EventKind::name`], its text for a reader [`EventKind::detail`].
#[derive(Debug, Clone, PartialEq)]
pub enum EventKind {
    /// The spin-up motor starts (engine, `maneuver.spin_up`).
    SpinUp {
        /// N·m, the motor's torque.
        torque: f64,
        /// rpm, the speed it spins the flywheel up to.
        flywheel_rpm: f64,
    },
    /// The body is at rest under the motor's reaction: the rest of the spin-up is advanced in
    /// closed form (engine).
    QuasiStatic {
        /// The largest |F_t| / F_n of the stance tips.
        friction_ratio: f64,
        /// s of spin-up advanced.
        duration: f64,
    },
    /// The spin-up is done; the flywheel spins freely until the brake (engine).
    Hold {
        /// rpm reached.
        flywheel_rpm: f64,
        /// N·m, the motor's torque.
        torque: f64,
        /// J, the motor's work.
        motor_work: f64,
        /// s until the brake.
        hold: f64,
    },
    /// The brake engages (t = 0).
    Brake(BrakeEngagement),
    /// The flywheel stops relative to the body.
    FlywheelStopped(FlywheelStop),
    /// The ground's last push falls to zero.
    Liftoff(Option<PinLiftoff>),
    /// A tip strikes the ground between the first liftoff and the launch (engine).
    Skip,
    /// The liftoff of the flight that carries the hop (engine).
    Launch {
        /// m/s, centre-of-mass speed.
        hop_speed: f64,
        /// degrees above the horizontal.
        hop_angle_deg: f64,
        /// Skips before it.
        skips: usize,
    },
    /// The first touchdown after the launch (engine).
    Landing {
        /// m/s, centre-of-mass speed.
        speed: f64,
    },
    /// A later touchdown (engine).
    Touchdown {
        /// m/s, centre-of-mass speed.
        speed: f64,
    },
    /// The rover has come to rest (engine).
    Rest,
    /// The centre of mass is back on the launch plane (reduced: it has no landing).
    LaunchPlane,
    /// A phase of the maneuver program starts (engine).
    PhaseStart {
        /// The phase's name (`ProgramPhase::name`).
        phase: &'static str,
    },
    /// A phase of the maneuver program ends (engine).
    PhaseEnd {
        /// The phase's name.
        phase: &'static str,
        /// J, the motor's work so far.
        motor_work: f64,
    },
    /// The motor's torque reaches a limit (engine: the phase's or the motor's).
    MotorSaturated {
        /// Which: `torque`, `speed` or `power`.
        limit: &'static str,
    },
    /// An `Extend` phase's spike motors stall: no spike moves, one held still at its force
    /// limit by an axial load beyond it (engine); the spikes hold the lengths reached.
    SpikeStalled {
        /// m, the most loaded held spike's length then.
        length: f64,
        /// N, its axial load, the force its motor would need.
        load: f64,
        /// N, the phase's force limit.
        force: f64,
    },
    /// The run's stop condition is met.
    Stop(crate::scene::Stop),
}

/// How the brake engaged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrakeEngagement {
    /// A constant torque until the flywheel stops.
    Constant {
        /// N·m.
        torque: f64,
    },
    /// Engine: the relative speed zeroed at once, keeping the spin momentum.
    Impulsive {
        /// rad/s, the body's rate about its centre of mass after it.
        body_rate: f64,
        /// J dissipated.
        brake_loss: f64,
    },
    /// Reduced: the pin's impulse gives θ̇₀ = −I_f ω_f / I_p (Eq 28).
    PinImpulse,
}

/// When and how the flywheel stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FlywheelStop {
    /// Engine: flywheel and platform locked, after this brake loss (J).
    Locked {
        /// J dissipated by the brake so far.
        brake_loss: f64,
    },
    /// Reduced: before liftoff.
    BeforeLiftoff,
    /// Reduced: in flight.
    InFlight,
}

/// The reduced model's stance at liftoff.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinLiftoff {
    /// degrees, θ.
    pub theta_deg: f64,
    /// m, y_c.
    pub y_c: f64,
}

impl EventKind {
    /// The name in `events.csv` and JSON.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::SpinUp { .. } => "spin_up",
            EventKind::QuasiStatic { .. } => "quasi_static",
            EventKind::Hold { .. } => "hold",
            EventKind::Brake(_) => "brake",
            EventKind::FlywheelStopped(_) => "flywheel_stopped",
            EventKind::Liftoff(_) => "liftoff",
            EventKind::Skip => "skip",
            EventKind::Launch { .. } => "launch",
            EventKind::Landing { .. } => "landing",
            EventKind::Touchdown { .. } => "touchdown",
            EventKind::Rest => "rest",
            EventKind::LaunchPlane => "launch_plane",
            EventKind::PhaseStart { .. } => "phase_start",
            EventKind::PhaseEnd { .. } => "phase_end",
            EventKind::MotorSaturated { .. } => "motor_saturated",
            EventKind::SpikeStalled { .. } => "spike_stalled",
            EventKind::Stop(_) => "stop",
        }
    }

    /// The data as text for a reader (empty where there is none).
    pub fn detail(&self) -> String {
        match self {
            EventKind::SpinUp {
                torque,
                flywheel_rpm,
            } => format!(
                "motor torque {} N·m towards {flywheel_rpm:.1} rpm",
                short(*torque)
            ),
            EventKind::QuasiStatic {
                friction_ratio,
                duration,
            } => format!(
                "body at rest under the motor's reaction (friction ratio {friction_ratio:.4}); \
                 {duration:.3} s of spin-up advanced in closed form"
            ),
            EventKind::Hold {
                flywheel_rpm,
                torque,
                motor_work,
                hold,
            } => format!(
                "spin-up done at {flywheel_rpm:.1} rpm (motor {} N·m, work {motor_work:.4} J); \
                 holding {hold:.4} s",
                short(*torque)
            ),
            EventKind::Brake(BrakeEngagement::Constant { torque }) => {
                format!("constant torque {} N·m", short(*torque))
            }
            EventKind::Brake(BrakeEngagement::Impulsive {
                body_rate,
                brake_loss,
            }) => format!(
                "impulsive: body rate {body_rate:.6} rad/s about the centre of mass, \
                 brake loss {brake_loss:.6} J"
            ),
            EventKind::Brake(BrakeEngagement::PinImpulse) => {
                "impulsive: the pin's impulse gives θ̇₀ = −I_f ω_f / I_p (Eq 28)".into()
            }
            EventKind::FlywheelStopped(FlywheelStop::Locked { brake_loss }) => {
                format!("brake loss {brake_loss:.6} J; locked")
            }
            EventKind::FlywheelStopped(FlywheelStop::BeforeLiftoff) => "before liftoff".into(),
            EventKind::FlywheelStopped(FlywheelStop::InFlight) => "in flight".into(),
            EventKind::Liftoff(Some(pin)) => format!(
                "F_n = 0 at θ = {:.4}°, y_c = {:.3e} m",
                pin.theta_deg, pin.y_c
            ),
            EventKind::Skip => "a tip strikes the ground before the launch".into(),
            EventKind::Launch {
                hop_speed,
                hop_angle_deg,
                skips,
            } => {
                format!("hop speed {hop_speed:.6} m/s at {hop_angle_deg:.4}° after {skips} skip(s)")
            }
            EventKind::Landing { speed } | EventKind::Touchdown { speed } => {
                format!("speed {speed:.6} m/s")
            }
            EventKind::LaunchPlane => "the centre of mass is back on the launch plane (the \
                                       reduced model has no landing)"
                .into(),
            EventKind::PhaseStart { phase } => (*phase).into(),
            EventKind::PhaseEnd { phase, motor_work } => {
                format!("{phase}; motor work {motor_work:.6} J")
            }
            EventKind::MotorSaturated { limit } => format!("at its {limit} limit"),
            EventKind::SpikeStalled {
                length,
                load,
                force,
            } => format!(
                "a spike held at {length:.6} m: an axial load of {load:.6} N needs more than the \
                 motor's {} N",
                short(*force)
            ),
            EventKind::Stop(stop) => format!("{stop:?}"),
            EventKind::Liftoff(None) | EventKind::Rest => String::new(),
        }
    }
}

/// `time_s`, `kind` (the name), `detail` (left out when empty).
impl Serialize for Event {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let detail = self.kind.detail();
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("time_s", &self.time_s)?;
        map.serialize_entry("kind", self.kind.name())?;
        if !detail.is_empty() {
            map.serialize_entry("detail", &detail)?;
        }
        map.end()
    }
}
