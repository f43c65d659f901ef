//! The `MonteCarlo(...)` study file (the book's *Monte Carlo studies*): parsing with located errors, and the
//! validated [`Study`] whose every varied path and distribution has been applied to the base
//! scene once before any sample runs.

use super::Error;
use super::dist::{Dist, Draw, sample_rng};
use super::traverse::TraverseSpec;
use crate::Model;
use crate::scene::{Override, Scene, SceneError, locate_path};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// A study file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "MonteCarlo", deny_unknown_fields)]
pub struct StudyFile {
    /// A label; the default output folder is `out/<name>`.
    pub name: String,
    /// The base scene file, relative to the study file.
    pub base: String,
    /// The model every sample runs.
    pub model: StudyModel,
    /// How many samples.
    pub samples: usize,
    /// The study's seed: sample i draws from (seed, i) only.
    pub seed: u64,
    /// Fixed overrides of the base scene, applied first: `[("simulation.stop", "Rest")]`.
    #[serde(default)]
    pub set: Vec<(String, String)>,
    /// The varied paths and their distributions, drawn in this order.
    pub vary: Vec<Vary>,
    /// Regions whose probability is estimated: `(name, key, from, to)`.
    #[serde(default)]
    pub targets: Vec<Target>,
    /// SVG plots drawn from the samples.
    #[serde(default)]
    pub plots: Vec<McPlot>,
    /// The largest share of failed samples, in [0, 1], above which the study exits non-zero
    /// after writing everything; [`super::DEFAULT_MAX_FAILED_SHARE`] when left out.
    #[serde(default = "default_max_failed_share")]
    pub max_failed_share: f64,
    /// How the samples are drawn: `Plain` (when left out), or `Sobol(bootstrap: B)`, a
    /// variance-based sensitivity design whose `samples` are N (k + 2) for N base samples of
    /// the k varied inputs.
    #[serde(default, skip_serializing_if = "Design::is_plain")]
    pub design: Design,
    /// When the study stops before `samples` (which is then its cap): `Some(Width(...))`, in
    /// deterministic batches until an interval is narrow enough. None runs `samples`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<StopRule>,
    /// Samples run again after the study, each with a single run's outputs (trajectory,
    /// events, replay) in `kept/sample_NNNN/` of the output folder: `[Largest(k: 3, output:
    /// "rest_x_m"), Nearest(k: 2, output: "rest_x_m", target: 21.5), Random(k: 2)]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub keep: Vec<Keep>,
}

/// Which samples a study keeps, among those that succeeded (and have a value of `output`);
/// ties go to the lower sample index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Keep {
    /// The `k` samples with the largest `output` (for `rest_x_m`, the farthest rests).
    Largest {
        /// How many, 1 … [`MAX_KEPT`].
        k: usize,
        /// A summary key or varied path.
        output: String,
    },
    /// The `k` samples with the smallest `output`.
    Smallest {
        /// How many, 1 … [`MAX_KEPT`].
        k: usize,
        /// A summary key or varied path.
        output: String,
    },
    /// The `k` samples whose `output` is nearest `target` (in the output's unit).
    Nearest {
        /// How many, 1 … [`MAX_KEPT`].
        k: usize,
        /// A summary key or varied path.
        output: String,
        /// The value they are nearest, finite.
        target: f64,
    },
    /// `k` samples drawn without replacement from the study's seed (see
    /// [`super::kept_samples`]).
    Random {
        /// How many, 1 … [`MAX_KEPT`].
        k: usize,
    },
}

/// The most samples one `keep` rule may keep: each is a run with its whole trajectory.
pub const MAX_KEPT: usize = 1000;

impl Keep {
    /// How many it keeps.
    pub fn k(&self) -> usize {
        match self {
            Keep::Largest { k, .. }
            | Keep::Smallest { k, .. }
            | Keep::Nearest { k, .. }
            | Keep::Random { k } => *k,
        }
    }

    /// The column it ranks by (None for `Random`).
    pub fn output(&self) -> Option<&str> {
        match self {
            Keep::Largest { output, .. }
            | Keep::Smallest { output, .. }
            | Keep::Nearest { output, .. } => Some(output),
            Keep::Random { .. } => None,
        }
    }
}

/// A study's stop rule: it runs samples 0 … n − 1 for n = batch, 2 batch, … (at most the
/// study's `samples`) and stops at the first n where the rule holds. Each n's decision reads
/// the first n samples only, which draw from (seed, index) only: the study is the same bytes
/// as one of that final n samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum StopRule {
    /// Stop once the 95 % interval of `statistic` of `output` is narrower than `width`.
    Width {
        /// An output of `convergence.csv`: a summary key (`rest_x_m`), `target:NAME`,
        /// `rest_pose:POSE` or `reach_within_hops:N`.
        output: String,
        /// `mean` or `p50` (a key), `probability` (a share).
        statistic: String,
        /// The interval's width at which the study stops, in the output's unit (SI; a
        /// probability for a share), > 0.
        width: f64,
        /// Samples between two decisions, 1 … samples (a multiple of k + 2 in a Sobol
        /// design), at most [`MAX_DECISIONS`] decisions a study.
        batch: usize,
    },
}

/// The most decisions a stop rule may take: each recomputes its statistic over every sample.
pub const MAX_DECISIONS: usize = 10_000;

impl StopRule {
    /// Checks the rule against a study of `samples` samples (its cap) whose convergence has
    /// `outputs`; the error is the field and what is wrong.
    pub(crate) fn check(
        &self,
        outputs: &[(String, &'static str)],
        samples: usize,
        design: &Design,
        k: usize,
    ) -> Result<(), (String, String)> {
        let StopRule::Width {
            output,
            statistic,
            width,
            batch,
        } = self;
        let statistics: Vec<&str> = outputs
            .iter()
            .filter(|(o, _)| o == output)
            .map(|(_, s)| *s)
            .collect();
        if statistics.is_empty() {
            let mut names: Vec<&str> = outputs.iter().map(|(o, _)| o.as_str()).collect();
            names.dedup();
            return Err((
                "stop.output".into(),
                format!(
                    "`{output}` is not an output of the study's convergence ({})",
                    names.join(", ")
                ),
            ));
        }
        if !statistics.contains(&statistic.as_str()) {
            return Err((
                "stop.statistic".into(),
                format!(
                    "`{statistic}` is not a statistic of `{output}` (one of: {})",
                    statistics.join(", ")
                ),
            ));
        }
        if !(width.is_finite() && *width > 0.0) {
            return Err((
                "stop.width".into(),
                format!("{width} is out of range: a finite width > 0, in the output's unit"),
            ));
        }
        let least = samples.div_ceil(MAX_DECISIONS).max(1);
        if !(least..=samples).contains(batch) {
            return Err((
                "stop.batch".into(),
                format!(
                    "{batch} is out of range: {least} … {samples} (the study's samples, its                      cap; at most {MAX_DECISIONS} decisions)"
                ),
            ));
        }
        if design.sobol().is_some() {
            check_design(design, k, *batch).map_err(|m| {
                (
                    "stop.batch".into(),
                    format!("{batch}: every batch must be whole blocks of the design: {m}"),
                )
            })?;
        }
        Ok(())
    }

    /// The rule's output, statistic and width.
    pub fn width(&self) -> (&str, &str, f64) {
        let StopRule::Width {
            output,
            statistic,
            width,
            ..
        } = self;
        (output, statistic, *width)
    }

    /// Samples between two decisions.
    pub fn batch(&self) -> usize {
        let StopRule::Width { batch, .. } = self;
        *batch
    }
}

/// How a study's samples are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Design {
    /// Each sample its own independent draws.
    #[default]
    Plain,
    /// Saltelli's A, B, A_B^i blocks (see [`super::DesignRow`]), for first-order and total
    /// indices.
    Sobol {
        /// Bootstrap resamples of the base samples for the indices' intervals, 1 … 10,000.
        #[serde(default = "default_bootstrap")]
        bootstrap: usize,
    },
}

impl Design {
    /// Whether it is [`Design::Plain`].
    pub fn is_plain(&self) -> bool {
        *self == Design::Plain
    }

    /// The bootstrap resamples of a Sobol design.
    pub fn sobol(&self) -> Option<usize> {
        match self {
            Design::Plain => None,
            Design::Sobol { bootstrap } => Some(*bootstrap),
        }
    }
}

/// The most bootstrap resamples: each is a pass over every base sample, key and input.
pub const MAX_BOOTSTRAP: usize = 10_000;

fn default_bootstrap() -> usize {
    200
}

/// Why `samples` cannot be the size of a design over `k` inputs, when it cannot.
pub(crate) fn check_design(design: &Design, k: usize, samples: usize) -> Result<(), String> {
    let Some(bootstrap) = design.sobol() else {
        return Ok(());
    };
    let block = k + 2;
    if !(1..=MAX_BOOTSTRAP).contains(&bootstrap) {
        return Err(format!(
            "Sobol(bootstrap: {bootstrap}) is out of range: 1 … {MAX_BOOTSTRAP}"
        ));
    }
    if k == 0 || !samples.is_multiple_of(block) || samples < 2 * block {
        return Err(format!(
            "samples = {samples}: a Sobol design over {k} varied inputs runs N (k + 2) = N × \
             {block} samples for N ≥ 2 base samples (e.g. {} or {})",
            block * (samples / block).max(2),
            block * (samples / block + 1).max(3)
        ));
    }
    Ok(())
}
fn default_max_failed_share() -> f64 {
    super::DEFAULT_MAX_FAILED_SHARE
}

/// What a sample runs: one of the three models on its scene, or a whole traverse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum StudyModel {
    /// [`Model::Analytic`].
    Analytic,
    /// [`Model::Reduced`].
    Reduced,
    /// [`Model::Engine`].
    Engine,
    /// A traverse (`hopsim traverse`) from the sample's start to `goal`.
    Traverse {
        /// m, the goal's x for the centre of mass.
        goal: f64,
        /// m; None: one spike pitch.
        tolerance: Option<f64>,
        /// The most hops tried, 1 … [`crate::study::MAX_HOPS`].
        max_hops: usize,
        /// How the hops are aimed; Predicted when left out.
        #[serde(default)]
        aim: StudyAim,
    },
}

/// A traverse study's aim: [`crate::study::Aim`], with the dispersion's travel measured by
/// the study itself.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum StudyAim {
    /// [`crate::study::Aim::Predicted`].
    #[default]
    Predicted,
    /// [`crate::study::Aim::Ballistic`].
    Ballistic,
    /// [`crate::study::Aim::Dispersion`], its ratio the `quantile` over `landings` engine
    /// landings of this study (see [`super::traverse::measure_travel_ratio`]).
    Dispersion {
        /// Landings measured, ≥ 6.
        landings: usize,
        /// q in (0, 1) of the travel ratio; 0.5 (the median) when left out. A hop that rests
        /// past the goal cannot come back (hops go towards +x), so the median's aim passes
        /// it about half the time; q = 0.9 about one hop in ten.
        #[serde(default = "median")]
        quantile: f64,
    },
}

fn median() -> f64 {
    0.5
}

impl StudyModel {
    /// The landing model, None for a traverse.
    pub fn landing(self) -> Option<Model> {
        match self {
            StudyModel::Analytic => Some(Model::Analytic),
            StudyModel::Reduced => Some(Model::Reduced),
            StudyModel::Engine => Some(Model::Engine),
            StudyModel::Traverse { .. } => None,
        }
    }

    /// The name in `manifest.json`.
    pub fn name(self) -> &'static str {
        self.landing().map_or("traverse", Model::name)
    }
}

/// One varied scene path and its distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Dotted scene path, as for `--set`.
    pub path: String,
    /// Where its values come from.
    pub dist: Dist,
}

/// A region of a summary key: a sample hits it when `from ≤ value ≤ to`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// A label.
    pub name: String,
    /// A summary key, e.g. `rest_x_m`.
    pub key: String,
    /// Lower bound, in the key's unit.
    pub from: f64,
    /// Upper bound.
    pub to: f64,
}

/// One SVG plot of the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct McPlot {
    /// Output file name, in the output folder.
    pub file: String,
    /// What is drawn.
    pub kind: McPlotKind,
}

/// The plots of a study. `key`, `x` and `y` name summary keys or varied paths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum McPlotKind {
    /// A histogram of `key` with `bins` equal bins over its range.
    Histogram {
        /// The column.
        key: String,
        /// Number of bins, ≥ 1.
        bins: usize,
    },
    /// The empirical CDF of `key`.
    Cdf {
        /// The column.
        key: String,
    },
    /// One point per sample.
    Scatter {
        /// Column on the x axis.
        x: String,
        /// Column on the y axis.
        y: String,
    },
    /// The running mean of `key` against the number of samples, with its 95 % band.
    Convergence {
        /// The column.
        key: String,
    },
    /// Spearman's ρ of `key` with each numeric varied input, with its 95 % interval (and, in
    /// a Sobol design, each input's first-order and total indices beside it).
    Sensitivity {
        /// The output key.
        key: String,
    },
}

/// A parsed, validated study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The file's contents.
    pub file: StudyFile,
    /// The base scene with the study's `set` and the caller's overrides applied, validated.
    pub base: Scene,
    /// The study file, for messages.
    pub origin: String,
    /// SHA-256 (hex) of the study file and of the base scene after overrides.
    pub sha256: String,
    /// A traverse study's options, its aim measured.
    pub traverse: Option<TraverseSpec>,
}

/// The name of a RON file's top-level struct (`Scene`, `MonteCarlo`, ...), skipping comments.
pub fn top_level_name(text: &str) -> Option<&str> {
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.split_once('\n').map_or("", |(_, r)| r);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.split_once("*/").map_or("", |(_, r)| r);
        } else if let Some(r) = rest.strip_prefix("#![") {
            rest = r.split_once(']').map_or("", |(_, r)| r);
        } else {
            break;
        }
    }
    let end = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    Some(&rest[..end]).filter(|s| !s.is_empty())
}

/// Turns a base scene and a sample's overrides into a validated scene: the study's one use
/// of the scene API, so that a change there is adapted here alone.
pub(crate) fn scene_with(
    base: &Scene,
    overrides: &[Override],
    origin: &str,
) -> Result<Scene, SceneError> {
    base.with_overrides(overrides, origin)
}

impl Study {
    /// Reads a study file, loads its base scene with the study's `set` and then `overrides`
    /// (the command line's `--set`, which thus win), and validates every varied path.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Study, Error> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: origin.clone(),
            source,
        })?;
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
        let file: StudyFile = crate::scene::from_ron(&text, &origin, &options)?;
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        // An error of the file's own `set` is located in the file, not called a `--set`.
        let own = |e: SceneError| match e {
            SceneError::Override { path, message }
                if file.set.iter().any(|(p, _)| *p == path)
                    && !overrides.iter().any(|o| o.path == path) =>
            {
                locate_path(&origin, &text, path, message)
            }
            e => e,
        };
        let mut all = file
            .set
            .iter()
            .map(|(p, v)| Override::new(p, v))
            .collect::<Result<Vec<_>, _>>()
            .map_err(own)?;
        all.extend_from_slice(overrides);
        if let Some((k, o)) = all.iter().enumerate().find_map(|(k, o)| {
            file.vary
                .iter()
                .find(|v| within(&o.path, &v.path))
                .map(|v| (k, (o, v)))
        }) {
            let (o, v) = o;
            let message = format!(
                "the study varies `{}`: every sample's draw would replace this value; to fix \
                 the value, take the path out of `vary`",
                v.path
            );
            return Err(if k < file.set.len() {
                locate_path(&origin, &text, o.path.clone(), message).into()
            } else {
                Error::Study {
                    origin: origin.clone(),
                    message: format!("--set {}: {message}", o.path),
                }
            });
        }
        let base = Scene::load(&dir.join(&file.base), &all).map_err(own)?;
        let scene_json = serde_json::to_string(base.file()).map_err(|e| Error::Study {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        let mut hash = Sha256::new();
        hash.update(text.as_bytes());
        hash.update(b"\n");
        hash.update(scene_json.as_bytes());
        let sha256 = hash.finalize().iter().map(|b| format!("{b:02x}")).collect();
        let mut study = Study {
            file,
            base,
            origin,
            sha256,
            traverse: None,
        };
        study.validate()?;
        study.traverse = super::traverse::spec(&study)?;
        if let Some(rule) = &study.file.stop {
            let manifest =
                super::output::Manifest::new(&study, study.file.seed, study.file.samples, None);
            rule.check(
                &super::convergence::outputs(&manifest),
                study.file.samples,
                &study.file.design,
                study.file.vary.len(),
            )
            .map_err(|(field, m)| study.invalid(field, m))?;
        }
        Ok(study)
    }

    fn invalid(&self, field: String, message: String) -> Error {
        Error::Study {
            origin: self.origin.clone(),
            message: format!("{field}: {message}"),
        }
    }

    /// Checks the distributions, applies a draw of each (every value of a choice) to the base
    /// scene, and checks the targets' and plots' keys.
    fn validate(&self) -> Result<(), Error> {
        let f = &self.file;
        if !(1..=super::run::MAX_SAMPLES).contains(&f.samples) {
            return Err(self.invalid(
                "samples".into(),
                format!(
                    "{} is out of range: 1 … {}",
                    f.samples,
                    super::run::MAX_SAMPLES
                ),
            ));
        }
        if !(0.0..=1.0).contains(&f.max_failed_share) {
            return Err(self.invalid(
                "max_failed_share".into(),
                format!(
                    "{} is out of range: 0 … 1 (a share of the samples)",
                    f.max_failed_share
                ),
            ));
        }
        check_design(&f.design, f.vary.len(), f.samples)
            .map_err(|m| self.invalid("design".into(), m))?;
        let (_, mut rng) = sample_rng(f.seed, 0);
        for (k, v) in f.vary.iter().enumerate() {
            let field = format!("vary[{k}] (path: \"{}\", dist: {:?})", v.path, v.dist);
            v.dist.check().map_err(|m| self.invalid(field.clone(), m))?;
            if f.vary[..k].iter().any(|w| w.path == v.path) {
                return Err(self.invalid(field, "this path is varied twice".into()));
            }
            if let Some(model) = f.model.landing()
                && let Some(why) = ignored_input(model, &v.path)
            {
                return Err(self.invalid(
                    field,
                    format!(
                        "the {} model ignores it ({why}): the study would vary nothing",
                        model.name()
                    ),
                ));
            }
            let trials: Vec<Draw> = match v.dist.choices().len() {
                0 => vec![v.dist.draw(&mut rng)],
                n => (0..n).map(Draw::Choice).collect(),
            };
            for draw in &trials {
                let o =
                    override_of(v, draw).map_err(|e| self.invalid(field.clone(), e.to_string()))?;
                scene_with(&self.base, &[o], &self.origin)
                    .map_err(|e| self.invalid(field.clone(), format!("cannot apply: {e}")))?;
            }
        }
        let columns = self.numeric_columns();
        let known = |key: &str| columns.iter().any(|c| c == key);
        for t in &f.targets {
            if !known(&t.key) || t.from.is_nan() || t.to.is_nan() || t.from > t.to {
                return Err(self.invalid(
                    format!("targets `{}`", t.name),
                    format!(
                        "needs a summary key or varied path and from ≤ to (key `{}`, from {}, to {}; keys: {})",
                        t.key,
                        t.from,
                        t.to,
                        columns.join(", ")
                    ),
                ));
            }
        }
        check_plots(&f.plots, &columns).map_err(|(field, m)| self.invalid(field, m))?;
        for (i, keep) in f.keep.iter().enumerate() {
            let field = format!("keep[{i}]");
            if f.model.landing().is_none() {
                return Err(self.invalid(
                    field,
                    "a traverse study's sample is a chain of runs; keep runs a landing \
                     study's samples again"
                        .into(),
                ));
            }
            if !(1..=MAX_KEPT).contains(&keep.k()) {
                return Err(self.invalid(
                    format!("{field}.k"),
                    format!("{} is out of range: 1 … {MAX_KEPT}", keep.k()),
                ));
            }
            if let Some(output) = keep.output().filter(|o| !known(o)) {
                return Err(self.invalid(
                    format!("{field}.output"),
                    format!(
                        "`{output}` is not a summary key or varied path ({})",
                        columns.join(", ")
                    ),
                ));
            }
            if let Keep::Nearest { target, .. } = keep
                && !target.is_finite()
            {
                return Err(self.invalid(
                    format!("{field}.target"),
                    format!("{target} is out of range: a finite value in the output's unit"),
                ));
            }
        }
        Ok(())
    }

    /// The varied paths and the model's summary keys: the columns a target or plot may name.
    pub fn numeric_columns(&self) -> Vec<String> {
        let mut cols: Vec<String> = self.file.vary.iter().map(|v| v.path.clone()).collect();
        cols.extend(
            super::traverse::numeric_keys(self.file.model.landing().is_none())
                .iter()
                .map(|k| k.to_string()),
        );
        cols
    }
}

/// Whether scene path `inner` is `outer` or lies inside it (`a.b.c` in `a.b`).
fn within(inner: &str, outer: &str) -> bool {
    inner
        .strip_prefix(outer)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with('.'))
}

/// The file names of a study's folder that no plot may take.
pub const RESERVED_FILES: [&str; 7] = [
    "samples.csv",
    "statistics.json",
    "manifest.json",
    super::convergence::CONVERGENCE_CSV,
    super::convergence::CONVERGENCE_SVG,
    super::run::JOURNAL,
    crate::output::MARKER,
];

/// The most bins a histogram may have: more than the plot's 900 pixels of width cannot be
/// told apart, and each bin is a counter and an SVG rectangle.
pub const MAX_BINS: usize = 1000;

/// Checks the plots of a study (or of a shard's manifest): plain file names, none of
/// [`RESERVED_FILES`], no name twice, every key one of `columns`, bins in 1 … [`MAX_BINS`].
/// The error is the plot's field and what is wrong.
pub(crate) fn check_plots(plots: &[McPlot], columns: &[String]) -> Result<(), (String, String)> {
    let known = |key: &str| columns.iter().any(|c| c == key);
    for (i, p) in plots.iter().enumerate() {
        let field = || format!("plots `{}`", p.file);
        let name = Path::new(&p.file);
        if name.components().count() != 1 || name.file_name().is_none_or(|n| n != p.file.as_str()) {
            return Err((
                field(),
                "must be a plain file name (it is written into the output folder)".into(),
            ));
        }
        if RESERVED_FILES.contains(&p.file.as_str()) {
            return Err((
                field(),
                format!(
                    "is a file the study writes itself ({}); give the plot another name",
                    RESERVED_FILES.join(", ")
                ),
            ));
        }
        if plots[..i].iter().any(|q| q.file == p.file) {
            return Err((
                field(),
                "two plots have this file name; one would overwrite the other".into(),
            ));
        }
        let keys: Vec<&String> = match &p.kind {
            McPlotKind::Histogram { key, bins } => {
                if !(1..=MAX_BINS).contains(bins) {
                    return Err((
                        field(),
                        format!("bins = {bins} is out of range: 1 … {MAX_BINS}"),
                    ));
                }
                vec![key]
            }
            McPlotKind::Cdf { key }
            | McPlotKind::Convergence { key }
            | McPlotKind::Sensitivity { key } => vec![key],
            McPlotKind::Scatter { x, y } => vec![x, y],
        };
        if let Some(bad) = keys.into_iter().find(|k| !known(k)) {
            return Err((
                field(),
                format!(
                    "`{bad}` is not a summary key or varied path ({})",
                    columns.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// Why `model` ignores the scene field at `path` (or a field under it), when it does: a study
/// that varies it would report the spread of its other inputs as this one's.
pub(crate) fn ignored_input(model: crate::Model, path: &str) -> Option<&'static str> {
    use crate::Model;
    let under = |prefix: &str| path == prefix || path.starts_with(&format!("{prefix}."));
    match model {
        Model::Reduced if under("environment.contact.restitution") => Some(
            "the reduced model's contact is the paper's Kelvin–Voigt law with \
             environment.contact.damping; restitution sets the engine's damping only",
        ),
        Model::Analytic if under("environment.contact") => Some(
            "the closed forms take the tip as a rigid pin: no contact law, stiffness or friction",
        ),
        Model::Analytic if under("simulation") => {
            Some("the closed forms integrate nothing: no step, tolerance or stop")
        }
        _ => None,
    }
}

/// The override a draw of `vary` makes.
pub(crate) fn override_of(vary: &Vary, draw: &Draw) -> Result<Override, SceneError> {
    match draw {
        Draw::Number(x) => Ok(Override::number(&vary.path, *x)),
        Draw::Choice(i) => Override::new(&vary.path, &vary.dist.choices()[*i]),
        Draw::Seed(n) => Override::new(&vary.path, &n.to_string()),
    }
}

/// How a draw is written in `samples.csv`: a number in shortest round-trip form, a choice as
/// its RON text.
pub(crate) fn label_of(vary: &Vary, draw: &Draw) -> String {
    match draw {
        Draw::Number(x) => crate::common::short(*x),
        Draw::Choice(i) => vary.dist.choices()[*i].clone(),
        Draw::Seed(n) => n.to_string(),
    }
}
