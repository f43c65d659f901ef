//! The hopper's links in a rapier world: the platform (mass m − m_f, inertia I_r − I_f) as a
//! free multibody root, the flywheel (m_f, I_f) on a revolute joint at the centre of mass, and
//! a collider per part on the platform (the disk, each spike's tip and shaft) through which
//! the world's other bodies find the hopper. The sets are the world's (the engine's own, or a
//! rapier user's): [`HopperBody`] holds the handles and the links' state between the world's
//! steps, read from the sets after a step ([`HopperBody::pull`]) and written to them before the
//! next ([`HopperBody::push`]), as rapier's vehicle controller reads its chassis and applies
//! impulses to it. The terrain's contact law is the engine's, so the hopper's colliders make no
//! contact pairs in rapier's narrow phase: their interaction groups match nothing.

use super::spike::spike_vector;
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

/// What a hopper collider's `user_data` holds: other hoppers leave its reaction to its own.
pub const HOPPER_PART: u128 = 0x686f_7073_696d_0000_0000_0000_0000_0001;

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

/// The handles a hopper's links and colliders have in the world's sets.
#[derive(Debug, Clone, PartialEq)]
pub struct HopperHandles {
    /// The platform: the multibody's root, carrying every collider.
    pub platform: RigidBodyHandle,
    /// The flywheel link.
    pub flywheel: RigidBodyHandle,
    /// The flywheel's revolute joint (its brake and motor).
    pub joint: MultibodyJointHandle,
    /// One ball per spike tip, the stance pair first.
    pub tips: Vec<ColliderHandle>,
    /// One segment per spike, rim (or centre) to tip, with `hopper.body_radius`.
    pub shafts: Vec<ColliderHandle>,
    /// The disk, with `hopper.body_radius`.
    pub disk: Option<ColliderHandle>,
}

/// The rapier sets a hopper is spawned into and stepped in: a rapier user's own, or the
/// engine's (`world.rs`).
pub struct Sets<'w> {
    /// The rigid bodies: the hopper's two links join them.
    pub bodies: &'w mut RigidBodySet,
    /// The colliders: the hopper's parts join them, on its platform.
    pub colliders: &'w mut ColliderSet,
    /// The multibody joints: the flywheel's revolute joint joins them.
    pub multibody_joints: &'w mut MultibodyJointSet,
}

/// A part's shape on the platform: a tip's point or the disk (balls), a shaft (a segment).
#[derive(Debug, Clone, Copy)]
pub(crate) enum PartShape {
    Ball(Ball),
    Segment(Segment),
}

impl PartShape {
    /// The shape for parry's queries.
    pub fn as_shape(&self) -> &dyn Shape {
        match self {
            PartShape::Ball(b) => b,
            PartShape::Segment(s) => s,
        }
    }

    /// The shape for a collider.
    fn shared(self) -> SharedShape {
        match self {
            PartShape::Ball(b) => SharedShape::new(b),
            PartShape::Segment(s) => SharedShape::new(s),
        }
    }
}

/// The forces and torques the stages put on the links for the next step.
#[derive(Debug, Clone, Copy, Default)]
struct Loads {
    force: Vector,
    platform_torque: f64,
    flywheel_torque: f64,
}

/// The hopper's handles, its spikes, and its links' state between the world's steps.
pub struct HopperBody {
    handles: HopperHandles,
    /// The tips (body frame, m) where the spikes last put them (a suspension's travel, a drive's length),
    /// where the parts' colliders are, or go at the next `push`; whether they moved since.
    placed: Vec<Vector>,
    moved: bool,
    /// m, the disk's radius (the shafts start at its rim), with `hopper.body_radius`.
    body_radius: Option<f64>,
    /// kg, kg·m²: total mass, platform inertia, flywheel inertia.
    mass: f64,
    platform_inertia: f64,
    flywheel_inertia: f64,
    /// The state and the platform's pose as of the last pull (or the stages' writes since).
    state: HopperState,
    pose: Pose,
    /// N·m, the brake's dry friction on the joint.
    joint_friction: f64,
    loads: Loads,
}

/// Spike directions in the body frame (angles counterclockwise from the down axis, rad), the
/// stance pair first: +α (the forward spike when the body stands upright) then −α.
pub fn spike_angles(scene: &Scene) -> Vec<f64> {
    scene.spike_directions()
}

impl HopperBody {
    /// Spawns the hopper into `sets` at rest, its centre of mass at `position` and the platform
    /// rotated by `angle` (rad): the two links, the flywheel's joint and the parts' colliders.
    pub fn spawn(scene: &Scene, position: Vector, angle: f64, sets: &mut Sets) -> HopperBody {
        let p = scene.params();
        let l = p.spike_length;
        let tips: Vec<Vector> = spike_angles(scene)
            .iter()
            .map(|&a| spike_vector(l, a))
            .collect();
        let m_f = FLYWHEEL_MASS_FRACTION * p.mass;
        let platform_inertia = p.inertia - p.flywheel_inertia;
        let link = |mass: f64, inertia: f64| {
            RigidBodyBuilder::dynamic()
                .can_sleep(false)
                // The engine applies the hopper's gravity itself, in two half kicks a step.
                .gravity_scale(0.0)
                .additional_mass_properties(MassProperties::new(Vector::ZERO, mass, inertia))
                .build()
        };
        let platform = sets.bodies.insert(link(p.mass - m_f, platform_inertia));
        let flywheel = sets.bodies.insert(link(m_f, p.flywheel_inertia));
        let revolute = RevoluteJointBuilder::new()
            .local_anchor1(Vector::ZERO)
            .local_anchor2(Vector::ZERO)
            .build();
        let joint = sets
            .multibody_joints
            .insert(platform, flywheel, revolute, true)
            .expect("a fresh dynamic pair always forms a multibody");
        let (tip_colliders, shafts, disk) =
            spawn_colliders(sets, platform, &tips, scene.hopper.body_radius);
        let handles = HopperHandles {
            platform,
            flywheel,
            joint,
            tips: tip_colliders,
            shafts,
            disk,
        };
        let mut hopper = HopperBody {
            handles,
            placed: tips,
            moved: false,
            body_radius: scene.hopper.body_radius,
            mass: p.mass,
            platform_inertia,
            flywheel_inertia: p.flywheel_inertia,
            state: HopperState {
                position: Vector::ZERO,
                angle: 0.0,
                velocity: Vector::ZERO,
                rate: 0.0,
                flywheel_rate: 0.0,
            },
            pose: Pose::IDENTITY,
            joint_friction: 0.0,
            loads: Loads::default(),
        };
        // rapier damps every free angular DoF by default; the hopper's must be lossless.
        hopper
            .multibody(sets.multibody_joints)
            .damping_mut()
            .fill(0.0);
        hopper.pull(sets.bodies, sets.multibody_joints);
        hopper.set_pose(position, angle, sets);
        hopper
    }

    fn multibody<'s>(&self, joints: &'s mut MultibodyJointSet) -> &'s mut Multibody {
        joints
            .get_mut(self.handles.joint)
            .expect("the hopper's joint is never removed")
            .0
    }

    /// The handles of the hopper's links, joint and colliders in the world's sets.
    pub fn handles(&self) -> &HopperHandles {
        &self.handles
    }

    /// The tips (body frame, m) where the parts' colliders are, or go at the next push: where
    /// the spikes put them at the step's start, the stance pair first (forward, rear).
    pub fn placed_tips(&self) -> &[Vector] {
        &self.placed
    }

    /// The tips (body frame, m) where the spikes hold them now, for the parts' colliders.
    pub fn place_tips(&mut self, tips: impl Iterator<Item = Vector>) {
        for (placed, tip) in self.placed.iter_mut().zip(tips) {
            if *placed != tip {
                *placed = tip;
                self.moved = true;
            }
        }
    }

    /// The parts as placed, in the body frame: each with its collider, its offset on the
    /// platform and its shape (a tip's point, a shaft from the rim to its tip, the disk).
    pub(crate) fn parts(&self) -> impl Iterator<Item = (ColliderHandle, Vector, PartShape)> + '_ {
        let tips = self
            .handles
            .tips
            .iter()
            .zip(&self.placed)
            .map(|(&c, &t)| (c, t, PartShape::Ball(Ball::new(0.0))));
        let r = self.body_radius.unwrap_or(0.0);
        let shafts = self
            .handles
            .shafts
            .iter()
            .zip(&self.placed)
            .map(move |(&c, &t)| {
                let shaft = Segment::new(t.normalize() * r, t);
                (c, Vector::ZERO, PartShape::Segment(shaft))
            });
        let disk = self
            .handles
            .disk
            .map(|c| (c, Vector::ZERO, PartShape::Ball(Ball::new(r))));
        tips.chain(shafts).chain(disk)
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
        self.state
    }

    /// The platform's pose (centre of mass and rotation) in the world.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// World position of body-frame point `local` (m).
    pub fn world_point(&self, local: Vector) -> Vector {
        self.pose.transform_point(local)
    }

    /// Sets the velocities (m/s, rad/s), keeping the pose.
    pub fn set_velocities(&mut self, velocity: Vector, rate: f64, flywheel_rate: f64) {
        self.state.velocity = velocity;
        self.state.rate = rate;
        self.state.flywheel_rate = flywheel_rate;
    }

    /// Moves the hopper in `sets` to `position` (m) and platform `angle` (rad), the flywheel
    /// with it.
    pub fn set_pose(&mut self, position: Vector, angle: f64, sets: &mut Sets) {
        // The root's pose lives in its free joint's coordinates (x, y, θ), not in the body.
        let shift = position - self.state.position;
        let disp = [shift.x, shift.y, angle - self.state.angle, 0.0];
        let mb = self.multibody(sets.multibody_joints);
        mb.apply_displacements(&disp);
        mb.forward_kinematics(sets.bodies, false);
        mb.update_rigid_bodies(sets.bodies, false);
        let rb = &sets.bodies[self.handles.platform];
        self.pose = *rb.position();
        self.state.position = rb.translation();
        self.state.angle = angle;
    }

    /// The brake as the joint's dry friction: at most `torque` N·m opposing the relative speed,
    /// holding it at zero once it is there (0: released).
    pub fn set_joint_friction(&mut self, torque: f64) {
        self.joint_friction = torque;
    }

    /// Clears the forces and torques the stages put on the links.
    pub fn reset_forces(&mut self) {
        self.loads = Loads::default();
    }

    /// Adds `force` (N) at world `point` (m) on the platform, its torque about the centre of
    /// mass.
    pub fn add_force_at_point(&mut self, force: Vector, point: Vector) {
        let torque = (point - self.state.position).perp_dot(force);
        self.loads.force += force;
        self.loads.platform_torque += torque;
    }

    /// Adds a motor torque (N·m) on the flywheel with its reaction on the platform.
    pub fn add_motor_torque(&mut self, torque: f64) {
        self.loads.flywheel_torque += torque;
        self.loads.platform_torque += -torque;
    }

    /// Writes the state, the brake's friction and the stages' forces into the sets, for the
    /// world's next step. rapier keeps user forces between steps: these replace the last ones.
    pub fn push(
        &mut self,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        joints: &mut MultibodyJointSet,
    ) {
        if self.moved {
            // The tips and shafts moved on the platform: their colliders follow, for the
            // world's queries (a neighbour's contact reads `parts`).
            let moving = self.handles.tips.len() + self.handles.shafts.len();
            for (handle, at, shape) in self.parts().take(moving) {
                if let Some(c) = colliders.get_mut(handle) {
                    c.set_translation_wrt_parent(at);
                    c.set_shape(shape.shared());
                }
            }
            self.moved = false;
        }
        self.push_velocities(joints);
        self.multibody(joints).frictions_mut()[DOF_FLYWHEEL] = self.joint_friction;
        let loads = [
            (
                self.handles.platform,
                self.loads.force,
                self.loads.platform_torque,
            ),
            (
                self.handles.flywheel,
                Vector::ZERO,
                self.loads.flywheel_torque,
            ),
        ];
        for (handle, force, torque) in loads {
            let rb = &mut bodies[handle];
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(force, false);
            rb.add_torque(torque, false);
        }
    }

    /// Writes the velocities alone into the sets (the closing half kick after a user's step).
    pub fn push_velocities(&self, joints: &mut MultibodyJointSet) {
        let s = self.state;
        let mut v = self.multibody(joints).generalized_velocity_mut();
        v[DOF_X] = s.velocity.x;
        v[DOF_Y] = s.velocity.y;
        v[DOF_BODY] = s.rate;
        v[DOF_FLYWHEEL] = s.flywheel_rate;
    }

    /// Reads the links' state from the sets after the world's step; the rotation unwrapped
    /// from the last one read.
    pub fn pull(&mut self, bodies: &RigidBodySet, joints: &MultibodyJointSet) {
        let rb = &bodies[self.handles.platform];
        let (mb, _) = joints
            .get(self.handles.joint)
            .expect("the hopper's joint is never removed");
        let v = mb.generalized_velocity();
        let mut turn = rb.rotation().angle() - self.pose.rotation.angle();
        turn -= std::f64::consts::TAU * (turn / std::f64::consts::TAU).round();
        self.pose = *rb.position();
        self.state = HopperState {
            position: rb.translation(),
            angle: self.state.angle + turn,
            velocity: Vector::new(v[DOF_X], v[DOF_Y]),
            rate: v[DOF_BODY],
            flywheel_rate: v[DOF_FLYWHEEL],
        };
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

/// The parts' colliders on `platform`: a point (a ball of radius 0) at each tip, and with a
/// body radius `r` the disk and each spike's shaft from the rim to the tip. Massless (the links
/// carry the mass), and in no contact pair of rapier's narrow phase: the hopper's contacts are
/// the engine's law.
fn spawn_colliders(
    sets: &mut Sets,
    platform: RigidBodyHandle,
    tips: &[Vector],
    body_radius: Option<f64>,
) -> (
    Vec<ColliderHandle>,
    Vec<ColliderHandle>,
    Option<ColliderHandle>,
) {
    let groups = InteractionGroups::new(Group::GROUP_1, Group::NONE, InteractionTestMode::And);
    let mut insert = |shape: SharedShape, at: Vector| {
        let collider = ColliderBuilder::new(shape)
            .translation(at)
            .density(0.0)
            .collision_groups(groups)
            .solver_groups(groups)
            .user_data(HOPPER_PART)
            .build();
        sets.colliders
            .insert_with_parent(collider, platform, sets.bodies)
    };
    let tip_colliders = tips
        .iter()
        .map(|&t| insert(SharedShape::ball(0.0), t))
        .collect();
    let (shafts, disk) = match body_radius {
        Some(r) => {
            let shafts = tips
                .iter()
                .map(|&t| insert(SharedShape::segment(t.normalize() * r, t), Vector::ZERO))
                .collect();
            (shafts, Some(insert(SharedShape::ball(r), Vector::ZERO)))
        }
        None => (Vec::new(), None),
    };
    (tip_colliders, shafts, disk)
}
