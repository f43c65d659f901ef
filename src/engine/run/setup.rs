//! The engine's start: the hopper in static equilibrium on its stance spikes (or a state set
//! by hand), every stage made and the first row recorded.

use super::Engine;
use crate::SimError;
use crate::engine::body::BodyShape;
use crate::engine::brake::{BrakeController, BrakePhase};
use crate::engine::contact::ContactModel;
use crate::engine::contacts::Contacts;
use crate::engine::control::Program;
use crate::engine::hopper::{HopperBody, HopperState, Sets, spike_angles};
use crate::engine::ledger::{EnergyCheck, Ledger};
use crate::engine::neighbours::Neighbours;
use crate::engine::recorder::Recorder;
use crate::engine::spike::Spikes;
use crate::engine::spin_up::SpinUp;
use crate::engine::stance::Stance;
use crate::engine::stepper::Stepper;
use crate::engine::tracker::Tracker;
use crate::engine::world::{World, terrain_collider};
use crate::scene::Scene;
use rapier2d_f64::math::Vector;
use rapier2d_f64::prelude::ColliderHandle;

impl Engine {
    /// The hopper at rest on its two stance spikes in static equilibrium on the ground at
    /// `environment.start_x`, flywheel at speed (or at rest before a simulated spin-up), at
    /// t = 0 (the brake) or at t = −(I_f ω_f / τ + hold) with a spin-up; or, with
    /// `environment.start_height`, in flight above that point at t = 0 in the `start_*` state,
    /// the flywheel locked at rest, its flight counted as the launch (no brake, no stride).
    pub fn new(scene: &Scene) -> Result<Engine, SimError> {
        let p = scene.params();
        let mut world = World::new(p.spike_length, Vector::new(0.0, -p.gravity));
        let friction = scene.environment.contact.friction;
        let terrain = world
            .colliders
            .insert(terrain_collider(&scene.ground(), friction));
        let mut engine = Engine::spawn(scene, &mut world.sets(), vec![terrain])?;
        engine.world = Some(world);
        Ok(engine)
    }

    /// The scene's hopper spawned into `sets` (a rapier user's, or the engine's own), as
    /// [`Engine::new`] starts it; its contacts with the `terrain` colliders are the scene
    /// ground's exact queries, not parry's. Its world is stepped by its owner (`plugin.rs`).
    pub(in crate::engine) fn spawn(
        scene: &Scene,
        sets: &mut Sets,
        terrain: Vec<ColliderHandle>,
    ) -> Result<Engine, SimError> {
        let p = scene.params();
        let ground = scene.ground();
        let model = ContactModel::from_scene(scene);
        let sim = &scene.simulation;
        let spin_up = SpinUp::from_scene(scene, &p);
        let (phase, time) = match &spin_up {
            Some((s, start)) => (BrakePhase::SpinUp(s.torque), *start),
            None => (BrakePhase::Hold, 0.0),
        };
        let flight = scene.flight_start();
        let stance = match &flight {
            Some(start) => Stance::in_flight(scene, &ground, start),
            None => Stance::equilibrium(scene, &p, &ground, model.stiffness),
        };
        let mut hopper = HopperBody::spawn(scene, stance.centre, stance.angle, sets);
        let spin = match phase {
            BrakePhase::SpinUp(_) => 0.0,
            _ => -p.flywheel_speed,
        };
        let (velocity, rate) = flight.map_or((Vector::ZERO, 0.0), |f| (f.velocity, f.rate));
        hopper.set_velocities(velocity, rate, spin);
        let anchors = [stance.front, stance.rear];
        let anchors: &[Vector] = if flight.is_some() { &[] } else { &anchors };
        let plane = scene.profile().vertices() == 0;
        // A stance start's compressed tips where the suspension holds them.
        let spikes = Spikes::new(
            &spike_angles(scene),
            p.spike_length,
            scene.hopper.spike_suspension,
            &stance.travel,
        );
        let full: Vec<Vector> = spikes.full_extension().collect();
        let body = scene
            .hopper
            .body_radius
            .map(|r| BodyShape::new(&ground, plane, r, &full, p.spike_length));
        let contacts = Contacts::new(model, &spikes, body, anchors);
        let reach = p.spike_length.max(scene.hopper.body_radius.unwrap_or(0.0));
        let omega_f = p.flywheel_speed;
        // A drop's energy: its kinetic energy and its fall to the ground under it.
        let drop = flight.map_or(0.0, |f| {
            0.5 * p.mass * f.velocity.length_squared()
                + 0.5 * p.inertia * f.rate * f.rate
                + p.mass * p.gravity * f.height
        });
        let energy_scale = 0.5 * p.flywheel_inertia * omega_f * omega_f
            + p.mass * p.gravity * p.spike_length
            + drop;
        // In flight the flywheel starts locked to the body and no brake engages.
        let phase = if flight.is_some() {
            BrakePhase::Locked
        } else {
            phase
        };
        let brake =
            BrakeController::new(scene.maneuver.brake, omega_f, p.inertia, phase, &mut hopper);
        let mut events = Vec::new();
        if let Some((s, _)) = &spin_up {
            events.push(s.start_event(time));
        }
        let ledger = Ledger::default();
        let tau_min = crate::analytic::tipping_torque(&p);
        let mut engine = Engine {
            tracker: Tracker::new(stance.front, p.spike_length),
            recorder: Recorder::new(
                sim.output_interval,
                time,
                stance.front,
                stance.angle,
                spikes.len(),
            ),
            stepper: Stepper::new(
                sim.dt,
                sim.flight_dt,
                Stepper::contact_cap(model.stiffness, p.tip_effective_mass()),
            ),
            check: EnergyCheck::new(&ledger, energy_scale),
            ledger,
            p,
            hopper,
            ground,
            contacts,
            brake,
            spin_up: spin_up.map(|(s, _)| s),
            program: Program::from_scene(scene, &p),
            spikes,
            events,
            time,
            start_height: stance.centre.y,
            origin: stance.front,
            tau_min,
            step_limit: super::MAX_STEPS,
            rest_pose: None,
            world: None,
            neighbours: Neighbours::new(model, terrain, reach),
            scene: scene.clone(),
        };
        engine
            .contacts
            .evaluate(&engine.hopper, &engine.spikes, &engine.ground, Vector::ZERO);
        let s = engine.hopper.state();
        if flight.is_some() {
            engine.tracker.start_in_flight(engine.time, &s);
        }
        engine.ledger.kinetic = engine.hopper.kinetic_energy(&s);
        engine.ledger.spring = engine.contacts.spring_energy(&engine.spikes);
        engine.check = EnergyCheck::new(&engine.ledger, energy_scale);
        engine.record(&s);
        Ok(engine)
    }

    /// Puts the hopper in `state` (world axes), clearing all contacts, e.g. to drop it onto the
    /// ground; the ledger and its baseline restart from the new state's energy.
    pub fn set_state(&mut self, state: HopperState) {
        let world = self
            .world
            .as_mut()
            .expect("an engine made by Engine::new owns its world");
        self.hopper
            .set_pose(state.position, state.angle, &mut world.sets());
        self.hopper
            .set_velocities(state.velocity, state.rate, state.flywheel_rate);
        self.contacts.clear();
        let contact =
            self.contacts
                .evaluate(&self.hopper, &self.spikes, &self.ground, Vector::ZERO);
        self.tracker.set_airborne(!contact.in_contact);
        let s = self.hopper.state();
        self.ledger = Ledger {
            kinetic: self.hopper.kinetic_energy(&s),
            potential: self.potential(&s),
            spring: self.contacts.spring_energy(&self.spikes),
            ..Ledger::default()
        };
        self.check.restart(&self.ledger);
        self.recorder.clear();
        self.record(&s);
    }
}
