//! The engine: its stages in the order [`Engine::step`] calls them. The [`Engine`]'s fields
//! are private to this module and its own files below it: `setup.rs` (its start), `report.rs`
//! (accessors, the run loop, the summary) and `maneuver.rs` (the program's place in a step);
//! every other file of the engine is a stage it holds and calls, and `plugin.rs` steps it
//! through `before_user_step` and `after_user_step`.

mod maneuver;
mod report;
mod setup;

pub use report::MAX_STEPS;

use super::brake::{BrakeController, BrakePhase};
use super::contact::ContactSummary;
use super::contacts::{Contacts, Motion};
use super::control::{CONTROL_DT, Program};
use super::hopper::{HopperBody, HopperState};
use super::ledger::{EnergyCheck, Ledger, StateEnergies, StepWork};
use super::neighbours::Neighbours;
use super::recorder::{FlightArc, MAX_ROWS, Pace, Recorder};
use super::spike::Spikes;
use super::spin_up::{Books, SpinUp};
use super::stepper::{Settling, StepKind, StepRequest, Stepper};
use super::terrain::Ground;
use super::tracker::{StepView, Tracker};
use super::world::World;
use crate::common::Extension;
use crate::scene::{Params, Scene, Stop};
use crate::{Event, SimError};
use rapier2d_f64::math::Vector;
use rapier2d_f64::prelude::{MultibodyJointSet, QueryPipeline, QueryPipelineMut, RigidBodySet};

/// The engine model of one scene: a rapier multibody on the engine's ground and contact law.
///
/// ```no_run
/// # use hopsim::engine::Engine;
/// # fn f(scene: &hopsim::scene::Scene) -> Result<(), hopsim::SimError> {
/// let mut engine = Engine::new(scene)?; // at rest on its stance spikes, brake about to engage
/// while engine.time() < 0.05 {
///     engine.step()?;
/// }
/// println!("{:?} {:?}", engine.state(), engine.ledger());
/// # Ok(()) }
/// ```
pub struct Engine {
    scene: Scene,
    p: Params,
    hopper: HopperBody,
    ground: Ground,
    contacts: Contacts,
    brake: BrakeController,
    spin_up: Option<SpinUp>,
    program: Program,
    /// Each spike's length, length motor and suspension.
    spikes: Spikes,
    stepper: Stepper,
    ledger: Ledger,
    check: EnergyCheck,
    tracker: Tracker,
    recorder: Recorder,
    events: Vec<Event>,
    /// s since the brake's engagement.
    time: f64,
    /// m, the centre of mass's initial height: potential energy's zero.
    start_height: f64,
    origin: Vector,
    /// N·m, τ_min (Eq 6): a constant brake below it holds the body still.
    tau_min: f64,
    /// The most steps [`Engine::run_to_stop`] takes.
    step_limit: usize,
    /// What the rover rested on at the tracker's rest.
    rest_pose: Option<crate::RestPose>,
    /// The engine's own rapier world (None: the hopper lives in a rapier user's world, stepped
    /// by them; `plugin.rs`).
    world: Option<World>,
    /// The contacts with the world's other bodies.
    neighbours: Neighbours,
}

/// A step as [`Engine::plan`] chose it: its length and kind and what the stages read of the
/// contact and the program at its start.
#[derive(Clone, Copy)]
pub(super) struct StepPlan {
    pub h: f64,
    pub kind: StepKind,
    /// The state at the step's start, after the brake's engagement.
    start: HopperState,
    before: ContactSummary,
    flight: bool,
    settling: bool,
    /// The contact solved implicitly: after the launch, or while a length motor is driven.
    implicit: bool,
    extension: Option<Extension>,
    motor: f64,
}

impl Engine {
    /// Takes one step of the engine's own world and returns how: the brake's engagement (and
    /// the spin-up's closed-form advance), the step's plan, the hopper's forces, the rapier
    /// step, and what follows from it.
    pub fn step(&mut self) -> Result<StepKind, SimError> {
        if let Some(kind) = self.engage()? {
            return Ok(kind);
        }
        let plan = self.plan(None);
        let mut world = self
            .world
            .take()
            .expect("an engine made by Engine::new owns its world");
        self.apply_forces(&plan, &world.queries());
        self.neighbours.react(plan.h, &mut world.bodies);
        world.step(plan.h, if plan.settling { 1 } else { 4 }, &mut self.hopper);
        self.world = Some(world);
        self.finish(&plan)
    }

    /// Before a rapier user's step of `dt` s (`plugin.rs`): the brake's engagement, the step's
    /// plan, the hopper's forces and the other bodies' reactions, written into the user's sets.
    pub(super) fn before_user_step(
        &mut self,
        dt: f64,
        queries: QueryPipelineMut,
        joints: &mut MultibodyJointSet,
    ) -> Result<StepPlan, SimError> {
        self.engage()?;
        let plan = self.plan(Some(dt));
        self.apply_forces(&plan, &queries.as_ref());
        self.neighbours.react(dt, queries.bodies);
        self.hopper.push(queries.bodies, queries.colliders, joints);
        Ok(plan)
    }

    /// After the rapier user's step planned as `plan`: the links read back from their sets,
    /// the stages that follow from the step, and the closing half kick written back where
    /// the user's reads of the links find it.
    pub(super) fn after_user_step(
        &mut self,
        plan: &StepPlan,
        bodies: &RigidBodySet,
        joints: &mut MultibodyJointSet,
    ) -> Result<StepKind, SimError> {
        self.hopper.pull(bodies, joints);
        let result = self.finish(plan);
        self.hopper.push_velocities(joints);
        result
    }

    /// The brake's engagement at t = 0, and the spin-up's quasi-static part advanced in
    /// closed form (only in the engine's own world, where nothing else moves meanwhile).
    fn engage(&mut self) -> Result<Option<StepKind>, SimError> {
        if self.brake.phase == BrakePhase::Hold && self.time >= 0.0 {
            let s = self.hopper.state();
            let event = self
                .brake
                .engage(self.time, &s, &mut self.hopper, &mut self.ledger);
            self.events.push(event);
        }
        let s = self.hopper.state();
        let g = self.p.gravity;
        if let (BrakePhase::SpinUp(_), Some(spin_up), true) =
            (self.brake.phase, &self.spin_up, self.world.is_some())
            && spin_up.quasi_static(self.time, &s, &self.contacts, g * self.stepper.dt)
        {
            let books = Books {
                ledger: &mut self.ledger,
                recorder: &mut self.recorder,
                events: &mut self.events,
            };
            self.time = spin_up.advance(
                self.time,
                &s,
                &mut self.hopper,
                &self.contacts,
                &self.spikes,
                books,
            );
            self.finish_spin_up(&self.hopper.state());
            self.stepper.steps += 1;
            self.rows_within_limit()?;
            return Ok(Some(StepKind::QuasiStatic));
        }
        Ok(None)
    }

    /// The next step: `fixed` s (a rapier user's step), or the stepper's choice.
    fn plan(&mut self, fixed: Option<f64>) -> StepPlan {
        let s = self.hopper.state();
        let g = self.p.gravity;
        let before = self.contacts.summary();
        let controlled = self.controlled_flight();
        let flight = (self.brake.torque_free() || controlled) && !before.in_contact;
        let settling = self.brake.torque_free() && self.tracker.launch.is_some();
        // An extension moves the tips along their spikes: a step bounds the spikes at
        // their longest, the lowest tip nearer by the whole travel, and ends where it arrives.
        let extension = self.program.extension();
        let (h, kind) = match fixed {
            Some(h) => (h, StepKind::Contact),
            None => {
                let (longest, travel) = self.spikes.reach(extension);
                let arrival = self.spikes.arrival(self.time, extension);
                let request = StepRequest {
                    time: self.time,
                    marks: [Some(0.0), self.stop_time(), arrival],
                    flight: flight.then_some((&s, before.lowest - travel)),
                    settling: settling.then_some(Settling {
                        state: &s,
                        lowest_free: before.lowest_free - travel,
                        entered: before.entered,
                    }),
                    gravity: g,
                    spike_length: longest,
                };
                let (h, kind) = self.stepper.next(request, &self.ground);
                (if controlled { h.min(CONTROL_DT) } else { h }, kind)
            }
        };
        StepPlan {
            h,
            kind,
            start: s,
            before,
            flight,
            settling,
            // A driven motor's force limit is an active set of the implicit contact step.
            implicit: settling || self.spikes.driven(),
            extension,
            motor: self.brake.motor_torque(),
        }
    }

    /// The step's forces on the hopper: the spikes' drive, the terrain's contact impulses, the
    /// other bodies' contacts (their reactions wait in `neighbours`), the motor's torque; then
    /// gravity's opening half kick.
    fn apply_forces(&mut self, plan: &StepPlan, queries: &QueryPipeline) {
        let (s, h, g) = (plan.start, plan.h, self.p.gravity);
        self.spikes.begin(plan.extension, h);
        self.hopper.place_tips(self.spikes.tips());
        self.hopper.reset_forces();
        let motion = Motion {
            centre: s.position,
            velocity: s.velocity - Vector::new(0.0, 0.5 * g * h),
            rate: s.rate
                + self.brake.platform_torque(s.flywheel_rate) * h / self.hopper.platform_inertia(),
            mass: self.p.mass,
            inertia: if self.brake.phase == BrakePhase::Locked {
                self.p.inertia
            } else {
                self.hopper.platform_inertia()
            },
        };
        let tolerance = self.stepper.tolerance;
        let estimate = self.contacts.solve(
            h,
            &motion,
            &mut self.hopper,
            &mut self.spikes,
            tolerance,
            plan.implicit,
        );
        if plan.settling && !plan.flight {
            self.stepper.adapt(estimate);
        }
        self.neighbours.find(h, &mut self.hopper, queries);
        if plan.motor != 0.0 {
            self.hopper.add_motor_torque(plan.motor);
        }
        let kick = Vector::new(0.0, -0.5 * g * h);
        self.hopper
            .set_velocities(s.velocity + kick, s.rate, s.flywheel_rate);
    }

    /// After the rapier step: gravity's closing half kick, then the drive, the contacts, the
    /// ledger and its check, the flight's rows, the brake controller, the tracker, the program
    /// and the row, each reading what the step did.
    fn finish(&mut self, plan: &StepPlan) -> Result<StepKind, SimError> {
        let (s, h, g) = (plan.start, plan.h, self.p.gravity);
        let mid = self.hopper.state();
        let kick = Vector::new(0.0, -0.5 * g * h);
        self.hopper
            .set_velocities(mid.velocity + kick, mid.rate, mid.flywheel_rate);
        self.stepper.steps += 1;
        let s1 = self.hopper.state();
        self.finish_drive(plan.extension, h);
        let start = self.time;
        self.time += h;
        // The implicit law's dampers read the velocity that moved the tips (the explicit one,
        // the stride's, the state's as it always did).
        let kick = Vector::new(0.0, if plan.implicit { -0.5 * g * h } else { 0.0 });
        let now = self
            .contacts
            .evaluate(&self.hopper, &self.spikes, &self.ground, kick);
        let work = StepWork {
            before: s,
            after: s1,
            h,
            motor: plan.motor,
            levers: self.contacts.levers(),
            impulses: self.contacts.impulses(),
            stick_change: self.contacts.stick_change(),
            flywheel_inertia: self.hopper.flywheel_inertia(),
            implicit: plan.implicit,
            state: StateEnergies {
                kinetic: self.hopper.kinetic_energy(&s1),
                potential: self.potential(&s1),
                spring: self.contacts.spring_energy(&self.spikes),
            },
            external_work: self.neighbours.work(),
        };
        self.check.book(&mut self.ledger, &work);
        self.check
            .check(self.time, &s1, &self.ledger)
            .map_err(|e| self.unstable_context(e, h, plan.implicit))?;
        if plan.kind == StepKind::Flight {
            self.stepper.flight_steps += 1;
            let (hopper, p, y0) = (&self.hopper, &self.p, self.start_height);
            let energies = |st: &HopperState| {
                let potential = p.mass * p.gravity * (st.position.y - y0);
                (hopper.kinetic_energy(st), potential)
            };
            let pace = self.pace();
            let arc = FlightArc {
                start: s,
                end: self.time,
                h,
                gravity: g,
            };
            let spikes = self.contacts.spike_rows(&self.spikes);
            self.recorder
                .record_flight(&arc, self.ledger, energies, &spikes, pace);
        }
        self.controller(&s, &s1, h);
        let landing = plan.settling && !plan.flight;
        let contact_force: Vector = self.contacts.impulses().iter().map(|f| f.force).sum();
        let view = StepView {
            start,
            time: self.time,
            h,
            state: s1,
            before: plan.before,
            now,
            braking: matches!(self.brake.phase, BrakePhase::Braking(t) if t >= self.tau_min),
            brake_stop: self.brake.stop,
            energy: self.hopper.kinetic_energy(&s1) + self.potential(&s1) + self.ledger.spring,
            landing_deceleration: landing.then_some(contact_force.length() / self.p.mass),
        };
        self.tracker.update(&view, &mut self.events);
        if self.tracker.rest.is_some() && self.rest_pose.is_none() {
            self.rest_pose = self.resting_on();
        }
        self.program_step(&s1, h)?;
        if plan.kind != StepKind::Flight && self.recorder.due(self.time, self.pace()) {
            self.record(&s1);
        }
        self.rows_within_limit()?;
        Ok(plan.kind)
    }

    /// An instability with what set the step's bound: K, the damping, the masses, the
    /// deepest part and what entered the ground in the step, and whether `simulation.dt`
    /// bounded that step (an implicit step's damper has no bound, so a smaller dt changes
    /// only its shortest length).
    fn unstable_context(&self, e: SimError, h: f64, implicit: bool) -> SimError {
        let SimError::Unstable { time_s, reason } = e else {
            return e;
        };
        let model = &self.contacts.model;
        let summary = self.contacts.summary();
        let damping = match (model.damping, model.law) {
            (Some(c), crate::scene::ContactLaw::KelvinVoigt) => format!("C = {c:.3e} N·s/m"),
            (Some(c), crate::scene::ContactLaw::HuntCrossley) => {
                format!("C = {c:.3e} N·s/m² (Hunt–Crossley, × the penetration)")
            }
            (None, _) => "C set per impact from environment.contact.restitution".into(),
        };
        let entered = summary.entries;
        let step = if implicit {
            "an implicit step (after the launch: its dampers have no step bound, so a smaller \
             simulation.dt shortens only the shortest step)"
        } else {
            "an explicit step (the stride: bounded by simulation.dt)"
        };
        SimError::Unstable {
            time_s,
            reason: format!(
                "{reason} [{step} of {h:.3e} s at simulation.dt = {:e} s; K = {:e} N/m, \
                 {damping}, m = {:e} kg, the tip's effective mass {:.3e} kg; deepest part: {} \
                 at {:.3e} m; entered this step: tip {}, shaft {}, body {}]",
                self.scene.simulation.dt,
                model.stiffness,
                self.p.mass,
                self.p.tip_effective_mass(),
                summary.lowest_part.name(),
                summary.lowest,
                entered.tip,
                entered.shaft,
                entered.body,
            ),
        }
    }

    /// An error once the recorder has refused a row at [`MAX_ROWS`].
    fn rows_within_limit(&self) -> Result<(), SimError> {
        if !self.recorder.full() {
            return Ok(());
        }
        Err(SimError::Limit {
            time_s: self.time,
            reason: format!(
                "the trajectory would hold more than {MAX_ROWS} rows (the limit per run); \
                 raise simulation.output_interval"
            ),
        })
    }

    /// J, m g (y − y₀).
    fn potential(&self, s: &HopperState) -> f64 {
        self.p.mass * self.p.gravity * (s.position.y - self.start_height)
    }

    /// How densely to sample after a row: quiet in flight and in the spin-up; densely inside
    /// an impact, through a step whose push drops out with a tip still in the ground too.
    fn pace(&self) -> Pace {
        let spin_up = matches!(self.brake.phase, BrakePhase::SpinUp(_));
        let contact = !spin_up && (self.contacts.summary().in_contact || !self.brake.torque_free());
        match (contact, self.tracker.launch.is_some()) {
            _ if !spin_up && self.tracker.impact(self.time) => Pace::Impact,
            (false, _) => Pace::Quiet,
            (true, true) => Pace::Landing,
            (true, false) => Pace::Stride,
        }
    }

    fn record(&mut self, s: &HopperState) {
        let (forces, pace) = (self.contacts.row_forces(), self.pace());
        let spikes = self.contacts.spike_rows(&self.spikes);
        self.recorder
            .record(self.time, *s, self.ledger, forces, &spikes, pace);
    }

    /// The brake controller's and the spin-up's transitions after a step from `before` to `s`.
    fn controller(&mut self, before: &HopperState, s: &HopperState, h: f64) {
        if self.brake.due(self.time) {
            self.time = self.time.max(0.0);
            let event = self
                .brake
                .engage(self.time, s, &mut self.hopper, &mut self.ledger);
            self.events.push(event);
            return;
        }
        let reached = self.spin_up.as_ref().is_some_and(|u| u.reached(s));
        match self.brake.phase {
            BrakePhase::SpinUp(_) if reached => self.finish_spin_up(s),
            _ => {
                let time = self.time;
                if let Some(e) =
                    self.brake
                        .after_step(time, h, before, s, &mut self.hopper, &self.ledger)
                {
                    self.events.push(e);
                }
            }
        }
    }

    fn finish_spin_up(&mut self, s: &HopperState) {
        if let Some(spin_up) = &self.spin_up {
            let event = spin_up.finish(self.time, s, &mut self.hopper, &mut self.ledger);
            self.brake.set(BrakePhase::Hold, &mut self.hopper);
            self.events.push(event);
        }
    }

    fn stop_time(&self) -> Option<f64> {
        match self.scene.simulation.stop {
            Stop::Time(t) => Some(t),
            _ => None,
        }
    }
}
