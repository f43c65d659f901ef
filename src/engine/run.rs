//! The engine's stepper: initial stance, brake controller, contact forces, step-size control,
//! events, energy ledger, trajectory and summary.

use super::contact::{ContactModel, TipContact, TipForce};
use super::hopper::{HopperBody, HopperState};
use super::terrain::Ground;
use crate::scene::{Brake, Params, Scene, Stop};
use crate::{Event, Launch, Model, RunOutput, SimError, Summary, Touchdown, Trajectory, analytic};
use rapier2d_f64::math::Vector;

/// Trajectory columns the engine adds to the contract's base columns (whose `flywheel_rpm` is
/// the flywheel's speed relative to the body, positive in its spin sense: clockwise, the sense
/// whose braking hops the rover to +x): summed contact forces,
/// whether any tip slides, how many tips touch, and the energy ledger (J), whose sum
/// `energy_total_J` = kinetic + potential + spring + damping + friction + brake losses − motor
/// work stays constant.
pub const TRAJECTORY_COLUMNS: [&str; 12] = [
    "normal_force_N",
    "tangential_force_N",
    "slipping",
    "contacts",
    "kinetic_J",
    "potential_J",
    "spring_J",
    "damping_loss_J",
    "friction_loss_J",
    "brake_loss_J",
    "motor_work_J",
    "energy_total_J",
];

/// A flight carries the hop (is the launch) once the brake has stopped and every tip rises this
/// many spike lengths above the ground ...
const LAUNCH_CLEARANCE: f64 = 0.5;
/// ... or once it has lasted this long (s).
const LAUNCH_DURATION: f64 = 2.0;
/// Rest: speed (m/s) and rate (rad/s) below these, in contact, for `REST_DURATION` s.
const REST_SPEED: f64 = 1e-4;
const REST_RATE: f64 = 1e-3;
const REST_DURATION: f64 = 1.0;
/// Joint friction (N·m) that holds the flywheel locked to the platform.
const LOCK_TORQUE: f64 = 1e9;
/// Relative energy growth beyond the ledger taken as instability.
const ENERGY_TOLERANCE: f64 = 0.02;
/// Default output spacing (s) while a tip can touch the ground (ten times longer after the
/// launch), and in flight or quasi-static.
const OUTPUT_CONTACT: f64 = 1e-3;
const OUTPUT_FLIGHT: f64 = 0.1;
/// Spin-up: the body counts as quasi-static below these speeds (m/s, rad/s) ...
const QUASI_STATIC_SPEED: f64 = 1e-7;
const QUASI_STATIC_RATE: f64 = 1e-6;
/// ... after at least this long of stepped transient (s).
const QUASI_STATIC_SETTLE: f64 = 0.5;

/// The brake controller's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrakePhase {
    /// The motor accelerates the flywheel with this torque (N·m), reaction on the body.
    SpinUp(f64),
    /// The flywheel spins freely at speed; the brake engages at t = 0.
    Hold,
    /// A constant brake torque (N·m) opposes the relative speed until it is zero.
    Braking(f64),
    /// Flywheel and platform locked together.
    Locked,
    /// Brake released: the flywheel spins freely (no torque between it and the platform).
    Released,
}

/// How a step was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// At `simulation.dt`: a tip touches or can touch the ground, or a torque acts.
    Contact,
    /// Longer, in free flight with no tip able to reach the ground within the step.
    Flight,
    /// The quasi-static part of the spin-up, advanced in closed form.
    QuasiStatic,
}

/// The energy ledger (J). Kinetic, potential (m g y, zero at the start) and spring energy are
/// state; the rest accumulate over the run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ledger {
    /// ½ m v² + ½ (I_r − I_f) ω² + ½ I_f (ω + ω_rel)².
    pub kinetic: f64,
    /// m g (y − y₀).
    pub potential: f64,
    /// Normal and tangential contact springs.
    pub spring: f64,
    /// Dissipated by the contact dampers (including the unilateral cut-off).
    pub damping_loss: f64,
    /// Dissipated by sliding tips.
    pub friction_loss: f64,
    /// Dissipated by the brake.
    pub brake_loss: f64,
    /// Done by the spin-up motor.
    pub motor_work: f64,
}

impl Ledger {
    /// The ledger's sum, constant up to the integrator's error.
    pub fn total(&self) -> f64 {
        self.kinetic
            + self.potential
            + self.spring
            + self.damping_loss
            + self.friction_loss
            + self.brake_loss
            - self.motor_work
    }
}

/// The launch: the liftoff of the flight that carries the hop.
#[derive(Debug, Clone, Copy)]
struct LiftoffRecord {
    time: f64,
    state: HopperState,
}

/// A touchdown after the launch.
#[derive(Debug, Clone, Copy)]
struct TouchdownRecord {
    time: f64,
    position: Vector,
    speed: f64,
    energy: f64,
    energy_after: Option<f64>,
}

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
    contact: ContactModel,
    tips: Vec<TipContact>,
    forces: Vec<TipForce>,
    phase: BrakePhase,
    time: f64,
    dt: f64,
    flight_dt: f64,
    steps: usize,
    flight_steps: usize,
    output: (f64, f64),
    output_given: bool,
    next_output: f64,
    origin: Vector,
    start_angle: f64,
    start_height: f64,
    ledger: Ledger,
    energy_scale: f64,
    damping_generated: f64,
    events: Vec<Event>,
    trajectory: Trajectory,
    // Contact bookkeeping from the previous step's start.
    airborne: bool,
    lowest: f64,
    contact_measure: f64,
    prev_time: f64,
    // Events of the hop.
    brake_stop: Option<f64>,
    first_liftoff: Option<f64>,
    flight_start: Option<LiftoffRecord>,
    /// A liftoff (and the mechanical energy then, J) not yet a flight: no tip has left the
    /// ground since the force fell to zero.
    pending_liftoff: Option<(LiftoffRecord, f64)>,
    launch: Option<LiftoffRecord>,
    skips: usize,
    touchdowns: Vec<TouchdownRecord>,
    bounces: usize,
    rest_since: Option<f64>,
    rest: Option<(f64, Vector)>,
    max_friction_ratio: f64,
    stance_slipped: bool,
    spin_up_settle: f64,
}

fn cross_scalar(w: f64, r: Vector) -> Vector {
    w * r.perp()
}

impl Engine {
    /// The hopper at rest on its two stance spikes in static equilibrium on the ground at
    /// `environment.start_x`, flywheel at speed (or at rest before a simulated spin-up), at
    /// t = 0 (the brake) or at t = −(I_f ω_f / τ + hold) with a spin-up.
    pub fn new(scene: &Scene) -> Result<Engine, SimError> {
        let p = scene.params();
        let ground = scene.ground();
        let contact = ContactModel::from_scene(scene);
        let sim = &scene.simulation;
        let omega_f = p.flywheel_speed;
        let (phase, time) = match scene.maneuver.spin_up {
            Some(tau) => {
                let tau_min = analytic::tipping_torque(&p);
                if !(tau > 0.0 && tau < tau_min) {
                    return Err(SimError::NotApplicable(format!(
                        "maneuver.spin_up = {tau} N·m must be in (0, τ_min = {tau_min:.6e} N·m) \
                         (Eq 6): the reaction would tip the body over"
                    )));
                }
                let duration = p.flywheel_inertia * omega_f / tau + scene.maneuver.hold_s;
                (BrakePhase::SpinUp(tau), -duration)
            }
            None => (BrakePhase::Hold, 0.0),
        };

        // Stance geometry: both stance tips on the ground, the forward one at start_x.
        let l = p.spike_length;
        let a = l * p.spike_angle.sin();
        let b = l * p.spike_angle.cos();
        let (front, _) = ground.surface_at(scene.environment.start_x);
        let rear = rear_contact(&ground, scene.environment.start_x, front, 2.0 * a);
        let chord = (front - rear).normalize();
        let psi = chord.y.atan2(chord.x);
        let normal = chord.perp();
        // Linear static equilibrium on two tip springs (K along n and t): sink u_n, slide u_t,
        // tilt φ, with the anchors at the touching points.
        let k = contact.stiffness;
        let mg = p.mass * p.gravity;
        let (g_t, g_n) = (mg * psi.sin(), mg * psi.cos());
        let u_n = match sim.initial_penetration {
            Some(pen) => -pen,
            None => -g_n / (2.0 * k),
        };
        let phi = b * g_t / (2.0 * k * a * a);
        let u_t = -g_t / (2.0 * k) - phi * b;
        let centre = front - a * chord + b * normal + u_t * chord + u_n * normal;
        let angle = psi + phi;
        let mut hopper = HopperBody::new(scene, centre, angle, sim.dt);
        let spin = match phase {
            BrakePhase::SpinUp(_) => 0.0,
            _ => -omega_f,
        };
        hopper.set_velocities(Vector::ZERO, 0.0, spin);
        let mut tips = vec![TipContact::default(); hopper.tips().len()];
        tips[0].anchor = Some(front);
        tips[1].anchor = Some(rear);
        let output = match sim.output_interval {
            Some(dt) => (dt, dt),
            None => (OUTPUT_CONTACT, OUTPUT_FLIGHT),
        };
        let energy_scale = 0.5 * p.flywheel_inertia * omega_f * omega_f + mg * l;
        let mut columns: Vec<&str> = Vec::new();
        columns.extend(TRAJECTORY_COLUMNS);
        let mut engine = Engine {
            p,
            hopper,
            ground,
            contact,
            forces: vec![TipForce::default(); tips.len()],
            tips,
            phase,
            time,
            dt: sim.dt,
            flight_dt: sim.flight_dt,
            steps: 0,
            flight_steps: 0,
            output,
            output_given: sim.output_interval.is_some(),
            next_output: time,
            origin: front,
            start_angle: angle,
            start_height: centre.y,
            ledger: Ledger::default(),
            energy_scale,
            damping_generated: 0.0,
            events: Vec::new(),
            trajectory: Trajectory::new(&columns),
            airborne: false,
            lowest: 0.0,
            contact_measure: 0.0,
            prev_time: time,
            brake_stop: None,
            first_liftoff: None,
            flight_start: None,
            pending_liftoff: None,
            launch: None,
            skips: 0,
            touchdowns: Vec::new(),
            bounces: 0,
            rest_since: None,
            rest: None,
            max_friction_ratio: 0.0,
            stance_slipped: false,
            spin_up_settle: time + QUASI_STATIC_SETTLE,
            scene: scene.clone(),
        };
        engine.set_brake_friction();
        if let BrakePhase::SpinUp(tau) = phase {
            engine.event(
                "spin_up",
                format!(
                    "motor torque {tau} N·m towards {:.1} rpm",
                    scene.maneuver.flywheel_rpm
                ),
            );
        }
        engine.evaluate_contacts();
        let s = engine.hopper.state();
        engine.ledger.kinetic = engine.hopper.kinetic_energy(&s);
        engine.ledger.spring = engine.forces.iter().map(|f| f.spring_energy).sum();
        engine.record_row(&s);
        Ok(engine)
    }

    /// s since the brake's engagement (negative during a simulated build-up).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The hopper's state in world axes (the terrain frame rotated by the slope).
    pub fn state(&self) -> HopperState {
        self.hopper.state()
    }

    /// The brake controller's phase.
    pub fn phase(&self) -> BrakePhase {
        self.phase
    }

    /// The energy ledger at the current time.
    pub fn ledger(&self) -> Ledger {
        self.ledger
    }

    /// Each tip's contact force from the latest evaluation (stance pair first).
    pub fn tip_forces(&self) -> &[TipForce] {
        &self.forces
    }

    /// The ground.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// The multibody.
    pub fn hopper(&self) -> &HopperBody {
        &self.hopper
    }

    /// World point of the forward stance tip's initial contact: the trajectory's origin.
    pub fn origin(&self) -> Vector {
        self.origin
    }

    /// Steps taken so far (all kinds; a closed-form spin-up counts as one).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Of [`Engine::steps`], those taken in free flight (longer than `simulation.dt`).
    pub fn flight_steps(&self) -> usize {
        self.flight_steps
    }

    /// The transitions so far, in time order.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Releases the brake: from now the flywheel spins freely relative to the platform.
    pub fn release_brake(&mut self) {
        self.phase = BrakePhase::Released;
        self.set_brake_friction();
        self.event("brake_released", String::new());
    }

    /// Puts the hopper in `state` (world axes), clearing all contacts, e.g. to drop it onto the
    /// ground; the ledger restarts from the new state's energy.
    pub fn set_state(&mut self, state: HopperState) {
        self.hopper.set_pose(state.position, state.angle);
        self.hopper
            .set_velocities(state.velocity, state.rate, state.flywheel_rate);
        for tip in &mut self.tips {
            *tip = TipContact::default();
        }
        self.evaluate_contacts();
        self.airborne = !self.in_contact();
        let s = self.hopper.state();
        self.ledger = Ledger {
            kinetic: self.hopper.kinetic_energy(&s),
            potential: self.p.mass * self.p.gravity * (s.position.y - self.start_height),
            spring: self.forces.iter().map(|f| f.spring_energy).sum(),
            ..Ledger::default()
        };
        self.energy_scale = self.energy_scale.max(self.ledger.total().abs());
        self.trajectory.rows.clear();
        self.record_row(&s);
    }

    fn event(&mut self, kind: &str, detail: String) {
        self.event_at(self.time, kind, detail);
    }

    fn event_at(&mut self, time_s: f64, kind: &str, detail: String) {
        self.events.push(Event {
            time_s,
            kind: kind.to_string(),
            detail,
        });
    }

    fn set_brake_friction(&mut self) {
        let torque = match self.phase {
            BrakePhase::SpinUp(_) | BrakePhase::Hold | BrakePhase::Released => 0.0,
            BrakePhase::Braking(t) => t,
            BrakePhase::Locked => LOCK_TORQUE,
        };
        self.hopper.set_joint_friction(torque);
    }

    /// Tip forces at the current state; updates the anchors; sets `lowest` (the smallest tip
    /// distance to the ground, m, negative inside) and `contact_measure` (the largest uncut
    /// normal force, N, > 0 in contact).
    fn evaluate_contacts(&mut self) {
        let s = self.hopper.state();
        let mut lowest = f64::INFINITY;
        for i in 0..self.tips.len() {
            let p = self.hopper.world_point(self.hopper.tips()[i]);
            let q = self.ground.query(p);
            lowest = lowest.min(q.distance);
            let v = s.velocity + cross_scalar(s.rate, p - s.position);
            self.forces[i] = self.tips[i].force(&self.contact, -q.distance, q.point, q.normal, v);
        }
        self.lowest = lowest;
        self.contact_measure = self
            .forces
            .iter()
            .map(|f| f.raw_normal)
            .fold(f64::NEG_INFINITY, f64::max);
    }

    /// Whether the ground pushes on any tip (the stride ends when this falls to zero, as in the
    /// reduced model; a tip inside the ground whose spring-damper force is cut at zero is
    /// leaving it).
    fn in_contact(&self) -> bool {
        self.forces.iter().any(|f| f.normal > 0.0)
    }

    /// s, the longest step in which no tip can reach the ground (bounds from the tips' speed
    /// and the body's, both conservative), clamped to [dt, flight_dt].
    fn flight_step(&self, s: &HopperState) -> f64 {
        let g = self.p.gravity;
        let l = self.p.spike_length;
        let reach = |d: f64, u: f64, a: f64| {
            if d <= 0.0 {
                0.0
            } else {
                2.0 * d / (u + (u * u + 2.0 * a * d).sqrt())
            }
        };
        let speed = s.velocity.length();
        let w = s.rate.abs();
        let by_tips = reach(self.lowest, speed + w * l, g + w * w * l);
        let centre = self.ground.query(s.position).distance - l;
        let by_body = reach(centre, speed, g);
        by_tips.max(by_body).clamp(self.dt, self.flight_dt)
    }

    /// Takes one step and returns how.
    pub fn step(&mut self) -> Result<StepKind, SimError> {
        if self.phase == BrakePhase::Hold && self.time >= 0.0 {
            let s = self.hopper.state();
            self.engage_brake(&s);
        }
        let s = self.hopper.state();
        if let BrakePhase::SpinUp(tau) = self.phase
            && self.time >= self.spin_up_settle
            && self.quasi_static(&s)
        {
            self.advance_spin_up(tau, &s);
            self.steps += 1;
            return Ok(StepKind::QuasiStatic);
        }
        let torque_free = matches!(self.phase, BrakePhase::Locked | BrakePhase::Released);
        let flight = torque_free && !self.in_contact();
        let mut h = if flight {
            self.flight_step(&s)
        } else {
            self.dt
        };
        let mut kind = if h > self.dt {
            StepKind::Flight
        } else {
            StepKind::Contact
        };
        // Land exactly on the brake's engagement and on a Time stop.
        for mark in [Some(0.0), self.stop_time()].into_iter().flatten() {
            if self.time < mark && self.time + h > mark {
                h = mark - self.time;
                if h <= self.dt {
                    kind = StepKind::Contact;
                }
            }
        }
        let g = self.p.gravity;
        let motor = match self.phase {
            BrakePhase::SpinUp(tau) => -tau,
            _ => 0.0,
        };
        self.hopper.reset_forces();
        let mut levers = [Vector::ZERO; 8];
        for i in 0..self.tips.len() {
            let p = self.hopper.world_point(self.hopper.tips()[i]);
            if let Some(r) = levers.get_mut(i) {
                *r = p - s.position;
            }
            if self.forces[i].normal > 0.0 || self.forces[i].tangential != 0.0 {
                self.hopper.add_force_at_point(self.forces[i].force, p);
            }
        }
        if motor != 0.0 {
            self.hopper.add_motor_torque(motor);
        }
        // Gravity in two half kicks around the rapier step: exact for a ballistic flight.
        let kick = Vector::new(0.0, -0.5 * g * h);
        self.hopper
            .set_velocities(s.velocity + kick, s.rate, s.flywheel_rate);
        self.hopper.step(h);
        let mid = self.hopper.state();
        self.hopper
            .set_velocities(mid.velocity + kick, mid.rate, mid.flywheel_rate);
        let s1 = self.hopper.state();
        self.steps += 1;

        // Ledger: every force's work over the step with the mean generalized velocity, which
        // is exact for semi-implicit Euler under constant forces.
        let v_mean = 0.5 * (s.velocity + s1.velocity);
        let w_mean = 0.5 * (s.rate + s1.rate);
        for i in 0..self.tips.len() {
            let f = self.forces[i];
            if f.viscous != Vector::ZERO {
                let r = levers.get(i).copied().unwrap_or_default();
                let v_tip = v_mean + cross_scalar(w_mean, r);
                let loss = -h * f.viscous.dot(v_tip);
                self.ledger.damping_loss += loss;
                // A passive damper only takes energy; an explicit one past its stable step
                // overshoots and gives it back.
                self.damping_generated += (-loss).max(0.0);
            }
        }
        let rel_mean = 0.5 * (s.flywheel_rate + s1.flywheel_rate);
        let flywheel_torque = self.hopper.flywheel_inertia()
            * ((s1.rate + s1.flywheel_rate) - (s.rate + s.flywheel_rate))
            / h;
        let brake_torque = flywheel_torque - motor;
        self.ledger.brake_loss -= h * brake_torque * rel_mean;
        self.ledger.motor_work += h * motor * rel_mean;
        self.prev_time = self.time;
        self.time += h;
        let prev = (self.contact_measure, self.lowest);
        let prev_airborne = self.airborne;
        self.evaluate_contacts();
        self.update_state_ledger(&s1);
        self.check(&s1)?;
        if kind == StepKind::Flight {
            self.flight_steps += 1;
            self.output_flight(&s, h);
        }
        self.controller(&s, &s1, h);
        self.contact_events(&s1, prev_airborne, prev, h);
        if kind != StepKind::Flight && self.time + 1e-12 >= self.next_output {
            self.record_row(&s1);
        }
        Ok(kind)
    }

    fn update_state_ledger(&mut self, s: &HopperState) {
        self.ledger.kinetic = self.hopper.kinetic_energy(s);
        self.ledger.potential = self.p.mass * self.p.gravity * (s.position.y - self.start_height);
        self.ledger.spring = self.forces.iter().map(|f| f.spring_energy).sum();
        self.ledger.friction_loss += self.forces.iter().map(|f| f.slip_loss).sum::<f64>();
    }

    fn check(&self, s: &HopperState) -> Result<(), SimError> {
        let finite = s.position.is_finite()
            && s.velocity.is_finite()
            && s.rate.is_finite()
            && s.flywheel_rate.is_finite();
        if !finite {
            return Err(SimError::Unstable {
                time_s: self.time,
                reason: "the state is not finite (NaN or infinity)".into(),
            });
        }
        let scale = self.energy_scale.max(self.ledger.motor_work.abs());
        if self.damping_generated > ENERGY_TOLERANCE * scale {
            return Err(SimError::Unstable {
                time_s: self.time,
                reason: format!(
                    "the contact dampers returned {:.3e} J: the explicit contact step is                      unstable for this K and C; reduce simulation.dt",
                    self.damping_generated
                ),
            });
        }
        let growth = self.ledger.total() - self.initial_total();
        if growth > ENERGY_TOLERANCE * scale {
            return Err(SimError::Unstable {
                time_s: self.time,
                reason: format!(
                    "energy grew {growth:.3e} J beyond the ledger ({:.1} % of {scale:.3e} J); \
                     reduce simulation.dt",
                    100.0 * growth / scale
                ),
            });
        }
        Ok(())
    }

    fn initial_total(&self) -> f64 {
        self.trajectory
            .rows
            .first()
            .and_then(|r| r.last().copied())
            .unwrap_or(self.ledger.total())
    }

    fn stop_time(&self) -> Option<f64> {
        match self.scene.simulation.stop {
            Stop::Time(t) => Some(t),
            _ => None,
        }
    }

    /// The brake controller's transitions after a step.
    fn controller(&mut self, before: &HopperState, s: &HopperState, h: f64) {
        if self.phase == BrakePhase::Hold && self.time >= -1e-12 {
            self.time = self.time.max(0.0);
            self.engage_brake(s);
            return;
        }
        let omega_f = self.p.flywheel_speed;
        match self.phase {
            BrakePhase::SpinUp(tau) if s.flywheel_rate.abs() >= omega_f => {
                self.end_spin_up(tau, s);
            }
            BrakePhase::Braking(torque) if s.flywheel_rate.abs() <= 1e-9 * omega_f.max(1.0) => {
                // The stop instant within the step, at the full torque's deceleration of the
                // relative speed (platform free: the upper bound of the rate).
                let i_f = self.hopper.flywheel_inertia();
                let decel = torque * (1.0 / i_f + 1.0 / self.hopper.platform_inertia());
                let frac = (before.flywheel_rate.abs() / (decel * h)).min(1.0);
                self.brake_stop = Some(self.time - h + frac * h);
                self.phase = BrakePhase::Locked;
                self.set_brake_friction();
                self.event_at(
                    self.time - h + frac * h,
                    "flywheel_stopped",
                    format!("brake loss {:.6} J; locked", self.ledger.brake_loss),
                );
            }
            _ => {}
        }
    }

    fn engage_brake(&mut self, s: &HopperState) {
        match self.scene.maneuver.brake {
            Brake::Impulsive => {
                // Zero the relative speed at once, keeping the spin momentum about the centre of
                // mass (an internal impulse: the compliant ground gives none in zero time).
                let before = self.hopper.kinetic_energy(s);
                let rate =
                    s.rate + self.hopper.flywheel_inertia() * s.flywheel_rate / self.p.inertia;
                self.hopper.set_velocities(s.velocity, rate, 0.0);
                let after = self.hopper.kinetic_energy(&self.hopper.state());
                self.ledger.brake_loss += before - after;
                self.ledger.kinetic = after;
                self.phase = BrakePhase::Locked;
                self.brake_stop = Some(self.time);
                self.event(
                    "brake",
                    format!(
                        "impulsive: body rate {rate:.6} rad/s about the centre of mass, \
                         brake loss {:.6} J",
                        before - after
                    ),
                );
            }
            Brake::Constant { torque } => {
                self.phase = if s.flywheel_rate == 0.0 {
                    self.brake_stop = Some(self.time);
                    BrakePhase::Locked
                } else {
                    BrakePhase::Braking(torque)
                };
                self.event("brake", format!("constant torque {torque} N·m"));
            }
        }
        self.set_brake_friction();
    }

    fn quasi_static(&self, s: &HopperState) -> bool {
        // At rest on the springs the step-end velocity reads −½ g dt (gravity's half kick).
        let speed = QUASI_STATIC_SPEED + self.p.gravity * self.dt;
        self.in_contact()
            && s.velocity.length() < speed
            && s.rate.abs() < QUASI_STATIC_RATE
            && self.forces.iter().all(|f| !f.slipping)
            && self
                .forces
                .iter()
                .all(|f| f.tangential.abs() <= 0.99 * self.contact.friction * f.normal)
    }

    /// The quasi-static build-up in closed form: the body held in static equilibrium by its
    /// stance springs against the motor's reaction, the flywheel accelerating at τ / I_f.
    fn advance_spin_up(&mut self, tau: f64, s: &HopperState) {
        let i_f = self.hopper.flywheel_inertia();
        let omega_f = self.p.flywheel_speed;
        let duration = (omega_f - s.flywheel_rate.abs()) * i_f / tau;
        let start = self.time;
        let ratio = self
            .forces
            .iter()
            .filter(|f| f.normal > 0.0)
            .map(|f| f.tangential.abs() / f.normal)
            .fold(0.0, f64::max);
        // Rows at the flight spacing along the closed form.
        let spacing = self.output.1;
        let mut t = self.next_output.max(start);
        while t < start + duration {
            let w = s.flywheel_rate.abs() + tau * (t - start) / i_f;
            let state = HopperState {
                flywheel_rate: -w,
                ..*s
            };
            let saved = self.time;
            self.time = t;
            let mut ledger = self.ledger;
            let before = self.hopper.kinetic_energy(s);
            let now = self.hopper.kinetic_energy(&state);
            ledger.kinetic = now;
            ledger.motor_work += now - before;
            let kept = self.ledger;
            self.ledger = ledger;
            self.record_row(&state);
            self.ledger = kept;
            self.time = saved;
            t += spacing;
        }
        let before = self.hopper.kinetic_energy(s);
        self.hopper.set_velocities(s.velocity, s.rate, -omega_f);
        let after_state = self.hopper.state();
        let after = self.hopper.kinetic_energy(&after_state);
        self.ledger.motor_work += after - before;
        self.ledger.kinetic = after;
        self.time = start + duration;
        self.event_at(
            start,
            "quasi_static",
            format!(
                "body at rest under the motor's reaction (friction ratio {ratio:.4}); \
                 {duration:.3} s of spin-up advanced in closed form"
            ),
        );
        self.end_spin_up(tau, &after_state);
    }

    fn end_spin_up(&mut self, tau: f64, s: &HopperState) {
        let omega_f = self.p.flywheel_speed;
        // Land the flywheel exactly on the commanded speed, keeping the spin momentum.
        let extra = s.flywheel_rate.abs() - omega_f;
        if extra != 0.0 {
            let before = self.hopper.kinetic_energy(s);
            let rel = -omega_f;
            let rate =
                s.rate - self.hopper.flywheel_inertia() * (rel - s.flywheel_rate) / self.p.inertia;
            self.hopper.set_velocities(s.velocity, rate, rel);
            let after = self.hopper.kinetic_energy(&self.hopper.state());
            self.ledger.motor_work += after - before;
            self.ledger.kinetic = after;
        }
        self.phase = BrakePhase::Hold;
        self.set_brake_friction();
        self.event(
            "hold",
            format!(
                "spin-up done at {:.1} rpm (motor {tau} N·m, work {:.4} J); holding {:.4} s",
                self.scene.maneuver.flywheel_rpm, self.ledger.motor_work, -self.time
            ),
        );
    }

    /// Liftoff, touchdown, launch, rest; friction statistics.
    fn contact_events(
        &mut self,
        s: &HopperState,
        prev_airborne: bool,
        (prev_measure, prev_lowest): (f64, f64),
        h: f64,
    ) {
        let braked = self.time > 0.0;
        if braked {
            for f in &self.forces {
                if f.normal > 0.0 {
                    self.max_friction_ratio =
                        self.max_friction_ratio.max(f.tangential.abs() / f.normal);
                }
                if f.slipping && self.first_liftoff.is_none() {
                    self.stance_slipped = true;
                }
            }
        }
        let airborne = !self.in_contact();
        // Liftoff at the contact force's zero crossing (but not before a brake stop in the same
        // step: the force drops when the brake torque ends), touchdown at the lowest tip's.
        let cross = |before: f64, now: f64| {
            let span = now - before;
            let frac = if span != 0.0 {
                (-before / span).clamp(0.0, 1.0)
            } else {
                1.0
            };
            self.prev_time + frac * h
        };
        let liftoff_time = cross(prev_measure, self.contact_measure)
            .max(self.brake_stop.unwrap_or(f64::NEG_INFINITY).min(self.time));
        let touchdown_time = cross(prev_lowest, self.lowest);
        // The state at the crossing, back along the (ballistic) step.
        let now = self.time;
        let at = |t: f64| s.position - s.velocity * (now - t);
        if airborne && !prev_airborne && braked {
            let record = LiftoffRecord {
                time: liftoff_time,
                state: *s,
            };
            self.pending_liftoff = Some((record, self.mechanical_energy(s)));
        }
        // The push can fall to zero while a tip is still in the ground (the damper's cut-off):
        // the liftoff counts once every tip is out, so such a dropout is neither a liftoff nor,
        // when the push returns, a skip.
        if airborne
            && self.lowest > 0.0
            && let Some((record, energy)) = self.pending_liftoff.take()
        {
            if self.first_liftoff.is_none() {
                self.first_liftoff = Some(record.time);
            }
            if let Some(last) = self.touchdowns.last_mut()
                && last.energy_after.is_none()
            {
                last.energy_after = Some(energy);
                self.bounces += 1;
            }
            self.flight_start = Some(record);
            self.event_at(record.time, "liftoff", String::new());
        }
        if !airborne && prev_airborne && braked && self.pending_liftoff.take().is_none() {
            let time = touchdown_time;
            self.flight_start = None;
            if self.launch.is_some() {
                let first = self.touchdowns.is_empty();
                self.touchdowns.push(TouchdownRecord {
                    time,
                    position: at(time) - self.origin,
                    speed: s.velocity.length(),
                    energy: self.mechanical_energy(s),
                    energy_after: None,
                });
                self.event_at(
                    time,
                    if first { "landing" } else { "touchdown" },
                    format!("speed {:.6} m/s", s.velocity.length()),
                );
            } else {
                self.skips += 1;
                self.event_at(time, "touchdown", "skip before the launch".into());
            }
        }
        // A body still spun by the brake can sweep its tips clear for an instant and strike
        // again: its flight is the launch only once the brake has stopped.
        if airborne
            && self.launch.is_none()
            && !matches!(self.phase, BrakePhase::Braking(_))
            && let Some(start) = self.flight_start
            && (self.lowest > LAUNCH_CLEARANCE * self.p.spike_length
                || self.time - start.time > LAUNCH_DURATION)
        {
            self.launch = Some(start);
            let v = start.state.velocity;
            self.event_at(
                start.time,
                "launch",
                format!(
                    "hop speed {:.6} m/s at {:.4}° after {} skip(s)",
                    v.length(),
                    v.y.atan2(v.x).to_degrees(),
                    self.skips
                ),
            );
        }
        self.airborne = airborne;
        // Rest.
        let still = !airborne
            && braked
            && s.velocity.length() < REST_SPEED
            && s.rate.abs() < REST_RATE
            && !matches!(self.phase, BrakePhase::Braking(_));
        if still {
            let since = *self.rest_since.get_or_insert(self.time);
            if self.rest.is_none() && self.time - since >= REST_DURATION {
                self.rest = Some((since, s.position - self.origin));
                let energy = self.mechanical_energy(s);
                if let Some(last) = self.touchdowns.last_mut()
                    && last.energy_after.is_none()
                {
                    last.energy_after = Some(energy);
                }
                self.event_at(since, "rest", String::new());
            }
        } else {
            self.rest_since = None;
        }
    }

    /// J, kinetic + potential + spring energy.
    fn mechanical_energy(&self, s: &HopperState) -> f64 {
        self.hopper.kinetic_energy(s)
            + self.p.mass * self.p.gravity * (s.position.y - self.start_height)
            + self.ledger.spring
    }

    /// Rows at the output times inside a flight step from `s` (exact ballistic motion).
    fn output_flight(&mut self, s: &HopperState, h: f64) {
        let start = self.time - h;
        let saved = (self.time, self.ledger);
        while self.next_output <= saved.0 {
            let tau = self.next_output - start;
            let state = HopperState {
                position: s.position + s.velocity * tau
                    - Vector::new(0.0, 0.5 * self.p.gravity * tau * tau),
                angle: s.angle + s.rate * tau,
                velocity: s.velocity - Vector::new(0.0, self.p.gravity * tau),
                ..*s
            };
            self.time = self.next_output;
            self.ledger.kinetic = self.hopper.kinetic_energy(&state);
            self.ledger.potential =
                self.p.mass * self.p.gravity * (state.position.y - self.start_height);
            self.record_forces_row(&state, 0.0, 0.0, false, 0);
        }
        (self.time, self.ledger) = saved;
    }

    fn record_row(&mut self, s: &HopperState) {
        let normal = self.forces.iter().map(|f| f.normal).sum();
        let tangential = self.forces.iter().map(|f| f.tangential).sum();
        let slipping = self.forces.iter().any(|f| f.slipping);
        let contacts = self.forces.iter().filter(|f| f.normal > 0.0).count();
        self.record_forces_row(s, normal, tangential, slipping, contacts);
    }

    fn record_forces_row(
        &mut self,
        s: &HopperState,
        normal: f64,
        tangential: f64,
        slipping: bool,
        contacts: usize,
    ) {
        let rel = s.position - self.origin;
        let l = &self.ledger;
        self.trajectory.rows.push(vec![
            self.time,
            rel.x,
            rel.y,
            (s.angle - self.start_angle).to_degrees(),
            s.velocity.x,
            s.velocity.y,
            s.rate,
            crate::scene::radps_to_rpm(-s.flywheel_rate),
            normal,
            tangential,
            if slipping { 1.0 } else { 0.0 },
            contacts as f64,
            l.kinetic,
            l.potential,
            l.spring,
            l.damping_loss,
            l.friction_loss,
            l.brake_loss,
            l.motor_work,
            l.total(),
        ]);
        let contact = !matches!(self.phase, BrakePhase::SpinUp(_))
            && (self.in_contact() || !matches!(self.phase, BrakePhase::Locked));
        let interval = match (contact, self.launch.is_some(), self.output_given) {
            (false, _, _) => self.output.1,
            // Landings and settling, which may last minutes, at a tenth of the stride's rate.
            (true, true, false) => 10.0 * self.output.0,
            (true, _, _) => self.output.0,
        };
        self.next_output = self.time + interval;
    }

    /// Whether the stop condition is met.
    fn done(&self) -> bool {
        match self.scene.simulation.stop {
            Stop::Liftoff => self.launch.is_some(),
            Stop::FirstTouchdown => !self.touchdowns.is_empty(),
            Stop::Rest => self.rest.is_some(),
            Stop::Time(t) => self.time >= t - 1e-12,
        }
    }

    /// Runs to the stop condition (`simulation.stop`), or to rest if the hopper comes to rest
    /// without launching while the stop waits for the hop, and reports the hop.
    pub fn run(mut self) -> Result<RunOutput, SimError> {
        self.run_to_stop()?;
        Ok(self.into_output())
    }

    /// Steps until the stop condition (see [`Engine::run`]); `simulation.max_time` guards it.
    pub fn run_to_stop(&mut self) -> Result<(), SimError> {
        let max_time = self.scene.simulation.max_time;
        let waits_for_hop = matches!(
            self.scene.simulation.stop,
            Stop::Liftoff | Stop::FirstTouchdown
        );
        while !self.done() {
            if waits_for_hop && self.rest.is_some() && self.launch.is_none() {
                break;
            }
            if self.time > max_time {
                let what = match self.scene.simulation.stop {
                    Stop::Liftoff => "launch",
                    Stop::FirstTouchdown => "touchdown after the launch",
                    Stop::Rest => "rest",
                    Stop::Time(_) => "end time",
                };
                return Err(SimError::Timeout {
                    what: what.into(),
                    time_s: max_time,
                });
            }
            self.step()?;
        }
        Ok(())
    }

    /// The summary of the run so far.
    pub fn summary(&self) -> Summary {
        let p = &self.p;
        let mut notes = Vec::new();
        let launch = self.launch.map(|l| l.state);
        let (v, rate, stride) = match (launch, self.launch) {
            (Some(s), Some(l)) => (s.velocity, -s.rate, l.time),
            _ => {
                notes.push("the hopper did not launch".to_string());
                (Vector::ZERO, 0.0, 0.0)
            }
        };
        let hop = Launch::from_velocity(v.x, v.y, p.gravity, p.slope);
        let fly = 0.5 * p.flywheel_inertia * p.flywheel_speed * p.flywheel_speed;
        let efficiency = if fly > 0.0 {
            (0.5 * p.mass * v.length_squared() + 0.5 * p.inertia * rate * rate) / fly
        } else {
            0.0
        };
        let stopped = match (self.brake_stop, self.first_liftoff) {
            (Some(stop), Some(lift)) => stop <= lift,
            (Some(_), None) => true,
            _ => false,
        };
        if self.skips > 0 {
            notes.push(format!(
                "{} skip(s) between the first liftoff and the launch",
                self.skips
            ));
        }
        let touchdowns = self
            .touchdowns
            .iter()
            .map(|t| Touchdown {
                time_s: t.time,
                x_m: t.position.x,
                y_m: t.position.y,
                speed_mps: t.speed,
                energy_lost_J: t.energy_after.map(|e| t.energy - e),
            })
            .collect();
        Summary {
            model: Model::Engine,
            tau_min_Nm: analytic::tipping_torque(p),
            efficiency,
            stride_duration_s: stride,
            hop_angle_deg: if launch.is_some() {
                hop.hop_angle_deg
            } else {
                0.0
            },
            hop_speed_mps: hop.hop_speed_mps,
            body_rate_radps: rate,
            range_flat_m: if launch.is_some() {
                hop.range_flat_m
            } else {
                0.0
            },
            range_slope_m: if launch.is_some() {
                hop.range_slope_m
            } else {
                0.0
            },
            flywheel_stopped_before_liftoff: stopped,
            first_liftoff_s: self.first_liftoff,
            skips: Some(self.skips),
            touchdowns: Some(touchdowns),
            bounces: Some(self.bounces),
            rest_time_s: self.rest.map(|r| r.0),
            rest_x_m: self.rest.map(|r| r.1.x),
            max_friction_ratio: Some(self.max_friction_ratio),
            stance_slipped: Some(self.stance_slipped),
            notes,
        }
    }

    /// The run's output: summary, trajectory (with a last row at the current time) and events.
    pub fn into_output(mut self) -> RunOutput {
        let s = self.hopper.state();
        if self.trajectory.rows.last().map(|r| r[0]) != Some(self.time) {
            self.record_row(&s);
        }
        self.event("stop", format!("{:?}", self.scene.simulation.stop));
        let summary = self.summary();
        self.events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        RunOutput {
            summary,
            trajectory: self.trajectory,
            events: self.events,
        }
    }
}

/// The rear stance tip's ground point: the surface point behind `front` at chord `span` (m).
fn rear_contact(ground: &Ground, start_x: f64, front: Vector, span: f64) -> Vector {
    let gap = |x: f64| (ground.surface_at(x).0 - front).length() - span;
    let mut lo = start_x;
    let mut hi = start_x - span;
    let mut tries = 0;
    while gap(hi) < 0.0 && tries < 60 {
        lo = hi;
        hi -= span;
        tries += 1;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if gap(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    ground.surface_at(0.5 * (lo + hi)).0
}
