//! A hopper in a rapier user's own world: the user's `PhysicsPipeline` and sets, the scene's
//! flat ground as a collider, a free 5 kg rock 1 m ahead of the hopper, and the Hedgehog
//! spawned on its stance spikes, its flywheel spun up by its motor below the tipping torque,
//! braked, and hopping into the rock. Prints the rock's and the hopper's momenta before and
//! after the impact.
//!
//! `cargo run --release --example rapier_world`

use hopsim::engine::{Hopper, Sets, terrain_collider};
use hopsim::scene::{Override, Scene};
use rapier2d_f64::prelude::*;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The paper's Table 1 Hedgehog on Phobos, spun up by its motor at 1.5e-3 N·m (below τ_min,
    // 1.58e-3 N·m) to 350 rpm, a hop of about a metre; then the 6 N·m brake.
    let sets = [
        "maneuver.flywheel_rpm=350.0",
        "maneuver.spin_up=Some(1.5e-3)",
        "hopper.body_radius=Some(0.09)",
        "simulation.stop=Rest",
    ];
    let overrides = sets
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &overrides)?;
    let g = scene.params().gravity;
    let friction = scene.environment.contact.friction;

    // The user's world.
    let mut pipeline = PhysicsPipeline::new();
    let params = IntegrationParameters {
        dt: scene.simulation.dt,
        ..IntegrationParameters::default()
    };
    let (mut islands, mut broad_phase, mut narrow_phase) = (
        IslandManager::new(),
        BroadPhaseBvh::new(),
        NarrowPhase::new(),
    );
    let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
    let (mut impulse_joints, mut multibody_joints) =
        (ImpulseJointSet::new(), MultibodyJointSet::new());
    let (mut soft_bodies, mut ccd) = (SoftBodySet::new(), CCDSolver::new());

    let ground = colliders.insert(terrain_collider(&scene.ground(), friction));
    let radius = 0.15;
    let rock = bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(1.0, radius))
            .can_sleep(false),
    );
    colliders.insert_with_parent(
        ColliderBuilder::ball(radius).mass(5.0).friction(friction),
        rock,
        &mut bodies,
    );
    let sets = Sets {
        bodies: &mut bodies,
        colliders: &mut colliders,
        multibody_joints: &mut multibody_joints,
    };
    let mut hopper = Hopper::spawn(&scene, sets, &[ground])?;
    let m = scene.params().mass;

    let mut touching = false;
    let mut impacts = 0;
    let mut t_user = 0.0;
    while !hopper.engine().done() && t_user < 400.0 {
        let queries = broad_phase.as_query_pipeline_mut(
            narrow_phase.query_dispatcher(),
            &mut bodies,
            &mut colliders,
            QueryFilter::default(),
        );
        let before = (
            m * hopper.engine().state().velocity.x,
            queries.bodies[rock].mass() * queries.bodies[rock].linvel().x,
        );
        hopper.before_step(params.dt, queries, &mut multibody_joints)?;
        pipeline.step(
            Vector::new(0.0, -g),
            &params,
            &mut islands,
            &mut broad_phase,
            &mut narrow_phase,
            &mut bodies,
            &mut colliders,
            &mut impulse_joints,
            &mut multibody_joints,
            &mut soft_bodies,
            &mut ccd,
            &(),
            &(),
        );
        hopper.after_step(&mut bodies, &mut multibody_joints)?;
        t_user += params.dt;
        let now = !hopper.engine().body_contacts().is_empty();
        if now && !touching {
            impacts += 1;
            println!(
                "impact {impacts} at t = {:.3} s: before, hopper {:+.5e}  rock {:+.5e}  sum {:+.5e} kg·m/s",
                hopper.engine().time(),
                before.0,
                before.1,
                before.0 + before.1
            );
        }
        if touching && !now {
            let after = (
                m * hopper.engine().state().velocity.x,
                bodies[rock].mass() * bodies[rock].linvel().x,
            );
            println!(
                "             after, hopper {:+.5e}  rock {:+.5e}  sum {:+.5e} kg·m/s",
                after.0,
                after.1,
                after.0 + after.1
            );
        }
        touching = now;
    }
    let s = hopper.engine().state();
    println!(
        "at t = {:.2} s: hopper at x = {:.3} m, rock at x = {:.3} m; {impacts} impact(s)",
        hopper.engine().time(),
        s.position.x,
        bodies[rock].translation().x
    );
    Ok(())
}
