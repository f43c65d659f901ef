//! Studies: one run of any model, sweeps, comparisons, inverse planning.

use crate::scene::Scene;
use crate::{Error, Model, RunOutput, analytic, engine, reduced};

/// Runs one model on a validated scene.
pub fn run(scene: &Scene, model: Model) -> Result<RunOutput, Error> {
    Ok(match model {
        Model::Analytic => RunOutput {
            summary: analytic::summarize(scene),
            trajectory: Default::default(),
            events: Vec::new(),
        },
        Model::Reduced => reduced::simulate(scene)?,
        Model::Engine => engine::simulate(scene)?,
    })
}
