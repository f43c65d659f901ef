//! The files of a finished run, all rendered from the rows in sample order, so a merge of
//! shards gives the same bytes as one run: `samples.csv`, `statistics.json`, the plots and
//! `manifest.json` (written last).

use super::convergence::{CONVERGENCE_CSV, CONVERGENCE_SVG, StopOutcome};
use super::dist::DesignRow;
use super::failure::{Failures, Outcome, failures};
use super::plots::render_plot;
use super::run::SampleRow;
use super::sensitivity::{RankCorrelation, SobolIndex, sobol_indices, spearman};
use super::stats::{KeyStats, key_stats, wilson95};
use super::study::{McPlot, Study, Target};
use super::traverse::{ReachWithin, TraverseSpec, numeric_keys, reach_within};
use super::{Error, McOutput};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What identifies a run: `manifest.json` and the journal's first line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The hopsim version that ran it.
    pub hopsim: String,
    /// The study's name.
    pub study: String,
    /// SHA-256 of the study file and of its base scene after overrides.
    pub study_sha256: String,
    /// The base scene file, as the study file names it (relative to the study file).
    pub base: String,
    /// The study file's fixed overrides of the base scene, `(path, RON value)`, in order
    /// (the command line's `--set` are in `study_sha256`).
    pub set: Vec<(String, String)>,
    /// The model's name (`analytic`, `reduced`, `engine`).
    pub model: String,
    /// The seed.
    pub seed: u64,
    /// All samples of the study (not only this shard's).
    pub samples: usize,
    /// (k, n): this is shard k of n; None for a whole run or a merge.
    pub shard: Option<(usize, usize)>,
    /// The varied paths, in order.
    pub vary: Vec<String>,
    /// Each varied path's distribution, in the order of `vary`.
    pub distributions: Vec<super::Dist>,
    /// The study's targets.
    pub targets: Vec<Target>,
    /// The study's plots.
    pub plots: Vec<McPlot>,
    /// A traverse study's options as run (absent for the landing models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traverse: Option<TraverseSpec>,
    /// The largest share of failed samples the study accepts (see
    /// [`super::DEFAULT_MAX_FAILED_SHARE`]).
    #[serde(default = "default_max_failed_share")]
    pub max_failed_share: f64,
    /// How the samples are drawn (absent for plain samples).
    #[serde(default, skip_serializing_if = "super::study::Design::is_plain")]
    pub design: super::study::Design,
    /// The study's stop rule (absent without one; `samples` is then the samples it ran).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<super::study::StopRule>,
}

fn default_max_failed_share() -> f64 {
    super::DEFAULT_MAX_FAILED_SHARE
}

impl Manifest {
    /// The manifest of a run of `study`.
    pub fn new(
        study: &Study,
        seed: u64,
        samples: usize,
        shard: Option<(usize, usize)>,
    ) -> Manifest {
        Manifest {
            hopsim: env!("CARGO_PKG_VERSION").to_string(),
            study: study.file.name.clone(),
            study_sha256: study.sha256.clone(),
            base: study.file.base.clone(),
            set: study.file.set.clone(),
            model: study.file.model.name().to_string(),
            seed,
            samples,
            shard,
            vary: study.file.vary.iter().map(|v| v.path.clone()).collect(),
            distributions: study.file.vary.iter().map(|v| v.dist.clone()).collect(),
            targets: study.file.targets.clone(),
            plots: study.file.plots.clone(),
            traverse: study.traverse.clone(),
            max_failed_share: study.file.max_failed_share,
            design: study.file.design,
            stop: study.file.stop.clone(),
        }
    }

    /// The numeric summary keys of a sample.
    pub fn keys(&self) -> &'static [&'static str] {
        numeric_keys(self.traverse.is_some())
    }

    /// Whether `samples.csv` has a `rest_pose` column: an engine landing study's.
    pub fn rest_pose(&self) -> bool {
        self.traverse.is_none() && self.model == crate::Model::Engine.name()
    }

    /// The columns of `samples.csv`.
    pub fn columns(&self) -> Vec<String> {
        let mut cols = vec!["sample".to_string(), "seed".to_string()];
        cols.extend(self.vary.iter().cloned());
        cols.extend(self.keys().iter().map(|k| k.to_string()));
        if self.traverse.is_some() {
            cols.push("reason".into());
        }
        if self.rest_pose() {
            cols.push("rest_pose".into());
        }
        cols.extend(["error".into(), "error_kind".into(), "error_field".into()]);
        cols
    }
}

/// A target's estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetStats {
    /// The target's name.
    pub name: String,
    /// Its key.
    pub key: String,
    /// Lower bound.
    pub from: f64,
    /// Upper bound.
    pub to: f64,
    /// Successful samples with a value of the key.
    pub n: usize,
    /// Of those, how many fall in [from, to].
    pub hits: usize,
    /// hits / n (None when n = 0).
    pub probability: Option<f64>,
    /// The Wilson score 95 % interval.
    pub ci95: Option<[f64; 2]>,
}

/// `statistics.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct Statistics {
    /// Samples run (this share's).
    pub samples: usize,
    /// Samples that failed; they count in no statistic.
    pub failed: usize,
    /// Per numeric summary key with a value in some successful sample, in the order of
    /// [`Manifest::keys`].
    pub keys: Vec<(String, KeyStats)>,
    /// Per target of the study.
    pub targets: Vec<TargetStats>,
    /// A traverse study's P(reach the goal within N hops), N = 1 … max_hops.
    pub reach_within_hops: Option<Vec<ReachWithin>>,
    /// An engine landing study's share of each rest pose among its rests.
    pub rest_poses: Option<Vec<PoseShare>>,
    /// The failures by kind, and whether they select on an input.
    pub failures: Failures,
    /// Which input drives each output.
    pub sensitivity: Sensitivity,
    /// Why a study with a stop rule stopped (None without one).
    pub stop: Option<StopOutcome>,
}

/// Pairs written as a JSON object, in their order.
#[derive(Debug, Clone, PartialEq)]
pub struct Ordered<T>(pub Vec<(String, T)>);

impl<T: Serialize> Serialize for Ordered<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

/// `statistics.json` `sensitivity`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    /// Per output key, per numeric varied input (not a `Choice` or a `Seed`): Spearman's
    /// rank correlation with its interval.
    pub rank_correlation: Ordered<Ordered<RankCorrelation>>,
    /// A variance-based design's indices (absent for plain samples).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sobol: Option<SobolStats>,
}

/// `statistics.json` `sensitivity.sobol`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolStats {
    /// Base samples N (the study has N (k + 2)).
    pub base_samples: usize,
    /// Bootstrap resamples of the intervals.
    pub bootstrap: usize,
    /// Per output key with a spread, per varied input: S_i and S_Ti.
    pub indices: Ordered<Ordered<SobolIndex>>,
}

/// One rest pose's share (`statistics.json` `rest_poses`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseShare {
    /// Its name (`rest_pose`).
    pub pose: &'static str,
    /// Successful samples that came to rest.
    pub n: usize,
    /// Of those, how many rest on this pose.
    pub hits: usize,
    /// hits / n (None when n = 0).
    pub probability: Option<f64>,
    /// The Wilson score 95 % interval.
    pub ci95: Option<[f64; 2]>,
}

impl Serialize for Statistics {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        struct Keys<'a>(&'a [(String, KeyStats)]);
        impl Serialize for Keys<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
            }
        }
        let mut st = s.serialize_struct("Statistics", 4)?;
        st.serialize_field("samples", &self.samples)?;
        st.serialize_field("failed", &self.failed)?;
        st.serialize_field("keys", &Keys(&self.keys))?;
        st.serialize_field("targets", &self.targets)?;
        if let Some(r) = &self.reach_within_hops {
            st.serialize_field("reach_within_hops", r)?;
        }
        if let Some(r) = &self.rest_poses {
            st.serialize_field("rest_poses", r)?;
        }
        st.serialize_field("failures", &self.failures)?;
        st.serialize_field("sensitivity", &self.sensitivity)?;
        if let Some(stop) = &self.stop {
            st.serialize_field("stop", stop)?;
        }
        st.end()
    }
}

/// A cell as a number: booleans 0/1, empty or RON text None.
pub fn number(cell: &str) -> Option<f64> {
    match cell {
        "true" => Some(1.0),
        "false" => Some(0.0),
        _ => cell.parse::<f64>().ok().filter(|x| x.is_finite()),
    }
}

/// Where column `name` is in [`SampleRow::cells`] (which lack `sample` and `seed`).
pub fn cell_index(manifest: &Manifest, name: &str) -> Option<usize> {
    manifest
        .columns()
        .iter()
        .position(|c| c == name)?
        .checked_sub(2)
}

/// The numeric values of column `name` over the successful rows, in sample order.
pub fn column_values(manifest: &Manifest, rows: &[SampleRow], name: &str) -> Option<Vec<f64>> {
    let at = cell_index(manifest, name)?;
    Some(
        rows.iter()
            .filter(|r| !r.failed())
            .filter_map(|r| r.number(at))
            .collect(),
    )
}

/// The rows whose inputs are independent draws of the study's distributions, those every
/// statistic and plot reads: all of them, or a variance-based design's A and B rows (its
/// A_B^i rows repeat their block's A and B draws).
pub(crate) fn independent<'a>(
    manifest: &Manifest,
    rows: &'a [SampleRow],
) -> std::borrow::Cow<'a, [SampleRow]> {
    match manifest.design.sobol() {
        None => std::borrow::Cow::Borrowed(rows),
        Some(_) => rows
            .iter()
            .filter(|r| {
                !matches!(
                    DesignRow::of(r.sample, manifest.vary.len()),
                    DesignRow::AB(..)
                )
            })
            .cloned()
            .collect(),
    }
}

/// The statistics of the rows.
pub fn statistics(manifest: &Manifest, all: &[SampleRow]) -> Statistics {
    use rayon::prelude::*;
    let rows = &independent(manifest, all)[..];
    let keys = manifest
        .keys()
        .par_iter()
        .filter_map(|k| {
            let values = column_values(manifest, rows, k)?;
            Some((k.to_string(), key_stats(&values)?))
        })
        .collect();
    let targets = manifest
        .targets
        .iter()
        .map(|t| {
            let values = column_values(manifest, rows, &t.key).unwrap_or_default();
            let hits = values.iter().filter(|&&x| t.from <= x && x <= t.to).count();
            let n = values.len();
            TargetStats {
                name: t.name.clone(),
                key: t.key.clone(),
                from: t.from,
                to: t.to,
                n,
                hits,
                probability: (n > 0).then(|| hits as f64 / n as f64),
                ci95: wilson95(hits, n),
            }
        })
        .collect();
    Statistics {
        samples: all.len(),
        failed: all.iter().filter(|r| r.failed()).count(),
        keys,
        targets,
        reach_within_hops: reach_within(manifest, rows),
        rest_poses: rest_poses(manifest, rows),
        failures: failures_of(manifest, all),
        sensitivity: Sensitivity {
            rank_correlation: rank_correlations(manifest, rows),
            sobol: sobol_of(manifest, all),
        },
        stop: super::convergence::stop_outcome(manifest, all),
    }
}

/// The varied inputs a rank correlation means something for: numbers (not a `Choice`'s
/// values, not a `Seed`, whose order says nothing of the scene it makes).
fn numeric_inputs(manifest: &Manifest) -> Vec<(usize, &String)> {
    manifest
        .vary
        .iter()
        .zip(&manifest.distributions)
        .enumerate()
        .filter(|(_, (_, d))| !matches!(d, super::Dist::Choice(_) | super::Dist::Seed))
        .map(|(i, (p, _))| (i, p))
        .collect()
}

/// Spearman's ρ of each output key with each numeric input, over the successful rows.
fn rank_correlations(manifest: &Manifest, rows: &[SampleRow]) -> Ordered<Ordered<RankCorrelation>> {
    use rayon::prelude::*;
    let inputs = numeric_inputs(manifest);
    let ok: Vec<&SampleRow> = rows.iter().filter(|r| !r.failed()).collect();
    let keys: Vec<_> = manifest
        .keys()
        .par_iter()
        .filter_map(|k| {
            let at = cell_index(manifest, k)?;
            let values: Vec<Option<f64>> = ok.iter().map(|r| r.number(at)).collect();
            values.iter().any(Option::is_some).then(|| {
                let per = inputs
                    .iter()
                    .map(|&(i, path)| {
                        let (x, y): (Vec<f64>, Vec<f64>) = ok
                            .iter()
                            .zip(&values)
                            .filter_map(|(r, v)| Some((r.number(i)?, (*v)?)))
                            .unzip();
                        (path.clone(), spearman(&x, &y))
                    })
                    .collect();
                (k.to_string(), Ordered(per))
            })
        })
        .collect();
    Ordered(keys)
}

/// A variance-based design's indices of each output key, from the blocks whose rows all
/// have it (a failed row drops its block for every key).
fn sobol_of(manifest: &Manifest, rows: &[SampleRow]) -> Option<SobolStats> {
    use rayon::prelude::*;
    let bootstrap = manifest.design.sobol()?;
    let k = manifest.vary.len();
    let block = k + 2;
    let n = manifest.samples / block;
    let indices = manifest
        .keys()
        .par_iter()
        .filter_map(|key| {
            let at = cell_index(manifest, key)?;
            let mut slots = vec![None; n * block];
            for r in rows.iter().filter(|r| r.sample < n * block) {
                slots[r.sample] = r.number(at);
            }
            let (mut f_a, mut f_b, mut f_ab) = (Vec::new(), Vec::new(), vec![Vec::new(); k]);
            // A shard's share may cut a block: only whole blocks count.
            for cells in slots.chunks(block) {
                let Some(cells) = cells.iter().copied().collect::<Option<Vec<f64>>>() else {
                    continue;
                };
                f_a.push(cells[0]);
                f_b.push(cells[1]);
                for (i, ab) in f_ab.iter_mut().enumerate() {
                    ab.push(cells[2 + i]);
                }
            }
            let found = sobol_indices(&f_a, &f_b, &f_ab, bootstrap, manifest.seed)?;
            Some((
                key.to_string(),
                Ordered(manifest.vary.iter().cloned().zip(found).collect()),
            ))
        })
        .collect();
    Some(SobolStats {
        base_samples: n,
        bootstrap,
        indices: Ordered(indices),
    })
}

/// The failure analysis of the rows.
fn failures_of(manifest: &Manifest, rows: &[SampleRow]) -> Failures {
    let vary = manifest.vary.len();
    let outcomes: Vec<Outcome> = rows
        .iter()
        .map(|r| Outcome {
            failure: r.failure(),
            inputs: &r.cells[..vary.min(r.cells.len())],
        })
        .collect();
    failures(
        &outcomes,
        &manifest.vary,
        &manifest.distributions,
        manifest.max_failed_share,
    )
}

/// Each rest pose's share of the successful samples that name one, with its Wilson interval.
fn rest_poses(manifest: &Manifest, rows: &[SampleRow]) -> Option<Vec<PoseShare>> {
    let at = cell_index(manifest, "rest_pose").filter(|_| manifest.rest_pose())?;
    let poses: Vec<&str> = rows
        .iter()
        .filter(|r| !r.failed())
        .map(|r| r.cells[at].as_str())
        .filter(|c| !c.is_empty())
        .collect();
    let n = poses.len();
    Some(
        crate::RestPose::ALL
            .iter()
            .map(|p| {
                let hits = poses.iter().filter(|&&c| c == p.name()).count();
                PoseShare {
                    pose: p.name(),
                    n,
                    hits,
                    probability: (n > 0).then(|| hits as f64 / n as f64),
                    ci95: wilson95(hits, n),
                }
            })
            .collect(),
    )
}

fn render_error(file: &str, e: impl std::fmt::Display) -> Error {
    Error::Output(crate::Error::Output {
        path: file.to_string(),
        message: e.to_string(),
    })
}

/// `samples.csv`: the header of [`Manifest::columns`], one row per sample in index order.
pub fn samples_csv(manifest: &Manifest, rows: &[SampleRow]) -> Result<String, Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let e = |e: csv::Error| render_error("samples.csv", e);
    w.write_record(manifest.columns()).map_err(e)?;
    for r in rows {
        let head = [r.sample.to_string(), r.seed.to_string()];
        w.write_record(head.iter().chain(&r.cells)).map_err(e)?;
    }
    let bytes = w.into_inner().map_err(|x| render_error("samples.csv", x))?;
    String::from_utf8(bytes).map_err(|x| render_error("samples.csv", x))
}

/// Renders every output of the rows and, with `out`, writes them there as the whole content
/// of the folder ([`crate::output::write_folder`]: together or not at all), with the journal
/// of the rows in sample order, after all have been rendered.
pub fn finish(
    manifest: &Manifest,
    rows: Vec<SampleRow>,
    out: Option<&Path>,
) -> Result<McOutput, Error> {
    finish_with(manifest, rows, out, None, Vec::new())
}

/// [`finish`], the page's command that reruns a sample naming `study_file` (None: a merge,
/// which has only the shards' folders), and the kept samples' files.
pub(super) fn finish_with(
    manifest: &Manifest,
    rows: Vec<SampleRow>,
    out: Option<&Path>,
    study_file: Option<&str>,
    kept: Vec<(String, Vec<u8>)>,
) -> Result<McOutput, Error> {
    use rayon::prelude::*;
    // Statistics, table and plots in parallel; each is a pure function of the rows.
    // Statistics and table in parallel, then the plots (which may draw the statistics).
    let (statistics, samples_csv) = rayon::join(
        || statistics(manifest, &rows),
        || samples_csv(manifest, &rows),
    );
    let samples_csv = samples_csv?;
    let convergence = super::convergence::convergence(manifest, &rows);
    let convergence_csv = super::convergence::convergence_csv(&convergence)?;
    let convergence_svg = super::plots::convergence_svg(&convergence)?;
    let independent_rows = independent(manifest, &rows);
    let plots = manifest
        .plots
        .par_iter()
        .map(|p| {
            let svg = render_plot(p, manifest, &independent_rows, &statistics)?;
            Ok((p.file.clone(), svg))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let page = super::page::study_page(manifest, &rows, study_file)?;
    let statistics_json = pretty(&statistics, "statistics.json")?;
    let manifest_json = pretty(manifest, "manifest.json")?;
    let mut files = Vec::new();
    if let Some(dir) = out {
        let journal = super::run::journal_text(manifest, &rows)?;
        let mut all: Vec<(String, Vec<u8>)> = vec![
            ("samples.csv".into(), samples_csv.clone().into_bytes()),
            (
                "statistics.json".into(),
                statistics_json.clone().into_bytes(),
            ),
        ];
        all.push((CONVERGENCE_CSV.into(), convergence_csv.clone().into_bytes()));
        all.push((CONVERGENCE_SVG.into(), convergence_svg.into_bytes()));
        all.extend(plots.into_iter().map(|(f, svg)| (f, svg.into_bytes())));
        all.push((super::page::PAGE.into(), page.into_bytes()));
        all.extend(kept);
        all.push(("manifest.json".into(), manifest_json.clone().into_bytes()));
        all.push((super::run::JOURNAL.into(), journal.into_bytes()));
        files = crate::output::write_folder(dir, &all)?;
    }
    Ok(McOutput {
        samples_csv,
        statistics_json,
        manifest_json,
        statistics,
        manifest: manifest.clone(),
        rows,
        convergence,
        convergence_csv,
        files,
    })
}

/// Pretty JSON and a final newline (serde_json writes f64 in shortest round-trip form).
fn pretty<T: Serialize>(value: &T, file: &str) -> Result<String, Error> {
    serde_json::to_string_pretty(value)
        .map(|s| s + "\n")
        .map_err(|e| render_error(file, e))
}

/// The terminal table of the statistics and targets.
pub fn table(stats: &Statistics) -> String {
    use crate::common::fmt_value;
    let mut t = format!(
        "{} samples, {} failed\n{:<32} {:>11} {:>25} {:>11} {:>11} {:>11} {:>11}\n",
        stats.samples, stats.failed, "key", "mean", "mean 95 % CI", "sd", "p05", "p50", "p95"
    );
    for (k, s) in &stats.keys {
        let ci = s
            .mean_ci95
            .map(|[a, b]| format!("[{}, {}]", fmt_value(a), fmt_value(b)))
            .unwrap_or_default();
        t.push_str(&format!(
            "{k:<32} {:>11} {ci:>25} {:>11} {:>11} {:>11} {:>11}\n",
            fmt_value(s.mean),
            fmt_value(s.sd),
            fmt_value(s.p05),
            fmt_value(s.p50),
            fmt_value(s.p95)
        ));
    }
    // A proportion's line: hits/n = p, its Wilson interval.
    let proportion = |hits: usize, n: usize, p: Option<f64>, ci: Option<[f64; 2]>| {
        let p = p.map(fmt_value).unwrap_or_else(|| "-".into());
        let ci = ci
            .map(|[a, b]| format!("[{}, {}]", fmt_value(a), fmt_value(b)))
            .unwrap_or_default();
        format!("{hits}/{n} = {p}, Wilson 95 % {ci}\n")
    };
    for g in &stats.targets {
        t.push_str(&format!(
            "target {} ({} in [{}, {}]): {}",
            g.name,
            g.key,
            fmt_value(g.from),
            fmt_value(g.to),
            proportion(g.hits, g.n, g.probability, g.ci95)
        ));
    }
    for r in stats.rest_poses.iter().flatten() {
        t.push_str(&format!(
            "rest pose {}: {}",
            r.pose,
            proportion(r.hits, r.n, r.probability, r.ci95)
        ));
    }
    for r in stats.reach_within_hops.iter().flatten() {
        t.push_str(&format!(
            "reach within {} hops: {}",
            r.hops,
            proportion(r.hits, r.n, r.probability, r.ci95)
        ));
    }
    for k in &stats.failures.by_kind {
        let field = k
            .field
            .as_ref()
            .map(|f| format!(" ({f})"))
            .unwrap_or_default();
        t.push_str(&format!("failed: {} {}{field}\n", k.count, k.kind));
    }
    for note in &stats.failures.notes {
        t.push_str(note);
        t.push('\n');
    }
    t
}
