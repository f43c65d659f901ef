//! The maneuver program (`maneuver.program`): its phases in order once the hop's brake has
//! locked the flywheel, each commanding the flywheel joint (a motor torque through the motor's
//! limits, a brake, free or locked) until its end condition.
//!
//! - **Attitude hold** (in flight): a rate loop around a square-root (near time-optimal)
//!   angle law, ω_d = −sgn(e) min(k_p |e|, √(2 r a |e|), r a T), a = τ_max / (I_r − I_f) the
//!   body's largest angular acceleration, T the predicted time to touchdown, r < 1 the share of
//!   it the law plans with: the body is brought to the target and stopped by touchdown when it
//!   can be, and otherwise turned as far as it can be while still stopping by touchdown. The
//!   motor's torque is internal, so the total spin momentum (I_r − I_f) ω + I_f (ω + ω_rel) is
//!   conserved: the controller only trades it between body and flywheel.
//! - **Tumble** (on the ground): the motor's reaction drives the body about its forward (or
//!   rear) stance tip at the rate ω* = √(g / 4l) (the centripetal l ω*² a quarter of gravity:
//!   the pivot stays loaded) with gravity's torque fed forward, up to the balance point; the
//!   body falls onto the next stance pair, and once still the flywheel is slowed at half τ_min
//!   (Eq 6, so the body stays put) and locked.
//! - **Self-right** (from rest): rolls until the rover rests on a hop stance, each roll the
//!   way `righting::Way` takes off its rest pose, the motor checked against statics first.
//! - **Wait flight**: until every tip is clear of the ground by the attitude hold's clearance.
//! - **Extend** (anywhere): the spike drive's command (`spike_drive.rs`) until the length is
//!   reached or the drive stalls; the flywheel joint as it was.

use super::attitude::{pairs, pivot, touchdown};
use super::brake::BrakePhase;
use super::hopper::HopperState;
use super::motor::deliver;
use super::righting::{Points, Way, motor_can_tip, tipping_torque};
use super::spike_drive::Extension;
use super::terrain::Ground;
use super::tracker::StillWatch;
use crate::common::{AttitudeGoal, MotorLimits, Params, ProgramPhase};
use crate::scene::{Brake, Scene};
use crate::{Event, EventKind, RestPose, SimError};
use rapier2d_f64::math::Vector;
use std::f64::consts::TAU;

/// What the engine does to the flywheel joint for the program.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Command {
    /// Set the joint's phase (a motor torque, free, locked).
    Phase(BrakePhase),
    /// Engage this brake.
    Engage(Brake),
}

/// One step as the program sees it.
pub(crate) struct ProgramView<'a> {
    /// s, the step's end and its length.
    pub time: f64,
    pub h: f64,
    pub state: &'a HopperState,
    /// Whether a tip is in the ground, and the lowest tip's height above it (m).
    pub in_contact: bool,
    pub lowest: f64,
    pub phase: BrakePhase,
    /// The tips in world axes (stance pair first).
    pub tips: &'a [Vector],
    pub ground: &'a Ground,
    /// Every contact point (tips first), with its distance to the ground.
    pub points: Points<'a>,
    /// J, the motor's work so far.
    pub motor_work: f64,
    /// m, the spikes' mean length now; whether every spike is at an `Extend`'s length, and
    /// whether its drive has stalled.
    pub spike_length: f64,
    pub extended: bool,
    pub spike_stalled: bool,
}

/// s, the longest flight step while the attitude controller acts (its sample period).
pub(crate) const CONTROL_DT: f64 = 1e-2;
/// 1/s, the attitude rate loop's gain k_v (k_v × `CONTROL_DT` = 0.1: far inside the sampled
/// loop's stability bound of 2).
const RATE_GAIN: f64 = 10.0;
/// 1/s, the angle gain k_p = k_v / 4: the two loops critically damped.
const ANGLE_GAIN: f64 = 0.25 * RATE_GAIN;
/// r, the share of the largest acceleration the angle law plans with (the rest is the rate
/// loop's margin).
pub const REACH_SHARE: f64 = 0.8;
/// The tumble's body rate ω* as √(`ROLL_LOAD` g / l).
const ROLL_LOAD: f64 = 0.25;
/// 1/s, the tumble's rate loop gain.
const ROLL_GAIN: f64 = 2.0;
/// The despin torque as a share of τ_min.
const DESPIN_SHARE: f64 = 0.5;
/// Control starts once every tip is this many spike lengths above the ground (the tracker's
/// launch clearance): a body turned at once after liftoff would strike the ground with a tip.
const CONTROL_CLEARANCE: f64 = 0.5;

/// The tumble's stages.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Roll {
    /// Driven about the pivot tip (world point, m) up to the balance point.
    Up(Vector),
    /// As `Up`, then `Lower`.
    Lift(Vector),
    /// Past the balance point, still driven at the tumble's rate until another point touches.
    Lower(Vector),
    /// Rolled on the disk until a tip ahead touches, then `Lift` over it.
    Disk,
    /// Free, falling onto the next pair and settling.
    Fall,
    /// The flywheel slowed at the despin torque.
    Despin,
    /// Locked, until rest.
    Settle,
}

/// The phase being run.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Active {
    SpinUp {
        speed: f64,
        torque: f64,
    },
    Brake,
    /// `aim`: rad, the target attitude chosen when control starts.
    Attitude {
        goal: AttitudeGoal,
        max_torque: f64,
        aim: Option<f64>,
    },
    WaitRest,
    WaitFlight,
    Extend(Extension),
    /// `righting`: a self-right, with the tumbles it has made.
    Tumble {
        forward: bool,
        roll: Roll,
        righting: Option<usize>,
    },
}

/// The program's state and what it reports.
pub(crate) struct Program {
    phases: Vec<ProgramPhase>,
    next: usize,
    current: Option<(ProgramPhase, Active)>,
    started: bool,
    limits: MotorLimits,
    /// rad, the spikes' body-frame directions.
    spikes: Vec<f64>,
    p: Params,
    /// The tracker's rest rule, for the phases that wait for rest.
    still: StillWatch,
    /// The limit the last command was cut at.
    cut: Option<&'static str>,
    /// s, an attitude hold's time at a limit (Some once a program holds one).
    pub saturated_s: Option<f64>,
    /// rad, attitude minus target at the touchdown that ended an attitude hold.
    pub landing_error: Option<f64>,
}

impl Program {
    /// The scene's program (empty without one).
    pub fn from_scene(scene: &Scene, p: &Params) -> Program {
        let phases = scene.program();
        let holds = phases
            .iter()
            .any(|ph| matches!(ph, ProgramPhase::AttitudeHold { .. }));
        Program {
            phases,
            next: 0,
            current: None,
            started: false,
            limits: scene.motor_limits(),
            spikes: scene.spike_directions(),
            p: *p,
            still: StillWatch::default(),
            cut: None,
            saturated_s: holds.then_some(0.0),
            landing_error: None,
        }
    }

    /// Whether the scene has a program.
    pub fn is_active(&self) -> bool {
        !self.phases.is_empty()
    }

    /// Whether every phase has ended.
    pub fn finished(&self) -> bool {
        self.next >= self.phases.len() && self.current.is_none()
    }

    /// The spikes' length command while an `Extend` runs.
    pub fn extension(&self) -> Option<Extension> {
        match self.current {
            Some((_, Active::Extend(e))) => Some(e),
            _ => None,
        }
    }

    /// Whether an attitude hold runs or is the next phase (flight steps then capped at
    /// [`CONTROL_DT`]).
    pub fn controlling(&self) -> bool {
        match self.current {
            Some((_, active)) => matches!(active, Active::Attitude { .. }),
            None => matches!(
                self.phases.get(self.next),
                Some(ProgramPhase::AttitudeHold { .. })
            ),
        }
    }

    /// After a step (its transitions booked): ends and starts phases, and the joint's command
    /// for the next step.
    pub fn update(
        &mut self,
        v: &ProgramView,
        events: &mut Vec<Event>,
    ) -> Result<Option<Command>, SimError> {
        if let (Some((_, Active::Attitude { .. })), Some(s)) = (self.current, &mut self.saturated_s)
            && self.cut.is_some()
        {
            *s += v.h;
        }
        // The stance geometry, tumble rate and touchdown predictions take the spikes as they are.
        self.p.spike_length = v.spike_length;
        if self.current.is_none() {
            let ready = self.started || v.phase == BrakePhase::Locked;
            if self.next >= self.phases.len() || !ready {
                return Ok(None);
            }
            self.started = true;
            if let Some(command) = self.start(v, events)? {
                return Ok(Some(command));
            }
        }
        let command = self.run(v, events)?;
        if self.current.is_none() && self.next < self.phases.len() {
            return Ok(self.start(v, events)?.or(command));
        }
        Ok(command)
    }

    /// Starts the next phase at `v.time`.
    fn start(
        &mut self,
        v: &ProgramView,
        events: &mut Vec<Event>,
    ) -> Result<Option<Command>, SimError> {
        let phase = self.phases[self.next];
        self.next += 1;
        self.still.reset();
        self.cut = None;
        events.push(Event {
            time_s: v.time,
            kind: EventKind::PhaseStart {
                phase: phase.name(),
            },
        });
        let (active, command) = match phase {
            ProgramPhase::SpinUp { speed, torque } => (Active::SpinUp { speed, torque }, None),
            ProgramPhase::Brake(b) => {
                let brake = b.map_or(Brake::Impulsive, |torque| Brake::Constant { torque });
                (Active::Brake, Some(Command::Engage(brake)))
            }
            ProgramPhase::AttitudeHold { target, max_torque } => (
                Active::Attitude {
                    goal: target,
                    max_torque,
                    aim: None,
                },
                None,
            ),
            ProgramPhase::WaitRest => (Active::WaitRest, None),
            ProgramPhase::WaitFlight => (Active::WaitFlight, None),
            ProgramPhase::Extend(e) => (Active::Extend(e), None),
            ProgramPhase::Tumble { forward } => {
                let roll = self.roll_up(v, forward)?;
                let righting = None;
                (
                    Active::Tumble {
                        forward,
                        roll,
                        righting,
                    },
                    None,
                )
            }
            ProgramPhase::SelfRight => {
                let (forward, roll) = match self.hop_stance(v) {
                    true => (true, Roll::Settle),
                    false => self.right(v)?,
                };
                let righting = Some(0);
                (
                    Active::Tumble {
                        forward,
                        roll,
                        righting,
                    },
                    None,
                )
            }
        };
        self.current = Some((phase, active));
        Ok(command)
    }

    /// A roll about the stance tip towards `forward`, if the motor can tip the body over it.
    fn roll_up(&self, v: &ProgramView, forward: bool) -> Result<Roll, SimError> {
        let l = self.p.spike_length;
        self.over(
            v,
            pivot(v.ground, v.tips, v.state.position, forward, l),
            false,
        )
    }

    /// A roll over `pivot` (world, m), if the motor can tip the body over it: its torque must
    /// beat gravity's, m g times the centre of mass's largest lever about it on the way;
    /// `lower`: lowered onto the next point under the motor, not let fall.
    fn over(&self, v: &ProgramView, pivot: Vector, lower: bool) -> Result<Roll, SimError> {
        let needed = tipping_torque(self.p.mass * self.p.gravity, v.state.position, pivot);
        let resting = matches!(self.pose(v), Some(RestPose::SpikeBody | RestPose::Body));
        motor_can_tip(self.limits.max_torque, needed, resting, v.time)?;
        Ok(if lower {
            Roll::Lift(pivot)
        } else {
            Roll::Up(pivot)
        })
    }

    /// What the rover rests on now.
    fn pose(&self, v: &ProgramView) -> Option<RestPose> {
        let l = self.p.spike_length;
        v.points.rest_pose(&self.spikes, self.p.spike_angle, l)
    }

    /// Whether the rover rests on two spikes 2α apart (the stance pair or its mirror) and
    /// nothing else: a pose it can hop from.
    fn hop_stance(&self, v: &ProgramView) -> bool {
        self.pose(v) == Some(RestPose::Stance)
    }

    /// A self-right's next roll from the pose at rest, and whether it goes forward.
    fn right(&self, v: &ProgramView) -> Result<(bool, Roll), SimError> {
        let l = self.p.spike_length;
        match v.points.way(self.pose(v), v.state.position, l) {
            Way::Disk => Ok((true, Roll::Disk)),
            Way::Over { tip, forward } => Ok((forward, self.over(v, tip, true)?)),
            Way::Tumble => Ok((true, self.roll_up(v, true)?)),
        }
    }

    fn end(&mut self, v: &ProgramView, events: &mut Vec<Event>) {
        if let Some((phase, _)) = self.current.take() {
            events.push(Event {
                time_s: v.time,
                kind: EventKind::PhaseEnd {
                    phase: phase.name(),
                    motor_work: v.motor_work,
                },
            });
        }
    }

    /// The motor's torque for `command` N·m (on the flywheel), with a saturation event when
    /// a limit starts to cut it.
    fn motor(
        &mut self,
        command: f64,
        cap: f64,
        v: &ProgramView,
        events: &mut Vec<Event>,
    ) -> Command {
        let (torque, cut) = if command.abs() > cap {
            let (t, cut) = deliver(&self.limits, cap.copysign(command), v.state.flywheel_rate);
            (t, cut.or(Some("torque")))
        } else {
            deliver(&self.limits, command, v.state.flywheel_rate)
        };
        if let (Some(limit), None) = (cut, self.cut) {
            events.push(Event {
                time_s: v.time,
                kind: EventKind::MotorSaturated { limit },
            });
        }
        self.cut = cut;
        Command::Phase(BrakePhase::Motor(torque))
    }

    /// Whether the rover has been still (the tracker's rest rule) for the rest duration.
    fn rested(&mut self, v: &ProgramView) -> bool {
        self.still.observe(v.time, v.state, v.in_contact);
        self.still.rested(v.time)
    }

    fn run(
        &mut self,
        v: &ProgramView,
        events: &mut Vec<Event>,
    ) -> Result<Option<Command>, SimError> {
        let Some((phase, active)) = self.current else {
            return Ok(None);
        };
        let s = v.state;
        match active {
            Active::SpinUp { speed, torque } => {
                if s.flywheel_rate.abs() >= speed {
                    self.end(v, events);
                    return Ok(Some(Command::Phase(BrakePhase::Free)));
                }
                Ok(Some(self.motor(-torque, torque, v, events)))
            }
            Active::Brake => {
                if v.phase == BrakePhase::Locked {
                    self.end(v, events);
                }
                Ok(None)
            }
            Active::Attitude {
                goal,
                max_torque,
                aim,
            } => {
                let aim = match aim {
                    Some(_) if v.in_contact => {
                        self.landing_error = aim.map(|a| s.angle - a);
                        self.end(v, events);
                        return Ok(Some(Command::Phase(BrakePhase::Free)));
                    }
                    Some(a) => a,
                    None if v.in_contact || v.lowest < CONTROL_CLEARANCE * self.p.spike_length => {
                        return Ok(None);
                    }
                    None => {
                        let a = self.aim(v, goal, max_torque);
                        self.current = Some((
                            phase,
                            Active::Attitude {
                                goal,
                                max_torque,
                                aim: Some(a),
                            },
                        ));
                        a
                    }
                };
                let torque = self.attitude_torque(v, aim, max_torque);
                Ok(Some(self.motor(torque, max_torque, v, events)))
            }
            Active::WaitRest => {
                if self.rested(v) {
                    self.end(v, events);
                }
                Ok(None)
            }
            Active::WaitFlight => {
                if !v.in_contact && v.lowest >= CONTROL_CLEARANCE * self.p.spike_length {
                    self.end(v, events);
                }
                Ok(None)
            }
            Active::Extend(_) => {
                if v.extended || v.spike_stalled {
                    self.end(v, events);
                }
                Ok(None)
            }
            Active::Tumble {
                forward,
                roll,
                righting,
            } => {
                let (mut next, command) = self.tumble(v, forward, roll, events)?;
                let (mut righting, mut forward) = (righting, forward);
                // A self-right rolls on until it rests on a hop stance, once per spike at most.
                if let (None, Some(n)) = (next, righting)
                    && !self.hop_stance(v)
                {
                    if n >= self.spikes.len() {
                        return Err(SimError::Maneuver {
                            time_s: v.time,
                            reason: format!("no hop stance after {n} tumbles"),
                        });
                    }
                    let (ahead, roll) = self.right(v)?;
                    (next, forward) = (Some(roll), ahead);
                    righting = Some(n + 1);
                }
                if next != Some(roll) {
                    self.still.reset();
                }
                if let Some(roll) = next {
                    let active = Active::Tumble {
                        forward,
                        roll,
                        righting,
                    };
                    self.current = Some((phase, active));
                } else {
                    self.end(v, events);
                }
                Ok(command)
            }
        }
    }

    /// kg·m², I_r − I_f.
    fn body_inertia(&self) -> f64 {
        self.p.platform_inertia()
    }

    /// rad/s², the body's largest angular acceleration under `max_torque` (and the motor's).
    fn reach(&self, max_torque: f64) -> f64 {
        max_torque.min(self.limits.max_torque) / self.body_inertia()
    }

    /// rad, the attitude to land in: of the target's equivalent turns, the one nearest where
    /// a stop at the planned acceleration from the current rate would leave the body.
    fn aim(&self, v: &ProgramView, goal: AttitudeGoal, max_torque: f64) -> f64 {
        let s = v.state;
        let a = REACH_SHARE * self.reach(max_torque);
        let stop = s.angle + s.rate * s.rate.abs() / (2.0 * a);
        let nearest = |base: f64, period: f64| base + period * ((stop - base) / period).round();
        match goal {
            AttitudeGoal::Angle(target) => nearest(target, TAU),
            AttitudeGoal::LandingPose => {
                let (_, point) = touchdown(v.ground, s, &self.spikes, &self.p, s.angle);
                let normal = v.ground.query(point).normal;
                // The body angle that points the pair's bisector b along −n: ψ − b, ψ the
                // normal's tilt from the vertical.
                let psi = (-normal.x).atan2(normal.y);
                pairs(&self.spikes)
                    .into_iter()
                    .map(|b| nearest(psi - b, TAU))
                    .min_by(|x, y| (x - stop).abs().total_cmp(&(y - stop).abs()))
                    .unwrap_or(stop)
            }
        }
    }

    /// N·m on the flywheel, the attitude law's command towards `aim` (see the module's doc).
    fn attitude_torque(&self, v: &ProgramView, aim: f64, max_torque: f64) -> f64 {
        let s = v.state;
        let a = REACH_SHARE * self.reach(max_torque);
        let (remaining, _) = touchdown(v.ground, s, &self.spikes, &self.p, aim);
        let e = s.angle - aim;
        let speed = (ANGLE_GAIN * e.abs())
            .min((2.0 * a * e.abs()).sqrt())
            .min(a * remaining);
        let wanted = -e.signum() * speed;
        let accel = RATE_GAIN * (wanted - s.rate);
        // The body's (I_r − I_f) ω̇ = −τ: the motor's reaction.
        -self.body_inertia() * accel
    }

    /// The tumble's next stage (None: done) and the joint's command.
    fn tumble(
        &mut self,
        v: &ProgramView,
        forward: bool,
        roll: Roll,
        events: &mut Vec<Event>,
    ) -> Result<(Option<Roll>, Option<Command>), SimError> {
        let s = v.state;
        let p = self.p;
        let sense = if forward { -1.0 } else { 1.0 };
        let free = Some(Command::Phase(BrakePhase::Free));
        let rate = sense * (ROLL_LOAD * p.gravity / p.spike_length).sqrt();
        Ok(match roll {
            Roll::Up(pivot) | Roll::Lift(pivot) | Roll::Lower(pivot) => {
                let r = s.position - pivot;
                let over = r.x * sense <= 0.0;
                let next = match roll {
                    Roll::Up(_) if over => return Ok((Some(Roll::Fall), free)),
                    Roll::Lift(_) if over => Roll::Lower(pivot),
                    Roll::Lower(_) if v.points.beside(pivot, p.spike_length) => {
                        return Ok((Some(Roll::Fall), free));
                    }
                    _ => roll,
                };
                // About the pivot, (I_p − I_f) θ̈ = −τ + τ_g with τ_g = −m g r_x.
                let inertia = p.inertia_about_tip() - p.flywheel_inertia;
                let command = self.drive(r, inertia, rate - s.rate);
                (
                    Some(next),
                    Some(self.motor(command, f64::INFINITY, v, events)),
                )
            }
            Roll::Disk => {
                let l = p.spike_length;
                match (v.points.ahead(s.position, forward, l), v.points.disk(l)) {
                    (Some(tip), _) => {
                        return self.tumble(v, forward, self.over(v, tip, true)?, events);
                    }
                    (None, Some(contact)) => {
                        // About the disk's contact: (I_r − I_f + m r²) θ̈ = −τ + τ_g.
                        let r = s.position - contact;
                        let inertia = p.platform_inertia() + p.mass * r.length_squared();
                        let command = self.drive(r, inertia, rate - s.rate);
                        let motor = self.motor(command, f64::INFINITY, v, events);
                        (Some(roll), Some(motor))
                    }
                    (None, None) => (Some(Roll::Fall), free),
                }
            }
            Roll::Fall if self.rested(v) => (Some(Roll::Despin), None),
            Roll::Fall => (Some(roll), None),
            Roll::Despin => {
                let torque = DESPIN_SHARE * p.tau_min();
                let rel = s.flywheel_rate;
                let decel = torque * (1.0 / p.flywheel_inertia + 1.0 / p.platform_inertia());
                if rel.abs() <= decel * v.h {
                    return Ok((Some(Roll::Settle), Some(Command::Phase(BrakePhase::Locked))));
                }
                let command = self.motor(-torque.copysign(rel), torque, v, events);
                (Some(roll), Some(command))
            }
            Roll::Settle if self.rested(v) => (None, None),
            Roll::Settle => (Some(roll), None),
        })
    }

    /// N·m on the flywheel that turns the body about a point at `r` (m, the centre of mass
    /// from it) with `inertia` (kg·m², about it): gravity's torque τ_g = −m g r_x fed forward,
    /// and the rate loop's acceleration ROLL_GAIN × `rate_error` (rad/s).
    fn drive(&self, r: Vector, inertia: f64, rate_error: f64) -> f64 {
        let gravity = -self.p.mass * self.p.gravity * r.x;
        gravity - inertia * (ROLL_GAIN * rate_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ContactPart;
    use crate::engine::paper_rover;

    #[test]
    fn a_free_attitude_slew_takes_no_less_than_the_bang_bang_time_and_settles_on_its_target() {
        // The paper's rover 100 m above flat Phobos, at rest, told to turn 60° with at most
        // 2 mN·m: the touchdown, 186 s away, does not bound it.
        let (target, max_torque) = (60.0_f64, 2e-3);
        let scene = paper_rover(&[&format!(
            "maneuver.program=Some([AttitudeHold(target: Angle({target}), max_torque: \
             {max_torque})])"
        )]);
        let p = scene.params();
        let ground = scene.ground();
        let mut program = Program::from_scene(&scene, &p);
        let i_b = p.platform_inertia();
        // 60° in the scene, π/3 rad inside.
        let theta = std::f64::consts::FRAC_PI_3;
        // The body turned by the motor's reaction alone, (I_r − I_f) ω̇ = −τ, integrated here
        // at 1 ms under each 10 ms command.
        let mut s = HopperState {
            position: Vector::new(0.0, 100.0),
            angle: 0.0,
            velocity: Vector::ZERO,
            rate: 0.0,
            flywheel_rate: 0.0,
        };
        let (mut phase, mut time, mut events) = (BrakePhase::Locked, 0.0, Vec::new());
        let (parts, gaps) = ([ContactPart::Tip; 4], [(100.0, Vector::ZERO); 4]);
        let mut arrived: Option<f64> = None;
        let mut largest: f64 = 0.0;
        while time < 60.0 {
            let view = ProgramView {
                time,
                h: CONTROL_DT,
                state: &s,
                in_contact: false,
                lowest: 99.8,
                phase,
                tips: &[],
                ground: &ground,
                points: Points {
                    parts: &parts,
                    gaps: &gaps,
                },
                motor_work: 0.0,
                spike_length: p.spike_length,
                extended: false,
                spike_stalled: false,
            };
            if let Some(Command::Phase(next)) = program.update(&view, &mut events).unwrap() {
                phase = next;
            }
            let tau = match phase {
                BrakePhase::Motor(tau) => tau,
                _ => 0.0,
            };
            largest = largest.max(tau.abs());
            for _ in 0..10 {
                let h = CONTROL_DT / 10.0;
                let accel = -tau / i_b;
                s.angle += h * (s.rate + 0.5 * h * accel);
                s.rate += h * accel;
                s.flywheel_rate += h * (tau / p.flywheel_inertia - accel);
            }
            time += CONTROL_DT;
            if arrived.is_none() && (s.angle - theta).abs() < 1e-3 && s.rate.abs() < 1e-3 {
                arrived = Some(time);
            }
        }
        // Never above its limit; no controller turns a body by θ from rest to rest under at
        // most τ faster than the bang-bang time 2 √(θ I / τ) (5.02 s here), less what the
        // arrival's rate of up to 1 mrad/s saves, 1e-3 I / τ = 6 ms.
        assert!(largest <= max_torque * (1.0 + 1e-12), "{largest} N·m");
        let bang_bang = 2.0 * (theta * i_b / max_torque).sqrt();
        let arrived = arrived.expect("the body reaches its target");
        let slack = 1e-3 * i_b / max_torque;
        assert!(
            arrived >= bang_bang - slack,
            "at {arrived} s, bang-bang {bang_bang} s"
        );
        // The law plans at REACH_SHARE (0.8) of the limit, whose bang-bang time is 5.62 s, and
        // closes linearly near the aim: measured 5.90 s, 1.17 times the bang-bang time;
        // bounded at 1.5 times.
        assert!(
            arrived < 1.5 * bang_bang,
            "at {arrived} s, bang-bang {bang_bang} s"
        );
        // And holds it, still, to the end (measured 2e-14 rad off, 5e-14 rad/s).
        assert!(
            (s.angle - theta).abs() < 1e-9,
            "{} rad, target {theta} rad",
            s.angle
        );
        assert!(s.rate.abs() < 1e-9, "{} rad/s", s.rate);
    }
}
