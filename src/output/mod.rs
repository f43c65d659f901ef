//! Outputs: summary JSON, CSV tables and trajectories, SVG plots, and atomic file writes.
//!
//! Everything is rendered to bytes first and written last, so an error leaves no partial
//! output; output paths never enter the bytes, so a result is the same wherever it goes.

pub mod csv;
pub mod json;
pub mod plot;
pub mod report;
pub mod text;
pub mod trajectory_svg;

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

/// Writes a sweep's `results.csv` and the plots its file asks for into `dir` (created if
/// missing) and returns the paths written, in that order. Every file is rendered before the
/// first is written: a plot that cannot be drawn leaves `dir` untouched.
pub fn write_sweep(
    dir: &Path,
    sweep: &Sweep,
    results: &SweepResults,
) -> Result<Vec<PathBuf>, Error> {
    let mut files = vec![(dir.join("results.csv"), csv::results_csv(results)?)];
    for spec in &sweep.plots {
        let name = Path::new(&spec.file);
        if name.components().count() != 1 || name.file_name().is_none() {
            return Err(output_error(
                name,
                "a plot's `file` must be a plain file name (it is written into the output folder)",
            ));
        }
        files.push((
            dir.join(name),
            plot::sweep_plot(spec, results)?.into_bytes(),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    for (path, bytes) in &files {
        write_atomic(path, bytes)?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

/// Writes one run of `scene` into `dir` (created if missing): `summary.json`, `events.csv`,
/// and for the models that have a trajectory, `trajectory.csv` and `trajectory.svg` (the
/// path over the scene's ground). Every file is rendered before the first is written.
pub fn write_run(
    dir: &Path,
    scene: &crate::scene::Scene,
    run: &crate::RunOutput,
) -> Result<Vec<PathBuf>, Error> {
    let mut files = vec![
        (
            dir.join("summary.json"),
            json::summary_json(&run.summary)?.into_bytes(),
        ),
        (dir.join("events.csv"), csv::events_csv(&run.events)?),
    ];
    if !run.trajectory.rows.is_empty() {
        files.push((
            dir.join("trajectory.csv"),
            csv::trajectory_csv(&run.trajectory)?,
        ));
        let ground = scene.ground();
        let (origin, _) = ground.surface_at(scene.environment.start_x);
        let svg = trajectory_svg::trajectory_svg(scene, &run.trajectory, &ground, origin)?;
        files.push((dir.join("trajectory.svg"), svg.into_bytes()));
    }
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    for (path, bytes) in &files {
        write_atomic(path, bytes)?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}
