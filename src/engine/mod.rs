//! The rapier multibody model: hopper, brake controller, contact law, terrain, stepping.
//!
//! - **Hopper** ([`HopperBody`]): a rapier2d-f64 multibody, the platform (m − m_f, I_r − I_f,
//!   one massless segment collider per spike of `hopper.spikes`) as the free root and the
//!   flywheel (m_f, I_f) on a revolute joint at the centre of mass; rapier's default joint
//!   damping zeroed, no sleeping, `length_unit` = l. Gravity is not rapier's: the engine gives
//!   it in two half kicks around each rapier step, which makes a ballistic flight exact at any
//!   step (semi-implicit Euler alone would be off by ½ g dt t).
//! - **Ground and contact** ([`Ground`], [`contact`]): no ground collider; each step every tip is
//!   projected on the ground, and the engine's own law (unilateral K δ + C δ̇ or Hunt–Crossley,
//!   Coulomb friction with a stick-spring anchor) is applied with `add_force_at_point`.
//! - **Brake controller** ([`BrakePhase`]): spin-up (motor torque on the flywheel, reaction on
//!   the body; once the body is quasi-static the rest of the build-up is advanced in closed
//!   form: ω̇_f = τ / I_f with the body held by its stance springs, checked against friction),
//!   hold, brake (`Impulsive`: the relative speed zeroed at once keeping the spin momentum;
//!   `Constant`: the joint's dry friction at τ̄ until the relative speed is zero), then locked
//!   (a friction far beyond any torque). Every transition is an [`crate::Event`].
//! - **Stepping** ([`Engine::step`]): `simulation.dt` while a tip touches or a torque acts; in free
//!   flight the longest step in which no tip can reach the ground (bounds from the tips' and
//!   the body's speeds), up to `simulation.flight_dt`, shrinking to `dt` on the approach, so
//!   the touchdown falls within a contact step and is interpolated there.
//! - **Events** (times from the brake): *liftoff* when the ground's last push falls to zero
//!   (the uncut law's zero crossing, as the reduced model's F_n = 0), counted once every tip is
//!   out of the ground (a push the damper's cut-off zeroes for a step while a tip is still in is
//!   no flight), *touchdown* when a tip then reaches the ground. The *launch* is the liftoff of the first flight in which, once the
//!   brake has stopped, every tip rises half a spike length above the ground, or that lasts over
//!   2 s (a body the brake still spins sweeps its tips clear and strikes again); touchdowns between the
//!   first liftoff and the launch are *skips*; after it, *landing* and *touchdown*s, with
//!   *bounces* the liftoffs after the landing. *Rest*: speed < 1e-4 m/s and rate < 1e-3 rad/s
//!   in contact for 1 s.
//! - **Energy ledger** ([`Ledger`]): kinetic, potential, spring (normal and stick springs),
//!   and the losses to the dampers (including the cut-off), to sliding and to the brake, less
//!   the motor's work; each loss is its force's work over the step at the step's mean velocity,
//!   which is exact for semi-implicit Euler under constant forces, so the sum stays constant to
//!   the springs' O(dt²) per step. A run whose sum grows (or whose dampers give energy back, an
//!   explicit step past its stability bound) stops with [`SimError::Unstable`].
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

pub mod contact;
mod hopper;
mod run;

pub use contact::{ContactModel, TipContact, TipForce};
pub use hopper::{HopperBody, HopperState, spike_angles};
pub use run::{BrakePhase, Engine, Ledger, StepKind, TRAJECTORY_COLUMNS};
pub use terrain::{Ground, SurfaceQuery};

use crate::common::terrain;
use crate::scene::Scene;
use crate::{RunOutput, SimError};

/// Simulates `scene` from the brake (or the build-up) to its stop condition.
///
/// Summary keys (DESIGN.md §4) plus the engine's own: the first liftoff, the skips (tip
/// touchdowns between the first liftoff and the launch), every touchdown after the launch,
/// bounces, rest, the largest friction ratio and whether the stance slipped. The launch is the
/// liftoff of the first flight that carries the hop: one in which, once the brake has stopped,
/// every tip rises at least half a spike length above the ground, or that lasts longer than 2 s.
pub fn simulate(scene: &Scene) -> Result<RunOutput, SimError> {
    Engine::new(scene)?.run()
}
