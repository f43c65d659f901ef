//! The engine's own rapier world: the sets a run's hopper is spawned into when no rapier user
//! gives theirs, the terrain among them as a collider, and the pipeline that steps them.

use super::hopper::{HopperBody, Sets};
use super::terrain::Ground;
use rapier2d_f64::math::Vector;
use rapier2d_f64::prelude::*;

/// A rapier world: the sets, the pipeline and its parameters.
pub struct World {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    /// The rigid bodies: the hopper's links, and any the user adds.
    pub bodies: RigidBodySet,
    /// The colliders: the terrain's, the hopper's parts, and any the user adds.
    pub colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    /// The multibody joints: the flywheel's.
    pub multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    /// m/s², what the world's own bodies fall with (the hopper's links take theirs from the
    /// engine's half kicks).
    gravity: Vector,
}

impl World {
    /// An empty world whose lengths are of the order of `length_unit` m, its bodies falling
    /// with `gravity` (m/s²).
    pub fn new(length_unit: f64, gravity: Vector) -> World {
        World {
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                length_unit,
                // No body here has rapier's continuous collision detection on; its sweep of
                // every body each step cost the engine 7 % of a landing.
                max_ccd_substeps: 0,
                ..IntegrationParameters::default()
            },
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            gravity,
        }
    }

    /// The sets a hopper is spawned into.
    pub fn sets(&mut self) -> Sets<'_> {
        Sets {
            bodies: &mut self.bodies,
            colliders: &mut self.colliders,
            multibody_joints: &mut self.multibody_joints,
        }
    }

    /// The world's scene queries (rapier's query pipeline over its broad phase).
    pub fn queries(&self) -> QueryPipeline<'_> {
        self.broad_phase.as_query_pipeline(
            self.narrow_phase.query_dispatcher(),
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        )
    }

    /// One rapier step of `h` s in `passes` solver passes (rapier's substeps), the `hopper`'s
    /// state written before it and read after it.
    pub fn step(&mut self, h: f64, passes: usize, hopper: &mut HopperBody) {
        self.params.dt = h;
        self.params.num_solver_iterations = passes;
        hopper.push(
            &mut self.bodies,
            &mut self.colliders,
            &mut self.multibody_joints,
        );
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        hopper.pull(&self.bodies, &self.multibody_joints);
    }
}

/// m, how far the terrain collider runs each way: the ground is flat beyond a profile's ends.
const EXTENT: f64 = 1e6;

/// The ground as a rapier collider with Coulomb `friction`, for the world's other bodies to
/// land on: a half-space for a plane, else the profile's vertices as a polyline (the tilt β
/// applied), flat beyond its ends as the ground is, out to 10⁶ m. The hopper's own
/// contacts with it are the engine's exact queries of the same ground: parry's polyline is
/// two-sided (a point below it is pushed further down), measured in the book's contact
/// chapter.
pub fn terrain_collider(ground: &Ground, friction: f64) -> Collider {
    let outline = ground.outline(-EXTENT, EXTENT);
    let shape = if outline.len() <= 2 {
        SharedShape::halfspace(ground.to_world(Vector::Y))
    } else {
        SharedShape::polyline(outline, None)
    };
    ColliderBuilder::new(shape).friction(friction).build()
}
