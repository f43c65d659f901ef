//! Multi-hop traverses: hops planned by the engine from where the rover rests,
//! self-rights after the landings that need one, and tumbles of one spike pitch to the goal.

use super::plan::plan;
use crate::engine::{Engine, HopperState};
use crate::scene::{Direction, Phase, Scene, SceneError, SceneFile, Stop, radps_to_rpm};
use crate::{Error, Model, SimError, Trajectory};
use rapier2d_f64::math::Vector;
use serde::{Deserialize, Serialize};

/// What a traverse is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraverseOptions {
    /// m, the goal's abscissa for the centre of mass (world x, as `environment.start_x`).
    pub goal: f64,
    /// m, > 0, how near the goal counts as reached; None: one spike pitch 2 l sin α.
    pub tolerance: Option<f64>,
    /// ≥ 1, the most hops tried.
    pub max_hops: usize,
    /// How each hop is aimed.
    pub aim: Aim,
}

/// How a hop towards a goal `d` m ahead is aimed: the ballistic range (`range_flat_m`, Eq 20,
/// back to launch height: the first touchdown on flat ground) the engine-based plan is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Aim {
    /// The range d, then shortened while the plan's own engine run of that very hop rests past
    /// the goal beyond the tumbles' reach: a deterministic foresight of this scene's landing
    /// (the behaviour before `--aim`).
    #[default]
    Predicted,
    /// The first touchdown at the goal: the range d (the naive plan).
    Ballistic,
    /// The first touchdown short of the goal by the expected travel after it: the range
    /// d / (1 + r), r the travel after first touchdown per metre of ballistic range measured
    /// by a landing Monte Carlo (`travel_after_landing_m / range_flat_m`, its median).
    Dispersion {
        /// r, > −1.
        travel_ratio: f64,
    },
}

impl Aim {
    /// From its name (`predicted`, `ballistic`, `dispersion`) and the travel ratio, which
    /// `dispersion` needs and the others refuse: the CLI's `--aim` and `--travel-ratio`.
    pub fn from_name(name: &str, travel_ratio: Option<f64>) -> Result<Aim, Error> {
        let invalid = |field: &str, value: String, allowed: &str| -> Error {
            SceneError::Invalid {
                origin: "traverse".into(),
                fields: vec![field.into()],
                value,
                allowed: allowed.into(),
            }
            .into()
        };
        match (name, travel_ratio) {
            ("predicted", None) => Ok(Aim::Predicted),
            ("ballistic", None) => Ok(Aim::Ballistic),
            ("dispersion", Some(travel_ratio)) => Ok(Aim::Dispersion { travel_ratio }),
            ("dispersion", None) => Err(invalid(
                "--travel-ratio",
                "none".into(),
                "a ratio > −1 with --aim dispersion (a landing Monte Carlo's median \
                 travel_after_landing_m / range_flat_m)",
            )),
            ("predicted" | "ballistic", Some(r)) => Err(invalid(
                "--travel-ratio",
                format!("{r:?}"),
                "none: it applies only with --aim dispersion",
            )),
            (other, _) => Err(invalid(
                "--aim",
                format!("{other:?}"),
                "predicted, ballistic or dispersion",
            )),
        }
    }

    /// Its name on the command line and in the study file.
    pub fn name(self) -> &'static str {
        match self {
            Aim::Predicted => "predicted",
            Aim::Ballistic => "ballistic",
            Aim::Dispersion { .. } => "dispersion",
        }
    }
}

/// The most hops a traverse may be asked for.
pub const MAX_HOPS: usize = 1000;
/// Tumbles in a row that do not bring the rover nearer the goal than it has ever been (by a
/// tenth of a pitch) before the traverse gives up: near the goal the tumbles alternate across
/// it, and one counted against the last distance alone was nearer every other time.
const MAX_IDLE_TUMBLES: usize = 2;
/// The most tumbles of one approach (from the last hop or the start): tumbles of one pitch
/// cover the two pitches of the tumble zone in two, so four times that is slip and
/// rebounds to spare; a bound no run of progress can reset.
pub const MAX_TUMBLES: usize = 8;
/// The share of a pitch a tumble must gain on the nearest distance so far to count as
/// progress: less is the rebound's scatter, not a step towards the goal.
const TUMBLE_PROGRESS: f64 = 0.1;
/// Plans of one hop, each aim scaled by the travel to rest the last one predicts.
const AIM_ITERATIONS: usize = 8;
/// The largest share of the last aim a re-plan keeps.
const AIM_SHRINK: f64 = 0.8;
/// Within this many spike pitches of the goal the traverse tumbles instead of hopping.
const TUMBLE_PITCHES: f64 = 2.0;

/// A motion primitive's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PrimitiveKind {
    /// A hop: brake, stride, flight, landing and rebounds to rest.
    Hop,
    /// A roll over a stance tip onto the next pair (one spike pitch).
    Tumble,
    /// Tumbles from a rest pose onto a hop stance.
    SelfRight,
}

/// One primitive of a traverse: its times from the traverse's start and its centre of mass's
/// abscissa (world x) at its start and its end.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct Primitive {
    /// What it was.
    pub kind: PrimitiveKind,
    /// s.
    pub start_s: f64,
    /// s.
    pub end_s: f64,
    /// m.
    pub x_start_m: f64,
    /// m.
    pub x_end_m: f64,
    /// rpm, the flywheel speed the hop was planned with (0 for the motor's primitives).
    pub flywheel_rpm: f64,
    /// J, drawn by the motor: ½ I_f ω_f² to spin up a hop (the body held on its stance),
    /// the motor's work in a program.
    pub motor_energy_J: f64,
}

/// A traverse's result; the keys of `--json` (the book's *Traverses*).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct Traverse {
    /// Whether the rover ended within the tolerance of the goal.
    pub reached: bool,
    /// Why not, when it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Hops made.
    pub hops: usize,
    /// Tumbles made (the self-rights' own not counted).
    pub tumbles: usize,
    /// Self-rights that tumbled the rover.
    pub self_rights: usize,
    /// s, the primitives' total time (the spin-ups not simulated).
    pub time_s: f64,
    /// J, the motor's energy over every primitive.
    pub motor_energy_J: f64,
    /// m, the centre of mass at the end (world x).
    pub final_x_m: f64,
    /// m, |goal − final_x_m|.
    pub final_distance_m: f64,
    /// m, the tolerance used.
    pub tolerance_m: f64,
    /// In order.
    pub primitives: Vec<Primitive>,
    /// The whole traverse's engine trajectory: times from the traverse's start, positions from
    /// [`Traverse::origin`]; the energy columns restart with each primitive.
    #[serde(skip)]
    pub trajectory: Trajectory,
    /// The first primitive's trajectory origin (world point): the forward stance tip's contact.
    #[serde(skip)]
    pub origin: Vector,
}

/// Runs a traverse of `scene` towards `options.goal` in the engine.
///
/// From the scene's start (its program and spin-up dropped): while the goal is more than
/// `TUMBLE_PITCHES` spike pitches (2 l sin α) ahead, plan the hop for the remaining distance
/// with the engine-based plan ([`plan`] with `Model::Engine`: the root of `range_flat_m(ω_f) =
/// d`) from a stance at the rest point, its aim shortened while the rest the plan's engine
/// run predicts passes the goal beyond the tumbles' reach, run it to rest, and self-right (`SelfRight` phase) from
/// the rest pose; nearer, tumble towards the goal until within the tolerance. Not reached: the
/// goal behind the rover beyond the tumbles' reach (hops go towards +x only), `max_hops` hops
/// used, tumbles that no longer bring it nearer (a tolerance under half a pitch), or a
/// primitive that cannot be done for a physical reason (see `ended`); a numerical failure is
/// an error.
///
/// ```no_run
/// use hopsim::prelude::*;
/// use hopsim::study::{Aim, TraverseOptions, traverse};
/// use std::path::Path;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let scene = Scene::load(Path::new("scenes/landing_flat.ron"), &[])?;
/// let options = TraverseOptions { goal: 35.5, tolerance: None, max_hops: 6, aim: Aim::Predicted };
/// let t = traverse(&scene, &options)?;
/// println!("reached: {} in {} hops, {:.3} m from the goal", t.reached, t.hops, t.final_distance_m);
/// # Ok(())
/// # }
/// ```
pub fn traverse(scene: &Scene, options: &TraverseOptions) -> Result<Traverse, Error> {
    let p = scene.params();
    let pitch = 2.0 * p.spike_length * p.spike_angle.sin();
    let tolerance = check_options(options, pitch)?;
    let goal = options.goal;
    let mut run = Runner::new(scene)?;
    // The approach's tumbles, those in a row without progress and the nearest distance yet.
    let (mut tumbles, mut idle, mut nearest) = (0, 0, f64::INFINITY);
    let reason = loop {
        let x = run.x;
        let remaining = goal - x;
        if remaining.abs() <= tolerance {
            break None;
        }
        if remaining > TUMBLE_PITCHES * pitch {
            if run.count(PrimitiveKind::Hop) >= options.max_hops {
                break Some(format!(
                    "{} hops (--max-hops) left the rover {remaining:.6} m short of the goal",
                    options.max_hops
                ));
            }
            // A self-right after the hop rolls the rover forward by up to l (sin α + cos α)
            // (off a wide pair); the rest must leave the tumbles' reach after it.
            let roll = p.spike_length * (p.spike_angle.sin() + p.spike_angle.cos());
            let hop = run.count(PrimitiveKind::Hop) + 1;
            if let Some(why) = ended(
                run.hop(remaining, TUMBLE_PITCHES * pitch - roll, options.aim),
                || format!("hop {hop} from x = {x:.6} m"),
            )? {
                break Some(why);
            }
            if let Some(why) = ended(run.self_right(), || {
                format!("the self-right after hop {hop} (x = {:.6} m)", run.x)
            })? {
                break Some(why);
            }
            (tumbles, idle, nearest) = (0, 0, f64::INFINITY);
        } else if remaining < -TUMBLE_PITCHES * pitch {
            break Some(format!(
                "the goal is {:.6} m behind the rover (x = {x:.6} m): hops go towards +x only, \
                 and tumbles cover {TUMBLE_PITCHES} spike pitches ({:.6} m)",
                -remaining,
                TUMBLE_PITCHES * pitch
            ));
        } else {
            if tumbles >= MAX_TUMBLES {
                break Some(format!(
                    "{MAX_TUMBLES} tumbles (the most of one approach) left the rover {:.6} m \
                     from the goal (tolerance {tolerance:.6} m, spike pitch {pitch:.6} m)",
                    remaining.abs()
                ));
            }
            let direction = if remaining > 0.0 {
                Direction::Forward
            } else {
                Direction::Backward
            };
            nearest = nearest.min(remaining.abs());
            if let Some(why) = ended(run.tumble(direction), || {
                format!("a tumble from x = {x:.6} m")
            })? {
                break Some(why);
            }
            tumbles += 1;
            let now = (goal - run.x).abs();
            if now > nearest - TUMBLE_PROGRESS * pitch {
                idle += 1;
                if idle >= MAX_IDLE_TUMBLES {
                    break Some(format!(
                        "tumbles of one spike pitch ({pitch:.6} m) no longer bring the rover \
                         nearer than {:.6} m (tolerance {tolerance:.6} m)",
                        nearest.min(now)
                    ));
                }
            } else {
                idle = 0;
            }
            nearest = nearest.min(now);
        }
    };
    Ok(run.finish(goal, tolerance, reason))
}

/// A primitive's outcome for the traverse: Ok(None) when it was done, Ok(Some(reason)) when
/// it could not be done for a physical reason, which ends the traverse not reached (the
/// rover does not hop, the motor cannot tip it on this ground, it did not come to rest by
/// `simulation.max_time`, no flywheel speed plans the hop), and the error of a numerical
/// failure (unstable, step size, the engine's limits, a non-finite result) or of a scene.
fn ended(done: Result<(), Error>, what: impl FnOnce() -> String) -> Result<Option<String>, Error> {
    match done {
        Ok(()) => Ok(None),
        Err(Error::Sim(
            e @ (SimError::NoHop { .. }
            | SimError::Maneuver { .. }
            | SimError::Timeout { .. }
            | SimError::NotApplicable(_)),
        )) => Ok(Some(format!("{}: {e}", what()))),
        Err(e) => Err(e),
    }
}

/// The tolerance (m) the options give, or the flag that is out of range.
pub(crate) fn check_options(o: &TraverseOptions, pitch: f64) -> Result<f64, Error> {
    let invalid = |field: &str, value: String, allowed: String| -> Error {
        SceneError::Invalid {
            origin: "traverse".into(),
            fields: vec![field.into()],
            value,
            allowed,
        }
        .into()
    };
    if !o.goal.is_finite() {
        return Err(invalid(
            "--goal",
            format!("{:?}", o.goal),
            "a finite x (m)".into(),
        ));
    }
    let tolerance = o.tolerance.unwrap_or(pitch);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(invalid(
            "--tolerance",
            format!("{tolerance:?}"),
            "a finite distance > 0 m".into(),
        ));
    }
    if let Aim::Dispersion { travel_ratio } = o.aim
        && !(travel_ratio.is_finite() && travel_ratio > -1.0)
    {
        return Err(invalid(
            "--travel-ratio",
            format!("{travel_ratio:?}"),
            "a finite ratio > −1 (travel after first touchdown per metre of range)".into(),
        ));
    }
    if !(1..=MAX_HOPS).contains(&o.max_hops) {
        return Err(invalid(
            "--max-hops",
            o.max_hops.to_string(),
            format!("1 to {MAX_HOPS}"),
        ));
    }
    Ok(tolerance)
}

/// The traverse so far: the rover's rest state and what each primitive added.
struct Runner<'a> {
    scene: &'a Scene,
    /// The scene without its program and spin-up, run to rest.
    base: SceneFile,
    /// The rest state the next primitive starts from (None: the scene's own stance).
    rest: Option<HopperState>,
    /// m, the centre of mass's abscissa now.
    x: f64,
    /// m, the centre of mass behind the forward stance tip's abscissa in a stance (start_x − x).
    lead: f64,
    time: f64,
    primitives: Vec<Primitive>,
    trajectory: Trajectory,
    origin: Vector,
}

impl<'a> Runner<'a> {
    fn new(scene: &'a Scene) -> Result<Runner<'a>, Error> {
        let mut base = scene.file().clone();
        base.maneuver.program = None;
        base.maneuver.spin_up = None;
        base.simulation.stop = Stop::Rest;
        let start = Engine::new(&scene.revise(base.clone(), "traverse start")?)?;
        let x = start.state().position.x;
        Ok(Runner {
            scene,
            lead: scene.environment.start_x - x,
            base,
            rest: None,
            x,
            time: 0.0,
            primitives: Vec::new(),
            trajectory: Trajectory::default(),
            origin: start.origin(),
        })
    }

    fn count(&self, kind: PrimitiveKind) -> usize {
        self.primitives.iter().filter(|p| p.kind == kind).count()
    }

    /// The base scene with its stance's centre of mass at the rover's abscissa and `edit`.
    /// On uneven ground the lead changes with the place: the stance there is made once more,
    /// shifted by its centre's miss.
    fn scene_here(&self, edit: impl FnOnce(&mut SceneFile)) -> Result<Scene, Error> {
        let mut file = self.base.clone();
        edit(&mut file);
        file.environment.start_x = self.x + self.lead;
        let trial = self.scene.revise(file.clone(), "traverse primitive")?;
        let miss = self.x - Engine::new(&trial)?.state().position.x;
        if miss == 0.0 {
            return Ok(trial);
        }
        file.environment.start_x += miss;
        Ok(self.scene.revise(file, "traverse primitive")?)
    }

    /// A hop towards a goal `distance` m ahead, from a stance here, run to rest. The
    /// engine-based plan aims the ballistic range (`range_flat_m`) that `aim` gives; the
    /// landing's rebounds carry the rover further, by a travel that jumps with the speed
    /// (measured on flat Phobos: 3 m after a 19 m hop at 1500 rpm, 27 m after a 27 m one at
    /// 1800 rpm). With [`Aim::Predicted`] the plan's own engine run predicts the rest, so an
    /// aim whose rest would pass the goal by more than `margin` m is scaled by the distance
    /// over that travel (at most [`AIM_SHRINK`]) and planned again, up to [`AIM_ITERATIONS`]
    /// plans; a rest short of the goal is kept (the next hop goes on).
    fn hop(&mut self, distance: f64, margin: f64, aim: Aim) -> Result<(), Error> {
        let here = self.scene_here(|_| {})?;
        let (mut aim, iterations) = match aim {
            Aim::Predicted => (distance, AIM_ITERATIONS),
            Aim::Ballistic => (distance, 1),
            Aim::Dispersion { travel_ratio } => (distance / (1.0 + travel_ratio), 1),
        };
        let mut planned = plan(&here, aim, Model::Engine)?;
        for _ in 1..iterations {
            let Some(rest) = planned.summary.rest_x_m else {
                break;
            };
            let travel = rest + here.environment.start_x - self.x;
            if travel <= distance + margin {
                break;
            }
            aim *= (distance / travel).min(AIM_SHRINK);
            planned = plan(&here, aim, Model::Engine)?;
        }
        let hop = self.scene_here(|f| f.maneuver.flywheel_rpm = planned.flywheel_rpm)?;
        let p = hop.params();
        let spin_up = 0.5 * p.flywheel_inertia * p.flywheel_speed * p.flywheel_speed;
        let engine = Engine::new(&hop)?;
        let rpm = radps_to_rpm(p.flywheel_speed);
        self.finish_primitive(PrimitiveKind::Hop, engine, rpm, spin_up, false)
    }

    /// A self-right from the rest pose; no primitive when the rover already rests on a hop
    /// stance (the phase then tumbles none).
    fn self_right(&mut self) -> Result<(), Error> {
        self.program(PrimitiveKind::SelfRight, Phase::SelfRight, true)
    }

    fn tumble(&mut self, direction: Direction) -> Result<(), Error> {
        self.program(PrimitiveKind::Tumble, Phase::Tumble { direction }, false)
    }

    /// Runs the program `phase`, the flywheel at rest, from the rest pose.
    fn program(&mut self, kind: PrimitiveKind, phase: Phase, optional: bool) -> Result<(), Error> {
        let scene = self.scene_here(|f| {
            f.maneuver.flywheel_rpm = 0.0;
            f.maneuver.program = Some(vec![phase]);
        })?;
        let mut engine = Engine::new(&scene)?;
        if let Some(rest) = self.rest {
            engine.set_state(rest);
        }
        self.finish_primitive(kind, engine, 0.0, 0.0, optional)
    }

    /// Runs `engine` to rest and books it; an `optional` primitive in which the motor did no
    /// work is dropped.
    fn finish_primitive(
        &mut self,
        kind: PrimitiveKind,
        mut engine: Engine,
        flywheel_rpm: f64,
        energy: f64,
        optional: bool,
    ) -> Result<(), Error> {
        let t0 = engine.time();
        let x_start = engine.state().position.x;
        engine.run_to_stop()?;
        let end = engine.state();
        let work = engine.ledger().motor_work;
        if optional && work == 0.0 {
            return Ok(());
        }
        let start_s = self.time;
        let end_s = start_s + (engine.time() - t0);
        let shift = engine.origin() - self.origin;
        let out = engine.into_output();
        self.append(&out.trajectory, start_s - t0, shift);
        self.primitives.push(Primitive {
            kind,
            start_s,
            end_s,
            x_start_m: x_start,
            x_end_m: end.position.x,
            flywheel_rpm,
            motor_energy_J: energy + work,
        });
        self.time = end_s;
        self.x = end.position.x;
        self.rest = Some(end);
        Ok(())
    }

    /// Appends `t`'s rows, their times shifted by `dt` s and their positions by `shift` m.
    fn append(&mut self, t: &Trajectory, dt: f64, shift: Vector) {
        if self.trajectory.columns.is_empty() {
            self.trajectory.columns = t.columns.clone();
        }
        let (it, ix, iy) = (t.index("t_s"), t.index("x_m"), t.index("y_m"));
        for row in &t.rows {
            let mut row = row.clone();
            for (i, d) in [(it, dt), (ix, shift.x), (iy, shift.y)] {
                if let Some(i) = i {
                    row[i] += d;
                }
            }
            self.trajectory.rows.push(row);
        }
    }

    fn finish(self, goal: f64, tolerance: f64, reason: Option<String>) -> Traverse {
        let count = |k| self.count(k);
        Traverse {
            reached: reason.is_none(),
            hops: count(PrimitiveKind::Hop),
            tumbles: count(PrimitiveKind::Tumble),
            self_rights: count(PrimitiveKind::SelfRight),
            reason,
            time_s: self.time,
            motor_energy_J: self
                .primitives
                .iter()
                .fold(0.0, |e, p| e + p.motor_energy_J),
            final_x_m: self.x,
            final_distance_m: (goal - self.x).abs(),
            tolerance_m: tolerance,
            primitives: self.primitives,
            trajectory: self.trajectory,
            origin: self.origin,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numerical_failures_stay_errors_and_physical_ones_end_the_traverse() {
        let numerical = [
            SimError::Unstable {
                time_s: 1.0,
                reason: "NaN".into(),
            },
            SimError::StepSize {
                time_s: 1.0,
                step_s: 1e-12,
            },
            SimError::Limit {
                time_s: 1.0,
                reason: "rows".into(),
            },
        ];
        for e in numerical {
            assert!(ended(Err(e.into()), String::new).is_err());
        }
        let physical = [
            SimError::NoHop {
                reason: "Eq 19".into(),
            },
            SimError::Maneuver {
                time_s: 1.0,
                reason: "weak".into(),
            },
            SimError::Timeout {
                what: "rest".into(),
                time_s: 1.0,
            },
        ];
        for e in physical {
            let text = e.to_string();
            let why = ended(Err(e.into()), || "hop 2".into()).unwrap().unwrap();
            assert_eq!(why, format!("hop 2: {text}"));
        }
        assert_eq!(ended(Ok(()), String::new).unwrap(), None);
    }
}
