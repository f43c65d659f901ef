//! `Scene::params`: the one place where the scene's degrees and rpm become radians and rad/s,
//! and where the spike layout becomes body-frame directions ([`Scene::spike_directions`]).

use super::{AttitudeTarget, Brake, Direction, Hopper, Phase, Scene, SpikeLayout};
use crate::common::terrain::Ground;
use crate::common::{AttitudeGoal, Extension, MotorLimits, Params, ProgramPhase, rpm_to_radps};
use glam::DVec2;

/// A start in flight (`environment.start_height` and the other `start_*` fields), in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightStart {
    /// m, the centre of mass above the ground under it.
    pub height: f64,
    /// m/s, the centre of mass's velocity.
    pub velocity: DVec2,
    /// rad, the platform's angle in the world: β + `start_angle_deg` (0: the body's down axis
    /// along gravity).
    pub angle: f64,
    /// rad/s, the body's rate, counterclockwise.
    pub rate: f64,
}

/// The unit vector `deg` degrees from straight up (+y) towards +x: a drop's impact and
/// rebound directions (`study::Drop`) in SI.
pub fn direction_from_up_deg(deg: f64) -> DVec2 {
    let a = deg.to_radians();
    DVec2::new(a.sin(), a.cos())
}

impl FlightStart {
    /// m, the centre of mass in the world: `height` above the surface point at the terrain
    /// abscissa `start_x`.
    pub fn centre(&self, ground: &Ground, start_x: f64) -> DVec2 {
        ground.surface_at(start_x).0 + DVec2::new(0.0, self.height)
    }
}

/// Two spike angles in degrees name the same spike when closer than this.
const SAME_SPIKE_DEG: f64 = 1e-9;

impl Scene {
    /// The scene's physics in SI units.
    pub fn params(&self) -> Params {
        let h = &self.hopper;
        let e = &self.environment;
        Params {
            mass: h.mass,
            inertia: h.inertia,
            flywheel_inertia: h.flywheel_inertia,
            spike_length: h.spike_length,
            spike_angle: h.spike_angle_deg.to_radians(),
            slope: e.slope_deg.to_radians(),
            gravity: e.gravity,
            stiffness: e.contact.stiffness,
            damping: e.contact.damping,
            friction: e.contact.friction,
            flywheel_speed: rpm_to_radps(self.maneuver.flywheel_rpm),
            brake_torque: match self.maneuver.brake {
                Brake::Impulsive => None,
                Brake::Constant { torque } => Some(torque),
            },
        }
    }

    /// The start in flight, if `environment.start_height` is given.
    pub fn flight_start(&self) -> Option<FlightStart> {
        let e = &self.environment;
        Some(FlightStart {
            height: e.start_height?,
            velocity: DVec2::new(e.start_velocity.0, e.start_velocity.1),
            angle: e.slope_deg.to_radians() + e.start_angle_deg.to_radians(),
            rate: e.start_rate_radps,
        })
    }

    /// Why the `model` of the stance (analytic, reduced) does not apply: a start in flight,
    /// which the engine alone simulates; None for a stance start.
    pub fn stance_only(&self, model: &str) -> Option<String> {
        let h = self.environment.start_height?;
        Some(format!(
            "environment.start_height = Some({h}): a start in flight has no stride, and the \
             {model} model simulates only the stride from the stance; use --model engine"
        ))
    }

    /// The note of a model whose spikes are rigid (the analytic and reduced models) on a
    /// scene with `hopper.spike_suspension`, which only the engine simulates.
    pub fn rigid_spikes_note(&self, model: &str) -> Option<String> {
        self.hopper.spike_suspension.map(|_| {
            format!(
                "the {model} model's spikes are rigid: hopper.spike_suspension is simulated \
                 by the engine only (--model engine)"
            )
        })
    }

    /// The flywheel motor's limits in SI units (infinite where the scene sets none).
    pub fn motor_limits(&self) -> MotorLimits {
        let m = &self.maneuver.motor;
        MotorLimits {
            max_torque: m.max_torque.unwrap_or(f64::INFINITY),
            max_speed: m.max_rpm.map_or(f64::INFINITY, rpm_to_radps),
            max_power: m.max_power.unwrap_or(f64::INFINITY),
        }
    }

    /// The maneuver program in SI units (empty without one).
    pub fn program(&self) -> Vec<ProgramPhase> {
        let phase = |p: &Phase| match *p {
            Phase::SpinUp { rpm, torque } => ProgramPhase::SpinUp {
                speed: rpm_to_radps(rpm),
                torque,
            },
            Phase::Brake(Brake::Impulsive) => ProgramPhase::Brake(None),
            Phase::Brake(Brake::Constant { torque }) => ProgramPhase::Brake(Some(torque)),
            Phase::AttitudeHold { target, max_torque } => ProgramPhase::AttitudeHold {
                target: match target {
                    AttitudeTarget::Angle(deg) => AttitudeGoal::Angle(deg.to_radians()),
                    AttitudeTarget::LandingPose => AttitudeGoal::LandingPose,
                },
                max_torque,
            },
            Phase::WaitRest => ProgramPhase::WaitRest,
            Phase::WaitFlight => ProgramPhase::WaitFlight,
            Phase::SelfRight => ProgramPhase::SelfRight,
            Phase::Extend {
                length,
                speed,
                force,
            } => ProgramPhase::Extend(Extension {
                length,
                speed,
                force,
            }),
            Phase::Tumble { direction } => ProgramPhase::Tumble {
                forward: direction == Direction::Forward,
            },
        };
        self.maneuver.program.iter().flatten().map(phase).collect()
    }

    /// rad, every spike's direction in the body frame, counterclockwise from the body's down
    /// axis, the stance pair first: +α (forward when the body stands upright), −α, then the
    /// rest of `hopper.spikes`.
    pub fn spike_directions(&self) -> Vec<f64> {
        spike_directions_deg(&self.hopper)
            .into_iter()
            .map(f64::to_radians)
            .collect()
    }
}

/// Spike directions in degrees counterclockwise from the body's down axis, the stance pair
/// first (+α, −α), then the rest of the layout: `Rhombus` adds 180° ∓ α, `Custom` its other
/// angles in the file's order.
fn spike_directions_deg(h: &Hopper) -> Vec<f64> {
    let a = h.spike_angle_deg;
    let mut deg = vec![a, -a];
    match &h.spikes {
        SpikeLayout::Rhombus => deg.extend([180.0 - a, 180.0 + a]),
        SpikeLayout::Custom(list) => deg.extend(
            list.iter()
                .copied()
                .filter(|x| (x - a).abs() > SAME_SPIKE_DEG && (x + a).abs() > SAME_SPIKE_DEG),
        ),
    }
    deg
}

/// Whether a `Custom` layout holds the stance pair ±α (a `Rhombus` always does).
pub(super) fn has_stance_pair(h: &Hopper) -> bool {
    match &h.spikes {
        SpikeLayout::Rhombus => true,
        SpikeLayout::Custom(list) => {
            let has = |x: f64| list.iter().any(|a| (a - x).abs() < SAME_SPIKE_DEG);
            has(h.spike_angle_deg) && has(-h.spike_angle_deg)
        }
    }
}
