//! Helpers shared by the test modules: scene paths, loading, and editing a validated scene.

use hopsim::scene::{Override, Scene, SceneFile};
use std::path::{Path, PathBuf};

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
