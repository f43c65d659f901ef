//! The rapier multibody model: hopper, brake controller, contact law, terrain, stepping.
//!
//! The hopper is a rapier2d-f64 multibody ([`HopperBody`]); the ground is not a rapier collider
//! but a [`Ground`] the engine's own contact law ([`contact`]) pushes against, so K, C and μ are
//! the scene's. [`Engine`] steps it: at `simulation.dt` while a tip can touch the ground, with
//! steps up to `simulation.flight_dt` in free flight (gravity applied in half kicks around each
//! rapier step, which makes the ballistic flight exact at any step), and the quasi-static part
//! of a simulated build-up in closed form. [`simulate`] runs a scene to its stop condition and
//! gives the [`RunOutput`].
//!
//! A run at a glance (times from the brake's engagement):
//! spin-up (optional, negative times) → hold → brake → stride → first liftoff → skips → launch
//! → flight → touchdown → bounces → rest.

pub mod contact;
mod hopper;
mod run;
pub mod terrain;

pub use contact::{ContactModel, TipContact, TipForce};
pub use hopper::{HopperBody, HopperState, spike_angles};
pub use run::{BrakePhase, Engine, Ledger, StepKind, TRAJECTORY_COLUMNS};
pub use terrain::{Ground, SurfaceQuery};

use crate::scene::Scene;
use crate::{RunOutput, SimError};

/// Simulates `scene` from the brake (or the build-up) to its stop condition.
///
/// Summary keys (DESIGN.md §4) plus the engine's own: the first liftoff, the skips (tip
/// touchdowns between the first liftoff and the launch), every touchdown after the launch,
/// bounces, rest, the largest friction ratio and whether the stance slipped. The launch is the
/// liftoff of the first flight that carries the hop: one in which every tip rises at least
/// half a spike length above the ground, or that lasts longer than 2 s.
pub fn simulate(scene: &Scene) -> Result<RunOutput, SimError> {
    Engine::new(scene)?.run()
}
