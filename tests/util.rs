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

/// The headless browser the page tests use: Chromium on `PATH`. Without it the calling test
/// fails under CI (`CI=true`: `.ci/run` installs it) and elsewhere is skipped, saying so on
/// stderr.
pub fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser"].iter().find_map(|name| {
        std::env::var_os("PATH").and_then(|paths| {
            std::env::split_paths(&paths)
                .map(|dir| dir.join(name))
                .find(|p| p.is_file())
        })
    });
    if found.is_none() {
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "chromium is not on PATH: the browser tests must run in CI (.ci/run installs it)"
        );
        eprintln!(
            "SKIPPED: chromium is not on PATH, so this browser test did not run \
             (apt-get install chromium)"
        );
    }
    found
}

/// Chromium, headless, on `page` with the URL fragment `fragment` and the extra flags
/// `args` (`--dump-dom`, `--screenshot=…`), in a profile of its own; panics on failure.
pub fn browse(chromium: &Path, page: &Path, fragment: &str, args: &[&str]) -> Output {
    let profile = tempfile::tempdir().expect("profile");
    let page = page.canonicalize().expect("page path");
    let url = format!("file://{}#{fragment}", page.display());
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-extensions",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(args)
        .arg(&url)
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "chromium failed on {url}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The text of the first element `<TAG id="ID">` in serialized HTML, its entities decoded.
pub fn element_text(html: &str, tag: &str, id: &str) -> Option<String> {
    let open = html.find(&format!("<{tag} id=\"{id}\""))?;
    let start = open + html[open..].find('>')? + 1;
    let end = start + html[start..].find(&format!("</{tag}>"))?;
    Some(
        html[start..end]
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&nbsp;", "\u{a0}")
            .replace("&amp;", "&"),
    )
}

/// The sorted names of `dir`'s entries.
pub fn folder_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("lists")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A CSV file's header and rows of cells.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader =
        csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = reader
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.expect("row").iter().map(String::from).collect())
        .collect();
    (header, rows)
}
