//! A maneuver program and the flywheel motor's limits in SI units, made only by
//! `Scene::program` and `Scene::motor_limits` (the scene's rpm and degrees converted there).

/// The flywheel motor's limits; infinity where the scene sets none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorLimits {
    /// N·m, the largest torque.
    pub max_torque: f64,
    /// rad/s, the flywheel's largest speed relative to the body.
    pub max_speed: f64,
    /// W, the largest mechanical power |τ ω_rel|.
    pub max_power: f64,
}

/// One phase of a program (see `scene::Phase`), in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProgramPhase {
    /// Motor torque (N·m) until the relative speed (rad/s, magnitude) is reached.
    SpinUp {
        /// rad/s.
        speed: f64,
        /// N·m.
        torque: f64,
    },
    /// The brake: None impulsive, Some(τ̄) N·m constant.
    Brake(Option<f64>),
    /// Attitude control in flight to `target`, at most `max_torque` N·m.
    AttitudeHold {
        /// Where to land.
        target: AttitudeGoal,
        /// N·m.
        max_torque: f64,
    },
    /// Until rest.
    WaitRest,
    /// Until every tip is clear of the ground.
    WaitFlight,
    /// A roll over the forward (`true`) or rear stance tip.
    Tumble {
        /// Over the forward tip.
        forward: bool,
    },
    /// Forward rolls until the rover rests on a hop stance.
    SelfRight,
    /// The spikes' lengths driven toward a length at a speed and force limit.
    Extend(Extension),
}

/// The attitude an attitude hold aims at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AttitudeGoal {
    /// rad, the body's rotation from upright, or an equivalent turn (mod 2π).
    Angle(f64),
    /// Two spikes symmetric about the ground normal at the predicted landing point.
    LandingPose,
}

impl ProgramPhase {
    /// The phase's name in events.
    pub fn name(&self) -> &'static str {
        match self {
            ProgramPhase::SpinUp { .. } => "spin_up",
            ProgramPhase::Brake(_) => "brake",
            ProgramPhase::AttitudeHold { .. } => "attitude_hold",
            ProgramPhase::WaitRest => "wait_rest",
            ProgramPhase::WaitFlight => "wait_flight",
            ProgramPhase::Tumble { forward: true } => "tumble_forward",
            ProgramPhase::Tumble { forward: false } => "tumble_backward",
            ProgramPhase::SelfRight => "self_right",
            ProgramPhase::Extend(_) => "extend",
        }
    }
}

/// An `Extend` phase's command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extension {
    /// m, the length to reach.
    pub length: f64,
    /// m/s, the motor's speed limit along the spike.
    pub speed: f64,
    /// N, each spike's motor force limit.
    pub force: f64,
}
