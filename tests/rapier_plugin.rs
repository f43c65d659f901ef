//! The hopper as a plugin in a rapier user's world (`engine::Hopper`): the user's own sets
//! and pipeline, other bodies beside the hopper. Checked against conservation laws, the
//! contact law's closed-form rebound, and the engine's own world.

use crate::util::{Edit, load};
use hopsim::engine::contact::unilateral_restitution;
use hopsim::engine::{Engine, Hopper, Sets, terrain_collider};
use hopsim::scene::Scene;
use rapier2d_f64::prelude::*;

/// A rapier user's world: the sets and the pipeline they own.
struct UserWorld {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    gravity: Vector,
}

impl UserWorld {
    fn new(dt: f64, gravity: f64) -> UserWorld {
        UserWorld {
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                dt,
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
            gravity: Vector::new(0.0, -gravity),
        }
    }

    fn sets(&mut self) -> Sets<'_> {
        Sets {
            bodies: &mut self.bodies,
            colliders: &mut self.colliders,
            multibody_joints: &mut self.multibody_joints,
        }
    }

    /// The scene's ground as a collider with Coulomb `friction`, and a hopper on it.
    fn spawn(&mut self, scene: &Scene, friction: f64) -> Hopper {
        let ground = self
            .colliders
            .insert(terrain_collider(&scene.ground(), friction));
        Hopper::spawn(scene, self.sets(), &[ground]).expect("the hopper spawns")
    }

    /// One step of the user's loop with every hopper in it.
    fn step(&mut self, hoppers: &mut [&mut Hopper]) {
        let dt = self.params.dt;
        for hopper in hoppers.iter_mut() {
            let queries = self.broad_phase.as_query_pipeline_mut(
                self.narrow_phase.query_dispatcher(),
                &mut self.bodies,
                &mut self.colliders,
                QueryFilter::default(),
            );
            hopper
                .before_step(dt, queries, &mut self.multibody_joints)
                .expect("before the step");
        }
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
        for hopper in hoppers.iter_mut() {
            hopper
                .after_step(&mut self.bodies, &mut self.multibody_joints)
                .expect("after the step");
        }
    }
}

/// A hop's stride in a user's world at the scene's dt is the engine's own stride: both step
/// at `simulation.dt` through it, with rapier's four solver passes, so the launch agrees bit
/// for bit (the engine then takes longer steps in flight, the user's world does not).
#[test]
fn a_hopper_alone_in_a_users_world_launches_as_the_engine_does() {
    let scene = load("scenes/hedgehog_phobos.ron", &["simulation.stop=Liftoff"]);
    let mut engine = Engine::new(&scene).expect("engine");
    engine.run_to_stop().expect("the engine launches");
    let launch = engine.summary();
    let mut world = UserWorld::new(scene.simulation.dt, scene.params().gravity);
    let mut hopper = world.spawn(&scene, scene.environment.contact.friction);
    while !hopper.engine().done() {
        world.step(&mut [&mut hopper]);
        assert!(hopper.engine().time() < 1.0, "no launch within 1 s");
    }
    let mine = hopper.engine().summary();
    assert_eq!(mine.hop_speed_mps, launch.hop_speed_mps);
    assert_eq!(mine.hop_angle_deg, launch.hop_angle_deg);
    assert_eq!(mine.stride_duration_s, launch.stride_duration_s);
}

/// A hopper flying into a free 5 kg rock on frictionless flat ground: the ground's forces are
/// all vertical, the contact's pair equal and opposite, so the momentum along the ground
/// before the impact is the momentum after it (to rounding), and the rock has taken some.
#[test]
fn momentum_along_frictionless_ground_is_conserved_through_a_hopper_rock_impact() {
    let scene = load(
        "scenes/drop_flat.ron",
        &[
            "environment.contact.friction=0.0",
            "environment.start_height=Some(0.3)",
            "environment.start_velocity=(0.2, 0.0)",
            "hopper.body_radius=Some(0.09)",
        ],
    );
    let dt = 1e-4;
    let mut world = UserWorld::new(dt, scene.params().gravity);
    let mut hopper = world.spawn(&scene, 0.0);
    let radius = 0.25;
    let rock = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.6, radius))
            .can_sleep(false),
    );
    world.colliders.insert_with_parent(
        ColliderBuilder::ball(radius).mass(5.0).friction(0.0),
        rock,
        &mut world.bodies,
    );
    let m = scene.params().mass;
    let momentum = |w: &UserWorld, h: &Hopper| {
        m * h.engine().state().velocity.x + w.bodies[rock].mass() * w.bodies[rock].linvel().x
    };
    let before = momentum(&world, &hopper);
    // The forward tip reaches the rock's flank after about 1.2 s; 3 s see the impact through.
    let mut touched = false;
    for _ in 0..30_000 {
        world.step(&mut [&mut hopper]);
        touched |= !hopper.engine().body_contacts().is_empty();
    }
    assert!(touched, "the hopper reached the rock");
    let after = momentum(&world, &hopper);
    let rock_share = world.bodies[rock].mass() * world.bodies[rock].linvel().x / before;
    // (1 + e) m_h m_r / (m_h + m_r) over m_h of a head-on impact is 0.89 at e = 0.3; a
    // glancing blow on the flank passes less.
    assert!(
        rock_share > 0.5,
        "the rock took {rock_share} of the momentum"
    );
    assert!(
        hopper.engine().body_contacts().is_empty(),
        "still in contact at 3 s"
    );
    assert!(
        ((after - before) / before).abs() < 1e-12,
        "momentum {before} → {after}"
    );
}

/// A light ball dropped onto the resting hopper's disk rebounds at the Kelvin–Voigt law's
/// unilateral restitution e(ζ), ζ = C / (2 √(K μ)) with μ the ball's and the hopper's
/// reduced mass: the hopper, 115 times heavier, stands on springs far slower than the impact
/// (ω 93 against 707 rad/s), so it takes the blow as a free body to within its mass ratio.
#[test]
fn a_ball_dropped_on_the_resting_hoppers_disk_rebounds_at_the_laws_restitution() {
    let scene = load(
        "scenes/hedgehog_phobos.ron",
        &[
            "maneuver.flywheel_rpm=0.0",
            "maneuver.brake=Impulsive",
            "hopper.body_radius=Some(0.09)",
            "environment.contact.damping=2.83",
            "simulation.dt=1e-5",
        ],
    );
    let p = scene.params();
    let dt = 1e-5;
    let mut world = UserWorld::new(dt, p.gravity);
    let mut hopper = world.spawn(&scene, scene.environment.contact.friction);
    let centre = hopper.engine().state().position;
    let (r_ball, m_ball, v0) = (0.02, 0.02, 0.1);
    let ball = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(centre + Vector::new(0.0, 0.09 + r_ball + 1e-4))
            .linvel(Vector::new(0.0, -v0))
            .can_sleep(false),
    );
    world.colliders.insert_with_parent(
        ColliderBuilder::ball(r_ball).mass(m_ball),
        ball,
        &mut world.bodies,
    );
    let mut touched = false;
    let mut approach = 0.0;
    for _ in 0..20_000 {
        if !touched {
            approach = -world.bodies[ball].linvel().y;
        }
        world.step(&mut [&mut hopper]);
        let contact = !hopper.engine().body_contacts().is_empty();
        touched |= contact;
        if touched && !contact {
            break;
        }
    }
    assert!(touched, "the ball reached the disk");
    let rebound = world.bodies[ball].linvel().y - hopper.engine().state().velocity.y;
    let reduced = m_ball * p.mass / (m_ball + p.mass);
    let k = scene.environment.contact.stiffness;
    let zeta = 2.83 / (2.0 * (k * reduced).sqrt());
    let expected = unilateral_restitution(zeta);
    let measured = rebound / approach;
    assert!(
        (measured - expected).abs() < 0.01 * expected,
        "rebound ratio {measured}, the law's {expected} (ζ = {zeta})"
    );
}

/// A suspended spike shortens as it lands: its tip's collider goes with the tip, so the
/// world's queries (and its neighbours' contacts) find the tip at the ground, not where the
/// spike's full extension would put it, its travel x below.
#[test]
fn a_suspended_spikes_tip_collider_stays_at_the_ground_as_the_spike_compresses() {
    let scene = load("scenes/drop_suspension.ron", &[]);
    let p = scene.params();
    let mut world = UserWorld::new(scene.simulation.dt, p.gravity);
    let mut hopper = world.spawn(&scene, scene.environment.contact.friction);
    let tips = hopper.engine().hopper().handles().tips.clone();
    let (mut deepest_travel, mut tip_then, mut full_then) = (0.0_f64, 0.0, 0.0);
    while hopper.engine().time() < 1.0 {
        world.step(&mut [&mut hopper]);
        let engine = hopper.engine();
        let (i, &x) = engine
            .spike_travel()
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("a suspended spike");
        if x > deepest_travel {
            deepest_travel = x;
            // After the user's step the collider sits where the step's start put the tip,
            // on the platform as the step moved it.
            tip_then = world.colliders[tips[i]].position().translation.y;
            full_then = engine
                .hopper()
                .world_point(engine.full_extension_tips()[i])
                .y;
        }
    }
    // A 0.2 m/s drop on k = 200 N/m compresses the spike about v √(m/k) = 2 cm.
    assert!(deepest_travel > 0.01, "travel {deepest_travel} m");
    // The tip is in the ground by its spring's force over K, (k x + preload) / K ≈ 0.4 mm;
    // within a step's travel of it (0.2 m/s × 1e-4 s) and 1 mm of margin.
    assert!(tip_then.abs() < 1e-3, "tip collider at y = {tip_then} m");
    assert!(
        (full_then + deepest_travel).abs() < 1e-3,
        "full extension at y = {full_then} m, travel {deepest_travel} m"
    );
}

/// Two hoppers 100 m apart in one world each do what they do alone, bit for bit: nothing of
/// one reaches the other's controller or its rapier island.
#[test]
fn two_hoppers_far_apart_in_one_world_each_hop_as_alone() {
    let near = load("scenes/hedgehog_phobos.ron", &["simulation.stop=Liftoff"]);
    let far = near.edit(|f| f.environment.start_x = 100.0);
    let steps = 600;
    let alone = |scene: &Scene| {
        let mut world = UserWorld::new(scene.simulation.dt, scene.params().gravity);
        let mut hopper = world.spawn(scene, scene.environment.contact.friction);
        for _ in 0..steps {
            world.step(&mut [&mut hopper]);
        }
        hopper.engine().state()
    };
    let (a, b) = (alone(&near), alone(&far));
    let mut world = UserWorld::new(near.simulation.dt, near.params().gravity);
    let friction = near.environment.contact.friction;
    let ground = world
        .colliders
        .insert(terrain_collider(&near.ground(), friction));
    let mut first = Hopper::spawn(&near, world.sets(), &[ground]).expect("first");
    let mut second = Hopper::spawn(&far, world.sets(), &[ground]).expect("second");
    for _ in 0..steps {
        world.step(&mut [&mut first, &mut second]);
    }
    assert_eq!(first.engine().state(), a);
    assert_eq!(second.engine().state(), b);
    assert!(a.velocity.length() > 0.0, "the hop has begun");
}

/// The plugin's calls out of order, or with a step that is no time, are errors that say so,
/// and leave the hopper as it was.
#[test]
fn the_plugins_calls_out_of_order_are_errors() {
    let scene = load("scenes/drop_flat.ron", &[]);
    let mut world = UserWorld::new(1e-4, scene.params().gravity);
    let mut hopper = world.spawn(&scene, 0.5);
    let err = hopper
        .after_step(&mut world.bodies, &mut world.multibody_joints)
        .expect_err("after_step first");
    assert!(err.to_string().contains("without before_step"), "{err}");
    for dt in [0.0, -1e-4, f64::NAN] {
        let queries = world.broad_phase.as_query_pipeline_mut(
            world.narrow_phase.query_dispatcher(),
            &mut world.bodies,
            &mut world.colliders,
            QueryFilter::default(),
        );
        let err = hopper
            .before_step(dt, queries, &mut world.multibody_joints)
            .expect_err("no time");
        assert!(err.to_string().contains("positive finite"), "{err}");
    }
    let step = |w: &mut UserWorld, h: &mut Hopper| {
        let queries = w.broad_phase.as_query_pipeline_mut(
            w.narrow_phase.query_dispatcher(),
            &mut w.bodies,
            &mut w.colliders,
            QueryFilter::default(),
        );
        h.before_step(1e-4, queries, &mut w.multibody_joints)
    };
    step(&mut world, &mut hopper).expect("a first before_step");
    let err = step(&mut world, &mut hopper).expect_err("twice");
    assert!(err.to_string().contains("twice"), "{err}");
    assert_eq!(hopper.engine().time(), 0.0);
}
