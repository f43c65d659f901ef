//! Helpers shared by the test modules: scene paths, loading, editing a validated scene, and
//! the CLI as a process.

use hopsim::scene::{Override, Scene, SceneFile};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The CLI built from this checkout, run with `args` from the crate's root.
pub fn hopsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args(args)
        .output()
        .expect("hopsim runs")
}

/// The shipped scenes' folder.
pub fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// A shipped scene (path relative to the crate) with `--set`-style overrides.
pub fn load(path: &str, sets: &[&str]) -> Scene {
    let overrides: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s).expect("override"))
        .collect();
    Scene::load(Path::new(path), &overrides).expect("scene")
}

/// A validated scene edited through its file and validated again.
pub trait Edit {
    /// This scene with `f` applied to a copy of its file; panics if the result is invalid.
    fn edit(&self, f: impl FnOnce(&mut SceneFile)) -> Scene;
}

impl Edit for Scene {
    fn edit(&self, f: impl FnOnce(&mut SceneFile)) -> Scene {
        let mut file = self.file().clone();
        f(&mut file);
        self.revise(file, "test")
            .expect("the edited scene is valid")
    }
}

/// J, the most the dampers give back in one step (the largest fall of the ledger's damping
/// loss) from `engine`'s state until it rests: a passive damper only takes energy.
pub fn largest_damping_giveback(engine: &mut hopsim::engine::Engine) -> f64 {
    let (mut worst, mut before) = (0.0f64, engine.ledger().damping_loss);
    while engine.summary().rest_time_s.is_none() {
        engine.step().unwrap();
        let now = engine.ledger().damping_loss;
        worst = worst.max(before - now);
        before = now;
    }
    worst
}
