//! Inputs that were silently changed or ignored: drawn seeds beyond an f64's integers, a start
//! in flight with a shaft inside a boulder beside it, runs past a field's end (flat ground
//! that is not terrain), a study varying what its model ignores, and drawn values written in
//! another number format than the rest of the tool's.

use crate::util::load;
use hopsim::scene::{Override, Scene, Terrain};
use std::path::{Path, PathBuf};

fn study_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hopsim-input-checks-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn scenes(file: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(file)
        .display()
        .to_string()
}

#[test]
fn drawn_seeds_stay_below_2_pow_53_so_their_cells_read_back_as_the_same_terrain() {
    // Drawn as full 64-bit words, 200 seeds would all be below 2^53 with probability
    // (2^-11)^200; as a float a seed above it loses its low bits (another terrain).
    let path = study_file(
        "seeds.ron",
        &format!(
            "MonteCarlo(name: \"seeds\", base: \"{}\", model: Analytic, samples: 200, seed: 22, \
             vary: [(path: \"environment.terrain.seed\", dist: Seed)])",
            scenes("landing_generated.ron")
        ),
    );
    let study = hopsim::montecarlo::Study::load(&path, &[]).unwrap();
    for i in 0..200 {
        let scene = hopsim::montecarlo::sample_scene(&study, 22, i).unwrap();
        let Terrain::Generated { seed, .. } = scene.environment.terrain else {
            panic!("generated terrain")
        };
        assert!(seed < 1 << 53, "sample {i}: seed {seed}");
        // The cell as any CSV reader takes it, a double, is the seed itself.
        let row = hopsim::montecarlo::run_sample(&study, 22, i);
        let cell: f64 = row.cells[0].parse().unwrap();
        assert_eq!(cell as u64, seed, "sample {i}");
        if i < 3 {
            let again = load(
                "scenes/landing_generated.ron",
                &[&format!("environment.terrain.seed={}", row.cells[0])],
            );
            assert_eq!(again.profile(), scene.profile(), "sample {i}");
        }
    }
}

#[test]
fn a_start_in_flight_with_a_shaft_inside_a_boulder_beside_it_is_refused() {
    // A 13 cm spire at x = 0.09 m, 2 cm wide. The body 0.2 m up at x = 0: the disk
    // (r = 0.0924 m) clears it by 2 cm, the down-right tip (at x = 0.119 m, 8 cm up) is over
    // flat ground, but the shaft between them passes x = 0.09 m at 0.2 − 0.09 = 0.11 m, inside
    // the spire. It clears the spire's top from 0.09 + 0.13 = 0.22 m.
    let spire = "environment.terrain=Polyline([(-1.0, 0.0), (0.08, 0.0), (0.09, 0.13), \
                 (0.10, 0.0), (1.0, 0.0)])";
    let at = |h: f64| -> Result<Scene, hopsim::scene::SceneError> {
        let sets: Vec<Override> = [
            spire,
            "hopper.body_radius=Some(0.0924)",
            format!("environment.start_height=Some({h})").as_str(),
        ]
        .iter()
        .map(|s| Override::parse(s).unwrap())
        .collect();
        Scene::load(Path::new("scenes/drop_body_boulder.ron"), &sets)
    };
    let err = at(0.2).unwrap_err().to_string();
    assert!(err.contains("environment.start_height"), "{err}");
    assert!(err.contains("shaft"), "{err}");
    // The least height the error names is the spire's 0.22 m (to the bisection's 1e-9 m).
    let least: f64 = err
        .split("≥ ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!(
        (least - 0.22).abs() < 1e-6,
        "least start height {least} m in {err}"
    );
    assert!(at(0.221).is_ok());
}

#[test]
fn a_start_past_the_end_of_a_generated_field_is_refused_at_load() {
    // A start past the end is refused at load, naming start_x and the field.
    let sets = [
        Override::parse("environment.terrain.length=50").unwrap(),
        Override::parse("environment.start_x=60").unwrap(),
    ];
    let err = Scene::load(Path::new("scenes/landing_generated.ron"), &sets)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("environment.start_x") && err.contains("50 m"),
        "{err}"
    );
}

#[test]
fn a_study_varying_restitution_under_the_reduced_model_is_refused() {
    // The reduced model's contact is Eq 21's C; restitution sets only the engine's damping.
    let path = study_file(
        "ignored.ron",
        &format!(
            "MonteCarlo(name: \"ignored\", base: \"{}\", model: Reduced, samples: 4, seed: 1, \
             vary: [(path: \"environment.contact.restitution\", dist: Uniform(from: 0.2, to: 0.4))])",
            scenes("landing_flat.ron")
        ),
    );
    let err = hopsim::montecarlo::Study::load(&path, &[])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("environment.contact.restitution") && err.contains("ignores"),
        "{err}"
    );
}

#[test]
fn drawn_values_are_written_in_the_tools_short_number_form() {
    // A gravity drawn from 1e-5 to 1e-4 m/s² was written 0.0000429…; the rest of the tool
    // writes 4.29…e-5. Both parse to the drawn value, which the sample's scene holds.
    let path = study_file(
        "format.ron",
        &format!(
            "MonteCarlo(name: \"format\", base: \"{}\", model: Analytic, samples: 20, seed: 5, \
             vary: [(path: \"environment.gravity\", dist: LogUniform(from: 1e-5, to: 1e-4))])",
            scenes("landing_flat.ron")
        ),
    );
    let study = hopsim::montecarlo::Study::load(&path, &[]).unwrap();
    for i in 0..20 {
        let row = hopsim::montecarlo::run_sample(&study, 5, i);
        let scene = hopsim::montecarlo::sample_scene(&study, 5, i).unwrap();
        let g = scene.environment.gravity;
        assert_eq!(row.cells[0].parse::<f64>().unwrap(), g);
        assert!(row.cells[0].contains("e-5"), "sample {i}: {}", row.cells[0]);
    }
}
