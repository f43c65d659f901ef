//! Text and JSON reports of the studies: a comparison's table and object, a plan's text.

use super::text::{ROWS, fmt_value, summary_text};
use crate::scene::Scene;
use crate::study::{Comparison, Plan};
use crate::{Error, Model};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A plan as text: the speed, the notes, then the hop at that speed; a non-finite number is an
/// error ([`crate::Summary::check_finite`]).
pub fn plan_text(plan: &Plan, distance: f64, model: Model) -> Result<String, Error> {
    super::json::finite_rpm(plan)?;
    let hop = summary_text(&plan.summary)?;
    let mut text = format!(
        "flywheel speed for a {} m hop ({model}): {} rpm\n",
        crate::common::short(distance),
        fmt_value(plan.flywheel_rpm)
    );
    for n in &plan.notes {
        let _ = writeln!(text, "note: {n}");
    }
    text.push_str(&hop);
    Ok(text)
}

/// `Ok` when every column's summary is finite ([`crate::Summary::check_finite`]).
fn check_columns(comparison: &Comparison) -> Result<(), Error> {
    for c in &comparison.columns {
        c.run.summary.check_finite()?;
    }
    Ok(())
}

/// One JSON object: `columns` (label and summary each) and `assumptions` by label.
pub fn comparison_json(comparison: &Comparison) -> Result<String, Error> {
    check_columns(comparison)?;
    let columns: Vec<serde_json::Value> = comparison
        .columns
        .iter()
        .map(|c| serde_json::json!({ "label": c.label, "summary": c.run.summary }))
        .collect();
    let assumptions: serde_json::Map<String, serde_json::Value> = comparison
        .assumptions
        .iter()
        .map(|(label, list)| (label.clone(), serde_json::json!(list)))
        .collect();
    let value = serde_json::json!({ "columns": columns, "assumptions": assumptions });
    Ok(format!("{value:#}\n"))
}

/// The table: one row per quantity, one column per model, then the differences from the
/// engine in percent (degrees for the hop angle), then the assumptions.
pub fn comparison_table(comparison: &Comparison) -> Result<String, Error> {
    check_columns(comparison)?;
    let mut out = String::new();
    let w = 2 + comparison
        .columns
        .iter()
        .map(|c| c.label.chars().count())
        .max()
        .unwrap_or(0);
    let _ = write!(out, "{:<30}", "");
    for c in &comparison.columns {
        let _ = write!(out, "{:>w$}", c.label);
    }
    out.push('\n');
    let engine = &comparison.columns[comparison.columns.len() - 1].run.summary;
    for (key, label) in ROWS {
        let values: Vec<Option<f64>> = comparison
            .columns
            .iter()
            .map(|c| c.run.summary.value(key))
            .collect();
        if values.iter().all(Option::is_none) {
            continue;
        }
        let _ = write!(out, "{label:<30}");
        for v in &values {
            let _ = write!(
                out,
                "{:>w$}",
                v.map(fmt_value).unwrap_or_else(|| "-".into())
            );
        }
        out.push('\n');
    }
    out.push_str("\ndifference from the engine:\n");
    for (key, label) in ROWS.iter().filter(|(k, _)| {
        matches!(
            *k,
            "stride_duration_s" | "hop_angle_deg" | "hop_speed_mps" | "range_flat_m"
        )
    }) {
        let Some(e) = engine.value(key) else { continue };
        let _ = write!(out, "{label:<30}");
        for c in &comparison.columns[..comparison.columns.len() - 1] {
            let cell = match c.run.summary.value(key) {
                Some(v) if *key == "hop_angle_deg" => format!("{:+.3}°", v - e),
                Some(v) if e != 0.0 => format!("{:+.2}%", 100.0 * (v - e) / e.abs()),
                Some(v) => format!("{:+.3e}", v - e),
                None => "-".into(),
            };
            let _ = write!(out, "{cell:>w$}");
        }
        out.push('\n');
    }
    for (label, list) in &comparison.assumptions {
        let _ = writeln!(out, "\n{label} vs engine:");
        for a in list {
            let _ = writeln!(out, "  - {a}");
        }
    }
    Ok(out)
}

/// Writes a comparison as the whole content of `dir` (see [`super::write_folder`]):
/// `comparison.json` and the engine's run files ([`super::run_files`]). Returns the paths written.
pub fn write_comparison(
    dir: &Path,
    scene: &Scene,
    comparison: &Comparison,
) -> Result<Vec<PathBuf>, Error> {
    let mut files = vec![(
        "comparison.json".to_string(),
        comparison_json(comparison)?.into_bytes(),
    )];
    if let Some(engine) = comparison.columns.last() {
        files.extend(super::run_files(scene, &engine.run)?);
    }
    super::write_folder(dir, &files)
}
