//! The hopper as a rapier2d-f64 multibody: the platform (mass m − m_f, inertia I_r − I_f) as
//! the free root, the flywheel (m_f, I_f) on a revolute joint at the centre of mass. The spikes
//! are massless tip points in the body frame: the contact law is the engine's, so rapier holds
//! no collider.

use crate::scene::Scene;
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::prelude::*;

/// Fraction of the total mass carried by the flywheel link. It sits at the centre of mass, so
/// the split changes nothing but the bookkeeping.
const FLYWHEEL_MASS_FRACTION: f64 = 0.1;

/// Generalized coordinates of the multibody: x, y, platform rotation, flywheel relative to it.
const DOF_X: usize = 0;
const DOF_Y: usize = 1;
const DOF_BODY: usize = 2;
const DOF_FLYWHEEL: usize = 3;

/// The kinematic state of the hopper in world axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HopperState {
    /// m, centre of mass.
    pub position: Vector,
    /// rad, platform rotation, counterclockwise, unwrapped (continuous through turns).
    pub angle: f64,
    /// m/s, centre-of-mass velocity.
    pub velocity: Vector,
    /// rad/s, platform rate, counterclockwise.
    pub rate: f64,
    /// rad/s, flywheel rate relative to the platform, counterclockwise.
    pub flywheel_rate: f64,
}

/// The rapier world holding the hopper; no ground collider (the contact law is the engine's).
pub struct HopperBody {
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
    platform: RigidBodyHandle,
    flywheel: RigidBodyHandle,
    joint: MultibodyJointHandle,
    /// Spike tips in the body frame (m), the stance pair first: forward (+α), then rear (−α).
    tips: Vec<Vector>,
    /// rad, their directions from the body's down axis.
    angles: Vec<f64>,
    angle: f64,
    /// kg, kg·m²: total mass, platform inertia, flywheel inertia.
    mass: f64,
    platform_inertia: f64,
    flywheel_inertia: f64,
}

/// Spike directions in the body frame (angles counterclockwise from the down axis, rad), the
/// stance pair first: +α (the forward spike when the body stands upright) then −α.
pub fn spike_angles(scene: &Scene) -> Vec<f64> {
    scene.spike_directions()
}

/// A body-frame vector of length `l` at angle `a` counterclockwise from the down axis.
fn spike_vector(l: f64, a: f64) -> Vector {
    Vector::new(l * a.sin(), -l * a.cos())
}

impl HopperBody {
    /// Builds the multibody at rest with its centre of mass at `position` and the platform
    /// rotated by `angle` (rad).
    pub fn new(scene: &Scene, position: Vector, angle: f64, dt: f64) -> HopperBody {
        let p = scene.params();
        let l = p.spike_length;
        let angles = spike_angles(scene);
        let tips: Vec<Vector> = angles.iter().map(|&a| spike_vector(l, a)).collect();
        let m_f = FLYWHEEL_MASS_FRACTION * p.mass;
        let platform_inertia = p.inertia - p.flywheel_inertia;
        let mut bodies = RigidBodySet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let body = |mass: f64, inertia: f64| {
            RigidBodyBuilder::dynamic()
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(Vector::ZERO, mass, inertia))
                .build()
        };
        let platform = bodies.insert(body(p.mass - m_f, platform_inertia));
        let flywheel = bodies.insert(body(m_f, p.flywheel_inertia));
        let revolute = RevoluteJointBuilder::new()
            .local_anchor1(Vector::ZERO)
            .local_anchor2(Vector::ZERO)
            .build();
        let joint = multibody_joints
            .insert(platform, flywheel, revolute, true)
            .expect("a fresh dynamic pair always forms a multibody");
        let params = IntegrationParameters {
            dt,
            length_unit: l,
            ..IntegrationParameters::default()
        };
        let mut hopper = HopperBody {
            pipeline: PhysicsPipeline::new(),
            params,
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            platform,
            flywheel,
            joint,
            tips,
            angles,
            angle: 0.0,
            mass: p.mass,
            platform_inertia,
            flywheel_inertia: p.flywheel_inertia,
        };
        // rapier damps every free angular DoF by default; the hopper's must be lossless.
        hopper.multibody().damping_mut().fill(0.0);
        hopper.set_pose(position, angle);
        hopper
    }

    fn multibody(&mut self) -> &mut Multibody {
        self.multibody_joints
            .get_mut(self.joint)
            .expect("the hopper's joint is never removed")
            .0
    }

    /// Spike tips in the body frame (m), the stance pair first (forward, rear).
    pub fn tips(&self) -> &[Vector] {
        &self.tips
    }

    /// Each spike `lengths` m long (a commanded extension; the spikes are massless).
    pub fn set_spike_lengths(&mut self, lengths: &[f64]) {
        for ((tip, &a), &l) in self.tips.iter_mut().zip(&self.angles).zip(lengths) {
            *tip = spike_vector(l, a);
        }
    }

    /// kg, total.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// kg·m², platform alone (I_r − I_f).
    pub fn platform_inertia(&self) -> f64 {
        self.platform_inertia
    }

    /// kg·m², I_f.
    pub fn flywheel_inertia(&self) -> f64 {
        self.flywheel_inertia
    }

    /// The current state.
    pub fn state(&self) -> HopperState {
        let rb = &self.bodies[self.platform];
        let (mb, _) = self
            .multibody_joints
            .get(self.joint)
            .expect("the hopper's joint is never removed");
        let v = mb.generalized_velocity();
        HopperState {
            position: rb.translation(),
            angle: self.angle,
            velocity: Vector::new(v[DOF_X], v[DOF_Y]),
            rate: v[DOF_BODY],
            flywheel_rate: v[DOF_FLYWHEEL],
        }
    }

    /// The platform's pose (centre of mass and rotation) in the world.
    pub fn pose(&self) -> Pose {
        *self.bodies[self.platform].position()
    }

    /// World position of body-frame point `local` (m).
    pub fn world_point(&self, local: Vector) -> Vector {
        self.bodies[self.platform].position().transform_point(local)
    }

    /// Sets the velocities (m/s, rad/s), keeping the pose.
    pub fn set_velocities(&mut self, velocity: Vector, rate: f64, flywheel_rate: f64) {
        let mb = self.multibody();
        let mut v = mb.generalized_velocity_mut();
        v[DOF_X] = velocity.x;
        v[DOF_Y] = velocity.y;
        v[DOF_BODY] = rate;
        v[DOF_FLYWHEEL] = flywheel_rate;
    }

    /// Moves the hopper to `position` (m) and platform `angle` (rad), the flywheel with it.
    pub fn set_pose(&mut self, position: Vector, angle: f64) {
        // The root's pose lives in its free joint's coordinates (x, y, θ), not in the body.
        let shift = position - self.bodies[self.platform].translation();
        let disp = [shift.x, shift.y, angle - self.angle, 0.0];
        let (mb, _) = self
            .multibody_joints
            .get_mut(self.joint)
            .expect("the hopper's joint is never removed");
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, false);
        self.angle = angle;
    }

    /// The brake as the joint's dry friction: at most `torque` N·m opposing the relative speed,
    /// holding it at zero once it is there (0: released).
    pub fn set_joint_friction(&mut self, torque: f64) {
        self.multibody().frictions_mut()[DOF_FLYWHEEL] = torque;
    }

    /// Clears the user forces and torques on both links (rapier keeps them between steps).
    pub fn reset_forces(&mut self) {
        for handle in [self.platform, self.flywheel] {
            let rb = &mut self.bodies[handle];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
    }

    /// Adds `force` (N) at world `point` (m) on the platform. The torque is taken about the
    /// platform's current position (its centre of mass): rapier's own `add_force_at_point`
    /// reads a world centre of mass that a pose set by hand leaves stale until the next step.
    pub fn add_force_at_point(&mut self, force: Vector, point: Vector) {
        let rb = &mut self.bodies[self.platform];
        let torque = (point - rb.translation()).perp_dot(force);
        rb.add_force(force, false);
        rb.add_torque(torque, false);
    }

    /// Adds a motor torque (N·m) on the flywheel with its reaction on the platform.
    pub fn add_motor_torque(&mut self, torque: f64) {
        self.bodies[self.flywheel].add_torque(torque, false);
        self.bodies[self.platform].add_torque(-torque, false);
    }

    /// One rapier step of `h` s without gravity (the engine applies gravity itself, exactly), in
    /// `passes` solver passes (rapier's substeps; the only constraint they solve is the flywheel
    /// joint's friction, the brake and the lock).
    pub fn step(&mut self, h: f64, passes: usize) {
        self.params.dt = h;
        self.params.num_solver_iterations = passes;
        let before = self.bodies[self.platform].rotation().angle();
        self.pipeline.step(
            Vector::ZERO,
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
        let after = self.bodies[self.platform].rotation().angle();
        let mut turn = after - before;
        turn -= std::f64::consts::TAU * (turn / std::f64::consts::TAU).round();
        self.angle += turn;
    }

    /// J: ½ m v² + ½ (I_r − I_f) ω² + ½ I_f (ω + ω_rel)².
    pub fn kinetic_energy(&self, s: &HopperState) -> f64 {
        let w_f = s.rate + s.flywheel_rate;
        0.5 * self.mass * s.velocity.length_squared()
            + 0.5 * self.platform_inertia * s.rate * s.rate
            + 0.5 * self.flywheel_inertia * w_f * w_f
    }

    /// kg·m²/s about the centre of mass: (I_r − I_f) ω + I_f (ω + ω_rel).
    pub fn spin_momentum(&self, s: &HopperState) -> f64 {
        self.platform_inertia * s.rate + self.flywheel_inertia * (s.rate + s.flywheel_rate)
    }
}
