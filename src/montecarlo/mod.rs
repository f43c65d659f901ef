//! Monte Carlo landing-dispersion studies (the book's *Monte Carlo studies*): a `MonteCarlo(...)` file
//! names a base scene, the distributions of its uncertain fields, targets and plots; every
//! sample draws from (seed, index) only, runs one model, and the statistics say how sure they
//! are. Runs can be sharded and merged, interrupted and resumed, with the same bytes.

mod check;
mod convergence;
mod dist;
mod failure;
mod keep;
pub mod ks;
mod merge;
mod output;
mod page;
mod plan;
mod plots;
mod run;
mod sensitivity;
mod stats;
mod study;
mod traverse;

pub use convergence::{
    CONVERGENCE_CSV, CONVERGENCE_SVG, ConvergencePoint, LADDER_DENSE, STATISTICS, StopOutcome,
    convergence, convergence_csv, ladder, stop_outcome,
};
pub use dist::{Choices, DesignRow, Dist, Draw, SEED_MASK, sample_draws, sample_rng};
pub use failure::{
    DEFAULT_MAX_FAILED_SHARE, FAMILY_LEVEL, FailureKind, Failures, InputTest, KindCount,
};
pub use keep::{KEPT, keep_stream, kept_folder, kept_samples};
pub use merge::merge;
pub use output::{
    Manifest, Ordered, Sensitivity, SobolStats, Statistics, TargetStats, cell_index, finish, table,
};
pub use page::PAGE;
pub use plan::{AimPlan, Candidate, plan_aim};
pub use run::{
    ERROR_CELLS, JOURNAL, MAX_SAMPLES, SampleRow, rerun_sample, run_montecarlo, run_sample,
    sample_scene, shard_range,
};
pub use sensitivity::{RankCorrelation, SobolIndex, ranks, sobol_indices, spearman};
pub use stats::{KeyStats, key_stats, median_rank, quantile, running_mean, t975, wilson95, z975};
pub use study::{
    Design, Keep, MAX_BOOTSTRAP, MAX_DECISIONS, MAX_KEPT, McPlot, McPlotKind, StopRule, Study,
    StudyAim, StudyFile, StudyModel, Target, Vary, top_level_name,
};
pub use traverse::{ReachWithin, TRAVERSE_KEYS, TraverseSpec, measure_travel_ratio};

use crate::scene::SceneError;
use std::path::PathBuf;

/// Errors of loading, running and merging studies.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The base scene, an override or the file's RON (located).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A study field that cannot apply, named with its value.
    #[error("{origin}: {message}")]
    Study {
        /// The study file.
        origin: String,
        /// The field and what is wrong.
        message: String,
    },
    /// A run option out of range.
    #[error("{0}")]
    Options(String),
    /// An output could not be rendered or written.
    #[error(transparent)]
    Output(#[from] crate::Error),
    /// The journal could not be read or written, or belongs to another run.
    #[error("journal {path}: {message}")]
    Journal {
        /// The journal file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Shards that cannot be merged.
    #[error("merge: {0}")]
    Merge(String),
    /// A sample failed under [`McOptions::fail_fast`]: the finished samples are in the journal.
    #[error("sample {sample} failed ({kind}): {message}; stopped after {done} of {total} samples (--fail-fast){}", .dir.as_ref().map(|d| format!("; they are journalled in {d}")).unwrap_or_default())]
    FailFast {
        /// The failed sample's index (the lowest of those that failed).
        sample: usize,
        /// Its failure's kind.
        kind: &'static str,
        /// Its error.
        message: String,
        /// Samples finished (this share's).
        done: usize,
        /// Samples of the share.
        total: usize,
        /// The journal file.
        dir: Option<String>,
    },
    /// Cancelled: the finished samples are in the journal.
    #[error("interrupted after {done} of {total} samples{}", .dir.as_ref().map(|d| format!("; they are journalled in {d}: run again with --resume")).unwrap_or_default())]
    Interrupted {
        /// Samples finished (this share's).
        done: usize,
        /// Samples of the share.
        total: usize,
        /// The journal file (beside the output folder until the run finishes).
        dir: Option<String>,
    },
}

/// How a study runs. None takes the study file's value (or all cores for `jobs`).
#[derive(Debug, Clone, Default)]
pub struct McOptions {
    /// Replaces the study's `samples`.
    pub samples: Option<usize>,
    /// Replaces the study's `seed`.
    pub seed: Option<u64>,
    /// Worker threads.
    pub jobs: Option<usize>,
    /// (k, n), k in 1..=n: run only shard k of n (a contiguous block of sample indices).
    pub shard: Option<(usize, usize)>,
    /// Keep the samples journalled in the output folder and run only the missing ones.
    pub resume: bool,
    /// Stop at the first failed sample ([`Error::FailFast`]): no new sample starts, the
    /// running ones finish and are journalled.
    pub fail_fast: bool,
}

/// What a run or a merge produced.
#[derive(Debug, Clone)]
pub struct McOutput {
    /// `samples.csv`.
    pub samples_csv: String,
    /// `statistics.json`.
    pub statistics_json: String,
    /// `manifest.json`.
    pub manifest_json: String,
    /// The statistics.
    pub statistics: Statistics,
    /// The run's identity.
    pub manifest: Manifest,
    /// The rows, in sample order.
    pub rows: Vec<SampleRow>,
    /// Every statistic with an interval against the number of samples (`convergence.csv`).
    pub convergence: Vec<ConvergencePoint>,
    /// `convergence.csv`.
    pub convergence_csv: String,
    /// The files written, in order (empty without an output folder).
    pub files: Vec<PathBuf>,
}

impl McOutput {
    /// Why the study as a whole failed, when it did: more of its samples failed than its
    /// `max_failed_share`. A shard is judged by its merge (a job array's merge runs only
    /// after every shard succeeded), so a shard's output gives None.
    pub fn study_failure(&self) -> Option<String> {
        let f = &self.statistics.failures;
        (f.exceeded && self.manifest.shard.is_none()).then(|| {
            format!(
                "{} of {} samples failed (share {}), more than max_failed_share = {}; every \
                 file was written",
                f.failed,
                self.statistics.samples,
                crate::common::fmt_value(f.share),
                crate::common::fmt_value(f.max_failed_share)
            )
        })
    }
}
