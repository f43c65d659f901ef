//! Studies: one run of any model, sweeps, comparisons, inverse planning.

mod compare;
pub mod montecarlo;
mod plan;
mod sweep;

pub use compare::{Column, Comparison, compare};
pub use plan::{Plan, plan};
pub use sweep::{
    CaseOutput, CaseResult, SweepOptions, SweepResults, case_count, expand, run_sweep,
};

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
