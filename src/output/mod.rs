//! Outputs: summary JSON, CSV tables and trajectories, SVG plots, and atomic file writes.
//!
//! Everything is rendered to bytes first and written last, and a run's folder is written whole
//! or not at all ([`write_folder`]); output paths never enter the bytes, so a result is the same
//! wherever it goes.

pub mod csv;
mod folder;
pub mod json;
pub mod plot;
pub mod replay;
pub mod report;
mod svg_geometry;
pub mod text;
pub mod trajectory_svg;

pub use folder::{MARKER, check_folder, remove_staging, write_folder};

use crate::Error;
use crate::scene::Sweep;
use crate::study::SweepResults;
use std::io::Write;
use std::path::{Path, PathBuf};

fn output_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so a
/// reader sees the old file or the whole new one, never a part.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| output_error(path, "not a file name"))?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        output_error(path, e)
    })
}

/// Writes a sweep's `results.csv` and the plots its file asks for as the whole content of `dir`
/// (see [`write_folder`]) and returns the paths written, in that order. Every file is rendered
/// before the first is written: a plot that cannot be drawn leaves `dir` untouched.
pub fn write_sweep(
    dir: &Path,
    sweep: &Sweep,
    results: &SweepResults,
) -> Result<Vec<PathBuf>, Error> {
    use rayon::prelude::*;
    // The table and the plots render in parallel; collect keeps their order.
    let (table, plots) = rayon::join(
        || csv::results_csv(results),
        || {
            sweep
                .plots
                .par_iter()
                .map(|spec| {
                    Ok((
                        spec.file.clone(),
                        plot::sweep_plot(spec, results)?.into_bytes(),
                    ))
                })
                .collect::<Result<Vec<_>, Error>>()
        },
    );
    let mut files = vec![("results.csv".to_string(), table?)];
    files.extend(plots?);
    write_folder(dir, &files)
}

/// The files of one run of `scene`: `summary.json`, `events.csv`, for the models that have a
/// trajectory `trajectory.csv` and `trajectory.svg` (the path over the scene's ground), the
/// page that plays the run `replay.html` (see [`replay`]), and for `Generated` terrain the
/// realized profile `terrain.csv`.
pub fn run_files(
    scene: &crate::scene::Scene,
    run: &crate::RunOutput,
) -> Result<Vec<(String, Vec<u8>)>, Error> {
    let mut files = vec![
        (
            "summary.json".to_string(),
            json::summary_json(&run.summary)?.into_bytes(),
        ),
        ("events.csv".to_string(), csv::events_csv(&run.events)?),
    ];
    let ground = scene.ground();
    let (origin, _) = ground.surface_at(scene.environment.start_x);
    if !run.trajectory.rows.is_empty() {
        files.push((
            "trajectory.csv".to_string(),
            csv::trajectory_csv(&run.trajectory)?,
        ));
        let svg = trajectory_svg::trajectory_svg(scene, &run.trajectory, &ground, origin)?;
        files.push(("trajectory.svg".to_string(), svg.into_bytes()));
    }
    let page = replay::replay_html(scene, run, &ground, origin)?;
    files.push(("replay.html".to_string(), page.into_bytes()));
    if let (crate::scene::Terrain::Generated { .. }, Some((spacing, heights))) = (
        &scene.environment.terrain,
        scene.profile().heightfield_samples(),
    ) {
        files.push((
            "terrain.csv".to_string(),
            csv::profile_csv(spacing, &heights)?,
        ));
    }
    Ok(files)
}

/// The files of a traverse of `scene`: `summary.json`, the whole traverse's `trajectory.csv`
/// and `trajectory.svg` over the scene's ground.
pub fn traverse_files(
    scene: &crate::scene::Scene,
    traverse: &crate::study::Traverse,
) -> Result<Vec<(String, Vec<u8>)>, Error> {
    let mut files = vec![(
        "summary.json".to_string(),
        json::traverse_json(traverse)?.into_bytes(),
    )];
    if !traverse.trajectory.rows.is_empty() {
        files.push((
            "trajectory.csv".to_string(),
            csv::trajectory_csv(&traverse.trajectory)?,
        ));
        let svg = trajectory_svg::trajectory_svg(
            scene,
            &traverse.trajectory,
            &scene.ground(),
            traverse.origin,
        )?;
        files.push(("trajectory.svg".to_string(), svg.into_bytes()));
    }
    Ok(files)
}

/// Writes one run of `scene` ([`run_files`]) as the whole content of `dir` (see
/// [`write_folder`]) and returns the paths written.
pub fn write_run(
    dir: &Path,
    scene: &crate::scene::Scene,
    run: &crate::RunOutput,
) -> Result<Vec<PathBuf>, Error> {
    write_folder(dir, &run_files(scene, run)?)
}
