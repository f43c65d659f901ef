//! Studies: one run of any model, sweeps, comparisons, inverse planning.

mod compare;
mod plan;
mod sweep;
mod traverse;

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
use crate::{Error, Model, RunOutput, SimError, Summary, analytic, engine, reduced};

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
    on_field(scene, &run.trajectory)?;
    Ok(run)
}

/// The trajectory's first row whose centre of mass is past an end of a generated or
/// heightfield terrain, as the error; a plane or polyline (whose flat ends are the scene's
/// own choice) passes. Rows are at most `simulation.output_interval` apart (1 ms in contact,
/// 0.1 s in flight by default), so a pass beyond the end and back within one row is not seen.
pub fn on_field(scene: &Scene, trajectory: &crate::Trajectory) -> Result<(), SimError> {
    let Some((from, to)) = scene.field_extent() else {
        return Ok(());
    };
    let ground = scene.ground();
    // The trajectory's origin: the ground point under start_x (see `output::run_files`).
    let (origin, _) = ground.surface_at(scene.environment.start_x);
    let (Some(it), Some(ix), Some(iy)) = (
        trajectory.index("t_s"),
        trajectory.index("x_m"),
        trajectory.index("y_m"),
    ) else {
        return Ok(());
    };
    for row in &trajectory.rows {
        let world = origin + glam::DVec2::new(row[ix], row[iy]);
        let x = ground.to_terrain(world).x;
        if !(from..=to).contains(&x) {
            return Err(SimError::OffTerrain {
                time_s: row[it],
                x_m: x,
                from_m: from,
                to_m: to,
            });
        }
    }
    Ok(())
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
