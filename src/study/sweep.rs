//! Sweeps: a [`Sweep`] file expanded into cases (the cartesian product of its varied paths),
//! every case validated before any runs, then run in parallel with results in case order.

use super::plan::{Plan, check_distance, plan};
use crate::scene::{Override, Scene, SceneError, Sweep, SweepTask};
use crate::{Error, Model, Summary};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How a sweep runs (not what it computes: results do not depend on these).
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// Worker threads; None: one per core.
    pub jobs: Option<usize>,
    /// Draw a progress bar on stderr (hidden anyway when stderr is not a terminal).
    pub progress: bool,
    /// When set (by another thread: a signal handler, Python's Ctrl-C), no new case starts
    /// and the sweep returns [`Error::Interrupted`].
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// What one model gave for one case.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseOutput {
    /// `task: Run`: the hop.
    Run(Summary),
    /// `task: Plan`: the flywheel speed and the hop at that speed.
    Plan(Plan),
}

impl CaseOutput {
    /// The summary of the hop (for a plan: at the planned speed).
    pub fn summary(&self) -> &Summary {
        match self {
            CaseOutput::Run(s) => s,
            CaseOutput::Plan(p) => &p.summary,
        }
    }

    /// A key as a number: `flywheel_rpm` of a plan, or any [`Summary::value`] key.
    pub fn value(&self, key: &str) -> Option<f64> {
        match (self, key) {
            (CaseOutput::Plan(p), "flywheel_rpm") => Some(p.flywheel_rpm),
            _ => self.summary().value(key),
        }
    }
}

/// One case of a sweep: its varied values and each model's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// The varied values as written in outputs, one per varied path.
    pub labels: Vec<String>,
    /// The varied values as numbers (None for a RON value that is not a number).
    pub values: Vec<Option<f64>>,
    /// Per model of [`SweepResults::models`], in order: the output, or the simulation's error
    /// message (a failed case does not stop the sweep).
    pub outputs: Vec<Result<CaseOutput, String>>,
}

/// Every case of a sweep, in case order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResults {
    /// The varied paths, in the sweep file's order.
    pub paths: Vec<String>,
    /// The models run on each case.
    pub models: Vec<Model>,
    /// What each case computed.
    pub task: SweepTask,
    /// The cases: the first varied path changes slowest.
    pub cases: Vec<CaseResult>,
}

impl SweepResults {
    /// How many (case, model) runs failed.
    pub fn failures(&self) -> usize {
        self.cases
            .iter()
            .flat_map(|c| &c.outputs)
            .filter(|o| o.is_err())
            .count()
    }
}

/// The cases of a sweep, validated, in order (the first varied path changes slowest).
///
/// A value that makes a case invalid fails the whole sweep with the scene error, its origin
/// naming the case.
pub fn expand(sweep: &Sweep) -> Result<Vec<Scene>, Error> {
    let cases = Cases::new(sweep)?;
    (0..cases.total).map(|i| cases.scene(i)).collect()
}

/// The most cases a sweep may have (README, Limits).
pub const MAX_CASES: usize = 1_000_000;

/// The number of cases of a sweep: the product of the lengths of its varied ranges, counted
/// in checked arithmetic before any value is built. An error past [`MAX_CASES`], naming the
/// varied paths and the figure, or when one path is varied twice.
pub fn case_count(sweep: &Sweep) -> Result<usize, Error> {
    let mut n = 1usize;
    for (i, v) in sweep.vary.iter().enumerate() {
        if sweep.vary[..i].iter().any(|w| w.path == v.path) {
            return Err(SceneError::Invalid {
                origin: sweep_origin(sweep),
                fields: vec![format!("vary.{}", v.path)],
                value: "varied twice".into(),
                allowed: "each path varied once: put all its values in one range".into(),
            }
            .into());
        }
        n = n
            .checked_mul(v.values.len())
            .filter(|&n| n <= MAX_CASES)
            .ok_or_else(|| SceneError::Invalid {
                origin: sweep_origin(sweep),
                fields: sweep
                    .vary
                    .iter()
                    .map(|v| format!("vary.{}", v.path))
                    .collect(),
                value: format!(
                    "{} cases",
                    sweep
                        .vary
                        .iter()
                        .map(|v| v.values.len().to_string())
                        .collect::<Vec<_>>()
                        .join(" × ")
                ),
                allowed: format!("≤ {MAX_CASES} cases"),
            })?;
    }
    Ok(n)
}

/// A sweep's cases, made one at a time from the base scene and the varied values (never
/// all in memory: a million cases of an engine sweep would not fit).
struct Cases<'a> {
    sweep: &'a Sweep,
    base: Scene,
    /// Per varied path: its values as overrides and as labels.
    axes: Vec<(Vec<Override>, Vec<String>)>,
    origin: String,
    total: usize,
}

impl Cases<'_> {
    /// The base scene and the varied values, checked; no case is built yet.
    fn new(sweep: &Sweep) -> Result<Cases<'_>, Error> {
        if let SweepTask::Plan { distance } = sweep.task {
            check_distance(distance, "task.Plan.distance")?;
        }
        if sweep.models.is_empty() {
            return Err(SceneError::Invalid {
                origin: sweep_origin(sweep),
                fields: vec!["models".into()],
                value: "[]".into(),
                allowed: "at least one of Analytic, Reduced, Engine".into(),
            }
            .into());
        }
        let total = case_count(sweep)?;
        let base = sweep.base_scene(&[])?;
        let mut axes = Vec::with_capacity(sweep.vary.len());
        for v in &sweep.vary {
            let overrides = v.values.overrides(&v.path).map_err(|e| sweep.locate(e))?;
            let labels = v.values.labels().map_err(|e| sweep.locate(e))?;
            if overrides.is_empty() {
                return Err(sweep
                    .locate(SceneError::Override {
                        path: v.path.clone(),
                        message: "a varied path needs at least one value".into(),
                    })
                    .into());
            }
            axes.push((overrides, labels));
        }
        Ok(Cases {
            sweep,
            base,
            axes,
            origin: sweep_origin(sweep),
            total,
        })
    }

    /// Which value of each varied path case `index` takes: the mixed-radix digits of the
    /// index, the last varied path fastest.
    fn picks(&self, index: usize) -> Vec<usize> {
        let mut rest = index;
        let mut picks = vec![0; self.axes.len()];
        for (k, (o, _)) in self.axes.iter().enumerate().rev() {
            picks[k] = rest % o.len();
            rest /= o.len();
        }
        picks
    }

    /// Case `index`'s varied values as labels and as numbers.
    fn labels_values(&self, index: usize) -> (Vec<String>, Vec<Option<f64>>) {
        self.picks(index)
            .iter()
            .zip(&self.axes)
            .map(|(&i, (o, l))| (l[i].clone(), o[i].number_value()))
            .unzip()
    }

    /// Case `index`'s scene (0-based), validated.
    fn scene(&self, index: usize) -> Result<Scene, Error> {
        let picks = self.picks(index);
        let overrides: Vec<Override> = picks
            .iter()
            .zip(&self.axes)
            .map(|(&i, (o, _))| o[i].clone())
            .collect();
        let origin = self.origin_of(index, &picks);
        self.base.with_overrides(&overrides, &origin).map_err(|e| {
            match e {
                SceneError::Override { path, message } => self.sweep.locate(SceneError::Override {
                    path,
                    message: format!("{message} (in {origin})"),
                }),
                other => other,
            }
            .into()
        })
    }

    /// `sweep `name` case i of n (path = value, ...)`: where a case's error comes from.
    fn origin_of(&self, index: usize, picks: &[usize]) -> String {
        let description = self
            .sweep
            .vary
            .iter()
            .zip(picks.iter().zip(&self.axes))
            .map(|(v, (&i, (_, labels)))| format!("{} = {}", v.path, labels[i]))
            .collect::<Vec<_>>()
            .join(", ");
        format!(
            "{} case {} of {} ({description})",
            self.origin,
            index + 1,
            self.total
        )
    }
}

fn sweep_origin(sweep: &Sweep) -> String {
    if sweep.name.is_empty() {
        "sweep".to_string()
    } else {
        format!("sweep `{}`", sweep.name)
    }
}

/// `--jobs N` clamped to min(N, cases, cores), at least 1: more threads than cases or cores
/// only cost their start-up (10,000 threads for 4 cases took 78 s).
pub fn worker_threads(jobs: usize, cases: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    jobs.min(cases).min(cores).max(1)
}

/// Runs every case of `sweep` with every model of the sweep.
///
/// All cases are expanded and validated first; then they run on `opts.jobs` threads. The
/// results are in case order whatever the number of threads. A simulation error of one case
/// and model is kept in its result ([`SweepResults::failures`] counts them); any other error
/// stops the sweep.
///
/// ```
/// use hopsim::scene::Sweep;
/// use hopsim::study::{SweepOptions, run_sweep};
/// use std::path::Path;
///
/// # fn main() -> Result<(), hopsim::Error> {
/// // Fig 4 of the paper: the flywheel speed for a 50 m hop at 41 gravities, two models.
/// let sweep = Sweep::load(Path::new("scenes/paper/fig4.ron"))?;
/// let results = run_sweep(&sweep, &SweepOptions { jobs: Some(2), ..Default::default() })?;
/// assert_eq!(results.cases.len(), 41);
/// assert_eq!(results.failures(), 0);
/// # Ok(())
/// # }
/// ```
pub fn run_sweep(sweep: &Sweep, opts: &SweepOptions) -> Result<SweepResults, Error> {
    let cases = Cases::new(sweep)?;
    let models = sweep.models.clone();
    let task = sweep.task;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = opts.jobs {
        builder = builder.num_threads(worker_threads(jobs, cases.total));
    }
    let pool = builder.build().map_err(|e| Error::Output {
        path: "--jobs".into(),
        message: format!("cannot start the worker threads: {e}"),
    })?;
    let bar = progress_bar((cases.total * models.len()) as u64, opts.progress);
    let done = AtomicUsize::new(0);
    let outcomes: Result<Vec<CaseResult>, Error> = pool.install(|| {
        // Every case is validated before any runs, in parallel; the first invalid one in case
        // order is the error, whatever the threads. Small sweeps keep their scenes for the run.
        let kept = validate_all(&cases)?;
        (0..cases.total)
            .into_par_iter()
            .map(|index| {
                if opts
                    .cancel
                    .as_ref()
                    .is_some_and(|c| c.load(Ordering::Relaxed))
                {
                    return Err(Error::Interrupted {
                        done: done.load(Ordering::Relaxed),
                        total: cases.total * models.len(),
                    });
                }
                let built;
                let scene = match &kept {
                    Some(scenes) => &scenes[index],
                    None => {
                        built = cases.scene(index)?;
                        &built
                    }
                };
                let outputs = models
                    .iter()
                    .map(|&model| {
                        let out = run_case(scene, model, task);
                        bar.inc(1);
                        done.fetch_add(1, Ordering::Relaxed);
                        match out {
                            Ok(o) => Ok(Ok(o)),
                            Err(Error::Sim(e)) => Ok(Err(e.to_string())),
                            Err(e) => Err(e),
                        }
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                let (labels, values) = cases.labels_values(index);
                Ok(CaseResult {
                    labels,
                    values,
                    outputs,
                })
            })
            .collect()
    });
    bar.finish_and_clear();
    let results = SweepResults {
        paths: sweep.vary.iter().map(|v| v.path.clone()).collect(),
        models,
        task,
        cases: outcomes?,
    };
    Ok(results)
}

/// Sweeps up to this many cases keep their validated scenes from the check to the run
/// instead of building each twice (a scene is about a kilobyte; the terrain is shared).
const KEEP_SCENES: usize = 10_000;

/// Builds and checks every case in parallel; the first error in case order. The scenes when
/// there are at most [`KEEP_SCENES`].
fn validate_all(cases: &Cases) -> Result<Option<Vec<Scene>>, Error> {
    if cases.total <= KEEP_SCENES {
        let built: Vec<Result<Scene, Error>> = (0..cases.total)
            .into_par_iter()
            .map(|i| cases.scene(i))
            .collect();
        return built.into_iter().collect::<Result<_, _>>().map(Some);
    }
    match (0..cases.total)
        .into_par_iter()
        .map(|i| cases.scene(i).err())
        .find_first(Option::is_some)
    {
        Some(Some(e)) => Err(e),
        _ => Ok(None),
    }
}

fn run_case(scene: &Scene, model: Model, task: SweepTask) -> Result<CaseOutput, Error> {
    Ok(match task {
        SweepTask::Run => CaseOutput::Run(super::summary(scene, model)?),
        SweepTask::Plan { distance } => CaseOutput::Plan(plan(scene, distance, model)?),
    })
}

fn progress_bar(len: u64, visible: bool) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    // A stderr target draws nothing when stderr is not a terminal.
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {elapsed_precise} (eta {eta})")
    {
        bar.set_style(style);
    }
    bar
}
