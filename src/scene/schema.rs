//! The scene contract (the book's *Scene files*): every field a scene file may hold, with its default.
//!
//! Units: SI, except angles in degrees (`*_deg`) and the flywheel speed in rpm, as people
//! think in them. They become SI in `Scene::params` only, never in the models.
//!
//! These types are what serde reads and what `--set` edits; nothing here is checked. The
//! models take a [`super::Scene`], which only [`SceneFile::prepare`] and its kin make.

pub use crate::common::terrain::generated::{Boulders, Roughness};
use serde::{Deserialize, Serialize};

/// A whole scene file: the hopper, where it stands, what it does, and how to simulate it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Scene")]
pub struct SceneFile {
    /// A label for outputs.
    #[serde(default = "default_name")]
    pub name: String,
    /// The rover (paper Table 1).
    pub hopper: Hopper,
    /// Gravity, slope, terrain and contact.
    pub environment: Environment,
    /// The flywheel speed and the brake; may be left out of a scene that starts in flight
    /// (`environment.start_height`), which needs neither (the default: flywheel at rest).
    #[serde(default)]
    pub maneuver: Maneuver,
    /// Formulation, initial state, steps, stop condition.
    #[serde(default)]
    pub simulation: Simulation,
}

fn default_name() -> String {
    "scene".to_string()
}

/// The rover: a disk with spikes and one flywheel at its centre of mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hopper {
    /// kg, total, flywheel included (m).
    pub mass: f64,
    /// kg·m², total about the centre of mass with the flywheel locked (the paper's I_r).
    pub inertia: f64,
    /// kg·m², the flywheel alone (I_f).
    pub flywheel_inertia: f64,
    /// m, centre of mass to spike tip (l).
    pub spike_length: f64,
    /// degrees, α: each stance spike from the body's down axis.
    pub spike_angle_deg: f64,
    /// Layout of the spikes around the body.
    #[serde(default)]
    pub spikes: SpikeLayout,
    /// m, Some(r): the body is a disk of radius r about the centre of mass, and it and each
    /// spike's shaft (from the disk's rim to the tip) touch the terrain as the tips do (engine
    /// model); None: the tips alone touch it.
    #[serde(default)]
    pub body_radius: Option<f64>,
    /// Some: each spike is a massless spring–damper along its own axis in series with its
    /// tip's ground contact (engine model); None: rigid spikes.
    #[serde(default)]
    pub spike_suspension: Option<SpikeSuspension>,
}

/// A spike's suspension: the tip slides along the spike's axis towards the body by x, from 0
/// (full extension, where the preload holds it) to `stroke` (the stop), against the axial
/// force P + k x + c ẋ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpikeSuspension {
    /// N/m, k.
    pub stiffness: f64,
    /// N·s/m, c.
    pub damping: f64,
    /// m, the travel from full extension to the stop.
    pub stroke: f64,
    /// N, P: the axial force below which the spike stays at full extension.
    pub preload: f64,
}

/// Where the spikes point, in the body frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum SpikeLayout {
    /// Four spikes at ±α about the down axis and ±α about the up axis (the Hedgehog's cut).
    #[default]
    Rhombus,
    /// Spikes at the given angles in degrees, measured counterclockwise from the body's down
    /// axis; the stance pair is the one at ±`spike_angle_deg`, which must be in the list.
    Custom(Vec<f64>),
}

/// The body the rover stands on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// m/s², magnitude of the surface gravity (g).
    pub gravity: f64,
    /// degrees, β, signed: > 0 when the terrain rises towards +x (the hop direction).
    #[serde(default)]
    pub slope_deg: f64,
    /// Shape of the ground, tilted as a whole by `slope_deg`.
    #[serde(default)]
    pub terrain: Terrain,
    /// Spike-tip contact law.
    pub contact: Contact,
    /// m, where the hopper stands along the terrain's x axis (before the tilt), engine model.
    #[serde(default)]
    pub start_x: f64,
    /// m, Some(h): start in flight (engine model), the centre of mass h above the ground under
    /// it at `start_x`, with no brake and the flywheel locked at rest; None: at rest on the
    /// stance spikes, the brake about to engage.
    #[serde(default)]
    pub start_height: Option<f64>,
    /// m/s, (vx, vy): the centre of mass's velocity at a start in flight.
    #[serde(default)]
    pub start_velocity: (f64, f64),
    /// degrees, counterclockwise: the body's rotation at a start in flight from the upright
    /// stance attitude (the stance pair symmetric about the terrain's normal, tilted by β).
    #[serde(default)]
    pub start_angle_deg: f64,
    /// rad/s, counterclockwise: the body's rate at a start in flight.
    #[serde(default)]
    pub start_rate_radps: f64,
}

/// The ground's shape in the terrain frame (x along the unslanted ground, y up), tilted by β.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum Terrain {
    /// The line y = 0.
    #[default]
    Plane,
    /// Straight segments through the points (m), x increasing.
    Polyline(Vec<(f64, f64)>),
    /// Heights (m) read from a CSV file at a fixed spacing (m), the first at x = 0.
    Heightfield {
        /// CSV file of heights, relative to the scene file.
        file: String,
        /// m between samples.
        spacing: f64,
    },
    /// One seeded realization of a rough surface with boulders, sampled every
    /// `spacing` m from x = 0 to the multiple of `spacing` nearest `length`; generated when the
    /// scene is loaded (`common::terrain::generated`), then a heightfield like `Heightfield`'s.
    Generated {
        /// m, the profile's length from x = 0 (flat beyond its ends, like a heightfield).
        length: f64,
        /// m between samples, > 0; at most `generated::MAX_INTERVALS` intervals.
        spacing: f64,
        /// Seed of the realization: the same seed gives the same profile, bit for bit.
        seed: u64,
        /// The self-affine rough surface; None: flat between the boulders.
        #[serde(default)]
        roughness: Option<Roughness>,
        /// The boulder field; None: no boulders.
        #[serde(default)]
        boulders: Option<Boulders>,
    },
}

/// Normal spring-damper and Coulomb friction at a spike tip (paper Eq 21).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// N/m, K.
    pub stiffness: f64,
    /// N·s/m, C (Kelvin–Voigt); with `law: HuntCrossley`, N·s/m² (F = K δ + C δ δ̇).
    pub damping: f64,
    /// Coulomb μ, ≥ 0.
    pub friction: f64,
    /// The normal force law.
    #[serde(default)]
    pub law: ContactLaw,
    /// Some(e): derive the damping from a coefficient of restitution e in (0, 1] instead of
    /// `damping` (engine model only; the reduced model keeps `damping`).
    #[serde(default)]
    pub restitution: Option<f64>,
}

/// How the normal force depends on penetration δ and its rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ContactLaw {
    /// F_n = K δ + C δ̇ (paper Eq 21), cut at zero: it never pulls.
    #[default]
    KelvinVoigt,
    /// F_n = K δ + C δ δ̇: damping vanishes with penetration, no force jump at touchdown.
    HuntCrossley,
}

/// The hop command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Maneuver {
    /// rpm, ≥ 0, flywheel speed relative to the body when the brake engages.
    pub flywheel_rpm: f64,
    /// How the flywheel is stopped.
    pub brake: Brake,
    /// Some(torque, N·m): simulate the build-up phase with this motor torque (engine model);
    /// must stay below τ_min (Eq 6).
    #[serde(default)]
    pub spin_up: Option<f64>,
    /// s, hold after the spin-up before the brake engages (engine model, with `spin_up`).
    #[serde(default = "default_hold")]
    pub hold_s: f64,
    /// The flywheel motor's limits (engine model); the default has none.
    #[serde(default)]
    pub motor: Motor,
    /// Phases run in order once the hop's brake has locked the flywheel (engine model); None:
    /// the hop alone, as without a program.
    #[serde(default)]
    pub program: Option<Vec<Phase>>,
}

/// The flywheel motor: limits on what it can give (each None: no limit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    /// N·m, > 0, the largest torque.
    #[serde(default)]
    pub max_torque: Option<f64>,
    /// rpm, > 0, the flywheel's largest speed relative to the body: no torque drives it faster.
    #[serde(default)]
    pub max_rpm: Option<f64>,
    /// W, > 0, the largest mechanical power |τ ω_rel| it gives.
    #[serde(default)]
    pub max_power: Option<f64>,
}

/// One phase of a maneuver program, with its end condition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Phase {
    /// The motor drives the flywheel at `torque` N·m (< τ_min, Eq 6: the body stays on its
    /// stance) until it turns at `rpm` relative to the body, in the hop's sense.
    SpinUp {
        /// rpm, > 0.
        rpm: f64,
        /// N·m, > 0.
        torque: f64,
    },
    /// The brake engages; ends when the flywheel is locked.
    Brake(Brake),
    /// In flight, the motor turns the body to `target` by touchdown, its torque at most
    /// `max_torque` N·m (and the motor's limits); ends at touchdown, the flywheel then free.
    AttitudeHold {
        /// The attitude to land in.
        target: AttitudeTarget,
        /// N·m, > 0.
        max_torque: f64,
    },
    /// Ends once the rover is at rest (the rest test of the landing).
    WaitRest,
    /// Ends once the rover is in flight, every tip half a spike length clear of the ground
    /// (where an attitude hold starts to act): e.g. before an `Extend` meant for the flight.
    WaitFlight,
    /// Rolls the rover over its forward (or rear) stance tip onto the next stance pair: the
    /// motor's reaction tips it up to the balance point, it falls onto the next pair, then the
    /// flywheel is slowed below τ_min (Eq 6) and locked; ends at rest.
    Tumble {
        /// Which way.
        direction: Direction,
    },
    /// From rest, forward tumbles until the rover rests on a hop stance (two spikes 2α apart:
    /// the stance pair or its mirror), none if it already does; an error naming the torque
    /// when the motor cannot tip the body; ends at rest.
    SelfRight,
    /// Drives every spike's length from the centre of mass toward `length` m, each spike's
    /// motor running at `speed` m/s while its axial load is below `force` N and pushing with
    /// `force` as fast as the load lets it at the limit (engine model; a suspension's spring
    /// base and a body's shafts move with it). Self-locking: a load never drives a spike back,
    /// and a spike holds its length wherever it stops. Ends once every spike is at the length,
    /// or when no spike can move, one held at its limit (a `spike_stalled` event). The analytic
    /// and reduced models keep `hopper.spike_length`.
    Extend {
        /// m, in (0, 2 × `hopper.spike_length`), beyond `hopper.body_radius` and the
        /// suspension's stroke.
        length: f64,
        /// m/s, > 0.
        speed: f64,
        /// N, > 0, per spike.
        force: f64,
    },
}

/// The attitude an [`Phase::AttitudeHold`] lands in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum AttitudeTarget {
    /// degrees, the body's rotation from upright (counterclockwise), or the nearest
    /// equivalent turn.
    Angle(f64),
    /// Two spikes symmetric about the ground normal at the predicted landing point (the
    /// ballistic arc met with the terrain).
    LandingPose,
}

/// The sense of a [`Phase::Tumble`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    /// Over the forward (+x) stance tip.
    Forward,
    /// Over the rear stance tip.
    Backward,
}

fn default_hold() -> f64 {
    1.0
}

/// No maneuver: the flywheel at rest, so nothing to brake (a scene that starts in flight).
impl Default for Maneuver {
    fn default() -> Self {
        Maneuver {
            flywheel_rpm: 0.0,
            brake: Brake::Impulsive,
            spin_up: None,
            hold_s: default_hold(),
            motor: Motor::default(),
            program: None,
        }
    }
}

/// The brake that transfers the flywheel's momentum to the body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Brake {
    /// The relative speed is zeroed at once (paper §3.1).
    Impulsive,
    /// A constant torque (N·m) opposing the relative speed until it is zero, then locked (§3.2).
    Constant {
        /// N·m, τ̄ > 0.
        torque: f64,
    },
}

/// Settings of the simulation, not of the physics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Reduced model only: the paper's equations or the coupled platform + flywheel.
    #[serde(default)]
    pub formulation: Formulation,
    /// m; None: static equilibrium, δ = m g cos β / K; the paper: Some(1.0e-4).
    #[serde(default)]
    pub initial_penetration: Option<f64>,
    /// s, the engine's step while a tip can reach the terrain.
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// s, the engine's largest step in flight, when no tip can reach the terrain.
    #[serde(default = "default_flight_dt")]
    pub flight_dt: f64,
    /// When a run ends.
    #[serde(default)]
    pub stop: Stop,
    /// Reduced model: the integrator.
    #[serde(default)]
    pub integrator: Integrator,
    /// Reduced model: relative error tolerance per step.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Reduced model: absolute error tolerance per step (SI units of each state).
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// s, spacing of trajectory CSV rows; None: a sensible rate for the model.
    #[serde(default)]
    pub output_interval: Option<f64>,
    /// s of simulated time after which a run stops with an error.
    #[serde(default = "default_max_time")]
    pub max_time: f64,
}

fn default_dt() -> f64 {
    1.0e-4
}
fn default_flight_dt() -> f64 {
    1.0
}
fn default_rtol() -> f64 {
    1.0e-8
}
fn default_atol() -> f64 {
    1.0e-10
}
fn default_max_time() -> f64 {
    3600.0
}

impl Default for Simulation {
    fn default() -> Self {
        Simulation {
            formulation: Formulation::default(),
            initial_penetration: None,
            dt: default_dt(),
            flight_dt: default_flight_dt(),
            stop: Stop::default(),
            integrator: Integrator::default(),
            rtol: default_rtol(),
            atol: default_atol(),
            output_interval: None,
            max_time: default_max_time(),
        }
    }
}

/// The two formulations of the reduced model (the book's *Conventions and corrected equations*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Formulation {
    /// Inertia about the tip is I_p throughout; the brake acts for Δt = I_f ω_f / τ̄ (Eq 14).
    Paper,
    /// Platform (I_r − I_f) and flywheel (I_f) apart; the brake opposes their relative speed.
    #[default]
    Coupled,
}

/// Integrators of the reduced model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Integrator {
    /// Stiffly accurate linearly implicit Rosenbrock method, suited to the stiff contact.
    #[default]
    Rosenbrock,
    /// Explicit Dormand–Prince 5(4), the baseline (the paper's fifth-order Runge–Kutta).
    DormandPrince,
}

/// Stop conditions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum Stop {
    /// At the end of the stride.
    Liftoff,
    /// When a spike first touches the ground after the launch.
    #[default]
    FirstTouchdown,
    /// Speed < 1e-4 m/s and rate < 1e-3 rad/s, in contact, for 1 s.
    Rest,
    /// After this many seconds.
    Time(f64),
}
