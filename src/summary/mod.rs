//! The summary every model produces (the book's *Summary keys*): one type, so every study runs any model.

use crate::SimError;
use serde::Serialize;

mod events;
mod keys;

pub use crate::common::Model;
pub use events::{BrakeEngagement, Event, EventKind, FlywheelStop, PinLiftoff};
use keys::key_names;
pub use keys::{KeyKind, SUMMARY_KEYS, SummaryKey, summary_key};

/// What part of the hopper touches the terrain (`touchdowns[].part`, `contacts_by_part`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactPart {
    /// A spike's tip.
    Tip,
    /// A spike's shaft, between the body's rim and the tip (`hopper.body_radius`).
    Shaft,
    /// The body's disk (`hopper.body_radius`).
    Body,
}

/// Touchdowns of each part over the run, from the launch (or the start in flight) on: each
/// time a tip, a shaft or the body enters the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ContactsByPart {
    /// Tips' touchdowns.
    pub tip: usize,
    /// Shafts' touchdowns.
    pub shaft: usize,
    /// The body's touchdowns.
    pub body: usize,
}

impl ContactPart {
    /// Its name in JSON and text.
    pub fn name(self) -> &'static str {
        match self {
            ContactPart::Tip => "tip",
            ContactPart::Shaft => "shaft",
            ContactPart::Body => "body",
        }
    }
}

impl Serialize for ContactPart {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl std::ops::AddAssign for ContactsByPart {
    fn add_assign(&mut self, other: ContactsByPart) {
        self.tip += other.tip;
        self.shaft += other.shaft;
        self.body += other.body;
    }
}

impl ContactsByPart {
    /// One more touchdown of `part`.
    pub fn add(&mut self, part: ContactPart) {
        match part {
            ContactPart::Tip => self.tip += 1,
            ContactPart::Shaft => self.shaft += 1,
            ContactPart::Body => self.body += 1,
        }
    }
}

/// What the rover rests on (`rest_pose`): the points within a thousandth of a spike length of
/// the ground once it is still.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RestPose {
    /// Two tips 2α apart and nothing else: a hop stance (the stance pair or its mirror).
    Stance,
    /// Tips only, not a hop stance (a pair of another width, or more tips).
    Pair,
    /// One or more tips and the body's disk or a shaft (`hopper.body_radius`).
    SpikeBody,
    /// The disk or a shaft, no tip.
    Body,
}

impl RestPose {
    /// Every pose, in the order `statistics.json`'s `rest_poses` lists them.
    pub const ALL: [RestPose; 4] = [
        RestPose::Stance,
        RestPose::Pair,
        RestPose::SpikeBody,
        RestPose::Body,
    ];

    /// Its name in JSON and text.
    pub fn name(self) -> &'static str {
        match self {
            RestPose::Stance => "stance",
            RestPose::Pair => "pair",
            RestPose::SpikeBody => "spike_body",
            RestPose::Body => "body",
        }
    }
}

impl Serialize for RestPose {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// One touchdown after the launch.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Touchdown {
    /// s since the brake engaged.
    pub time_s: f64,
    /// m, centre of mass.
    pub x_m: f64,
    /// m, centre of mass.
    pub y_m: f64,
    /// m/s, centre-of-mass speed just before the impact.
    pub speed_mps: f64,
    /// What touched first (the deepest part in the ground at the impact's first step).
    pub part: ContactPart,
    /// J, mechanical energy lost in this impact (to the next flight or to rest).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_lost_J: Option<f64>,
}

/// The hop of one scene by one model. Times count from the brake's engagement.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The model.
    pub model: Model,
    /// N·m, Eq 6 for the scene's slope.
    pub tau_min_Nm: f64,
    /// Kinetic energy at liftoff over the flywheel's before the brake (Eq 13 corrected: I_f / I_p).
    pub efficiency: f64,
    /// s, brake to the launch (liftoff of the flight that carries the hop).
    pub stride_duration_s: f64,
    /// degrees, direction of the centre-of-mass velocity above the horizontal at launch.
    pub hop_angle_deg: f64,
    /// m/s, centre-of-mass speed at launch.
    pub hop_speed_mps: f64,
    /// rad/s, the body's rate at launch, positive in the hop direction (Eq 29's sign).
    pub body_rate_radps: f64,
    /// m, Eq 20: v² sin 2γ / g, back to launch height.
    pub range_flat_m: f64,
    /// m, along the slope plane to where the centre of mass returns to the launch plane.
    pub range_slope_m: f64,
    /// Whether the brake had stopped the flywheel (relative to the body) before liftoff.
    pub flywheel_stopped_before_liftoff: bool,
    /// s, the first loss of contact (engine: may precede the launch by skips).
    pub first_liftoff_s: Option<f64>,
    /// Tip skips between the first liftoff and the launch (engine).
    pub skips: Option<usize>,
    /// Every touchdown after the launch (engine).
    pub touchdowns: Option<Vec<Touchdown>>,
    /// Number of rebounds after the first touchdown (engine).
    pub bounces: Option<usize>,
    /// s, when the rover came to rest (engine, `stop: Rest`).
    pub rest_time_s: Option<f64>,
    /// m, centre of mass at rest (engine).
    pub rest_x_m: Option<f64>,
    /// What the rover rested on then (engine; JSON only, not a CSV column).
    pub rest_pose: Option<RestPose>,
    /// The largest |F_t| / F_n while in contact (engine).
    pub max_friction_ratio: Option<f64>,
    /// Whether the stance tip slipped before liftoff (engine).
    pub stance_slipped: Option<bool>,
    /// Touchdowns of each part (engine).
    pub contacts_by_part: Option<ContactsByPart>,
    /// Whether the run started in flight (`environment.start_height`, engine): it has no
    /// launch, and the launch keys (efficiency, stride, hop angle and speed, body rate, ranges,
    /// the flywheel flag; their fields here hold 0 and `false`) have no value in
    /// [`Summary::value`], the JSON, CSV and text outputs.
    pub start_in_flight: bool,
    /// J, the flywheel motor's work ∫ τ ω_rel dt, positive when drawn (engine).
    pub motor_energy_J: Option<f64>,
    /// s, how long an attitude hold's torque was held at a limit (engine, with one).
    pub attitude_saturated_s: Option<f64>,
    /// degrees, body attitude minus an attitude hold's target at the touchdown that ended it
    /// (engine).
    pub landing_attitude_error_deg: Option<f64>,
    /// m, centre of mass from the first touchdown to rest, along x (engine, at rest).
    pub travel_after_landing_m: Option<f64>,
    /// m/s², the largest contact force over the mass from the launch on, the impacts' peak
    /// deceleration (engine, once it has landed).
    pub peak_deceleration_mps2: Option<f64>,
    /// Remarks on the assumptions that apply (or fail) for this scene.
    pub notes: Vec<String>,
}

impl Summary {
    /// The hop quantities of `launch` with the engine's keys unset; the caller fills in the
    /// efficiency, stride, body rate, flywheel flag and notes.
    pub fn from_launch(model: Model, tau_min_nm: f64, launch: &Launch) -> Summary {
        Summary {
            model,
            tau_min_Nm: tau_min_nm,
            efficiency: 0.0,
            stride_duration_s: 0.0,
            hop_angle_deg: launch.hop_angle_deg,
            hop_speed_mps: launch.hop_speed_mps,
            body_rate_radps: 0.0,
            range_flat_m: launch.range_flat_m,
            range_slope_m: launch.range_slope_m,
            flywheel_stopped_before_liftoff: false,
            first_liftoff_s: None,
            skips: None,
            touchdowns: None,
            bounces: None,
            rest_time_s: None,
            rest_x_m: None,
            rest_pose: None,
            max_friction_ratio: None,
            stance_slipped: None,
            contacts_by_part: None,
            start_in_flight: false,
            motor_energy_J: None,
            attitude_saturated_s: None,
            landing_attitude_error_deg: None,
            travel_after_landing_m: None,
            peak_deceleration_mps2: None,
            notes: Vec::new(),
        }
    }

    /// Column names of [`Summary::csv_row`], in order: the names of [`SUMMARY_KEYS`].
    pub const CSV_KEYS: [&'static str; SUMMARY_KEYS.len()] = key_names();

    /// The scalar keys as CSV cells (empty where a model has no such value; `touchdowns` is
    /// their count).
    pub fn csv_row(&self) -> Vec<String> {
        SUMMARY_KEYS
            .iter()
            .map(|k| (k.value)(self).map(|v| k.kind.cell(v)).unwrap_or_default())
            .collect()
    }

    /// The cells of [`Summary::csv_row`] as numbers (what parsing them gives; flags 1/0),
    /// without formatting and parsing them.
    pub fn csv_numbers(&self) -> Vec<Option<f64>> {
        SUMMARY_KEYS
            .iter()
            .map(|k| (k.value)(self).and_then(|v| k.kind.number(v)))
            .collect()
    }

    /// `Ok` when every scalar key and every touchdown's field is a finite number; otherwise
    /// [`SimError::NonFinite`] naming the first that is not. Every output of a summary (JSON,
    /// text, tables, CSV rows, run folders) passes this check before it is rendered.
    pub fn check_finite(&self) -> Result<(), SimError> {
        let scalars = SUMMARY_KEYS
            .iter()
            .filter_map(|k| Some((k.name.to_string(), (k.value)(self)?)));
        let touchdowns = self
            .touchdowns
            .iter()
            .flatten()
            .enumerate()
            .flat_map(|(i, t)| {
                [
                    ("time_s", Some(t.time_s)),
                    ("x_m", Some(t.x_m)),
                    ("y_m", Some(t.y_m)),
                    ("speed_mps", Some(t.speed_mps)),
                    ("energy_lost_J", t.energy_lost_J),
                ]
                .into_iter()
                .filter_map(move |(name, v)| Some((format!("touchdowns[{i}].{name}"), v?)))
            });
        match scalars.chain(touchdowns).find(|(_, v)| !v.is_finite()) {
            None => Ok(()),
            Some((key, v)) => Err(SimError::NonFinite {
                model: self.model.to_string(),
                key,
                value: crate::common::short(v),
            }),
        }
    }

    /// A summary key by name, as a number (booleans 0/1), for plots and comparisons.
    pub fn value(&self, key: &str) -> Option<f64> {
        (summary_key(key)?.value)(self)
    }
}

/// The hop quantities (the book's *Conventions and corrected equations*) from the centre-of-mass velocity at launch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Launch {
    /// degrees above the horizontal.
    pub hop_angle_deg: f64,
    /// m/s.
    pub hop_speed_mps: f64,
    /// m, Eq 20.
    pub range_flat_m: f64,
    /// m, along the slope to the launch plane.
    pub range_slope_m: f64,
}

impl Launch {
    /// From the velocity (vx, vy) in m/s, gravity g in m/s² and the slope β in radians.
    ///
    /// `range_slope` = 2 v² sin(γ − β) cos γ / (g cos² β): the ballistic path meets the plane
    /// through the launch point parallel to the slope (negative when γ < β: into the slope).
    pub fn from_velocity(vx: f64, vy: f64, g: f64, beta: f64) -> Launch {
        let speed = vx.hypot(vy);
        let gamma = vy.atan2(vx);
        Launch {
            hop_angle_deg: gamma.to_degrees(),
            hop_speed_mps: speed,
            range_flat_m: speed * speed * (2.0 * gamma).sin() / g,
            range_slope_m: 2.0 * speed * speed * (gamma - beta).sin() * gamma.cos()
                / (g * beta.cos() * beta.cos()),
        }
    }
}

/// A sampled trajectory: named columns (units in the names), one row per output time.
///
/// Columns start with the contract's `t_s, x_m, y_m, angle_deg, vx_mps, vy_mps, rate_radps,
/// flywheel_rpm`: centre of mass in the world frame with the origin at the forward stance
/// tip's initial contact point, the body's rotation from its initial attitude and its rate
/// (counterclockwise positive), and the flywheel speed relative to the body.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<f64>>,
}

impl Trajectory {
    /// The contract's leading columns.
    pub const BASE_COLUMNS: [&'static str; 8] = [
        "t_s",
        "x_m",
        "y_m",
        "angle_deg",
        "vx_mps",
        "vy_mps",
        "rate_radps",
        "flywheel_rpm",
    ];

    /// An empty trajectory with the base columns followed by `extra`.
    pub fn new(extra: &[&str]) -> Trajectory {
        Trajectory {
            columns: Self::BASE_COLUMNS
                .iter()
                .chain(extra)
                .map(|c| c.to_string())
                .collect(),
            rows: Vec::new(),
        }
    }

    /// Index of a column by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The values of the column `name`, one per row.
    pub fn column(&self, name: &str) -> Option<impl Iterator<Item = f64> + '_> {
        let i = self.index(name)?;
        Some(self.rows.iter().map(move |r| r[i]))
    }

    /// The value of the column `name` in row `row`.
    pub fn at(&self, row: usize, name: &str) -> Option<f64> {
        Some(*self.rows.get(row)?.get(self.index(name)?)?)
    }

    /// The value of the column `name` in the last row.
    pub fn last(&self, name: &str) -> Option<f64> {
        self.at(self.rows.len().checked_sub(1)?, name)
    }
}

/// Everything one run of one model gives.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// The hop.
    pub summary: Summary,
    /// The sampled motion (empty for the analytic model).
    pub trajectory: Trajectory,
    /// The transitions, in time order.
    pub events: Vec<Event>,
}
