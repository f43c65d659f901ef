//! Same scene, same binary, same bytes: each model twice on a fixed scene, golden
//! trajectories as snapshot files (`tests/snapshots/`) that show a diff when results move, and
//! an engine landing study whatever its worker threads and shards.

use hopsim::Trajectory;
use hopsim::montecarlo::{self as mc, McOptions, Study};
use hopsim::output::csv::trajectory_csv;
use hopsim::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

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

#[test]
fn an_engine_landing_study_is_the_same_bytes_whatever_the_jobs_and_its_shards_merged() {
    // The boulder-field study: generated terrain, the body's and shafts' contacts and the
    // landing's adaptive step all in the samples, so thread- or order-dependent state anywhere
    // in the engine would show.
    let study = Study::load(Path::new("scenes/studies/landing_boulders.ron"), &[]).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let run = |jobs: usize, shard: Option<(usize, usize)>, out: Option<&Path>| {
        let opts = McOptions {
            samples: Some(6),
            jobs: Some(jobs),
            shard,
            ..Default::default()
        };
        mc::run_montecarlo(&study, &opts, out, &|_, _| {}, &AtomicBool::new(false)).unwrap()
    };
    let one = run(1, None, None);
    let two = run(2, None, None);
    assert!(one.rows.iter().all(|r| !r.failed()), "{}", one.samples_csv);
    assert_eq!(one.samples_csv, two.samples_csv);
    assert_eq!(one.statistics_json, two.statistics_json);
    let shards: Vec<PathBuf> = (1..=2).map(|k| tmp.path().join(format!("s{k}"))).collect();
    run(2, Some((1, 2)), Some(&shards[0]));
    run(1, Some((2, 2)), Some(&shards[1]));
    let merged = mc::merge(
        &tmp.path().join("merged"),
        &[shards[1].clone(), shards[0].clone()],
    )
    .unwrap();
    assert_eq!(merged.samples_csv, one.samples_csv);
    assert_eq!(merged.statistics_json, one.statistics_json);
}
