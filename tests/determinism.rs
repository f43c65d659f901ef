//! Same scene, same binary, same bytes: each model twice on a fixed scene, and golden
//! trajectories as snapshot files (`tests/snapshots/`) that show a diff when results move.

use hopsim::Trajectory;
use hopsim::output::csv::trajectory_csv;
use hopsim::prelude::*;
use std::path::Path;

fn trajectory(model: Model) -> Trajectory {
    let scene = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[Override::parse("simulation.stop=Liftoff").unwrap()],
    )
    .unwrap();
    run(&scene, model).unwrap().trajectory
}

/// The trajectory as CSV with every number rounded to 12 significant digits (then printed in
/// its shortest form): a diff shows which rows and columns moved, while the last bits a
/// compiler may legitimately change stay out of it.
fn rounded_csv(t: &Trajectory) -> String {
    let round = |v: f64| {
        format!("{v:.11e}")
            .parse::<f64>()
            .expect("a formatted f64 parses")
            .to_string()
    };
    let mut out = t.columns.join(",");
    out.push('\n');
    for row in &t.rows {
        let cells: Vec<String> = row.iter().map(|&v| round(v)).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

#[test]
fn two_runs_give_identical_bytes() {
    for model in [Model::Reduced, Model::Engine] {
        let bytes = || trajectory_csv(&trajectory(model)).unwrap();
        let (a, b) = (bytes(), bytes());
        assert!(!a.is_empty());
        assert!(a == b, "{model}: two runs of one scene differ");
    }
}

// Update these snapshots (`cargo insta review`) only with a change that is meant to move
// results, and say so in its commit.
#[test]
fn golden_trajectory_reduced() {
    insta::assert_snapshot!(rounded_csv(&trajectory(Model::Reduced)));
}

#[test]
fn golden_trajectory_engine() {
    insta::assert_snapshot!(rounded_csv(&trajectory(Model::Engine)));
}
