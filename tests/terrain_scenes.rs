//! Shipped scenes load, and terrain files that are missing or malformed give errors that name
//! the file (and the line).

use hopsim::prelude::*;
use hopsim::scene::SceneError;
use std::path::{Path, PathBuf};

#[test]
fn every_shipped_scene_loads_and_has_a_ground() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let scene = Scene::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            scene.ground();
            names.push(path);
        }
    }
    for want in [
        "landing_flat.ron",
        "landing_slope.ron",
        "landing_heightfield.ron",
        "hop_boulders.ron",
    ] {
        assert!(
            names.iter().any(|p| p.ends_with(want)),
            "{want} not shipped"
        );
    }
}

/// The asset read through a scene: 6001 samples, the start zone level, boulders in the field.
#[test]
fn heightfield_scene_reads_the_asset() {
    let scene = Scene::load(Path::new("scenes/landing_heightfield.ron"), &[]).unwrap();
    let Terrain::Heightfield { spacing, .. } = &scene.environment.terrain else {
        panic!("not a heightfield")
    };
    assert_eq!(scene.profile().vertices(), 6001);
    assert_eq!(*spacing, 0.05);
    let ground = scene.ground();
    let heights: Vec<f64> = (0..6001)
        .map(|i| ground.height_at(i as f64 * 0.05))
        .collect();
    let x0 = scene.environment.start_x;
    let level = ground.height_at(x0);
    for k in -100..=100 {
        let x = x0 + 0.05 * k as f64;
        assert!((ground.height_at(x) - level).abs() < 1e-9);
    }
    // A boulder field: somewhere in 30–80 m the ground stands 0.2 m above its undulation.
    let peak = (600..1600)
        .map(|i| heights[i] - heights[i.saturating_sub(20)].min(heights[(i + 20).min(6000)]))
        .fold(f64::MIN, f64::max);
    assert!(peak > 0.2, "{peak}");
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hopsim-terrain-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A copy of the heightfield scene whose terrain file is `file`, in `dir`.
fn scene_with_file(dir: &Path, file: &str) -> PathBuf {
    let text = std::fs::read_to_string("scenes/landing_heightfield.ron")
        .unwrap()
        .replace("../assets/rough_boulders.csv", file);
    let path = dir.join("scene.ron");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn missing_terrain_file_names_the_file() {
    let dir = temp_dir("missing");
    let err = Scene::load(&scene_with_file(&dir, "nowhere.csv"), &[]).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("nowhere.csv"), "{msg}");
    assert!(matches!(err, SceneError::Io { .. }), "{msg}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn malformed_terrain_line_names_file_and_line() {
    let dir = temp_dir("malformed");
    std::fs::write(
        dir.join("bad.csv"),
        "height_m\n0.0\n0.01\n# note\n0.02, oops\n0.0\n",
    )
    .unwrap();
    let err = Scene::load(&scene_with_file(&dir, "bad.csv"), &[]).unwrap_err();
    let msg = err.to_string();
    match &err {
        SceneError::TerrainFile { file, line, .. } => {
            assert!(file.ends_with("bad.csv"), "{msg}");
            assert_eq!(*line, 5, "{msg}");
        }
        _ => panic!("not a terrain file error: {msg}"),
    }
    assert!(msg.contains("bad.csv:5"), "{msg}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn heightfield_of_one_sample_is_refused() {
    let dir = temp_dir("short");
    std::fs::write(dir.join("one.csv"), "0.0\n").unwrap();
    let err = Scene::load(&scene_with_file(&dir, "one.csv"), &[]).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("environment.terrain.file") && msg.contains("2"),
        "{msg}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// The heightfield scene with its terrain file replaced by `csv`.
fn load_heightfield(csv: &str) -> Result<Scene, hopsim::scene::SceneError> {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("h.csv");
    std::fs::write(&path, csv).expect("write");
    let set = format!(
        "environment.terrain=Heightfield(file: {:?}, spacing: 0.5)",
        path.display().to_string()
    );
    let set = hopsim::scene::Override::parse(&set).unwrap();
    Scene::load(Path::new("scenes/landing_heightfield.ron"), &[set])
}

#[test]
fn heightfield_first_line_typo_is_an_error_not_a_header() {
    let tail = "0.0\n".repeat(200);
    for first in ["0.5x", "O.3"] {
        match load_heightfield(&format!("{first}\n{tail}")) {
            Err(hopsim::scene::SceneError::TerrainFile { line, .. }) => assert_eq!(line, 1),
            other => panic!("{first}: {other:?}"),
        }
    }
    // A header with no digit, and a byte-order mark, are skipped: the heights all stay.
    let scene = load_heightfield(&format!("\u{feff}height_m\n{tail}")).unwrap();
    let plain = load_heightfield(&tail).unwrap();
    assert_eq!(scene.profile(), plain.profile());
}
