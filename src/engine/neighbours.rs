//! Neighbours: the hopper's contacts with the world's other bodies (a rock, a lander, a second
//! hopper), found as a rapier user's controller finds them: rapier's query pipeline gives the
//! colliders near the hopper, parry's contact query each part's penetration into them, and
//! the scene's contact law the force. The force joins the step's other forces on the hopper;
//! its reaction goes to the other body as an impulse (a hopper part's reaction is left to that
//! hopper's own controller, which finds the same pair from its side).
//!
//! The law is the terrain's: the normal K δ + C δ̇ (Kelvin–Voigt) or K δ + C δ δ̇
//! (Hunt–Crossley), cut at zero, taken explicitly at the step's start (its step bound is the
//! tip's, `ω h < 2` with ω = √(K / m) of the lighter body); Coulomb friction as a viscous
//! force capped at μ F_n (no stick anchor: a part rests on another body by the cap's creep).

use super::contact::ContactModel;
use super::hopper::{HOPPER_PART, HopperBody};
use crate::scene::ContactLaw;
use rapier2d_f64::math::Vector;
use rapier2d_f64::parry::bounding_volume::Aabb;
use rapier2d_f64::parry::query;
use rapier2d_f64::prelude::*;

/// One part of the hopper in contact with another body's collider at a step's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyContact {
    /// The other body's collider.
    pub collider: ColliderHandle,
    /// Its body (None: a collider without one).
    pub body: Option<RigidBodyHandle>,
    /// m, the contact point, midway between the two surfaces.
    pub point: Vector,
    /// The unit normal from the other body towards the hopper.
    pub normal: Vector,
    /// m, the penetration.
    pub depth: f64,
    /// N, the force on the hopper (its reaction acts on the other body).
    pub force: Vector,
    /// Whether the reaction is this controller's to apply (not another hopper's part).
    pub reacts: bool,
}

/// The neighbour contacts' law, the colliders they ignore, and the last step's contacts.
pub(crate) struct Neighbours {
    model: ContactModel,
    /// Colliders whose contact is not parry's: the hopper's own terrain (queried exactly).
    ignored: Vec<ColliderHandle>,
    /// m, how far from the centre of mass a part reaches (the longest spike, the disk).
    reach: f64,
    contacts: Vec<BodyContact>,
    /// J, the other bodies' work on the hopper over the run.
    work: f64,
}

impl Neighbours {
    /// Contacts under `model`, ignoring the `ignored` colliders; parts within `reach` m of the
    /// centre of mass.
    pub fn new(model: ContactModel, ignored: Vec<ColliderHandle>, reach: f64) -> Neighbours {
        Neighbours {
            model,
            ignored,
            reach,
            contacts: Vec::new(),
            work: 0.0,
        }
    }

    /// The contacts of the last step's start.
    pub fn contacts(&self) -> &[BodyContact] {
        &self.contacts
    }

    /// J, the work the other bodies' contact forces did on the hopper over the run (each step's
    /// force at its start's velocity: first order in the step).
    pub fn work(&self) -> f64 {
        self.work
    }

    /// The contacts at the poses now and their forces, put on `hopper` for a step of `h` s;
    /// `queries` sees the world's colliders. The reactions wait for [`Neighbours::react`].
    pub fn find(&mut self, h: f64, hopper: &mut HopperBody, queries: &QueryPipeline) {
        self.contacts.clear();
        let (s, pose) = (hopper.state(), hopper.pose());
        let handles = hopper.handles();
        let margin = self.reach + s.velocity.length() * h + 0.01 * self.reach;
        let aabb = Aabb::new(
            s.position - Vector::splat(margin),
            s.position + Vector::splat(margin),
        );
        let others = queries.intersect_aabb_conservative(aabb).filter(|(c, co)| {
            co.parent() != Some(handles.platform) && !self.ignored.contains(c) && !co.is_sensor()
        });
        for (handle, other) in others {
            for (_, offset, shape) in hopper.parts() {
                // The part where the hopper's state and its contacts put it (its collider's
                // pose is the world's last step's, before the spikes' latest travel).
                let Ok(Some(c)) = query::contact(
                    &(pose * Pose::from_translation(offset)),
                    shape.as_shape(),
                    other.position(),
                    other.shape(),
                    0.0,
                ) else {
                    continue;
                };
                if c.dist >= 0.0 {
                    continue;
                }
                let body = other.parent();
                // parry's normal1 points out of the hopper's part, towards the other body.
                let normal = -c.normal1;
                let point = 0.5 * (c.point1 + c.point2);
                let v_other = body
                    .and_then(|b| queries.bodies.get(b))
                    .map_or(Vector::ZERO, |rb| rb.velocity_at_point(point));
                let v_mine = s.velocity + s.rate * (point - s.position).perp();
                let force = self.force(-c.dist, normal, v_mine - v_other);
                self.work += h * force.dot(v_mine);
                self.contacts.push(BodyContact {
                    collider: handle,
                    body,
                    point,
                    normal,
                    depth: -c.dist,
                    force,
                    reacts: other.user_data != HOPPER_PART,
                });
            }
        }
        for c in &self.contacts {
            hopper.add_force_at_point(c.force, c.point);
        }
    }

    /// Applies the reactions of the contacts [`Neighbours::find`] found, as impulses over a
    /// step of `h` s, to the other bodies in `bodies`.
    pub fn react(&self, h: f64, bodies: &mut RigidBodySet) {
        for c in self.contacts.iter().filter(|c| c.reacts) {
            if let Some(rb) = c.body.and_then(|b| bodies.get_mut(b))
                && rb.is_dynamic()
            {
                rb.apply_impulse_at_point(-c.force * h, c.point, true);
            }
        }
    }

    /// N, the law's force on the hopper at penetration `depth` (m) along `normal`, the
    /// hopper's point moving at `relative` (m/s) against the other body's.
    fn force(&self, depth: f64, normal: Vector, relative: Vector) -> Vector {
        let m = &self.model;
        let approach = -relative.dot(normal);
        // Hunt–Crossley's C from the restitution is per impact; a neighbour contact has no
        // impact record, so it takes the mapping at the contact's own speed.
        let damping = match (m.law, m.damping) {
            (ContactLaw::KelvinVoigt, Some(c)) => c,
            (ContactLaw::HuntCrossley, Some(c)) => c * depth,
            (_, None) => m.impact_damping(approach.abs()) * depth,
        };
        let normal_force = (m.stiffness * depth + damping * approach).max(0.0);
        let slide = relative - relative.dot(normal) * normal;
        let speed = slide.length();
        let friction = if speed > 0.0 {
            let viscous = m.explicit_tangential_damping * speed;
            -viscous.min(m.friction * normal_force) * slide / speed
        } else {
            Vector::ZERO
        };
        normal_force * normal + friction
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::paper_rover;
    use crate::engine::world::World;

    #[test]
    fn a_rock_pressed_on_a_tip_pushes_it_with_k_delta_along_the_line_of_centres_and_takes_the_reaction()
     {
        // K = 1e4 N/m, C = 1e3 N·s/m; everything at rest, so only the spring acts.
        let scene = paper_rover(&[]);
        let p = scene.params();
        let mut world = World::new(p.spike_length, Vector::ZERO);
        let mut hopper = HopperBody::spawn(&scene, Vector::new(0.0, 10.0), 0.0, &mut world.sets());
        let tip = hopper.world_point(hopper.placed_tips()[0]);
        // A 5 kg rock of radius 5 cm below the forward tip, 30° off the vertical, its surface
        // 1 mm past the tip (a tip's collider is a point).
        let (radius, depth, mass) = (0.05, 1e-3, 5.0);
        let towards = Vector::new(0.5, -(0.75_f64).sqrt());
        let rock = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(tip + (radius - depth) * towards)
                .build(),
        );
        let collider = ColliderBuilder::ball(radius).mass(mass).build();
        world
            .colliders
            .insert_with_parent(collider, rock, &mut world.bodies);
        // A step of a nanosecond puts the rock into the broad phase the queries read.
        world.step(1e-9, 1, &mut hopper);
        let mut neighbours =
            Neighbours::new(ContactModel::from_scene(&scene), Vec::new(), p.spike_length);
        let h = 1e-4;
        neighbours.find(h, &mut hopper, &world.queries());
        let [contact] = neighbours.contacts() else {
            panic!("{:?}", neighbours.contacts());
        };
        // K δ from the rock's centre towards the tip, to rounding of the 1 mm depth read off
        // positions of 10 m (ε 10 m K ≈ 2e-11 N; measured 2e-13 N), bounded at 1e-9 N.
        let closed = -1e4 * depth * towards;
        assert!(
            (contact.force - closed).length() < 1e-9,
            "{:?} N, closed form {closed:?} N",
            contact.force
        );
        assert!(contact.reacts);
        // Its reaction on the rock: −F h, the rock's momentum change (rapier's impulse on
        // its 5 kg; measured exact).
        let before = world.bodies[rock].linvel();
        neighbours.react(h, &mut world.bodies);
        let change = mass * (world.bodies[rock].linvel() - before);
        assert!(
            (change + contact.force * h).length() < 1e-15,
            "{change:?} N·s against −F h = {:?} N·s",
            -contact.force * h
        );
    }
}
