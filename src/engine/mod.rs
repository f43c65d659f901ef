//! The rapier multibody model: a hopper in a rapier world (the engine's own, [`World`], or a
//! rapier user's, [`Hopper`]), driven by stages that [`Engine::step`] calls in a fixed order,
//! each in its own file with its own state (rapier's `pipeline/` is the model):
//!
//! | file | stage | owns |
//! | --- | --- | --- |
//! | `stance.rs` | initial pose | static equilibrium on the two stance springs |
//! | `spin_up.rs` | spin-up (optional, t < 0) | motor torque, the closed-form quasi-static advance |
//! | `brake.rs` | brake controller | [`BrakePhase`]: hold → brake → locked; the stop time |
//! | `stepper.rs` | stepper | step-size policy, the adaptive landing step; [`StepKind`] |
//! | `hopper.rs` | (links) | [`HopperBody`]: the multibody and its colliders in the world's sets, its state between steps |
//! | `world.rs` | (world) | [`World`]: the engine's own sets and pipeline; [`terrain_collider`] |
//! | `neighbours.rs` | neighbours | contacts with the world's other bodies (query pipeline, parry), their reactions |
//! | `plugin.rs` | [`Hopper`] | the engine in a rapier user's world: `before_step`, `after_step` |
//! | `contacts.rs` | contacts | per-point contact state and forces; the per-step contact summary; the step's impulses; what the other stages read of them |
//! | `spike.rs` | spikes | `Spike`: each spike's direction, length motor, suspension travel and tip in one place; the drive's command over them |
//! | `body.rs` | (geometry) | the disk, the shafts and a tip's shaft stretch against the terrain |
//! | `ledger.rs` | ledger | [`Ledger`] and the stability check with its own baseline |
//! | `tracker.rs` | tracker | liftoff, skips, launch, landing, touchdowns, bounces, rest |
//! | `recorder.rs` | recorder | trajectory rows from the values it is handed; [`TRAJECTORY_COLUMNS`] |
//! | `attitude.rs` | (program) | a pose's touchdown on the ballistic arc, spike pairs, the tumble's pivot |
//! | `control.rs` | program (optional) | `maneuver.program`'s phases after the brake; the attitude law, the tumble; the view of a step it reads (`ProgramView`) and its `Command` |
//! | `run/maneuver.rs` | (program) | the program's view of a step built, its command applied to the flywheel joint, the spikes' lengths moved |
//! | `motor.rs` | (motor) | a torque cut to `maneuver.motor`'s limits |
//! | `spike_drive.rs` | (spikes) | a spike's length motor (`Extend`): its bounds, its active set in the contact solve |
//! | `suspension.rs` | (spikes) | a spike's spring–damper: its travel, its series rows in the contact solve |
//! | `righting.rs` | (program) | the rest pose, a self-right's tipping torque from statics |
//! | `run/report.rs` | report | accessors, the run loop, the summary and the run's output |
//! | `run.rs` | [`Engine`] | the stages and [`Engine::step`], which calls them in order; the plugin's `before_user_step` and `after_user_step`; its fields private to it and `run/` |
//! | `run/setup.rs` | (start) | [`Engine::new`], `Engine::spawn`: the stance, every stage made, the first row |
//!
//! One step, five stages: `engage` (the brake at t = 0; the spin-up advanced in closed form
//! once quasi-static) → `plan` (`dt` in contact or under torque, longer in free flight,
//! landing on t = 0 and a `Time` stop) → `apply_forces` (the tips' impulses, the other bodies'
//! contacts, the motor's torque, gravity's opening half kick) → the world's rapier step →
//! `finish` (the closing half kick, the contacts evaluated, the ledger booked and checked,
//! rows inside a flight step, brake controller, tracker, program, a row if due).
//!
//! - **Hopper** ([`HopperBody`]): a rapier2d-f64 multibody, the platform (m − m_f, I_r − I_f)
//!   as the free root and the flywheel (m_f, I_f) on a revolute joint at the centre of mass;
//!   rapier's default joint damping zeroed, no sleeping, gravity scale 0 (the engine's half
//!   kicks). The spikes (`spike.rs`: each one's length, motor and suspension) end in
//!   body-frame tip points with a collider each, placed at each step's start
//!   ([`HopperBody::placed_tips`]; and the disk and shafts with a body radius), in no
//!   narrow-phase pair: other bodies find them through rapier's query pipeline
//!   ([`BodyContact`]).
//! - **Ground and contact** ([`Ground`], [`contact`]): the ground is a collider for the world's
//!   other bodies ([`terrain_collider`]); the hopper's own contact with it is exact: each step
//!   every tip is projected on the ground, and the engine's own law (unilateral K δ + C δ̇ or Hunt–Crossley,
//!   Coulomb friction with a stick-spring anchor) is applied as a force at the tip: explicitly
//!   at `simulation.dt` through the stride, linearly implicitly after the launch (one 3 × 3
//!   solve of the tips' impulses, `contacts.rs`) with the adaptive landing step (`stepper.rs`).
//! - **Energy ledger** ([`Ledger`]): kinetic, potential, spring (normal and stick springs),
//!   and the losses to the dampers (including the cut-off), to sliding and to the brake, less
//!   the motor's work; each loss is the work of the impulse the step applied at the step's mean
//!   velocity, which is exact for semi-implicit Euler under constant forces (the tangential
//!   work less the stick spring's energy change), so the sum moves only by the normal spring's
//!   step error, O(h). A run whose sum grows beyond its value at the start (or whose explicit
//!   dampers give energy back, a step past its stability bound) stops with
//!   [`SimError::Unstable`].
//! - **Events** ([`crate::EventKind`], times from the brake): see `tracker.rs` for liftoff,
//!   skip, launch, landing, touchdown and rest; the brake controller and the spin-up add theirs.
//! - **Guards** ([`Engine::run_to_stop`]): a rest without a launch is [`SimError::NoHop`] (but
//!   for a `Time` stop); more than [`MAX_STEPS`] steps or [`MAX_ROWS`] trajectory rows is
//!   [`SimError::Limit`]; `simulation.max_time` is [`SimError::Timeout`].
//!
//! What the engine shows against the rigid pin (`examples/engine_compliance.rs`): an impulsive
//! brake, far faster than the contact's time scale √(m/K) ≈ 15 ms, first spins the body about
//! its centre of mass at I_f ω_f / I_r; the tip then strikes the ground and the hop is what that
//! impact makes of it: −0.1 % in speed at 45° when the tip slides (μ = 1), +0.9 % at 42.5° when
//! it sticks (μ = 10), at K = 1e4, C = 1e3. It tends to the pin as the contact stiffens with a
//! plastic impact (C ∝ √K: +0.29 % at 45.05° for K = 1e6) or as the brake slows.
//!
//! A run at a glance: spin-up (optional, negative times) → hold → brake → stride → first
//! liftoff → skips → launch → flight → landing → bounces → rest.

mod attitude;
mod body;
mod brake;
pub mod contact;
mod contacts;
mod control;
mod hopper;
mod ledger;
mod motor;
mod neighbours;
mod plugin;
mod recorder;
mod righting;
mod run;
mod spike;
mod spike_drive;
mod spin_up;
mod stance;
mod stepper;
mod suspension;
mod tracker;
mod world;

pub use brake::BrakePhase;
pub use contact::{ContactModel, TipContact, TipForce};
pub use control::REACH_SHARE;
pub use hopper::{HOPPER_PART, HopperBody, HopperHandles, HopperState, Sets, spike_angles};
pub use ledger::Ledger;
pub use neighbours::BodyContact;
pub use plugin::Hopper;
pub use recorder::{MAX_ROWS, TRAJECTORY_COLUMNS};
pub use run::Engine;
pub use run::MAX_STEPS;
pub use stepper::StepKind;
pub use terrain::{Ground, SurfaceQuery};
pub use world::{World, terrain_collider};

use crate::common::terrain;
use crate::scene::Scene;
use crate::{RunOutput, SimError};

/// Simulates `scene` from the brake (or the build-up) to its stop condition.
///
/// Summary keys (the book's reference of them) plus the engine's own: the first liftoff, the skips (tip
/// touchdowns between the first liftoff and the launch), every touchdown after the launch,
/// bounces, rest, the largest friction ratio and whether the stance slipped. The launch is the
/// liftoff of the first flight that carries the hop: one in which, once the brake has stopped,
/// every tip rises at least half a spike length above the ground, or that lasts longer than 2 s.
pub fn simulate(scene: &Scene) -> Result<RunOutput, SimError> {
    Engine::new(scene)?.run()
}

/// The paper's rover (Table 1 on flat Phobos, `scenes/hedgehog_phobos.ron`) with the
/// `overrides` (`PATH=RON`), for the stages' unit tests.
#[cfg(test)]
pub(crate) fn paper_rover(overrides: &[&str]) -> Scene {
    let text = include_str!("../../scenes/hedgehog_phobos.ron");
    let overrides: Vec<crate::scene::Override> = overrides
        .iter()
        .map(|o| crate::scene::Override::parse(o).expect("a valid override"))
        .collect();
    crate::scene::SceneFile::from_ron(text, "hedgehog_phobos.ron")
        .and_then(|f| f.prepare(&overrides, "hedgehog_phobos.ron"))
        .expect("the repository's scene is valid")
}
