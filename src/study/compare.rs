//! The three models side by side on one scene, with the assumption behind each difference.

use crate::common::{fmt_value, short};
use crate::scene::{Brake, Formulation, Scene};
use crate::{Error, Model, RunOutput, Summary};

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
///
/// ```
/// use hopsim::prelude::*;
/// use hopsim::study::compare;
/// use std::path::Path;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[])?;
/// let c = compare(&scene)?;
/// // analytic, reduced (Paper), reduced (Coupled), engine: the engine last.
/// assert_eq!(c.columns.len(), 4);
/// assert_eq!(c.columns.last().map(|col| col.run.summary.model), Some(Model::Engine));
/// # Ok(())
/// # }
/// ```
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
        let mut file = scene.file().clone();
        file.simulation.formulation = Formulation::Coupled;
        let coupled = scene.revise(file, "compare (Coupled)")?;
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
    if let Some(s) = &scene.hopper.spike_suspension
        && model.model != Model::Engine
    {
        out.push(format!(
            "rigid spikes vs suspension: the spikes are rigid; the engine's compress on \
             k = {} N/m, c = {} N·s/m, stroke {} m, preload {} N (hopper.spike_suspension)",
            short(s.stiffness),
            short(s.damping),
            short(s.stroke),
            short(s.preload)
        ));
    }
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
                    "initial penetration: {} m preset; the engine starts at static equilibrium",
                    short(d)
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
