//! The paper's reduced-order stride model: Eq 27, corrected on slopes (the book's *Conventions and corrected equations*), with a
//! Kelvin–Voigt normal contact (Eq 21), a no-slip pin along the surface, and the flywheel's
//! relative speed as a fifth state. The stride runs from the brake's engagement (t = 0) to
//! liftoff, where F_n = −K y_c − C ẏ_c falls to zero; the hop follows from the centre-of-mass
//! velocity there.
//!
//! [`stride`] integrates the stride alone (what sweeps and benchmarks call); [`simulate`] adds
//! the summary, the events and the sampled trajectory through the ballistic arc.

pub mod integrator;
pub mod model;

use crate::analytic;
use crate::common::roots;
use crate::scene::{Brake, ContactLaw, Formulation, Integrator, Params, Scene, Stop, Terrain};
use crate::summary::{
    BrakeEngagement, Event, EventKind, FlywheelStop, Launch, Model, PinLiftoff, RunOutput, Summary,
    Trajectory,
};
use crate::{SimError, scene::radps_to_rpm};
pub use integrator::Stats;
use integrator::{Crossing, DormandPrince, EventFn, Method, Outcome, Rodas5P, Tolerance};
use model::{Constants, S, Stance, TH, VC, W, YC};

/// The end of a stride: the liftoff state and what it cost to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stride {
    /// s from the brake's engagement to liftoff (F_n = 0).
    pub liftoff_s: f64,
    /// The state at liftoff: y_c (m), θ (rad), ẏ_c (m/s), θ̇ (rad/s), flywheel speed relative
    /// to the body (rad/s, > 0 in the sense that drives the hop).
    pub state: [f64; 5],
    /// s, when the brake stopped the flywheel, if before liftoff.
    pub flywheel_stop_s: Option<f64>,
    /// The state when the flywheel stopped, if before liftoff.
    pub flywheel_stop_state: Option<[f64; 5]>,
    /// m/s, the centre of mass's velocity at liftoff in world axes: ẏ_c n + l θ̇ (−cos θ, −sin θ).
    pub velocity: (f64, f64),
    /// Hop angle, speed and ranges from that velocity.
    pub launch: Launch,
    /// Integrator work.
    pub stats: Stats,
}

/// Everything the stride needs, derived once from a scene.
#[derive(Debug, Clone, Copy)]
struct Setup {
    p: Params,
    constants: Constants,
    formulation: Formulation,
    y0: [f64; 5],
    tol: Tolerance,
    max_time: f64,
}

impl Setup {
    fn new(scene: &Scene) -> Result<Setup, SimError> {
        if let Some(why) = scene.stance_only("reduced") {
            return Err(SimError::NotApplicable(why));
        }
        let p = scene.params();
        if scene.environment.contact.law == ContactLaw::HuntCrossley {
            return Err(SimError::NotApplicable(
                "environment.contact.law = HuntCrossley: the reduced model implements the paper's \
                 Kelvin–Voigt law (Eq 21) only; use KelvinVoigt"
                    .into(),
            ));
        }
        if p.flywheel_speed <= 0.0 {
            return Err(SimError::NoHop {
                reason: "maneuver.flywheel_rpm = 0: there is no momentum to hop with".into(),
            });
        }
        let penetration = match scene.simulation.initial_penetration {
            Some(d) => d,
            None => p.mass * p.gravity * p.slope.cos() / p.stiffness,
        };
        if penetration.is_nan() || penetration <= 0.0 {
            return Err(SimError::NotApplicable(format!(
                "simulation.initial_penetration = {penetration}: the stride starts in contact, \
                 with the tip pressed into the ground (> 0)"
            )));
        }
        let i_p = p.inertia_about_tip();
        let (rate0, s0) = match p.brake_torque {
            // Eq 28 with the sign fixed: the pin's impulse gives θ̇₀ = −I_f ω_f / I_p.
            None => (-p.flywheel_inertia * p.flywheel_speed / i_p, 0.0),
            Some(_) => (0.0, p.flywheel_speed),
        };
        Ok(Setup {
            p,
            constants: Constants {
                mass: p.mass,
                spike_length: p.spike_length,
                stiffness: p.stiffness,
                damping: p.damping,
                gravity: p.gravity,
                slope: p.slope,
                flywheel_inertia: p.flywheel_inertia,
            },
            formulation: scene.simulation.formulation,
            y0: [-penetration, p.initial_stance_angle(), 0.0, rate0, s0],
            tol: Tolerance {
                rtol: scene.simulation.rtol,
                atol: scene.simulation.atol,
            },
            max_time: scene.simulation.max_time,
        })
    }

    /// The braking phase (constant torque, flywheel still turning relative to the body).
    fn braking(&self, torque: f64) -> Stance {
        let i_p = self.p.inertia_about_tip();
        match self.formulation {
            Formulation::Paper => Stance::new(&self.constants, i_p, torque, false),
            Formulation::Coupled => {
                Stance::new(&self.constants, i_p - self.p.flywheel_inertia, torque, true)
            }
        }
    }

    /// The locked phase: no torque, the whole body about the tip.
    fn locked(&self) -> Stance {
        Stance::new(&self.constants, self.p.inertia_about_tip(), 0.0, false)
    }

    /// The centre of mass's position and velocity (world axes, origin at the tip's initial
    /// contact point) in stance state `y`.
    fn kinematics(&self, y: &[f64; 5]) -> ([f64; 2], [f64; 2]) {
        let (sb, cb) = self.p.slope.sin_cos();
        let (st, ct) = y[TH].sin_cos();
        let l = self.p.spike_length;
        let n = [-sb, cb];
        (
            [y[YC] * n[0] - l * st, y[YC] * n[1] + l * ct],
            [y[VC] * n[0] - l * y[W] * ct, y[VC] * n[1] - l * y[W] * st],
        )
    }
}

const LIFTOFF: usize = 0;
const SURFACE: usize = 1;
const LYING: usize = 2;
const STOP: usize = 3;
const FALLBACK: usize = 3;

fn events(setup: &Setup, braking: bool) -> ([EventFn<5>; 4], usize) {
    let beta = setup.p.slope;
    let unit = |i: usize| {
        let mut c = [0.0; 5];
        c[i] = 1.0;
        c
    };
    let mut liftoff = [0.0; 5];
    liftoff[YC] = -setup.p.stiffness;
    liftoff[VC] = -setup.p.damping;
    let fourth = if braking {
        // The flywheel stops relative to the body.
        EventFn {
            coef: unit(S),
            offset: 0.0,
            crossing: Crossing::Falling,
        }
    } else {
        // With the brake over, θ̇ turning positive means the body falls back.
        EventFn {
            coef: unit(W),
            offset: 0.0,
            crossing: Crossing::Rising,
        }
    };
    (
        [
            EventFn {
                coef: liftoff,
                offset: 0.0,
                crossing: Crossing::Falling,
            },
            EventFn {
                coef: unit(TH),
                offset: -beta,
                crossing: Crossing::Falling,
            },
            EventFn {
                coef: unit(TH),
                offset: -(beta + std::f64::consts::FRAC_PI_2),
                crossing: Crossing::Rising,
            },
            fourth,
        ],
        4,
    )
}

/// Integrates the stride of `setup` with method `M`, calling `observe` on each step's dense
/// output (see [`integrator::Integrator::integrate`]).
fn run<M, F>(setup: &Setup, sample: bool, mut observe: F) -> Result<Stride, SimError>
where
    M: Method<5> + Default,
    F: FnMut(f64, f64, &dyn Fn(f64) -> [f64; 5]),
{
    let mut integ = integrator::Integrator::<M, 5>::new(setup.tol);
    let mut t = 0.0;
    let mut y = setup.y0;
    let mut flywheel_stop_s = None;
    let mut flywheel_stop_state = None;
    let mut braking = setup.p.brake_torque.is_some();
    let liftoff = |te: f64, ye: [f64; 5], stop: Option<(f64, [f64; 5])>, stats| {
        let (_, v) = setup.kinematics(&ye);
        Stride {
            liftoff_s: te,
            state: ye,
            flywheel_stop_s: stop.map(|s| s.0),
            flywheel_stop_state: stop.map(|s| s.1),
            velocity: (v[0], v[1]),
            launch: Launch::from_velocity(v[0], v[1], setup.p.gravity, setup.p.slope),
            stats,
        }
    };
    loop {
        let sys = match setup.p.brake_torque {
            Some(torque) if braking => setup.braking(torque),
            _ => setup.locked(),
        };
        let (ev, n) = events(setup, braking);
        let outcome =
            integ.integrate(&sys, (t, y), setup.max_time, &ev[..n], sample, &mut observe)?;
        match outcome {
            Outcome::End { t, .. } => {
                return Err(SimError::Timeout {
                    what: "liftoff".into(),
                    time_s: t,
                });
            }
            Outcome::Event {
                index,
                t: te,
                y: ye,
            } => match index {
                LIFTOFF => {
                    let stop = flywheel_stop_s.zip(flywheel_stop_state);
                    return Ok(liftoff(te, ye, stop, integ.stats));
                }
                SURFACE => {
                    return Err(SimError::NoHop {
                        reason: format!(
                            "at t = {te:.6} s, before liftoff, the stance spike reached the surface \
                         normal (θ − β = 0): the body vaulted over its tip without leaving the \
                         ground, and the stride model no longer applies"
                        ),
                    });
                }
                LYING => {
                    return Err(SimError::NoHop {
                        reason: format!(
                            "at t = {te:.6} s the body fell back onto the surface (θ − β = 90°) \
                         without lifting off: the brake torque cannot tip it forwards"
                        ),
                    });
                }
                _ if braking => {
                    debug_assert_eq!(index, STOP);
                    flywheel_stop_s = Some(te);
                    flywheel_stop_state = Some(ye);
                    braking = false;
                    t = te;
                    y = ye;
                    y[S] = 0.0;
                    // Stop and liftoff at one instant: F_n may already be at zero (round-off).
                    if -setup.p.stiffness * y[YC] - setup.p.damping * y[VC] <= 0.0 {
                        return Ok(liftoff(te, y, Some((te, ye)), integ.stats));
                    }
                }
                _ => {
                    debug_assert_eq!(index, FALLBACK);
                    return Err(SimError::NoHop {
                        reason: format!(
                            "at t = {te:.6} s the body stopped turning forwards (θ̇ = 0) without \
                         lifting off: it falls back; more flywheel momentum is needed"
                        ),
                    });
                }
            },
        }
    }
}

/// Integrates the stride of a validated scene to liftoff, without building a trajectory.
///
/// Uses `simulation.integrator` (Rodas5P for `Rosenbrock`, or Dormand–Prince 5(4)) at
/// `simulation.rtol` / `atol`; liftoff and the flywheel stop are located to far below 1e-9 s.
/// Errors: `NotApplicable` for a Hunt–Crossley contact, no flywheel speed, no initial
/// penetration, or a stride that ends without liftoff (the spike reaches the surface normal,
/// or the body falls back); `Timeout` past `simulation.max_time`; `Unstable` on NaN.
pub fn stride(scene: &Scene) -> Result<Stride, SimError> {
    let setup = Setup::new(scene)?;
    match scene.simulation.integrator {
        Integrator::Rosenbrock => run::<Rodas5P<5>, _>(&setup, false, |_, _, _| {}),
        Integrator::DormandPrince => run::<DormandPrince<5>, _>(&setup, false, |_, _, _| {}),
    }
}

/// [`stride`] with an integration method chosen in code (e.g.
/// [`integrator::Rodas5P`], [`integrator::DormandPrince`]), whatever `simulation.integrator` says.
pub fn stride_with<M: Method<5> + Default>(scene: &Scene) -> Result<Stride, SimError> {
    run::<M, _>(&Setup::new(scene)?, false, |_, _, _| {})
}

/// The brake torque τ* (N·m) at which the flywheel stops exactly at liftoff: above it the brake
/// ends during the stance, below it the hop leaves with the flywheel still turning.
///
/// Bisection on log τ̄ up to 10⁴ N·m, to 1e-9 relative; the lower end starts at 2 τ_min (Eq 6)
/// and doubles while the stride ends without liftoff there. The scene's brake torque is replaced.
pub fn critical_torque(scene: &Scene) -> Result<f64, SimError> {
    // ±1: whether the flywheel stops before liftoff at the torque e^u.
    let stops_first = |u: f64| -> Result<f64, SimError> {
        let mut file = scene.file().clone();
        file.maneuver.brake = Brake::Constant { torque: u.exp() };
        let s = scene
            .revise(file, "critical_torque")
            .map_err(|e| SimError::NotApplicable(e.to_string()))?;
        Ok(if stride(&s)?.flywheel_stop_s.is_some() {
            1.0
        } else {
            -1.0
        })
    };
    let (mut lo, hi) = (2.0 * analytic::tipping_torque(&scene.params()), 1.0e4);
    let low_end = loop {
        match stops_first(lo.ln()) {
            Err(SimError::NotApplicable(_) | SimError::NoHop { .. }) if lo < hi => lo *= 2.0,
            other => break other? > 0.0,
        }
    };
    if low_end || stops_first(hi.ln())? < 0.0 {
        return Err(SimError::NotApplicable(format!(
            "τ* is not between {lo:.3e} and {hi:.1e} N·m"
        )));
    }
    let tol = roots::Tolerance {
        x_tol: 1e-9,
        ..roots::Tolerance::bisection(200)
    };
    let bracket = roots::refine(
        stops_first,
        (lo.ln(), -1.0),
        (hi.ln(), 1.0),
        |v| v > 0.0,
        tol,
    )?;
    Ok(bracket.mid().exp())
}

/// The reduced model's summary of a stride `st`, with the notes the run has gathered so far.
fn summary_of(scene: &Scene, setup: &Setup, st: &Stride, mut notes: Vec<String>) -> Summary {
    let p = setup.p;
    notes.extend(scene.rigid_spikes_note("reduced"));
    if !matches!(scene.environment.terrain, Terrain::Plane) {
        notes.push(
            "the reduced model sees only the plane tilted by environment.slope_deg, not the \
             terrain's shape"
                .into(),
        );
    }
    if st.flywheel_stop_s.is_none() && p.brake_torque.is_some() {
        notes.push(format!(
            "the flywheel still turns at liftoff ({:.1} rpm relative to the body): the brake \
             torque is below τ*",
            radps_to_rpm(st.state[S])
        ));
    }

    let (v2, w) = (
        st.velocity.0 * st.velocity.0 + st.velocity.1 * st.velocity.1,
        st.state[W],
    );
    let efficiency = (p.mass * v2 + p.inertia * w * w)
        / (p.flywheel_inertia * p.flywheel_speed * p.flywheel_speed);
    Summary {
        efficiency,
        stride_duration_s: st.liftoff_s,
        body_rate_radps: -w,
        flywheel_stopped_before_liftoff: p.brake_torque.is_none() || st.flywheel_stop_s.is_some(),
        notes,
        ..Summary::from_launch(Model::Reduced, analytic::tipping_torque(&p), &st.launch)
    }
}

/// The summary that [`simulate`] reports, without sampling a trajectory or building events:
/// what a sweep needs of each case.
pub fn summarize(scene: &Scene) -> Result<Summary, SimError> {
    let setup = Setup::new(scene)?;
    let st = match scene.simulation.integrator {
        Integrator::Rosenbrock => run::<Rodas5P<5>, _>(&setup, false, |_, _, _| {})?,
        Integrator::DormandPrince => run::<DormandPrince<5>, _>(&setup, false, |_, _, _| {})?,
    };
    let mut notes = Vec::new();
    if let Stop::Rest | Stop::Time(_) = scene.simulation.stop {
        notes.push(NO_LANDING.to_string());
    }
    if scene.simulation.stop != Stop::Liftoff && into_slope(&setup, &st) {
        notes.push(INTO_SLOPE.to_string());
    }
    Ok(summary_of(scene, &setup, &st, notes))
}

/// The note of a run asked to stop after a landing.
const NO_LANDING: &str = "the reduced model has no landing: stop Rest / Time run as \
    FirstTouchdown (the centre of mass back on the launch plane)";
/// The note of a hop whose velocity points below the launch plane.
const INTO_SLOPE: &str =
    "the hop leaves into the slope (the velocity points below the launch plane): no flight";

/// Whether the launch velocity points into the slope (no flight).
fn into_slope(setup: &Setup, st: &Stride) -> bool {
    let (sb, cb) = setup.p.slope.sin_cos();
    -sb * st.velocity.0 + cb * st.velocity.1 <= 0.0
}

/// The extra trajectory columns of the reduced model, after the contract's base columns.
pub const EXTRA_COLUMNS: [&str; 3] = ["y_c_m", "theta_deg", "normal_force_N"];

/// Default spacing of stance rows (s) when `simulation.output_interval` is not set.
const STANCE_INTERVAL: f64 = 1.0e-3;
/// Default number of flight rows when `simulation.output_interval` is not set.
const FLIGHT_ROWS: f64 = 500.0;

/// Integrates the stride of a validated scene and reports the hop: the summary (model
/// `reduced`, the keys of the book's *Summary keys*), the events `brake`, `flywheel_stop`, `liftoff` (and
/// `launch_plane` with a flight), and the trajectory with the base columns plus `y_c_m`,
/// `theta_deg` and `normal_force_N`.
///
/// The trajectory runs through the stride at `simulation.output_interval` (default 1 ms) and,
/// with `stop: FirstTouchdown`, through the ballistic flight (500 rows by default) until the
/// centre of mass returns to the launch plane; `stop: Liftoff` ends at liftoff. The reduced
/// model has no landing: `Rest` and `Time` are run as `FirstTouchdown`, with a note. In flight
/// the brake, if still on, goes on turning the body (angular momentum about the centre of mass
/// is conserved).
pub fn simulate(scene: &Scene) -> Result<RunOutput, SimError> {
    let setup = Setup::new(scene)?;
    let p = setup.p;
    let interval = scene.simulation.output_interval;
    let dt_out = interval.unwrap_or(STANCE_INTERVAL);
    let mut traj = Trajectory::new(&EXTRA_COLUMNS);
    let mut next = 0usize;
    let row = |t: f64, y: &[f64; 5]| -> Vec<f64> {
        let (x, v) = setup.kinematics(y);
        vec![
            t,
            x[0],
            x[1],
            (y[TH] - setup.y0[TH]).to_degrees(),
            // + 0.0 turns −0 into 0 in the CSV.
            v[0] + 0.0,
            v[1] + 0.0,
            y[W],
            radps_to_rpm(y[S]),
            y[YC],
            y[TH].to_degrees(),
            -p.stiffness * y[YC] - p.damping * y[VC],
        ]
    };
    let rows = &mut traj.rows;
    let observe = |ta: f64, tb: f64, dense: &dyn Fn(f64) -> [f64; 5]| loop {
        let ts = next as f64 * dt_out;
        if ts >= tb {
            break;
        }
        if ts >= ta {
            rows.push(row(ts, &dense(ts)));
        }
        next += 1;
    };
    let st = match scene.simulation.integrator {
        Integrator::Rosenbrock => run::<Rodas5P<5>, _>(&setup, true, observe)?,
        Integrator::DormandPrince => run::<DormandPrince<5>, _>(&setup, true, observe)?,
    };
    traj.rows.push(row(st.liftoff_s, &st.state));

    let mut notes = Vec::new();
    let mut events = vec![Event {
        time_s: 0.0,
        kind: EventKind::Brake(match p.brake_torque {
            None => BrakeEngagement::PinImpulse,
            Some(torque) => BrakeEngagement::Constant { torque },
        }),
    }];
    if let Some(ts) = st.flywheel_stop_s {
        events.push(Event {
            time_s: ts,
            kind: EventKind::FlywheelStopped(FlywheelStop::BeforeLiftoff),
        });
    }
    events.push(Event {
        time_s: st.liftoff_s,
        kind: EventKind::Liftoff(Some(PinLiftoff {
            theta_deg: st.state[TH].to_degrees(),
            y_c: st.state[YC],
        })),
    });

    match scene.simulation.stop {
        Stop::Liftoff => {}
        stop => {
            if matches!(stop, Stop::Rest | Stop::Time(_)) {
                notes.push(NO_LANDING.into());
            }
            flight(&setup, &st, interval, &mut traj, &mut events, &mut notes);
        }
    }
    let summary = summary_of(scene, &setup, &st, notes);
    Ok(RunOutput {
        summary,
        trajectory: traj,
        events,
    })
}

/// Appends the ballistic flight from liftoff until the centre of mass returns to the launch
/// plane (through the launch point, parallel to the slope).
fn flight(
    setup: &Setup,
    st: &Stride,
    interval: Option<f64>,
    traj: &mut Trajectory,
    events: &mut Vec<Event>,
    notes: &mut Vec<String>,
) {
    let p = setup.p;
    let (x0, _) = setup.kinematics(&st.state);
    let v0 = [st.velocity.0, st.velocity.1];
    let (sb, cb) = p.slope.sin_cos();
    let v_n = -sb * v0[0] + cb * v0[1];
    if into_slope(setup, st) {
        notes.push(INTO_SLOPE.into());
        return;
    }
    let duration = 2.0 * v_n / (p.gravity * cb);
    // The brake, if still on, turns the body against the flywheel: body inertia about the
    // centre of mass I_r (Paper) or I_r − I_f (Coupled).
    let (body_acc, s_rate) = match p.brake_torque {
        Some(torque) if st.state[S] > 0.0 => {
            let acc = match setup.formulation {
                Formulation::Paper => -torque / p.inertia,
                Formulation::Coupled => -torque / (p.inertia - p.flywheel_inertia),
            };
            let kappa = match setup.formulation {
                Formulation::Paper => 0.0,
                Formulation::Coupled => 1.0,
            };
            (acc, -torque / p.flywheel_inertia + kappa * acc)
        }
        _ => (0.0, 0.0),
    };
    let t_stop = if s_rate < 0.0 {
        st.state[S] / -s_rate
    } else {
        f64::INFINITY
    };
    let l = p.spike_length;
    let row = |tau: f64| -> Vec<f64> {
        let tb = tau.min(t_stop);
        let rate = st.state[W] + body_acc * tb;
        let theta = st.state[TH] + st.state[W] * tau + body_acc * tb * (tau - 0.5 * tb);
        let s = st.state[S] + s_rate * tb;
        let x = x0[0] + v0[0] * tau;
        let y = x0[1] + v0[1] * tau - 0.5 * p.gravity * tau * tau;
        let tip = [x + l * theta.sin(), y - l * theta.cos()];
        vec![
            st.liftoff_s + tau,
            x,
            y,
            (theta - setup.y0[TH]).to_degrees(),
            v0[0],
            v0[1] - p.gravity * tau,
            rate,
            radps_to_rpm(s),
            -sb * tip[0] + cb * tip[1],
            theta.to_degrees(),
            0.0,
        ]
    };
    let dt = interval.unwrap_or(duration / FLIGHT_ROWS);
    let n = (duration / dt).ceil() as usize;
    for i in 1..n {
        traj.rows.push(row(i as f64 * dt));
    }
    traj.rows.push(row(duration));
    if t_stop < duration {
        events.push(Event {
            time_s: st.liftoff_s + t_stop,
            kind: EventKind::FlywheelStopped(FlywheelStop::InFlight),
        });
    }
    events.push(Event {
        time_s: st.liftoff_s + duration,
        kind: EventKind::LaunchPlane,
    });
}
