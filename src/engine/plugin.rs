//! The hopper as a plugin in a rapier user's world, on the model of rapier's own
//! `DynamicRayCastVehicleController`: the user owns the sets and the pipeline; the hopper is
//! spawned into them and owns its controller's state (brake, spin-up motor, program, spike
//! drive and suspension, contact anchors, energy books, events). Each step the user calls
//! [`Hopper::before_step`], their own `PhysicsPipeline::step`, then [`Hopper::after_step`]:
//!
//! - `before_step` engages the brake when due, puts the terrain's contact impulses (the scene
//!   ground's exact queries and law), the other bodies' contact forces (found by rapier's query
//!   pipeline and parry, `neighbours.rs`) and the motor's torque on the hopper's links, applies
//!   the reactions to the other bodies as impulses, and gives the hopper gravity's opening
//!   half kick;
//! - the user's step integrates every body, the hopper's links with the forces written to
//!   them (the links' gravity scale is 0: the hopper's gravity is the scene's, in the two half
//!   kicks that make its ballistic flight exact at any step);
//! - `after_step` reads the links back, gives the closing half kick, and runs the stages that
//!   read the step: the contact state, the energy ledger and its check, the brake controller,
//!   the event tracker, the program and the trajectory row.
//!
//! It is the engine [`Engine`] itself, stepped at the user's fixed `dt` instead of its own
//! adaptive step: `hopsim run` is this hopper in a world the engine owns.

use super::hopper::Sets;
use super::run::{Engine, StepPlan};
use crate::scene::Scene;
use crate::{RunOutput, SimError};
use rapier2d_f64::prelude::*;

/// A hopper in a rapier user's world.
///
/// ```
/// use hopsim::engine::{Hopper, Sets, terrain_collider};
/// use hopsim::scene::Scene;
/// use rapier2d_f64::prelude::*;
///
/// let scene = Scene::load(std::path::Path::new("scenes/drop_flat.ron"), &[]).unwrap();
/// let (mut bodies, mut colliders, mut joints) =
///     (RigidBodySet::new(), ColliderSet::new(), MultibodyJointSet::new());
/// let ground = colliders.insert(terrain_collider(&scene.ground(), 0.5));
/// let sets = Sets { bodies: &mut bodies, colliders: &mut colliders, multibody_joints: &mut joints };
/// let mut hopper = Hopper::spawn(&scene, sets, &[ground]).unwrap();
/// let (mut pipeline, mut islands, mut broad_phase, mut narrow_phase) =
///     (PhysicsPipeline::new(), IslandManager::new(), BroadPhaseBvh::new(), NarrowPhase::new());
/// let (mut impulse_joints, mut ccd, mut soft) =
///     (ImpulseJointSet::new(), CCDSolver::new(), SoftBodySet::new());
/// let params = IntegrationParameters { dt: 1e-3, ..Default::default() };
/// let gravity = Vector::new(0.0, -scene.params().gravity);
/// for _ in 0..100 {
///     let queries = broad_phase.as_query_pipeline_mut(
///         narrow_phase.query_dispatcher(), &mut bodies, &mut colliders, QueryFilter::default());
///     hopper.before_step(params.dt, queries, &mut joints).unwrap();
///     pipeline.step(gravity, &params, &mut islands, &mut broad_phase, &mut narrow_phase,
///         &mut bodies, &mut colliders, &mut impulse_joints, &mut joints, &mut soft, &mut ccd,
///         &(), &());
///     hopper.after_step(&mut bodies, &mut joints).unwrap();
/// }
/// assert!(hopper.engine().state().velocity.y < 0.0); // falling towards the ground
/// ```
pub struct Hopper {
    engine: Engine,
    /// The step between `before_step` and `after_step`.
    pending: Option<StepPlan>,
}

impl Hopper {
    /// Spawns `scene`'s hopper into the user's `sets` where the scene puts it (standing on its
    /// stance spikes at `environment.start_x`, or in flight at `start_height`). Its ground is
    /// the scene's: spawn that ground into the world with [`super::terrain_collider`] for the
    /// other bodies, and name its collider in `terrain`, so that the hopper's own contacts with
    /// it are the ground's exact queries and not parry's two-sided ones.
    pub fn spawn(
        scene: &Scene,
        mut sets: Sets,
        terrain: &[ColliderHandle],
    ) -> Result<Hopper, SimError> {
        Ok(Hopper {
            engine: Engine::spawn(scene, &mut sets, terrain.to_vec())?,
            pending: None,
        })
    }

    /// Before the user's `PhysicsPipeline::step` of `dt` s (their `IntegrationParameters::dt`):
    /// the hopper's forces for the step on its links, the other bodies' reactions on them.
    pub fn before_step(
        &mut self,
        dt: f64,
        queries: QueryPipelineMut,
        multibody_joints: &mut MultibodyJointSet,
    ) -> Result<(), SimError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SimError::PluginCall(format!(
                "before_step's dt = {dt} s: it must be a positive finite time"
            )));
        }
        if self.pending.is_some() {
            return Err(SimError::PluginCall(
                "before_step called twice without after_step between".into(),
            ));
        }
        let plan = self
            .engine
            .before_user_step(dt, queries, multibody_joints)?;
        self.pending = Some(plan);
        Ok(())
    }

    /// After the user's step: the links read back and the stages that follow from the step.
    /// An error stops the hopper (an unstable step, a limit): its books say why.
    pub fn after_step(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
    ) -> Result<(), SimError> {
        let Some(plan) = self.pending.take() else {
            return Err(SimError::PluginCall(
                "after_step called without before_step".into(),
            ));
        };
        self.engine
            .after_user_step(&plan, bodies, multibody_joints)
            .map(|_| ())
    }

    /// The hopper's engine: its state, events, energy books, contacts and handles.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The run so far, as `hopsim run` reports one: summary, events and trajectory.
    pub fn into_output(self) -> RunOutput {
        self.engine.into_output()
    }
}
