//! Running a study: the samples of a share in parallel, journalled as they finish, then the
//! output files rendered from the rows in sample order.

use super::dist::Draw;
use super::dist::sample_draws;
use super::failure::FailureKind;
use super::output::{Manifest, finish_with};
use super::study::{Study, Vary, label_of, override_of, scene_with};
use super::traverse::TRAVERSE_KEYS;
use super::{Error, McOptions, McOutput};
use crate::Summary;
use crate::scene::{Scene, SceneError};
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

/// The most samples one study may have (README, Limits).
pub const MAX_SAMPLES: usize = 1_000_000;

/// The cells a row ends with: `error`, `error_kind`, `error_field`.
pub const ERROR_CELLS: usize = 3;

/// The journal's file name in the output folder: one JSON line per finished sample, after a
/// first line naming the run (its [`Manifest`]).
pub const JOURNAL: &str = "journal.jsonl";

/// One sample's row of `samples.csv`: its index, its seed, then the cells of the varied
/// paths, of the summary keys, and the [`ERROR_CELLS`] `error`, `error_kind` and
/// `error_field` (empty when the sample succeeded).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SampleRow {
    /// 0-based sample index.
    pub sample: usize,
    /// The sample's own seed (see [`super::dist::sample_rng`]).
    pub seed: u64,
    /// The varied values, the summary keys and the error, as written.
    pub cells: Vec<String>,
    /// The cells as numbers, kept from the run so that the statistics do not parse what was
    /// just formatted; empty for a row read back from a file (the cells are then parsed).
    #[serde(skip)]
    numbers: Vec<Option<f64>>,
}

impl PartialEq for SampleRow {
    fn eq(&self, other: &SampleRow) -> bool {
        (self.sample, self.seed, &self.cells) == (other.sample, other.seed, &other.cells)
    }
}

impl SampleRow {
    /// A row of `cells` as written (read back from a journal or a shard).
    pub fn new(sample: usize, seed: u64, cells: Vec<String>) -> SampleRow {
        SampleRow {
            sample,
            seed,
            cells,
            numbers: Vec::new(),
        }
    }

    /// The `error` cell: the error's message, empty when the sample succeeded.
    pub fn error(&self) -> &str {
        self.cells
            .len()
            .checked_sub(ERROR_CELLS)
            .map_or("", |i| self.cells[i].as_str())
    }

    /// Whether the sample failed (its error cell is not empty).
    pub fn failed(&self) -> bool {
        !self.error().is_empty()
    }

    /// The failure's kind and field (`error_kind`, `error_field`), None when the sample
    /// succeeded (or its kind cell names no kind).
    pub fn failure(&self) -> Option<(FailureKind, &str)> {
        let n = self.cells.len().checked_sub(ERROR_CELLS - 1)?;
        let kind = FailureKind::from_name(&self.cells[n])?;
        Some((kind, self.cells[n + 1].as_str()))
    }

    /// The cells of the model's keys (and a traverse's `reason` or `rest_pose`), after the
    /// `vary` varied cells and before the error's.
    pub fn key_cells(&self, vary: usize) -> &[String] {
        let end = self.cells.len().saturating_sub(ERROR_CELLS);
        &self.cells[vary.min(end)..end]
    }

    /// Cell `i` as a number (see `output::number`), None when empty or not a number.
    pub fn number(&self, i: usize) -> Option<f64> {
        match self.numbers.get(i) {
            Some(x) => *x,
            None => self.cells.get(i).and_then(|c| super::output::number(c)),
        }
    }
}

/// Finished samples of one worker not yet journalled: sent when [`BATCH_AGE`] has passed
/// since the first or [`BATCH_ROWS`] are held (one message per sample cost more than the
/// analytic model), so that a kill loses at most that much finished work per worker.
struct Batch {
    rows: Vec<SampleRow>,
    since: std::time::Instant,
}

/// The longest a finished sample waits for the journal.
const BATCH_AGE: std::time::Duration = std::time::Duration::from_millis(20);
/// The most finished samples a worker holds.
const BATCH_ROWS: usize = 512;

impl Batch {
    fn new() -> Batch {
        Batch {
            rows: Vec::new(),
            since: std::time::Instant::now(),
        }
    }

    fn due(&self) -> bool {
        self.rows.len() >= BATCH_ROWS || self.since.elapsed() >= BATCH_AGE
    }

    fn take(&mut self) -> Vec<SampleRow> {
        self.since = std::time::Instant::now();
        std::mem::take(&mut self.rows)
    }
}

/// The samples of shard `k` of `n` (1-based) out of `samples`: a contiguous block.
pub fn shard_range(samples: usize, shard: Option<(usize, usize)>) -> std::ops::Range<usize> {
    match shard {
        None => 0..samples,
        Some((k, n)) => (k - 1) * samples / n..k * samples / n,
    }
}

/// Sample `index` of `study` (seeded `seed`): its own seed and each varied path's draw.
fn draws(study: &Study, seed: u64, index: usize) -> (u64, Vec<(&Vary, Draw)>) {
    let dists: Vec<_> = study.file.vary.iter().map(|v| v.dist.clone()).collect();
    let (own, draws) = sample_draws(&dists, seed, index, study.file.design.sobol().is_some());
    (own, study.file.vary.iter().zip(draws).collect())
}

/// The scene sample `index` of `study` (seeded `seed`) runs: the base with its draws.
pub fn sample_scene(study: &Study, seed: u64, index: usize) -> Result<Scene, SceneError> {
    let (_, draws) = draws(study, seed, index);
    scene_of(study, &draws)
}

fn scene_of(study: &Study, draws: &[(&Vary, Draw)]) -> Result<Scene, SceneError> {
    draws
        .iter()
        .map(|(v, d)| override_of(v, d))
        .collect::<Result<Vec<_>, _>>()
        .and_then(|o| scene_with(&study.base, &o, &study.origin))
}

/// Runs sample `index` of `study` (seeded `seed`): draws, the scene, the model.
pub fn run_sample(study: &Study, seed: u64, index: usize) -> SampleRow {
    let (own, draws) = draws(study, seed, index);
    // The model's cells: its keys, and a traverse's `reason` or the engine's `rest_pose`.
    let rest_pose = study.file.model.landing() == Some(crate::Model::Engine);
    let keys = match &study.traverse {
        Some(_) => TRAVERSE_KEYS.len() + 1,
        None => Summary::CSV_KEYS.len() + usize::from(rest_pose),
    };
    let width = draws.len() + keys + ERROR_CELLS;
    let mut cells = Vec::with_capacity(width);
    cells.extend(draws.iter().map(|(v, d)| label_of(v, d)));
    let mut numbers = Vec::with_capacity(width);
    numbers.extend(cells.iter().map(|c| super::output::number(c)));
    let outcome = scene_of(study, &draws)
        .map_err(crate::Error::from)
        .and_then(
            |scene| match (&study.traverse, study.file.model.landing()) {
                (Some(spec), _) => crate::study::traverse(&scene, &spec.options())
                    .map(|t| super::traverse::cells(&t)),
                (None, Some(model)) => crate::study::summary(&scene, model).map(|s| {
                    let (mut cells, mut numbers) = (s.csv_row(), s.csv_numbers());
                    if rest_pose {
                        cells.push(s.rest_pose.map_or("", crate::RestPose::name).to_string());
                        numbers.push(None);
                    }
                    (cells, numbers)
                }),
                (None, None) => Err(crate::SimError::NotApplicable(
                    "a traverse study without its options".into(),
                )
                .into()),
            },
        );
    match outcome {
        Ok((c, n)) => {
            cells.extend(c);
            numbers.extend(n);
            cells.extend(std::iter::repeat_n(String::new(), ERROR_CELLS));
        }
        Err(e) => {
            cells.extend(std::iter::repeat_n(String::new(), keys));
            numbers.extend(std::iter::repeat_n(None, keys));
            let (kind, field) = FailureKind::of(&e);
            cells.extend([e.to_string(), kind.name().to_string(), field]);
        }
    }
    numbers.extend(std::iter::repeat_n(None, ERROR_CELLS));
    SampleRow {
        sample: index,
        seed: own,
        cells,
        numbers,
    }
}

fn journal_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Journal {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The rows of a journal written for `manifest` (a torn last line, from a kill, is dropped).
fn read_journal(path: &Path, manifest: &Manifest) -> Result<Vec<SampleRow>, Error> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(journal_error(path, e)),
    };
    let mut lines = text.split_inclusive('\n').filter(|l| l.ends_with('\n'));
    let Some(head) = lines.next() else {
        return Ok(Vec::new());
    };
    let theirs: Manifest = serde_json::from_str(head).map_err(|e| journal_error(path, e))?;
    // A study with a stop rule journals under its cap; its finished folder's journal under
    // the samples it ran.
    let stopped_early = manifest.stop.is_some()
        && theirs.samples <= manifest.samples
        && Manifest {
            samples: manifest.samples,
            ..theirs.clone()
        } == *manifest;
    if theirs != *manifest && !stopped_early {
        return Err(journal_error(
            path,
            format!(
                "it was written by another run (study {} sha256 {}, seed {}, samples {}, shard {:?}, hopsim {}); \
                 run without --resume to start over, or use another --out",
                theirs.study,
                theirs.study_sha256,
                theirs.seed,
                theirs.samples,
                theirs.shard,
                theirs.hopsim
            ),
        ));
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        let bad = |e: &dyn std::fmt::Display| {
            journal_error(
                path,
                format!("line {}: {e}; run without --resume to start over", k + 2),
            )
        };
        let row: SampleRow = serde_json::from_str(line).map_err(|e| bad(&e))?;
        manifest.check_row(&row).map_err(|e| bad(&e))?;
        rows.push(row);
    }
    rows.sort_by_key(|r| r.sample);
    rows.dedup_by_key(|r| r.sample);
    Ok(rows)
}

/// A journal holding `rows` in the order given: the manifest's line, then a line a row.
pub(crate) fn journal_text(manifest: &Manifest, rows: &[SampleRow]) -> Result<String, Error> {
    let e = |e: serde_json::Error| journal_error(Path::new(JOURNAL), e);
    let mut text = serde_json::to_string(manifest).map_err(e)?;
    text.push('\n');
    for r in rows {
        text.push_str(&serde_json::to_string(r).map_err(e)?);
        text.push('\n');
    }
    Ok(text)
}

/// The journal, rewritten with `rows`, open for appending and locked against a second run
/// on the same folder.
fn open_journal(path: &Path, manifest: &Manifest, rows: &[SampleRow]) -> Result<File, Error> {
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|e| journal_error(path, e))?;
    if let Err(e) = file.try_lock() {
        return Err(journal_error(
            path,
            match e {
                std::fs::TryLockError::WouldBlock => {
                    "another hopsim is running a study into this folder".to_string()
                }
                std::fs::TryLockError::Error(e) => e.to_string(),
            },
        ));
    }
    crate::output::write_atomic(path, journal_text(manifest, rows)?.as_bytes())?;
    // The rename put a new file in the locked one's place: lock and append to that one.
    let file = OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| journal_error(path, e))?;
    file.try_lock().map_err(|e| journal_error(path, e))?;
    Ok(file)
}

/// Where the journal of a study into `out` lives while it runs: a file beside the folder
/// (`.NAME.hopsim-journal.jsonl`), so that `out` holds one whole run or an earlier one,
/// never a part. The finished run's folder holds it as [`JOURNAL`], in sample order.
pub fn work_journal(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    out.with_file_name(format!(".{name}.hopsim-journal.jsonl"))
}

/// Runs `study` (or its shard) on `opts.jobs` threads.
///
/// With `out`, every finished sample is appended to [`JOURNAL`] there at once, and at the end
/// `samples.csv`, `statistics.json`, the plots and `manifest.json` are written (each
/// atomically). `progress(done, total)` is called on the calling thread after each sample.
/// When `cancel` is set no new sample starts, the running ones finish and are journalled, and
/// the call returns [`Error::Interrupted`]. The outputs are the same bytes whatever `jobs`,
/// and with `resume` the same as an uninterrupted run's.
///
/// ```
/// use hopsim::montecarlo::{McOptions, Study, run_montecarlo};
/// use std::path::Path;
/// use std::sync::atomic::AtomicBool;
///
/// # fn main() -> Result<(), hopsim::montecarlo::Error> {
/// // The analytic range with ω_f ~ Normal(1500, 150) rpm: its mean is c (μ² + σ²).
/// let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[])?;
/// let opts = McOptions { samples: Some(200), ..Default::default() };
/// let out = run_montecarlo(&study, &opts, None, &|_, _| {}, &AtomicBool::new(false))?;
/// assert_eq!((out.statistics.samples, out.statistics.failed), (200, 0));
/// assert!(out.samples_csv.starts_with("sample,seed,maneuver.flywheel_rpm,"));
/// # Ok(())
/// # }
/// ```
pub fn run_montecarlo(
    study: &Study,
    opts: &McOptions,
    out: Option<&Path>,
    progress: &dyn Fn(usize, usize),
    cancel: &AtomicBool,
) -> Result<McOutput, Error> {
    let samples = opts.samples.unwrap_or(study.file.samples);
    let seed = opts.seed.unwrap_or(study.file.seed);
    if !(1..=MAX_SAMPLES).contains(&samples) {
        return Err(Error::Options(format!(
            "samples = {samples} is out of range: 1 … {MAX_SAMPLES} (every row is held in \
             memory for the statistics, about 1.6 kB a sample; run a larger study as several \
             studies with different seeds)"
        )));
    }
    super::study::check_design(&study.file.design, study.file.vary.len(), samples)
        .map_err(|m| Error::Options(format!("{}: {m}", study.origin)))?;
    if let Some((k, n)) = opts.shard
        && !(n >= 1 && (1..=n).contains(&k) && n <= samples)
    {
        return Err(Error::Options(format!(
            "--shard {k}/{n}: needs 1 ≤ K ≤ N ≤ samples ({samples})"
        )));
    }
    let manifest = Manifest::new(study, seed, samples, opts.shard);
    if let Some(rule) = &study.file.stop {
        if let Some((k, n)) = opts.shard {
            return Err(Error::Options(format!(
                "--shard {k}/{n}: {} has a stop rule, which decides the samples from all of \
                 them: run it whole",
                study.origin
            )));
        }
        rule.check(
            &super::convergence::outputs(&manifest),
            samples,
            &study.file.design,
            study.file.vary.len(),
        )
        .map_err(|(field, m)| Error::Options(format!("{}: {field}: {m}", study.origin)))?;
    }
    let range = shard_range(samples, opts.shard);
    let mut journal = None;
    let mut rows = Vec::new();
    if let Some(dir) = out {
        // A folder the run could not replace at its end is refused before any sample runs.
        crate::output::check_folder(dir)?;
        let path = work_journal(dir);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| journal_error(parent, e))?;
        }
        if opts.resume {
            rows = read_journal(&path, &manifest)?;
            // A finished run's folder holds its journal: a resume of it runs nothing.
            if rows.is_empty() && !path.exists() {
                rows = read_journal(&dir.join(JOURNAL), &manifest)?;
            }
        }
        journal = Some((open_journal(&path, &manifest, &rows)?, path));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = opts.jobs {
        builder = builder.num_threads(jobs.max(1));
    }
    let pool = builder
        .build()
        .map_err(|e| Error::Options(format!("cannot start the worker threads: {e}")))?;
    let mut share = Share {
        study,
        opts,
        seed,
        pool: &pool,
        journal: journal.as_mut(),
        progress,
        cancel,
    };
    let manifest = match &study.file.stop {
        None => {
            share.run(range, &mut rows)?;
            manifest
        }
        Some(rule) => {
            // Batches 0 … n − 1, each decision on the first n samples alone; a resumed
            // journal may hold samples past the final n, which are dropped.
            let mut n = 0;
            loop {
                n = (n + rule.batch()).min(samples);
                share.run(0..n, &mut rows)?;
                rows.sort_by_key(|r| r.sample);
                let upto = rows.partition_point(|r| r.sample < n);
                let at_n = Manifest::new(study, seed, n, None);
                if n == samples || super::convergence::narrow_enough(&at_n, &rows[..upto], rule) {
                    rows.truncate(upto);
                    break at_n;
                }
            }
        }
    };
    rows.sort_by_key(|r| r.sample);
    // A shard keeps nothing: its rules choose among the whole study's samples.
    let kept = match (out, opts.shard) {
        (Some(_), None) => super::keep::kept_files(study, &manifest, &rows, &pool)?,
        _ => Vec::new(),
    };
    let output = finish_with(&manifest, rows, out, Some(&study.origin), kept)?;
    // The folder holds the journal now; a failed write above keeps this one for a resume.
    if let Some((file, path)) = journal {
        drop(file);
        let _ = std::fs::remove_file(path);
    }
    Ok(output)
}

/// What running a share's samples needs: the study, its options, the worker pool, the open
/// journal, the progress callback and the cancel flag.
struct Share<'a> {
    study: &'a Study,
    opts: &'a McOptions,
    seed: u64,
    pool: &'a rayon::ThreadPool,
    journal: Option<&'a mut (File, PathBuf)>,
    progress: &'a dyn Fn(usize, usize),
    cancel: &'a AtomicBool,
}

impl Share<'_> {
    /// Runs the samples of `range` not in `rows` yet, journalling each and adding it to
    /// `rows`; an error when one failed under `fail_fast`, when cancelled, or when the
    /// journal cannot be written.
    fn run(
        &mut self,
        range: std::ops::Range<usize>,
        rows: &mut Vec<SampleRow>,
    ) -> Result<(), Error> {
        let (study, opts, seed, cancel) = (self.study, self.opts, self.seed, self.cancel);
        let mut have = vec![false; range.len()];
        let mut first_failed = None;
        for r in rows.iter().filter(|r| range.contains(&r.sample)) {
            have[r.sample - range.start] = true;
            if r.failed() && first_failed.is_none_or(|f| r.sample < f) {
                first_failed = Some(r.sample);
            }
        }
        let todo: Vec<usize> = range.clone().filter(|i| !have[i - range.start]).collect();
        let total = range.len();
        let mut done = total - todo.len();
        (self.progress)(done, total);
        let (tx, rx) = mpsc::channel::<Vec<SampleRow>>();
        // Set when the journal cannot be written, or a sample failed under `fail_fast`: the
        // workers start no more samples.
        let broken = AtomicBool::new(false);
        let failed = AtomicBool::new(opts.fail_fast && first_failed.is_some());
        let pool = self.pool;
        let written: Result<(), Error> = std::thread::scope(|s| {
            s.spawn(|| {
                pool.install(|| {
                    use rayon::prelude::*;
                    // The receiver outlives the workers; a send cannot fail.
                    todo.par_iter()
                        .fold(Batch::new, |mut batch, &i| {
                            if !cancel.load(Ordering::Relaxed)
                                && !broken.load(Ordering::Relaxed)
                                && !failed.load(Ordering::Relaxed)
                            {
                                let row = run_sample(study, seed, i);
                                if opts.fail_fast && row.failed() {
                                    failed.store(true, Ordering::Relaxed);
                                }
                                batch.rows.push(row);
                                if batch.due() {
                                    let _ = tx.send(batch.take());
                                }
                            }
                            batch
                        })
                        .for_each(|mut batch| {
                            if !batch.rows.is_empty() {
                                let _ = tx.send(batch.take());
                            }
                        });
                });
                drop(tx);
            });
            for batch in rx {
                if let Some((file, path)) = self.journal.as_mut() {
                    let mut lines = String::new();
                    for row in &batch {
                        let line = serde_json::to_string(row).map_err(|e| journal_error(path, e));
                        match line {
                            Ok(l) => {
                                lines.push_str(&l);
                                lines.push('\n');
                            }
                            Err(e) => {
                                broken.store(true, Ordering::Relaxed);
                                return Err(e);
                            }
                        }
                    }
                    if let Err(e) = file.write_all(lines.as_bytes()) {
                        broken.store(true, Ordering::Relaxed);
                        return Err(journal_error(path, e));
                    }
                }
                for r in batch.iter().filter(|r| r.failed()) {
                    if first_failed.is_none_or(|f| r.sample < f) {
                        first_failed = Some(r.sample);
                    }
                }
                done += batch.len();
                rows.extend(batch);
                (self.progress)(done, total);
            }
            Ok(())
        });
        written?;
        let dir = || self.journal.as_ref().map(|(_, p)| p.display().to_string());
        if opts.fail_fast
            && let Some(first) = first_failed.and_then(|f| rows.iter().find(|r| r.sample == f))
        {
            return Err(Error::FailFast {
                sample: first.sample,
                kind: first.failure().map_or("", |(k, _)| k.name()),
                message: first.error().to_string(),
                done,
                total,
                dir: dir(),
            });
        }
        if done < total {
            return Err(Error::Interrupted {
                done,
                total,
                dir: dir(),
            });
        }
        Ok(())
    }
}

/// Sample `index` of `study` alone (seeded `opts.seed`, else the study's; `index` below
/// `opts.samples`, else the study's): its scene and the run of the study's model, the same run
/// that gave row `index` of `samples.csv`. Landing studies only: a traverse study's sample is a
/// chain of runs.
pub fn rerun_sample(
    study: &Study,
    opts: &McOptions,
    index: usize,
) -> Result<(Scene, crate::RunOutput), Error> {
    let samples = opts.samples.unwrap_or(study.file.samples);
    if index >= samples {
        return Err(Error::Options(format!(
            "--rerun {index}: the study has samples 0 … {} ({samples} samples)",
            samples.saturating_sub(1)
        )));
    }
    let Some(model) = study.file.model.landing() else {
        return Err(Error::Options(format!(
            "--rerun {index}: {} is a traverse study; --rerun runs a landing study's sample \
             (run its row's scene with hopsim traverse)",
            study.origin
        )));
    };
    let scene = sample_scene(study, opts.seed.unwrap_or(study.file.seed), index)?;
    let run = crate::study::run(&scene, model)?;
    Ok((scene, run))
}
