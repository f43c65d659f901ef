//! The summary every model produces (DESIGN.md §4): one type, so every study runs any model.

use serde::Serialize;

/// Which model produced a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all(serialize = "lowercase"))]
pub enum Model {
    /// Closed-form model of the paper's §3.
    Analytic,
    /// The paper's stride model (Eq 27), integrated.
    Reduced,
    /// The rapier multibody model.
    Engine,
}

impl Model {
    /// The name used on the command line and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Model::Analytic => "analytic",
            Model::Reduced => "reduced",
            Model::Engine => "engine",
        }
    }
}

impl std::fmt::Display for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "analytic" => Ok(Model::Analytic),
            "reduced" => Ok(Model::Reduced),
            "engine" => Ok(Model::Engine),
            _ => Err(format!("unknown model `{s}` (analytic, reduced, engine)")),
        }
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
    /// The largest |F_t| / F_n while in contact (engine).
    pub max_friction_ratio: Option<f64>,
    /// Whether the stance tip slipped before liftoff (engine).
    pub stance_slipped: Option<bool>,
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
            max_friction_ratio: None,
            stance_slipped: None,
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

    /// A summary key by name, as a number (booleans 0/1), for plots and comparisons.
    pub fn value(&self, key: &str) -> Option<f64> {
        (summary_key(key)?.value)(self)
    }
}

/// How a summary key's value is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyKind {
    /// A real number, in Rust's shortest round-trip form.
    Number,
    /// A whole count.
    Count,
    /// A yes/no, `true`/`false` (1/0 as a number).
    Flag,
}

impl KeyKind {
    /// `v` as a CSV cell.
    fn cell(self, v: f64) -> String {
        match self {
            KeyKind::Number => v.to_string(),
            KeyKind::Count => (v as usize).to_string(),
            KeyKind::Flag => (v != 0.0).to_string(),
        }
    }
}

/// One scalar summary key: its name in CSV and JSON, its unit, how the text report and the
/// plots label it, and how to read it from a [`Summary`].
#[derive(Debug, Clone, Copy)]
pub struct SummaryKey {
    /// The contract's key (DESIGN.md §4), units in the name.
    pub name: &'static str,
    /// The unit, empty for a pure number.
    pub unit: &'static str,
    /// The text report's label, with the unit in brackets.
    pub label: &'static str,
    /// The plot's axis name, without the unit.
    pub axis: &'static str,
    /// How the value is written.
    pub kind: KeyKind,
    /// The value, `None` where the model does not compute it.
    pub value: fn(&Summary) -> Option<f64>,
}

const fn flag(v: bool) -> f64 {
    if v { 1.0 } else { 0.0 }
}

/// Every scalar summary key, in the contract's order (the CSV columns and the JSON keys).
pub const SUMMARY_KEYS: [SummaryKey; 17] = {
    use KeyKind::{Count, Flag, Number};
    const fn key(
        name: &'static str,
        unit: &'static str,
        label: &'static str,
        axis: &'static str,
        kind: KeyKind,
        value: fn(&Summary) -> Option<f64>,
    ) -> SummaryKey {
        SummaryKey {
            name,
            unit,
            label,
            axis,
            kind,
            value,
        }
    }
    [
        key(
            "tau_min_Nm",
            "N·m",
            "tipping torque τ_min [N·m]",
            "τ_min",
            Number,
            |s| Some(s.tau_min_Nm),
        ),
        key(
            "efficiency",
            "",
            "energy efficiency",
            "efficiency",
            Number,
            |s| Some(s.efficiency),
        ),
        key(
            "stride_duration_s",
            "s",
            "stride (launch) [s]",
            "stride duration",
            Number,
            |s| Some(s.stride_duration_s),
        ),
        key(
            "hop_angle_deg",
            "deg",
            "hop angle [deg]",
            "hop angle",
            Number,
            |s| Some(s.hop_angle_deg),
        ),
        key(
            "hop_speed_mps",
            "m/s",
            "hop speed [m/s]",
            "hop speed",
            Number,
            |s| Some(s.hop_speed_mps),
        ),
        key(
            "body_rate_radps",
            "rad/s",
            "body rate [rad/s]",
            "body rate",
            Number,
            |s| Some(s.body_rate_radps),
        ),
        key(
            "range_flat_m",
            "m",
            "range, flat (Eq 20) [m]",
            "hop distance to launch height (Eq 20)",
            Number,
            |s| Some(s.range_flat_m),
        ),
        key(
            "range_slope_m",
            "m",
            "range along slope [m]",
            "hop distance along the slope",
            Number,
            |s| Some(s.range_slope_m),
        ),
        key(
            "flywheel_stopped_before_liftoff",
            "",
            "flywheel stopped before liftoff",
            "flywheel stopped before liftoff (1 = yes)",
            Flag,
            |s| Some(flag(s.flywheel_stopped_before_liftoff)),
        ),
        key(
            "first_liftoff_s",
            "s",
            "first liftoff [s]",
            "first liftoff",
            Number,
            |s| s.first_liftoff_s,
        ),
        key("skips", "", "skips before launch", "skips", Count, |s| {
            s.skips.map(|n| n as f64)
        }),
        key("touchdowns", "", "touchdowns", "touchdowns", Count, |s| {
            s.touchdowns.as_ref().map(|t| t.len() as f64)
        }),
        key("bounces", "", "bounces", "bounces", Count, |s| {
            s.bounces.map(|n| n as f64)
        }),
        key(
            "rest_time_s",
            "s",
            "rest time [s]",
            "rest time",
            Number,
            |s| s.rest_time_s,
        ),
        key("rest_x_m", "m", "rest x [m]", "rest x", Number, |s| {
            s.rest_x_m
        }),
        key(
            "max_friction_ratio",
            "",
            "max |F_t| / F_n",
            "max friction ratio",
            Number,
            |s| s.max_friction_ratio,
        ),
        key(
            "stance_slipped",
            "",
            "stance tip slipped",
            "stance slipped",
            Flag,
            |s| s.stance_slipped.map(flag),
        ),
    ]
};

const fn key_names() -> [&'static str; SUMMARY_KEYS.len()] {
    let mut names = [""; SUMMARY_KEYS.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = SUMMARY_KEYS[i].name;
        i += 1;
    }
    names
}

/// The entry of [`SUMMARY_KEYS`] named `name`.
pub fn summary_key(name: &str) -> Option<&'static SummaryKey> {
    SUMMARY_KEYS.iter().find(|k| k.name == name)
}

/// The JSON object of DESIGN.md §4: `model`, the keys of [`SUMMARY_KEYS`] that the model
/// computes (`touchdowns` as the list), then the notes.
impl Serialize for Summary {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("model", &self.model)?;
        for key in &SUMMARY_KEYS {
            match (key.name, &self.touchdowns) {
                ("touchdowns", Some(list)) => map.serialize_entry(key.name, list)?,
                _ => match ((key.value)(self), key.kind) {
                    (None, _) => {}
                    (Some(v), KeyKind::Number) => map.serialize_entry(key.name, &v)?,
                    (Some(v), KeyKind::Count) => map.serialize_entry(key.name, &(v as u64))?,
                    (Some(v), KeyKind::Flag) => map.serialize_entry(key.name, &(v != 0.0))?,
                },
            }
        }
        if !self.notes.is_empty() {
            map.serialize_entry("notes", &self.notes)?;
        }
        map.end()
    }
}

/// The hop quantities of DESIGN.md §2 from the centre-of-mass velocity at launch.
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

/// One transition of a run, at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// s since the brake engaged (negative during a simulated build-up).
    pub time_s: f64,
    /// What happened, with its data.
    pub kind: EventKind,
}

/// What happened at an [`Event`]: one variant per transition, shared by the reduced model and
/// the engine (rapier's `CollisionEvent` is the model). Its name in CSV and JSON is
/// [`EventKind::name`], its text for a reader [`EventKind::detail`].
#[derive(Debug, Clone, PartialEq)]
pub enum EventKind {
    /// The spin-up motor starts (engine, `maneuver.spin_up`).
    SpinUp {
        /// N·m, the motor's torque.
        torque: f64,
        /// rpm, the speed it spins the flywheel up to.
        flywheel_rpm: f64,
    },
    /// The body is at rest under the motor's reaction: the rest of the spin-up is advanced in
    /// closed form (engine).
    QuasiStatic {
        /// The largest |F_t| / F_n of the stance tips.
        friction_ratio: f64,
        /// s of spin-up advanced.
        duration: f64,
    },
    /// The spin-up is done; the flywheel spins freely until the brake (engine).
    Hold {
        /// rpm reached.
        flywheel_rpm: f64,
        /// N·m, the motor's torque.
        torque: f64,
        /// J, the motor's work.
        motor_work: f64,
        /// s until the brake.
        hold: f64,
    },
    /// The brake engages (t = 0).
    Brake(BrakeEngagement),
    /// The flywheel stops relative to the body.
    FlywheelStopped(FlywheelStop),
    /// The ground's last push falls to zero.
    Liftoff(Option<PinLiftoff>),
    /// A tip strikes the ground between the first liftoff and the launch (engine).
    Skip,
    /// The liftoff of the flight that carries the hop (engine).
    Launch {
        /// m/s, centre-of-mass speed.
        hop_speed: f64,
        /// degrees above the horizontal.
        hop_angle_deg: f64,
        /// Skips before it.
        skips: usize,
    },
    /// The first touchdown after the launch (engine).
    Landing {
        /// m/s, centre-of-mass speed.
        speed: f64,
    },
    /// A later touchdown (engine).
    Touchdown {
        /// m/s, centre-of-mass speed.
        speed: f64,
    },
    /// The rover has come to rest (engine).
    Rest,
    /// The centre of mass is back on the launch plane (reduced: it has no landing).
    LaunchPlane,
    /// The run's stop condition is met.
    Stop(crate::scene::Stop),
}

/// How the brake engaged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrakeEngagement {
    /// A constant torque until the flywheel stops.
    Constant {
        /// N·m.
        torque: f64,
    },
    /// Engine: the relative speed zeroed at once, keeping the spin momentum.
    Impulsive {
        /// rad/s, the body's rate about its centre of mass after it.
        body_rate: f64,
        /// J dissipated.
        brake_loss: f64,
    },
    /// Reduced: the pin's impulse gives θ̇₀ = −I_f ω_f / I_p (Eq 28).
    PinImpulse,
}

/// When and how the flywheel stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FlywheelStop {
    /// Engine: flywheel and platform locked, after this brake loss (J).
    Locked {
        /// J dissipated by the brake so far.
        brake_loss: f64,
    },
    /// Reduced: before liftoff.
    BeforeLiftoff,
    /// Reduced: in flight.
    InFlight,
}

/// The reduced model's stance at liftoff.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinLiftoff {
    /// degrees, θ.
    pub theta_deg: f64,
    /// m, y_c.
    pub y_c: f64,
}

impl EventKind {
    /// The name in `events.csv` and JSON.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::SpinUp { .. } => "spin_up",
            EventKind::QuasiStatic { .. } => "quasi_static",
            EventKind::Hold { .. } => "hold",
            EventKind::Brake(_) => "brake",
            EventKind::FlywheelStopped(_) => "flywheel_stopped",
            EventKind::Liftoff(_) => "liftoff",
            EventKind::Skip => "skip",
            EventKind::Launch { .. } => "launch",
            EventKind::Landing { .. } => "landing",
            EventKind::Touchdown { .. } => "touchdown",
            EventKind::Rest => "rest",
            EventKind::LaunchPlane => "launch_plane",
            EventKind::Stop(_) => "stop",
        }
    }

    /// The data as text for a reader (empty where there is none).
    pub fn detail(&self) -> String {
        match self {
            EventKind::SpinUp {
                torque,
                flywheel_rpm,
            } => format!("motor torque {torque} N·m towards {flywheel_rpm:.1} rpm"),
            EventKind::QuasiStatic {
                friction_ratio,
                duration,
            } => format!(
                "body at rest under the motor's reaction (friction ratio {friction_ratio:.4}); \
                 {duration:.3} s of spin-up advanced in closed form"
            ),
            EventKind::Hold {
                flywheel_rpm,
                torque,
                motor_work,
                hold,
            } => format!(
                "spin-up done at {flywheel_rpm:.1} rpm (motor {torque} N·m, work {motor_work:.4} J); \
                 holding {hold:.4} s"
            ),
            EventKind::Brake(BrakeEngagement::Constant { torque }) => {
                format!("constant torque {torque} N·m")
            }
            EventKind::Brake(BrakeEngagement::Impulsive {
                body_rate,
                brake_loss,
            }) => format!(
                "impulsive: body rate {body_rate:.6} rad/s about the centre of mass, \
                 brake loss {brake_loss:.6} J"
            ),
            EventKind::Brake(BrakeEngagement::PinImpulse) => {
                "impulsive: the pin's impulse gives θ̇₀ = −I_f ω_f / I_p (Eq 28)".into()
            }
            EventKind::FlywheelStopped(FlywheelStop::Locked { brake_loss }) => {
                format!("brake loss {brake_loss:.6} J; locked")
            }
            EventKind::FlywheelStopped(FlywheelStop::BeforeLiftoff) => "before liftoff".into(),
            EventKind::FlywheelStopped(FlywheelStop::InFlight) => "in flight".into(),
            EventKind::Liftoff(Some(pin)) => format!(
                "F_n = 0 at θ = {:.4}°, y_c = {:.3e} m",
                pin.theta_deg, pin.y_c
            ),
            EventKind::Skip => "a tip strikes the ground before the launch".into(),
            EventKind::Launch {
                hop_speed,
                hop_angle_deg,
                skips,
            } => {
                format!("hop speed {hop_speed:.6} m/s at {hop_angle_deg:.4}° after {skips} skip(s)")
            }
            EventKind::Landing { speed } | EventKind::Touchdown { speed } => {
                format!("speed {speed:.6} m/s")
            }
            EventKind::LaunchPlane => "the centre of mass is back on the launch plane (the \
                                       reduced model has no landing)"
                .into(),
            EventKind::Stop(stop) => format!("{stop:?}"),
            EventKind::Liftoff(None) | EventKind::Rest => String::new(),
        }
    }
}

/// `time_s`, `kind` (the name), `detail` (left out when empty).
impl Serialize for Event {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let detail = self.kind.detail();
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("time_s", &self.time_s)?;
        map.serialize_entry("kind", self.kind.name())?;
        if !detail.is_empty() {
            map.serialize_entry("detail", &detail)?;
        }
        map.end()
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
