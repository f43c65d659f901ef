//! Studies: one run of any model, sweeps, comparisons, inverse planning.

mod calibrate;
mod compare;
mod plan;
mod sweep;
mod traverse;

pub use calibrate::{Calibration, Drop, FitParameter, Fitted, calibrate, simulate_drop};
pub use compare::{Column, Comparison, compare};
pub use plan::{Plan, plan};
pub use sweep::{
    CaseOutput, CaseResult, MAX_CASES, SweepOptions, SweepResults, case_count, expand, run_sweep,
    worker_threads,
};
pub(crate) use traverse::check_options;
pub use traverse::{
    Aim, MAX_HOPS, MAX_TUMBLES, Primitive, PrimitiveKind, Traverse, TraverseOptions, traverse,
};

use crate::scene::Scene;
use crate::{Error, Model, RunOutput, Summary, analytic, engine, reduced};

/// Runs one model on a validated scene. A summary with a non-finite number is an error
/// ([`Summary::check_finite`]), so no study, sweep row or sample carries one.
///
/// ```
/// use hopsim::prelude::*;
/// use std::path::Path;
///
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[])?;
/// let hop = run(&scene, Model::Reduced)?;
/// // Eq 20 from the launch's own speed and angle.
/// let s = &hop.summary;
/// let eq20 = s.hop_speed_mps.powi(2) * (2.0 * s.hop_angle_deg.to_radians()).sin() / 5.8e-3;
/// assert!((s.range_flat_m - eq20).abs() < 1e-9 * eq20);
/// assert_eq!(hop.trajectory.columns[0], "t_s");
/// # Ok(())
/// # }
/// ```
pub fn run(scene: &Scene, model: Model) -> Result<RunOutput, Error> {
    let run = match model {
        Model::Analytic => RunOutput {
            summary: analytic::summarize(scene)?,
            trajectory: Default::default(),
            events: Vec::new(),
        },
        Model::Reduced => reduced::simulate(scene)?,
        Model::Engine => engine::simulate(scene)?,
    };
    run.summary.check_finite()?;
    Ok(run)
}

/// The summary [`run`] would give, without the trajectory and events where a model can skip
/// them (the reduced model samples nothing): what sweeps and plans need.
pub fn summary(scene: &Scene, model: Model) -> Result<Summary, Error> {
    Ok(match model {
        Model::Reduced => {
            let summary = reduced::summarize(scene)?;
            summary.check_finite()?;
            summary
        }
        Model::Analytic | Model::Engine => run(scene, model)?.summary,
    })
}
