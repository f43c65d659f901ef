//! Why samples failed: each failure's kind from the error's variant (never from its text),
//! the counts by kind, and whether the failed samples' drawn inputs differ from the others'
//! (a failure that selects on an input leaves statistics of a biased sub-population).

use super::dist::Dist;
use super::ks::two_sample;
use crate::SimError;
use crate::scene::SceneError;
use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// What kind of failure a sample's error is: one per variant of the errors a sample can
/// end with ([`crate::Error`], [`SceneError`], [`SimError`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FailureKind {
    /// The drawn scene was refused at validation (`error_field` names the fields).
    Invalid,
    /// A draw could not be applied to the scene (`error_field` names the path).
    Override,
    /// A drawn value's RON did not parse.
    Parse,
    /// A terrain file was malformed.
    TerrainFile,
    /// A file could not be read.
    Io,
    /// NaN, infinity or energy growing beyond the ledger.
    Unstable,
    /// The integrator could not meet its tolerance.
    StepSize,
    /// No stop condition (rest, liftoff) by `simulation.max_time`.
    Timeout,
    /// The rover does not hop.
    NoHop,
    /// The model does not apply to the drawn scene.
    NotApplicable,
    /// A result that is not a finite number (`error_field` names the key).
    NonFinite,
    /// A phase of the maneuver program could not be carried out.
    Maneuver,
    /// The run would pass one of the engine's limits (steps, trajectory rows).
    Limit,
    /// The rapier plugin was called out of order.
    PluginCall,
    /// A run inside the sample (a traverse's) was cancelled.
    Interrupted,
    /// An output could not be written.
    Output,
}

impl FailureKind {
    /// Every kind, in the order of `statistics.json`.
    pub const ALL: [FailureKind; 16] = [
        FailureKind::Invalid,
        FailureKind::Override,
        FailureKind::Parse,
        FailureKind::TerrainFile,
        FailureKind::Io,
        FailureKind::Unstable,
        FailureKind::StepSize,
        FailureKind::Timeout,
        FailureKind::NoHop,
        FailureKind::NotApplicable,
        FailureKind::NonFinite,
        FailureKind::Maneuver,
        FailureKind::Limit,
        FailureKind::PluginCall,
        FailureKind::Interrupted,
        FailureKind::Output,
    ];

    /// The name in `samples.csv`'s `error_kind` and in `statistics.json`.
    pub fn name(self) -> &'static str {
        match self {
            FailureKind::Invalid => "invalid",
            FailureKind::Override => "override",
            FailureKind::Parse => "parse",
            FailureKind::TerrainFile => "terrain_file",
            FailureKind::Io => "io",
            FailureKind::Unstable => "unstable",
            FailureKind::StepSize => "step_size",
            FailureKind::Timeout => "timeout",
            FailureKind::NoHop => "no_hop",
            FailureKind::NotApplicable => "not_applicable",
            FailureKind::NonFinite => "non_finite",
            FailureKind::Maneuver => "maneuver",
            FailureKind::Limit => "limit",
            FailureKind::PluginCall => "plugin_call",
            FailureKind::Interrupted => "interrupted",
            FailureKind::Output => "output",
        }
    }

    /// The kind named `name`.
    pub fn from_name(name: &str) -> Option<FailureKind> {
        FailureKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether the kind names a field in `error_field`.
    pub fn has_field(self) -> bool {
        matches!(
            self,
            FailureKind::Invalid | FailureKind::Override | FailureKind::NonFinite
        )
    }

    /// The kind of `e` and, for the kinds that have one, the field it names (the scene's
    /// fields that together break a rule, the override's path, the summary key).
    pub fn of(e: &crate::Error) -> (FailureKind, String) {
        let none = |k| (k, String::new());
        match e {
            crate::Error::Scene(s) => match s {
                SceneError::Invalid { fields, .. } => (FailureKind::Invalid, fields.join(", ")),
                SceneError::Override { path, .. } => (FailureKind::Override, path.clone()),
                SceneError::Parse { .. } => none(FailureKind::Parse),
                SceneError::TerrainFile { .. } => none(FailureKind::TerrainFile),
                SceneError::Io { .. } => none(FailureKind::Io),
            },
            crate::Error::Sim(s) => match s {
                SimError::Unstable { .. } => none(FailureKind::Unstable),
                SimError::StepSize { .. } => none(FailureKind::StepSize),
                SimError::Timeout { .. } => none(FailureKind::Timeout),
                SimError::NoHop { .. } => none(FailureKind::NoHop),
                SimError::NotApplicable(_) => none(FailureKind::NotApplicable),
                SimError::PluginCall(_) => none(FailureKind::PluginCall),
                SimError::NonFinite { key, .. } => (FailureKind::NonFinite, key.clone()),
                SimError::Maneuver { .. } => none(FailureKind::Maneuver),
                SimError::Limit { .. } => none(FailureKind::Limit),
            },
            crate::Error::Interrupted { .. } => none(FailureKind::Interrupted),
            crate::Error::Output { .. } => none(FailureKind::Output),
        }
    }
}

/// The largest share of failed samples a study accepts when its file states none: above it
/// the study exits non-zero (after writing everything). The successful samples' estimate of
/// a probability can be off by as much as the failed share (had every failed sample hit, or
/// none), and 0.05 is the 95 % half-width of a probability near ½ from 400 samples: so by
/// default the worst case of the failures stays within a typical study's sampling error.
pub const DEFAULT_MAX_FAILED_SHARE: f64 = 0.05;

/// The family-wise level of the tests of the inputs: each input is tested at
/// `FAMILY_LEVEL / m` (Bonferroni, m inputs tested), so that a study with many inputs does
/// not flag one by chance.
pub const FAMILY_LEVEL: f64 = 0.05;

/// Failed samples of one kind (and field).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KindCount {
    /// The kind's name.
    pub kind: &'static str,
    /// The fields, for the kinds that name them (else absent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// How many samples.
    pub count: usize,
}

/// One varied input's values in the failed samples against the others'.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputTest {
    /// The varied path.
    pub path: String,
    /// `ks` (two-sample Kolmogorov–Smirnov, numeric draws) or `chi_square` (homogeneity of a
    /// choice's counts).
    pub test: &'static str,
    /// Failed samples.
    pub n_failed: usize,
    /// Successful samples.
    pub n_ok: usize,
    /// D for `ks`, χ² for `chi_square`.
    pub statistic: f64,
    /// The test's p-value.
    pub p_value: f64,
    /// p below [`FAMILY_LEVEL`] / (inputs tested).
    pub differs: bool,
    /// The failed samples' median draw (`ks` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_median: Option<f64>,
    /// The successful samples' median draw (`ks` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ok_median: Option<f64>,
}

/// `statistics.json` `failures`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failures {
    /// Failed samples.
    pub failed: usize,
    /// failed / samples.
    pub share: f64,
    /// The study's `max_failed_share`.
    pub max_failed_share: f64,
    /// share > max_failed_share: the study exits non-zero.
    pub exceeded: bool,
    /// The counts, by kind in [`FailureKind::ALL`]'s order, then by field.
    pub by_kind: Vec<KindCount>,
    /// Each varied input tested (when some samples failed and some did not).
    pub inputs: Vec<InputTest>,
    /// Plain sentences: the inputs the failures select on, and the share's verdict.
    pub notes: Vec<String>,
}

/// One sample as the failure analysis sees it: its failure (kind, field), if any, and its
/// varied cells.
pub(crate) struct Outcome<'a> {
    pub failure: Option<(FailureKind, &'a str)>,
    pub inputs: &'a [String],
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    super::stats::quantile(v, 0.5)
}

/// The failure analysis of `samples` (varied `paths` drawn from `dists`).
pub(crate) fn failures(
    samples: &[Outcome],
    paths: &[String],
    dists: &[Dist],
    max_failed_share: f64,
) -> Failures {
    let failed = samples.iter().filter(|s| s.failure.is_some()).count();
    let share = if samples.is_empty() {
        0.0
    } else {
        failed as f64 / samples.len() as f64
    };
    let mut counts: std::collections::BTreeMap<(FailureKind, &str), usize> = Default::default();
    for s in samples {
        if let Some(f) = s.failure {
            *counts.entry(f).or_default() += 1;
        }
    }
    let by_kind = counts
        .into_iter()
        .map(|((kind, field), count)| KindCount {
            kind: kind.name(),
            field: kind.has_field().then(|| field.to_string()),
            count,
        })
        .collect();
    let mut inputs = Vec::new();
    if failed > 0 && failed < samples.len() {
        for (i, (path, dist)) in paths.iter().zip(dists).enumerate() {
            let (bad, ok): (Vec<&Outcome>, Vec<&Outcome>) =
                samples.iter().partition(|s| s.failure.is_some());
            let cells =
                |g: &[&Outcome]| -> Vec<String> { g.iter().map(|s| s.inputs[i].clone()).collect() };
            let test = match dist {
                Dist::Choice(_) => chi_square(path, &cells(&bad), &cells(&ok)),
                _ => {
                    let numbers = |g: &[&Outcome]| -> Vec<f64> {
                        g.iter()
                            .filter_map(|s| super::output::number(&s.inputs[i]))
                            .collect()
                    };
                    let (mut a, mut b) = (numbers(&bad), numbers(&ok));
                    let ks = two_sample(&a, &b);
                    InputTest {
                        path: path.clone(),
                        test: "ks",
                        n_failed: a.len(),
                        n_ok: b.len(),
                        statistic: ks.statistic,
                        p_value: ks.p_value,
                        differs: false,
                        failed_median: Some(median(&mut a)),
                        ok_median: Some(median(&mut b)),
                    }
                }
            };
            inputs.push(test);
        }
    }
    let level = FAMILY_LEVEL / inputs.len().max(1) as f64;
    let mut notes = Vec::new();
    for t in &mut inputs {
        t.differs = t.p_value < level;
        if t.differs {
            let direction = match (t.failed_median, t.ok_median) {
                (Some(a), Some(b)) => format!(
                    " (median {} in the failed samples, {} in the others)",
                    crate::common::fmt_value(a),
                    crate::common::fmt_value(b)
                ),
                _ => String::new(),
            };
            notes.push(format!(
                "The failed samples' `{}` differs from the others'{direction}: {} p = {:.2e} \
                 < {:.2e}. The failures select on this input, so the statistics describe the \
                 successful samples only, a biased part of the study's input distribution.",
                t.path,
                if t.test == "ks" {
                    "Kolmogorov–Smirnov"
                } else {
                    "χ²"
                },
                t.p_value,
                level
            ));
        }
    }
    let exceeded = share > max_failed_share;
    if exceeded {
        notes.push(format!(
            "{failed} of {} samples failed (share {}), more than max_failed_share = {}: the \
             study is a failure.",
            samples.len(),
            crate::common::fmt_value(share),
            crate::common::fmt_value(max_failed_share)
        ));
    }
    Failures {
        failed,
        share,
        max_failed_share,
        exceeded,
        by_kind,
        inputs,
        notes,
    }
}

/// The χ² test of homogeneity of a choice's values between the failed and the other
/// samples (a 2 × k table; values seen in neither group drop out).
fn chi_square(path: &str, bad: &[String], ok: &[String]) -> InputTest {
    let mut values: Vec<&String> = bad.iter().chain(ok).collect();
    values.sort();
    values.dedup();
    let (na, nb) = (bad.len() as f64, ok.len() as f64);
    let n = na + nb;
    let mut chi2 = 0.0;
    for v in &values {
        let (a, b) = (
            bad.iter().filter(|x| x == v).count() as f64,
            ok.iter().filter(|x| x == v).count() as f64,
        );
        let col = a + b;
        for (obs, row) in [(a, na), (b, nb)] {
            let expected = row * col / n;
            chi2 += (obs - expected).powi(2) / expected;
        }
    }
    let dof = values.len().saturating_sub(1);
    let p_value = if dof == 0 {
        1.0
    } else {
        ChiSquared::new(dof as f64).map_or(1.0, |d| d.sf(chi2))
    };
    InputTest {
        path: path.to_string(),
        test: "chi_square",
        n_failed: bad.len(),
        n_ok: ok.len(),
        statistic: chi2,
        p_value,
        differs: false,
        failed_median: None,
        ok_median: None,
    }
}
