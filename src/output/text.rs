//! Plain-text reports for a terminal: the summary and the comparison tables.

use crate::Summary;
use std::fmt::Write;

/// (key, label with unit) of the rows printed for every model.
pub(crate) const ROWS: [(&str, &str); 10] = [
    ("tau_min_Nm", "tipping torque τ_min [N·m]"),
    ("efficiency", "energy efficiency"),
    ("first_liftoff_s", "first liftoff [s]"),
    ("stride_duration_s", "stride (launch) [s]"),
    ("hop_angle_deg", "hop angle [deg]"),
    ("hop_speed_mps", "hop speed [m/s]"),
    ("body_rate_radps", "body rate [rad/s]"),
    ("range_flat_m", "range, flat (Eq 20) [m]"),
    ("range_slope_m", "range along slope [m]"),
    ("skips", "skips before launch"),
];

/// A summary as aligned `label  value` lines, then touchdowns, rest and notes.
pub fn summary_text(s: &Summary) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "model: {}", s.model);
    for (key, label) in ROWS {
        if let Some(v) = s.value(key) {
            let _ = writeln!(out, "  {label:<30} {}", fmt_value(v));
        }
    }
    let _ = writeln!(
        out,
        "  {:<30} {}",
        "flywheel stopped before liftoff", s.flywheel_stopped_before_liftoff
    );
    if let Some(r) = s.max_friction_ratio {
        let _ = writeln!(out, "  {:<30} {}", "max |F_t| / F_n", fmt_value(r));
    }
    if let Some(slip) = s.stance_slipped {
        let _ = writeln!(out, "  {:<30} {slip}", "stance tip slipped");
    }
    for (i, t) in s.touchdowns.iter().flatten().enumerate() {
        let _ = write!(
            out,
            "  touchdown {}: t = {} s, x = {} m, y = {} m, speed = {} m/s",
            i + 1,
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
        let _ = writeln!(out, "  {:<30} {b}", "bounces");
    }
    if let (Some(t), Some(x)) = (s.rest_time_s, s.rest_x_m) {
        let _ = writeln!(
            out,
            "  rest at t = {} s, x = {} m",
            fmt_value(t),
            fmt_value(x)
        );
    }
    for n in &s.notes {
        let _ = writeln!(out, "  note: {n}");
    }
    out
}

pub use crate::common::fmt_value;
