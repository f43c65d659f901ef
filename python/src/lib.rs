//! `hopsim._hopsim`: the hopsim library for Python (PyO3). The calls return the library's own
//! outputs (the summary JSON, the CSV tables, trajectories as raw f64) and `hopsim/__init__.py`
//! turns them into dicts, numpy arrays and DataFrames, so every key and column is the CLI's.
//!
//! Long calls run on a worker thread with the GIL released; the calling thread polls Python's
//! signal handlers, so Ctrl-C stops a Monte Carlo study or a sweep (both take a cancel flag)
//! and, for the other calls, raises `KeyboardInterrupt` as soon as the call returns.

use hopsim::output;
use hopsim::scene::{Override, Scene, Sweep};
use hopsim::study;
use hopsim::{Error, Model};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::panic::PanicException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

create_exception!(
    hopsim,
    SceneError,
    PyValueError,
    "An invalid scene, sweep or study: the message names the file (with line and column for a \
     parse error) or the field, its value and the allowed range, as the CLI does."
);
create_exception!(
    hopsim,
    SimulationError,
    PyRuntimeError,
    "A simulation that could not go on (unstable, step size, timeout) or a model that does not \
     apply to the scene."
);

/// What a notebook may act on, beside the message of a `SceneError`.
#[derive(Default)]
struct Located {
    fields: Option<Vec<String>>,
    value: Option<String>,
    allowed: Option<String>,
    file: Option<String>,
    line: Option<usize>,
    col: Option<usize>,
}

/// A `SceneError` with `message` and the attributes `fields`, `value`, `allowed` (a value out of
/// range), `file`, `line`, `col` (a parse error), None where they do not apply.
fn scene_exception(message: String, at: Located) -> PyErr {
    let err = SceneError::new_err(message);
    Python::attach(|py| {
        let exc = err.value(py);
        // Setting attributes on a fresh exception object cannot fail short of memory.
        let _ = exc.setattr("fields", at.fields);
        let _ = exc.setattr("value", at.value);
        let _ = exc.setattr("allowed", at.allowed);
        let _ = exc.setattr("file", at.file);
        let _ = exc.setattr("line", at.line);
        let _ = exc.setattr("col", at.col);
    });
    err
}

fn scene_err(e: hopsim::scene::SceneError) -> PyErr {
    use hopsim::scene::SceneError as E;
    let at = match &e {
        E::Invalid {
            fields,
            value,
            allowed,
            ..
        } => Located {
            fields: Some(fields.clone()),
            value: Some(value.clone()),
            allowed: Some(allowed.clone()),
            ..Located::default()
        },
        E::Parse {
            file, line, col, ..
        } => Located {
            file: Some(file.clone()),
            line: Some(*line),
            col: Some(*col),
            ..Located::default()
        },
        E::Override { path, .. } => Located {
            fields: Some(vec![path.clone()]),
            ..Located::default()
        },
        _ => Located::default(),
    };
    scene_exception(e.to_string(), at)
}

fn to_py(e: Error) -> PyErr {
    match e {
        Error::Scene(e) => scene_err(e),
        Error::Sim(e) => SimulationError::new_err(e.to_string()),
        // Output files (and any variant the library adds later).
        other => PyOSError::new_err(other.to_string()),
    }
}

/// How often the calling thread looks at Python's signals while a call runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a worker thread with the GIL released and polls Python's signal handlers
/// meanwhile. On an exception from a handler (Ctrl-C: `KeyboardInterrupt`) `cancel` is raised,
/// the worker is joined and the exception returned, so no thread outlives the call.
fn interruptible<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let (done, mut result) = mpsc::channel();
        let worker = s.spawn(move || {
            // The receiver is gone only once the call has returned: nothing left to tell.
            let _ = done.send(work());
        });
        loop {
            // The receiver is not Sync: it goes into the GIL-free closure and comes back.
            let (back, received) = py.detach(move || {
                let r = result.recv_timeout(SIGNAL_POLL);
                (result, r)
            });
            result = back;
            match received {
                Ok(out) => return Ok(out),
                Err(RecvTimeoutError::Disconnected) => {
                    let _ = py.detach(|| worker.join());
                    return Err(PanicException::new_err("the hopsim worker thread panicked"));
                }
                Err(RecvTimeoutError::Timeout) => {}
            }
            if let Err(interrupt) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                // The result of a cancelled call is dropped: the exception is the answer.
                let _ = py.detach(|| worker.join());
                return Err(interrupt);
            }
        }
    })
}

fn parse_model(model: &str) -> PyResult<Model> {
    model.parse().map_err(PyValueError::new_err)
}

fn overrides(pairs: Vec<(String, String)>) -> PyResult<Vec<Override>> {
    pairs
        .iter()
        .map(|(path, value)| Override::new(path, value).map_err(scene_err))
        .collect()
}

/// A validated scene (the book's *Scene files*): what `hopsim.load_scene` returns and the models take.
#[pyclass(name = "Scene", module = "hopsim", frozen)]
struct PyScene {
    scene: Scene,
    origin: String,
}

#[pymethods]
impl PyScene {
    /// The scene's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.scene.name
    }

    /// Where the scene came from (its file, or the origin given for RON text).
    #[getter]
    fn origin(&self) -> &str {
        &self.origin
    }

    /// The scene as RON text (after overrides), readable by `load_scene`.
    fn to_ron(&self) -> PyResult<String> {
        let config = ron::ser::PrettyConfig::default();
        ron::ser::to_string_pretty(self.scene.file(), config)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The scene's fields as JSON text (enums externally tagged, as `--set` paths see them).
    fn _to_json(&self) -> PyResult<String> {
        serde_json::to_string(self.scene.file()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// A copy with `PATH=RON` overrides applied and validated again.
    fn _with_overrides(&self, overrides_: Vec<(String, String)>) -> PyResult<PyScene> {
        let list = overrides(overrides_)?;
        let scene = self
            .scene
            .with_overrides(&list, &self.origin)
            .map_err(scene_err)?;
        Ok(PyScene {
            scene,
            origin: self.origin.clone(),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(name={:?}, origin={:?})",
            self.scene.name, self.origin
        )
    }
}

/// Reads, overrides and validates a scene file (`Scene::load`).
#[pyfunction]
fn load_scene_file(path: PathBuf, overrides_: Vec<(String, String)>) -> PyResult<PyScene> {
    let list = overrides(overrides_)?;
    let scene = Scene::load(&path, &list).map_err(scene_err)?;
    Ok(PyScene {
        scene,
        origin: path.display().to_string(),
    })
}

/// Parses RON text, overrides and validates it (`Scene::from_ron` + `SceneFile::prepare_in`); terrain
/// files are read relative to `base_dir` (None: the working directory).
#[pyfunction]
#[pyo3(signature = (text, origin, overrides_, base_dir=None))]
fn scene_from_ron(
    text: &str,
    origin: &str,
    overrides_: Vec<(String, String)>,
    base_dir: Option<PathBuf>,
) -> PyResult<PyScene> {
    let list = overrides(overrides_)?;
    let dir = base_dir.unwrap_or_else(|| PathBuf::from("."));
    let scene = Scene::from_ron(text, origin)
        .and_then(|file| file.prepare_in(&dir, &list, origin))
        .map_err(scene_err)?;
    Ok(PyScene {
        scene,
        origin: origin.to_string(),
    })
}

/// One run: (summary JSON, trajectory columns, trajectory rows as little-endian f64 bytes,
/// events as (time_s, kind, detail)).
type RawRun = (String, Vec<String>, Py<PyBytes>, Vec<(f64, String, String)>);

/// Runs one model on a scene (`study::run`); the summary JSON is the CLI's `run --json`.
#[pyfunction]
fn run(py: Python<'_>, scene: &PyScene, model: &str) -> PyResult<RawRun> {
    let model = parse_model(model)?;
    let never = AtomicBool::new(false);
    let out = interruptible(py, &never, || study::run(&scene.scene, model))?.map_err(to_py)?;
    let json = output::json::summary_json(&out.summary).map_err(to_py)?;
    let data: Vec<u8> = out
        .trajectory
        .rows
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let events = out
        .events
        .into_iter()
        .map(|e| (e.time_s, e.kind.name().to_string(), e.kind.detail()))
        .collect();
    Ok((
        json,
        out.trajectory.columns,
        PyBytes::new(py, &data).unbind(),
        events,
    ))
}

/// The flywheel speed for a hop of `distance` m (`study::plan`), as the CLI's `plan --json`.
#[pyfunction]
fn plan(py: Python<'_>, scene: &PyScene, distance: f64, model: &str) -> PyResult<String> {
    let model = parse_model(model)?;
    let never = AtomicBool::new(false);
    let plan =
        interruptible(py, &never, || study::plan(&scene.scene, distance, model))?.map_err(to_py)?;
    output::json::plan_json(&plan).map_err(to_py)
}

/// A traverse to `goal` (`study::traverse`), as the CLI's `traverse --json`; with `out`, also
/// its files (`summary.json`, `trajectory.csv`, `trajectory.svg`), as `traverse --out`.
#[pyfunction]
#[pyo3(signature = (scene, goal, tolerance=None, max_hops=10, aim="predicted", travel_ratio=None, out=None))]
#[allow(clippy::too_many_arguments)]
fn traverse(
    py: Python<'_>,
    scene: &PyScene,
    goal: f64,
    tolerance: Option<f64>,
    max_hops: usize,
    aim: &str,
    travel_ratio: Option<f64>,
    out: Option<PathBuf>,
) -> PyResult<String> {
    let options = study::TraverseOptions {
        goal,
        tolerance,
        max_hops,
        aim: study::Aim::from_name(aim, travel_ratio).map_err(to_py)?,
    };
    let never = AtomicBool::new(false);
    let t =
        interruptible(py, &never, || study::traverse(&scene.scene, &options))?.map_err(to_py)?;
    if let Some(dir) = &out {
        let files = output::traverse_files(&scene.scene, &t).map_err(to_py)?;
        output::write_folder(dir, &files).map_err(to_py)?;
    }
    output::json::traverse_json(&t).map_err(to_py)
}

/// Runs a sweep file (`study::run_sweep`) and returns its `results.csv`; with `out`, also
/// writes `results.csv` and the sweep's plots there, as `hopsim sweep --out`.
#[pyfunction]
#[pyo3(signature = (path, jobs=None, out=None))]
fn sweep(
    py: Python<'_>,
    path: PathBuf,
    jobs: Option<usize>,
    out: Option<PathBuf>,
) -> PyResult<Py<PyBytes>> {
    let file = Sweep::load(&path).map_err(scene_err)?;
    let cancel = std::sync::Arc::new(AtomicBool::new(false));
    let options = study::SweepOptions {
        jobs,
        progress: false,
        cancel: Some(cancel.clone()),
    };
    let results =
        interruptible(py, &cancel, || study::run_sweep(&file, &options))?.map_err(to_py)?;
    if let Some(dir) = &out {
        output::write_sweep(dir, &file, &results).map_err(to_py)?;
    }
    let csv = output::csv::results_csv(&results).map_err(to_py)?;
    Ok(PyBytes::new(py, &csv).unbind())
}

mod montecarlo {
    use super::*;
    use hopsim::montecarlo::{self as mc, McOptions, McOutput, Study};
    use pyo3::exceptions::PyKeyboardInterrupt;

    fn raw(out: McOutput) -> (String, String, String) {
        (out.samples_csv, out.statistics_json, out.convergence_csv)
    }

    /// The study's errors: its file and options are input (`SceneError`), the journal and the
    /// outputs are files (`OSError`).
    fn mc_err(e: mc::Error) -> PyErr {
        match e {
            mc::Error::Scene(e) => scene_err(e),
            mc::Error::Output(e) => to_py(e),
            e @ mc::Error::FailFast { .. } => SimulationError::new_err(e.to_string()),
            e @ (mc::Error::Study { .. } | mc::Error::Options(_) | mc::Error::Merge(_)) => {
                scene_exception(e.to_string(), Located::default())
            }
            e @ mc::Error::Journal { .. } => PyOSError::new_err(e.to_string()),
            e @ mc::Error::Interrupted { .. } => PyKeyboardInterrupt::new_err(e.to_string()),
        }
    }

    /// Runs a Monte Carlo study file (`run_montecarlo`): (samples.csv, statistics.json,
    /// convergence.csv).
    /// Ctrl-C raises the library's cancel flag.
    #[pyfunction]
    #[pyo3(signature = (path, overrides_, samples=None, seed=None, jobs=None, shard=None, out=None, resume=false, fail_fast=false))]
    #[allow(clippy::too_many_arguments)]
    pub fn montecarlo(
        py: Python<'_>,
        path: PathBuf,
        overrides_: Vec<(String, String)>,
        samples: Option<usize>,
        seed: Option<u64>,
        jobs: Option<usize>,
        shard: Option<(usize, usize)>,
        out: Option<PathBuf>,
        resume: bool,
        fail_fast: bool,
    ) -> PyResult<(String, String, String)> {
        let list = overrides(overrides_)?;
        let study = Study::load(&path, &list).map_err(mc_err)?;
        let opts = McOptions {
            samples,
            seed,
            jobs,
            shard,
            resume,
            fail_fast,
        };
        let cancel = AtomicBool::new(false);
        let result = interruptible(py, &cancel, || {
            mc::run_montecarlo(&study, &opts, out.as_deref(), &|_, _| {}, &cancel)
        })?;
        result.map(raw).map_err(mc_err)
    }

    /// Merges shard folders into `out` (`merge`): (samples.csv, statistics.json,
    /// convergence.csv).
    #[pyfunction]
    pub fn merge(
        py: Python<'_>,
        out: PathBuf,
        shard_dirs: Vec<PathBuf>,
    ) -> PyResult<(String, String, String)> {
        let never = AtomicBool::new(false);
        interruptible(py, &never, || mc::merge(&out, &shard_dirs))?
            .map(raw)
            .map_err(mc_err)
    }
}

#[pymodule]
fn _hopsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add_class::<PyScene>()?;
    m.add_function(wrap_pyfunction!(load_scene_file, m)?)?;
    m.add_function(wrap_pyfunction!(scene_from_ron, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(traverse, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo::montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo::merge, m)?)?;
    Ok(())
}
