//! Plain-text reports for a terminal: the summary and the comparison tables.

use crate::{SUMMARY_KEYS, Summary, summary_key};
use std::fmt::Write;

/// (key, label with unit) of the rows printed for every model, in this order, from
/// [`SUMMARY_KEYS`].
pub(crate) const ROWS: [(&str, &str); 10] = [
    row("tau_min_Nm"),
    row("efficiency"),
    row("first_liftoff_s"),
    row("stride_duration_s"),
    row("hop_angle_deg"),
    row("hop_speed_mps"),
    row("body_rate_radps"),
    row("range_flat_m"),
    row("range_slope_m"),
    row("skips"),
];

/// The (name, label) of the summary key `name` (a compile error if there is none).
const fn row(name: &str) -> (&'static str, &'static str) {
    let mut i = 0;
    while i < SUMMARY_KEYS.len() {
        if same(SUMMARY_KEYS[i].name.as_bytes(), name.as_bytes()) {
            return (SUMMARY_KEYS[i].name, SUMMARY_KEYS[i].label);
        }
        i += 1;
    }
    panic!("not a summary key")
}

const fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The text label of the summary key `name`.
fn label(name: &str) -> &'static str {
    summary_key(name).map_or("", |k| k.label)
}

/// A summary as aligned `label  value` lines, then touchdowns, rest and notes; a non-finite
/// number is an error ([`Summary::check_finite`]).
pub fn summary_text(s: &Summary) -> Result<String, crate::Error> {
    s.check_finite()?;
    let mut out = String::new();
    let _ = writeln!(out, "model: {}", s.model);
    for (key, label) in ROWS {
        if let Some(v) = s.value(key) {
            let _ = writeln!(out, "  {label:<30} {}", fmt_value(v));
        }
    }
    if let Some(v) = s.value("flywheel_stopped_before_liftoff") {
        let _ = writeln!(
            out,
            "  {:<30} {}",
            label("flywheel_stopped_before_liftoff"),
            v != 0.0
        );
    }
    if let Some(r) = s.max_friction_ratio {
        let _ = writeln!(
            out,
            "  {:<30} {}",
            label("max_friction_ratio"),
            fmt_value(r)
        );
    }
    if let Some(slip) = s.stance_slipped {
        let _ = writeln!(out, "  {:<30} {slip}", label("stance_slipped"));
    }
    for (i, t) in s.touchdowns.iter().flatten().enumerate() {
        let _ = write!(
            out,
            "  touchdown {} ({}): t = {} s, x = {} m, y = {} m, speed = {} m/s",
            i + 1,
            t.part.name(),
            fmt_value(t.time_s),
            fmt_value(t.x_m),
            fmt_value(t.y_m),
            fmt_value(t.speed_mps)
        );
        if let Some(e) = t.energy_lost_J {
            let _ = write!(out, ", energy lost = {} J", fmt_value(e));
        }
        out.push('\n');
    }
    if let Some(b) = s.bounces {
        let _ = writeln!(out, "  {:<30} {b}", label("bounces"));
    }
    if let Some(c) = s.contacts_by_part {
        let _ = writeln!(
            out,
            "  {:<30} tip {}, shaft {}, body {}",
            "touchdowns by part", c.tip, c.shaft, c.body
        );
    }
    if let (Some(t), Some(x)) = (s.rest_time_s, s.rest_x_m) {
        let on = s.rest_pose.map(|p| format!(", on {}", p.name()));
        let _ = writeln!(
            out,
            "  rest at t = {} s, x = {} m{}",
            fmt_value(t),
            fmt_value(x),
            on.unwrap_or_default()
        );
    }
    // The flywheel motor's and the maneuver program's keys (engine), where they apply.
    let control = [
        "motor_energy_J",
        "travel_after_landing_m",
        "peak_deceleration_mps2",
        "attitude_saturated_s",
        "landing_attitude_error_deg",
    ];
    for key in control {
        if let Some(v) = s
            .value(key)
            .filter(|&v| key != "motor_energy_J" || v != 0.0)
        {
            let _ = writeln!(out, "  {:<30} {}", label(key), fmt_value(v));
        }
    }
    for n in &s.notes {
        let _ = writeln!(out, "  note: {n}");
    }
    Ok(out)
}

pub use crate::common::fmt_value;
