//! Sweeps: a [`Sweep`] file expanded into cases (the cartesian product of its varied paths),
//! every case validated before any runs, then run in parallel with results in case order.

use super::plan::{Plan, check_distance, plan};
use crate::scene::{Override, Scene, SceneError, Sweep, SweepTask};
use crate::{Error, Model, Summary};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

/// How a sweep runs (not what it computes: results do not depend on these).
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// Worker threads; None: one per core.
    pub jobs: Option<usize>,
    /// Draw a progress bar on stderr (hidden anyway when stderr is not a terminal).
    pub progress: bool,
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

/// One expanded case: its labels, numbers and the validated scene.
struct Case {
    labels: Vec<String>,
    values: Vec<Option<f64>>,
    scene: Scene,
}

/// The cases of a sweep, validated, in order (the first varied path changes slowest).
///
/// A value that makes a case invalid fails the whole sweep with the scene error, its origin
/// naming the case.
pub fn expand(sweep: &Sweep) -> Result<Vec<Scene>, Error> {
    Ok(cases(sweep)?.into_iter().map(|c| c.scene).collect())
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

fn cases(sweep: &Sweep) -> Result<Vec<Case>, Error> {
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
        let overrides = v.values.overrides(&v.path)?;
        let labels = v.values.labels()?;
        if overrides.is_empty() {
            return Err(SceneError::Override {
                path: v.path.clone(),
                message: "a varied path needs at least one value".into(),
            }
            .into());
        }
        axes.push((overrides, labels));
    }
    let mut out = Vec::with_capacity(total);
    for index in 0..total {
        // Mixed-radix digits of the case index, the last varied path fastest.
        let mut rest = index;
        let mut picks = vec![0; axes.len()];
        for (k, (o, _)) in axes.iter().enumerate().rev() {
            picks[k] = rest % o.len();
            rest /= o.len();
        }
        let overrides: Vec<Override> = picks
            .iter()
            .zip(&axes)
            .map(|(&i, (o, _))| o[i].clone())
            .collect();
        let labels: Vec<String> = picks
            .iter()
            .zip(&axes)
            .map(|(&i, (_, l))| l[i].clone())
            .collect();
        let values = overrides.iter().map(Override::number_value).collect();
        let description = sweep
            .vary
            .iter()
            .zip(&labels)
            .map(|(v, l)| format!("{} = {l}", v.path))
            .collect::<Vec<_>>()
            .join(", ");
        let origin = format!(
            "{} case {} of {total} ({description})",
            sweep_origin(sweep),
            index + 1
        );
        let scene = base
            .with_overrides(&overrides, &origin)
            .map_err(|e| match e {
                SceneError::Override { path, message } => SceneError::Override {
                    path,
                    message: format!("{message} (in {origin})"),
                },
                other => other,
            })?;
        out.push(Case {
            labels,
            values,
            scene,
        });
    }
    Ok(out)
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
pub fn run_sweep(sweep: &Sweep, opts: &SweepOptions) -> Result<SweepResults, Error> {
    let cases = cases(sweep)?;
    let models = sweep.models.clone();
    let task = sweep.task;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = opts.jobs {
        builder = builder.num_threads(worker_threads(jobs, cases.len()));
    }
    let pool = builder.build().map_err(|e| Error::Output {
        path: "--jobs".into(),
        message: format!("cannot start the worker threads: {e}"),
    })?;
    let bar = progress_bar((cases.len() * models.len()) as u64, opts.progress);
    let outcomes: Result<Vec<CaseResult>, Error> = pool.install(|| {
        cases
            .into_par_iter()
            .map(|case| {
                let outputs = models
                    .iter()
                    .map(|&model| {
                        let out = run_case(&case.scene, model, task);
                        bar.inc(1);
                        match out {
                            Ok(o) => Ok(Ok(o)),
                            Err(Error::Sim(e)) => Ok(Err(e.to_string())),
                            Err(e) => Err(e),
                        }
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                Ok(CaseResult {
                    labels: case.labels,
                    values: case.values,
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
