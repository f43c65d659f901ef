//! Terrain files, generated realizations and profiles: what loading a scene reads or makes,
//! once, and shares from then on.

use super::{SceneError, Terrain, validate};
use crate::common::terrain::Profile;
use std::path::Path;

/// The checked profile of `terrain`, reading a heightfield file relative to `dir`. The rules
/// themselves live in [`Profile`]; this names the field that breaks them.
pub(super) fn load_profile(
    terrain: &Terrain,
    dir: &Path,
    origin: &str,
) -> Result<Profile, SceneError> {
    let invalid = |field: &str, value: String, allowed: String| SceneError::Invalid {
        origin: origin.to_string(),
        fields: vec![field.to_string()],
        value,
        allowed,
    };
    match terrain {
        Terrain::Plane => Ok(Profile::plane()),
        Terrain::Polyline(points) => {
            validate::terrain_samples(origin, "environment.terrain", points.len(), "points")?;
            Profile::polyline(points)
                .map_err(|why| invalid("environment.terrain", format!("{points:?}"), why))
        }
        Terrain::Heightfield { file, spacing } => {
            if !(spacing.is_finite() && *spacing > 0.0) {
                return Err(invalid(
                    "environment.terrain.spacing",
                    crate::common::short(*spacing),
                    "> 0".into(),
                ));
            }
            let heights = read_heightfield(&dir.join(file), origin)?;
            Profile::heightfield(&heights, *spacing).map_err(|why| {
                invalid(
                    "environment.terrain.file",
                    format!("{} samples in {file}", heights.len()),
                    why,
                )
            })
        }
        Terrain::Generated {
            length,
            spacing,
            seed,
            roughness,
            boulders,
        } => {
            validate::validate_generated(
                origin,
                *length,
                *spacing,
                roughness.as_ref(),
                boulders.as_ref(),
            )?;
            let realization = crate::common::terrain::generated::generate(
                *length,
                *spacing,
                *seed,
                roughness.as_ref(),
                boulders.as_ref(),
            );
            Profile::heightfield(&realization.heights, *spacing).map_err(|why| {
                invalid(
                    "environment.terrain",
                    format!("{} m", crate::common::short(*length)),
                    why,
                )
            })
        }
    }
}

/// Reads heights (m) from a CSV file: numbers separated by commas or newlines; lines starting
/// with `#` are comments; a UTF-8 byte-order mark is skipped. The first line is a header only
/// when none of its fields holds a digit: `0.5x` or `O.3` there is a typo, not a header.
/// A file over [`validate::MAX_TERRAIN_FILE_BYTES`] is refused unread, and one with more than
/// [`validate::MAX_TERRAIN_SAMPLES`] heights at the line that passes the limit.
fn read_heightfield(path: &Path, origin: &str) -> Result<Vec<f64>, SceneError> {
    let file = path.display().to_string();
    let io = |source| SceneError::Io {
        path: format!("{file} (environment.terrain.file of {origin})"),
        source,
    };
    let bytes = std::fs::metadata(path).map_err(io)?.len();
    if bytes > validate::MAX_TERRAIN_FILE_BYTES {
        return Err(SceneError::Invalid {
            origin: origin.to_string(),
            fields: vec!["environment.terrain.file".into()],
            value: format!("{file}: {bytes} bytes"),
            allowed: format!(
                "≤ {} bytes (a heightfield holds ≤ {} samples)",
                validate::MAX_TERRAIN_FILE_BYTES,
                validate::MAX_TERRAIN_SAMPLES
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(io)?;
    let mut heights = Vec::new();
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line
            .split(',')
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .collect();
        let parsed: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
        match parsed {
            Ok(values) => {
                if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
                    return Err(SceneError::TerrainFile {
                        file,
                        line: i + 1,
                        message: format!("height {bad:?} is not finite"),
                    });
                }
                heights.extend(values);
                if heights.len() > validate::MAX_TERRAIN_SAMPLES {
                    return Err(SceneError::TerrainFile {
                        file,
                        line: i + 1,
                        message: format!(
                            "more than {} heights (the limit of a terrain's samples)",
                            validate::MAX_TERRAIN_SAMPLES
                        ),
                    });
                }
            }
            Err(_) if i == 0 && !line.contains(|c: char| c.is_ascii_digit()) => {}
            Err(_) => {
                return Err(SceneError::TerrainFile {
                    file,
                    line: i + 1,
                    message: format!("`{line}` is not a list of heights in metres"),
                });
            }
        }
    }
    Ok(heights)
}
