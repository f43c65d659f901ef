//! Sweep files: a base scene, the paths to vary and their values, the models, the plots.

use super::{Override, Scene, SceneError};
use crate::common::Model;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A parameter study over one base scene (the book's *Sweeps*): what serde reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Sweep")]
pub struct SweepFile {
    /// A label for outputs.
    #[serde(default)]
    pub name: String,
    /// The base scene file, relative to the sweep file.
    pub base: String,
    /// Fixed overrides applied to the base first: `[("simulation.formulation", "Paper")]`,
    /// values in RON.
    #[serde(default)]
    pub set: Vec<(String, String)>,
    /// The varied paths; the cases are every combination of their values.
    pub vary: Vec<Vary>,
    /// The models run on every case.
    #[serde(default = "default_models")]
    pub models: Vec<Model>,
    /// What each case computes.
    #[serde(default)]
    pub task: SweepTask,
    /// SVG plots drawn from the results.
    #[serde(default)]
    pub plots: Vec<PlotSpec>,
}

/// A sweep file and the folder its `base` path resolves against. Reads like the file
/// (`sweep.vary`, through `Deref`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    file: SweepFile,
    source_dir: PathBuf,
    /// The file's path and text when it was read from one, to locate errors in it.
    source: Option<(String, String)>,
}

impl std::ops::Deref for Sweep {
    type Target = SweepFile;
    fn deref(&self) -> &SweepFile {
        &self.file
    }
}

fn default_models() -> Vec<Model> {
    vec![Model::Analytic, Model::Reduced]
}

/// One varied path and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Dotted scene path, as for `--set`.
    pub path: String,
    /// Its values.
    pub values: Range,
}

/// Values of a varied path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Range {
    /// These numbers.
    List(Vec<f64>),
    /// `n` values evenly spaced from `from` to `to`, both included.
    Linear {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// How many, ≥ 2.
        n: usize,
    },
    /// `n` values evenly spaced in log from `from` to `to` (both > 0), both included.
    Log {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// How many, ≥ 2.
        n: usize,
    },
    /// RON values, e.g. `["Impulsive", "Constant(torque: 6.0)"]`.
    Ron(Vec<String>),
}

/// What a sweep computes for each case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum SweepTask {
    /// Run the scene: one summary per model.
    #[default]
    Run,
    /// The flywheel speed for a hop of `distance` m (Eq 30; numerically for the reduced model).
    Plan {
        /// m, the hop distance back to launch height.
        distance: f64,
    },
}

/// One SVG plot of a summary key against a varied path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// Output file name, in the sweep's output folder.
    pub file: String,
    /// Title above the plot.
    #[serde(default)]
    pub title: String,
    /// Varied path on the x axis.
    pub x: String,
    /// Summary key on the y axis (`flywheel_rpm` for a plan).
    pub y: String,
    /// A varied path: one series per value (and per model).
    #[serde(default)]
    pub group: Option<String>,
    /// Log x axis.
    #[serde(default)]
    pub log_x: bool,
    /// Log y axis.
    #[serde(default)]
    pub log_y: bool,
    /// Only these models (default: all of the sweep's).
    #[serde(default)]
    pub models: Option<Vec<Model>>,
}

impl Range {
    /// The values as override values for `path`.
    pub fn overrides(&self, path: &str) -> Result<Vec<Override>, SceneError> {
        let err = |message: String| SceneError::Override {
            path: path.to_string(),
            message,
        };
        let numbers = |xs: Vec<f64>| xs.into_iter().map(|x| Override::number(path, x)).collect();
        Ok(match self {
            Range::List(xs) => numbers(xs.clone()),
            Range::Linear { from, to, n } => {
                if *n < 2 {
                    return Err(err(format!("Linear needs n ≥ 2, not {n}")));
                }
                numbers(
                    (0..*n)
                        .map(|i| from + (to - from) * i as f64 / (*n - 1) as f64)
                        .collect(),
                )
            }
            Range::Log { from, to, n } => {
                if *n < 2 || *from <= 0.0 || *to <= 0.0 {
                    return Err(err(format!(
                        "Log needs n ≥ 2 and from, to > 0, not n = {n}, from = {from}, to = {to}"
                    )));
                }
                let (a, b) = (from.ln(), to.ln());
                // The ends exactly as written; exp(ln x) may miss x by an ulp.
                numbers(
                    (0..*n)
                        .map(|i| match i {
                            0 => *from,
                            i if i == *n - 1 => *to,
                            i => (a + (b - a) * i as f64 / (*n - 1) as f64).exp(),
                        })
                        .collect(),
                )
            }
            Range::Ron(texts) => texts
                .iter()
                .map(|t| Override::new(path, t))
                .collect::<Result<_, _>>()?,
        })
    }

    /// How many values, counted without building them.
    pub fn len(&self) -> usize {
        match self {
            Range::List(xs) => xs.len(),
            Range::Linear { n, .. } | Range::Log { n, .. } => *n,
            Range::Ron(texts) => texts.len(),
        }
    }

    /// Whether the range has no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values as labels for outputs (numbers as written, RON text as given).
    pub fn labels(&self) -> Result<Vec<String>, SceneError> {
        Ok(match self {
            Range::Ron(texts) => texts.clone(),
            _ => self
                .overrides("")?
                .iter()
                .map(|o| {
                    o.number_value()
                        .map(crate::common::short)
                        .unwrap_or_default()
                })
                .collect(),
        })
    }
}

impl Sweep {
    /// `file`, its `base` relative to `source_dir`.
    pub fn new(file: SweepFile, source_dir: impl Into<PathBuf>) -> Sweep {
        Sweep {
            file,
            source_dir: source_dir.into(),
            source: None,
        }
    }

    /// Reads a sweep file.
    pub fn load(path: &Path) -> Result<Sweep, SceneError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: origin.clone(),
            source,
        })?;
        let file: SweepFile = super::from_ron(&text, &origin, &ron::Options::default())?;
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| ".".into());
        Ok(Sweep {
            source: Some((origin, text)),
            ..Sweep::new(file, dir)
        })
    }

    /// The sweep file as read.
    pub fn file(&self) -> &SweepFile {
        &self.file
    }

    /// The folder the `base` path resolves against.
    pub fn source_dir(&self) -> &Path {
        &self.source_dir
    }

    /// The base scene with the sweep's fixed `set` overrides (and `extra`) applied.
    pub fn base_scene(&self, extra: &[Override]) -> Result<Scene, SceneError> {
        let mut overrides = self
            .set
            .iter()
            .map(|(p, v)| Override::new(p, v))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| self.locate(e))?;
        let own = overrides.len();
        overrides.extend_from_slice(extra);
        Scene::load(&self.source_dir.join(&self.base), &overrides).map_err(|e| match &e {
            SceneError::Override { path, .. }
                if !overrides[own..].iter().any(|o| &o.path == path) =>
            {
                self.locate(e)
            }
            _ => e,
        })
    }

    /// An override error of a path this file names itself (in `set` or `vary`), located at
    /// that path in the file; any other error as it is. The file's own paths are not `--set`s.
    pub fn locate(&self, e: SceneError) -> SceneError {
        match (&self.source, e) {
            (Some((origin, text)), SceneError::Override { path, message })
                if self.set.iter().any(|(p, _)| *p == path)
                    || self.vary.iter().any(|v| v.path == path) =>
            {
                locate_path(origin, text, path, message)
            }
            (_, e) => e,
        }
    }
}

/// `file:line:col: `path`: message`, at the first string literal `"path"` in `text` (line 1
/// when the path is not written as one).
pub(crate) fn locate_path(origin: &str, text: &str, path: String, message: String) -> SceneError {
    let at = text.find(&format!("\"{path}\"")).unwrap_or(0);
    let before = &text[..at];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    SceneError::Parse {
        file: origin.to_string(),
        line: before.matches('\n').count() + 1,
        col: before[line_start..].chars().count() + 1,
        message: format!("`{path}`: {message}"),
    }
}
