//! The summary's scalar keys in one table: names, units, text labels, plot axis names, values.

use super::Summary;
use serde::Serialize;

/// How a summary key's value is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyKind {
    /// A real number, in its shortest round-trip form ([`crate::common::short`]).
    Number,
    /// A whole count.
    Count,
    /// A yes/no, `true`/`false` (1/0 as a number).
    Flag,
}

impl KeyKind {
    /// `v` as a CSV cell.
    pub(crate) fn cell(self, v: f64) -> String {
        match self {
            KeyKind::Number => crate::common::short(v),
            KeyKind::Count => (v as usize).to_string(),
            KeyKind::Flag => (v != 0.0).to_string(),
        }
    }

    /// `v` as a number read back from its cell: the same value for a finite number (the cell
    /// is its shortest round-trip form), the whole count, 1/0 for a flag; None if not finite.
    pub(crate) fn number(self, v: f64) -> Option<f64> {
        match self {
            KeyKind::Number => Some(v).filter(|v| v.is_finite()),
            KeyKind::Count => Some((v as usize) as f64),
            KeyKind::Flag => Some(if v != 0.0 { 1.0 } else { 0.0 }),
        }
    }
}

/// One scalar summary key: its name in CSV and JSON, its unit, how the text report and the
/// plots label it, and how to read it from a [`Summary`].
#[derive(Debug, Clone, Copy)]
pub struct SummaryKey {
    /// The contract's key (the book's *Summary keys*), units in the name.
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
pub const SUMMARY_KEYS: [SummaryKey; 25] = {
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
            |s| s.launch(s.efficiency),
        ),
        key(
            "stride_duration_s",
            "s",
            "stride (launch) [s]",
            "stride duration",
            Number,
            |s| s.launch(s.stride_duration_s),
        ),
        key(
            "hop_angle_deg",
            "deg",
            "hop angle [deg]",
            "hop angle",
            Number,
            |s| s.launch(s.hop_angle_deg),
        ),
        key(
            "hop_speed_mps",
            "m/s",
            "hop speed [m/s]",
            "hop speed",
            Number,
            |s| s.launch(s.hop_speed_mps),
        ),
        key(
            "body_rate_radps",
            "rad/s",
            "body rate [rad/s]",
            "body rate",
            Number,
            |s| s.launch(s.body_rate_radps),
        ),
        key(
            "range_flat_m",
            "m",
            "range, flat (Eq 20) [m]",
            "hop distance to launch height (Eq 20)",
            Number,
            |s| s.launch(s.range_flat_m),
        ),
        key(
            "range_slope_m",
            "m",
            "range along slope [m]",
            "hop distance along the slope",
            Number,
            |s| s.launch(s.range_slope_m),
        ),
        key(
            "flywheel_stopped_before_liftoff",
            "",
            "flywheel stopped before liftoff",
            "flywheel stopped before liftoff (1 = yes)",
            Flag,
            |s| s.launch(flag(s.flywheel_stopped_before_liftoff)),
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
        key(
            "contacts_by_part.tip",
            "",
            "tip touchdowns",
            "tip touchdowns",
            Count,
            |s| s.contacts_by_part.map(|c| c.tip as f64),
        ),
        key(
            "contacts_by_part.shaft",
            "",
            "shaft touchdowns",
            "shaft touchdowns",
            Count,
            |s| s.contacts_by_part.map(|c| c.shaft as f64),
        ),
        key(
            "contacts_by_part.body",
            "",
            "body touchdowns",
            "body touchdowns",
            Count,
            |s| s.contacts_by_part.map(|c| c.body as f64),
        ),
        key(
            "motor_energy_J",
            "J",
            "motor energy drawn [J]",
            "motor energy",
            Number,
            |s| s.motor_energy_J,
        ),
        key(
            "attitude_saturated_s",
            "s",
            "attitude torque saturated [s]",
            "attitude saturation time",
            Number,
            |s| s.attitude_saturated_s,
        ),
        key(
            "landing_attitude_error_deg",
            "deg",
            "landing attitude error [deg]",
            "landing attitude error",
            Number,
            |s| s.landing_attitude_error_deg,
        ),
        key(
            "travel_after_landing_m",
            "m",
            "travel after first touchdown [m]",
            "travel after first touchdown",
            Number,
            |s| s.travel_after_landing_m,
        ),
        key(
            "peak_deceleration_mps2",
            "m/s²",
            "peak deceleration [m/s²]",
            "peak deceleration",
            Number,
            |s| s.peak_deceleration_mps2,
        ),
    ]
};

pub(super) const fn key_names() -> [&'static str; SUMMARY_KEYS.len()] {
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

impl Summary {
    /// `v`, a launch key's value, unless the run started in flight (it had no launch).
    fn launch(&self, v: f64) -> Option<f64> {
        (!self.start_in_flight).then_some(v)
    }
}

/// The JSON object of the book's *Summary keys*: `model`, the keys of [`SUMMARY_KEYS`] that the model
/// computes (`touchdowns` as the list, `contacts_by_part.*` as one object), then the notes.
impl Serialize for Summary {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry("model", &self.model)?;
        for key in &SUMMARY_KEYS {
            match (key.name, &self.touchdowns) {
                ("touchdowns", Some(list)) => map.serialize_entry(key.name, list)?,
                // The three `contacts_by_part.*` columns are one object in JSON.
                ("contacts_by_part.tip", _) => {
                    if let Some(c) = &self.contacts_by_part {
                        map.serialize_entry("contacts_by_part", c)?;
                    }
                }
                ("contacts_by_part.shaft" | "contacts_by_part.body", _) => {}
                // `rest_pose`, a name, follows the rest's place.
                ("rest_x_m", _) => {
                    if let Some(x) = self.rest_x_m {
                        map.serialize_entry(key.name, &x)?;
                    }
                    if let Some(pose) = &self.rest_pose {
                        map.serialize_entry("rest_pose", pose)?;
                    }
                }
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
