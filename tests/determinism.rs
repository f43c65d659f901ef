//! Same scene, same binary, same bytes: each model twice on a fixed scene, and a golden hash of
//! the trajectories that a change moving the results must update deliberately.

use hopsim::output::csv::trajectory_csv;
use hopsim::prelude::*;
use std::path::Path;

fn trajectory_bytes(model: Model) -> Vec<u8> {
    let scene = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[Override::parse("simulation.stop=Liftoff").unwrap()],
    )
    .unwrap();
    trajectory_csv(&run(&scene, model).unwrap().trajectory).unwrap()
}

/// FNV-1a, 64 bit: a fixed, dependency-free hash.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[test]
fn two_runs_give_identical_bytes() {
    for model in [Model::Reduced, Model::Engine] {
        let (a, b) = (trajectory_bytes(model), trajectory_bytes(model));
        assert!(!a.is_empty());
        assert!(a == b, "{model}: two runs of one scene differ");
    }
}

#[test]
fn golden_trajectory_hashes() {
    // Update these only with a change that is meant to move results, and say so in its commit.
    let expected = [
        (Model::Reduced, GOLDEN_REDUCED),
        (Model::Engine, GOLDEN_ENGINE),
    ];
    for (model, golden) in expected {
        let hash = fnv1a(&trajectory_bytes(model));
        assert_eq!(
            hash, golden,
            "{model}: trajectory hash {hash:#018x} ≠ golden {golden:#018x}"
        );
    }
}

const GOLDEN_REDUCED: u64 = 0xf980_3c22_8133_282e;
const GOLDEN_ENGINE: u64 = 0x17f1_0e1c_bbf3_ad0e;
