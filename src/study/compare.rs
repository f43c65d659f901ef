//! The three models side by side on one scene, with the assumption behind each difference.

use crate::output::text::{ROWS, fmt_value};
use crate::scene::{Brake, Formulation, Scene};
use crate::{Error, Model, RunOutput, Summary};
use std::fmt::Write;

/// One column of a comparison.
#[derive(Debug, Clone)]
pub struct Column {
    /// e.g. `reduced (Coupled)`.
    pub label: String,
    /// The run.
    pub run: RunOutput,
}

/// The models on one scene; `columns[last]` is the engine, the reference of the differences.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Analytic, reduced in the scene's formulation (and Coupled when that is Paper), engine.
    pub columns: Vec<Column>,
    /// For each non-engine column, the assumptions in which it differs from the engine.
    pub assumptions: Vec<(String, Vec<String>)>,
}

/// Runs every model on `scene` (validated) and lists where their assumptions differ.
pub fn compare(scene: &Scene) -> Result<Comparison, Error> {
    let mut columns = vec![Column {
        label: "analytic".into(),
        run: super::run(scene, Model::Analytic)?,
    }];
    let formulation = scene.simulation.formulation;
    columns.push(Column {
        label: format!("reduced ({formulation:?})"),
        run: super::run(scene, Model::Reduced)?,
    });
    if formulation == Formulation::Paper {
        let mut coupled = scene.clone();
        coupled.simulation.formulation = Formulation::Coupled;
        columns.push(Column {
            label: "reduced (Coupled)".into(),
            run: super::run(&coupled, Model::Reduced)?,
        });
    }
    let engine = super::run(scene, Model::Engine)?;
    let formulations = [formulation, formulation, Formulation::Coupled];
    let assumptions = columns
        .iter()
        .zip(formulations)
        .map(|(c, f)| {
            (
                c.label.clone(),
                differences(scene, f, &c.run.summary, &engine.summary),
            )
        })
        .collect();
    columns.push(Column {
        label: "engine".into(),
        run: engine,
    });
    Ok(Comparison {
        columns,
        assumptions,
    })
}

/// What a model assumes that the engine does not, in the scene's numbers.
fn differences(
    scene: &Scene,
    formulation: Formulation,
    model: &Summary,
    engine: &Summary,
) -> Vec<String> {
    let p = scene.params();
    let mut out = Vec::new();
    let slipped = engine.stance_slipped.unwrap_or(false);
    let pin = format!(
        "pin vs friction: the stance tip is pinned; the engine has Coulomb μ = {} (max |F_t|/F_n \
         = {}, the stance tip {})",
        p.friction,
        engine
            .max_friction_ratio
            .map(fmt_value)
            .unwrap_or_else(|| "-".into()),
        if slipped { "slipped" } else { "held" }
    );
    let skips = engine.skips.unwrap_or(0);
    let single = format!(
        "single liftoff vs skips: one liftoff ends the stride; the engine launched after {skips} \
         skip(s), first liftoff at {} s",
        engine
            .first_liftoff_s
            .map(fmt_value)
            .unwrap_or_else(|| "-".into())
    );
    match model.model {
        Model::Analytic => {
            out.push(
                "rigid pin: no contact compliance, the stride is the brake (Eq 14) or zero (Eq 29)"
                    .into(),
            );
            if let Brake::Constant { torque } = scene.maneuver.brake {
                out.push(format!(
                    "aggressive-hop limit (Eq 16): gravity torque neglected, τ̄ / τ_min = {}",
                    fmt_value(torque / model.tau_min_Nm)
                ));
            }
            out.push(pin);
            out.push(single);
        }
        Model::Reduced => {
            out.push(pin);
            out.push(single);
            if formulation == Formulation::Paper {
                out.push(
                    "paper vs coupled formulation: I_p throughout and the brake acts for Δt; the \
                     engine's platform and flywheel are separate bodies"
                        .into(),
                );
            }
            if let Some(d) = scene.simulation.initial_penetration {
                out.push(format!(
                    "initial penetration: {d} m preset; the engine starts at static equilibrium"
                ));
            }
            if scene.maneuver.brake == Brake::Impulsive {
                out.push(
                    "impulsive start: the reduced model takes the pin's impulse (θ̇₀ = I_f ω_f / \
                     I_p); a compliant contact cannot give it"
                        .into(),
                );
            }
        }
        Model::Engine => {}
    }
    out
}

impl Comparison {
    /// One JSON object: `columns` (label and summary each) and `assumptions` by label.
    pub fn to_json(&self) -> String {
        let columns: Vec<serde_json::Value> = self
            .columns
            .iter()
            .map(|c| serde_json::json!({ "label": c.label, "summary": c.run.summary }))
            .collect();
        let assumptions: serde_json::Map<String, serde_json::Value> = self
            .assumptions
            .iter()
            .map(|(label, list)| (label.clone(), serde_json::json!(list)))
            .collect();
        let value = serde_json::json!({ "columns": columns, "assumptions": assumptions });
        format!("{value:#}\n")
    }

    /// The table: one row per quantity, one column per model, then the differences from the
    /// engine in percent (degrees for the hop angle), then the assumptions.
    pub fn to_table(&self) -> String {
        let mut out = String::new();
        let w = 2 + self
            .columns
            .iter()
            .map(|c| c.label.chars().count())
            .max()
            .unwrap_or(0);
        let _ = write!(out, "{:<30}", "");
        for c in &self.columns {
            let _ = write!(out, "{:>w$}", c.label);
        }
        out.push('\n');
        let engine = &self.columns[self.columns.len() - 1].run.summary;
        for (key, label) in ROWS {
            let values: Vec<Option<f64>> = self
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
            for c in &self.columns[..self.columns.len() - 1] {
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
        for (label, list) in &self.assumptions {
            let _ = writeln!(out, "\n{label} vs engine:");
            for a in list {
                let _ = writeln!(out, "  - {a}");
            }
        }
        out
    }
}
