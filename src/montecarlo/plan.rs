//! Planning under uncertainty: the aim of the flywheel speed that maximizes the probability
//! of coming to rest inside [A, B], the study's spread kept around each candidate aim.
//!
//! Every candidate runs the same sample indices with the same seed, so all draws but the
//! flywheel's are equal across candidates and the flywheel's differ by the aim alone (common
//! random numbers, see [`super::Dist::recentred`]): the comparison sees the aim, not noise.

use super::output::column_values;
use super::study::{Study, scene_with};
use super::{Error, McOptions, run, wilson95};
use crate::Model;
use crate::scene::Override;
use std::sync::atomic::AtomicBool;

const FLYWHEEL: &str = "maneuver.flywheel_rpm";

/// One candidate aim and its estimate.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// rpm, the aim.
    pub flywheel_rpm: f64,
    /// Successful samples with a value of the key.
    pub n: usize,
    /// Samples at rest inside [from, to].
    pub hits: usize,
    /// hits / n.
    pub probability: f64,
    /// Wilson score 95 % interval.
    pub ci95: Option<[f64; 2]>,
}

/// The chosen aim and every candidate tried.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AimPlan {
    /// The summary key the region bounds.
    pub key: String,
    /// Lower bound.
    pub from: f64,
    /// Upper bound.
    pub to: f64,
    /// Samples per candidate.
    pub samples: usize,
    /// The best candidate (the middle one of a tie).
    pub best: Candidate,
    /// Every candidate, by increasing aim.
    pub candidates: Vec<Candidate>,
}

/// The study with its flywheel speed aimed at `aim`: its distribution recentred, or the
/// base scene's fixed speed replaced.
fn aimed(study: &Study, aim: f64) -> Result<Study, Error> {
    let mut s = study.clone();
    match s.file.vary.iter_mut().find(|v| v.path == FLYWHEEL) {
        Some(v) => {
            v.dist = v.dist.recentred(aim).ok_or_else(|| Error::Study {
                origin: study.origin.clone(),
                message: format!(
                    "{FLYWHEEL}: planning needs a numeric distribution, not {:?}",
                    v.dist
                ),
            })?;
        }
        None => {
            s.base = scene_with(
                &study.base,
                &[Override::number(FLYWHEEL, aim)],
                &study.origin,
            )?
        }
    }
    Ok(s)
}

/// The aim of `maneuver.flywheel_rpm` that maximizes P(from ≤ key ≤ to).
///
/// `key` defaults to the study's first target's, else `rest_x_m` for the engine and
/// `range_flat_m` for the other models. A pilot run at the study's own aim gives the key's
/// mean m₀; as distances grow with ω_f², the `candidates` aims ω₀ √(d/m₀) for d evenly from
/// 0.8 A to 1.2 B are tried, then as many again between the neighbours of the best.
/// `progress(done, total)` counts samples over all candidates.
pub fn plan_aim(
    study: &Study,
    key: Option<&str>,
    (from, to): (f64, f64),
    opts: &McOptions,
    candidates: usize,
    progress: &dyn Fn(usize, usize),
    cancel: &AtomicBool,
) -> Result<AimPlan, Error> {
    let Some(model) = study.file.model.landing() else {
        return Err(Error::Options(format!(
            "{}: plan aims one landing's flywheel speed; a traverse study plans its own hops",
            study.origin
        )));
    };
    let key = key
        .map(str::to_string)
        .or_else(|| study.file.targets.first().map(|t| t.key.clone()))
        .unwrap_or_else(|| match model {
            Model::Engine => "rest_x_m".into(),
            _ => "range_flat_m".into(),
        });
    if !(from.is_finite() && to.is_finite() && 0.0 < from && from < to) || candidates < 2 {
        return Err(Error::Options(format!(
            "plan needs 0 < --target-from < --target-to and ≥ 2 candidates, not [{from}, {to}], {candidates}"
        )));
    }
    let aim0 = match study.file.vary.iter().find(|v| v.path == FLYWHEEL) {
        Some(v) => v.dist.centre(),
        None => Some(study.base.maneuver.flywheel_rpm),
    }
    .filter(|a| *a > 0.0)
    .ok_or_else(|| Error::Options(format!("{FLYWHEEL} needs a positive centre to plan from")))?;
    let samples = opts.samples.unwrap_or(study.file.samples);
    let total = samples * (1 + candidates + candidates);
    let mut done = 0;
    let mut eval = |aim: f64| -> Result<(Candidate, f64), Error> {
        let opts = McOptions {
            shard: None,
            resume: false,
            fail_fast: false,
            ..opts.clone()
        };
        let base = done;
        let out = run::run_montecarlo(
            &aimed(study, aim)?,
            &opts,
            None,
            &|d, _| progress(base + d, total),
            cancel,
        )?;
        done += samples;
        let values = column_values(&out.manifest, &out.rows, &key).unwrap_or_default();
        let hits = values.iter().filter(|&&x| from <= x && x <= to).count();
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n.max(1) as f64;
        let candidate = Candidate {
            flywheel_rpm: aim,
            n,
            hits,
            probability: hits as f64 / n.max(1) as f64,
            ci95: wilson95(hits, n),
        };
        Ok((candidate, mean))
    };
    let (_, m0) = eval(aim0)?;
    if m0.is_nan() || m0 <= 0.0 {
        return Err(Error::Options(format!(
            "the mean of `{key}` at {aim0} rpm is {m0}: planning needs a key that grows with the flywheel speed"
        )));
    }
    let aim_for = |d: f64| aim0 * (d / m0).sqrt();
    let (lo, hi) = (aim_for(0.8 * from), aim_for(1.2 * to));
    let grid =
        |a: f64, b: f64, k: usize| (0..k).map(move |i| a + (b - a) * i as f64 / (k - 1) as f64);
    let mut tried = Vec::new();
    for aim in grid(lo, hi, candidates) {
        tried.push(eval(aim)?.0);
    }
    let best = best_index(&tried);
    let step = (hi - lo) / (candidates - 1) as f64;
    let centre = tried[best].flywheel_rpm;
    for aim in grid(centre - step, centre + step, candidates + 2)
        .skip(1)
        .take(candidates)
    {
        if aim > 0.0 && (aim - centre).abs() > 1e-9 * centre {
            tried.push(eval(aim)?.0);
        }
    }
    tried.sort_by(|a, b| a.flywheel_rpm.total_cmp(&b.flywheel_rpm));
    let best = tried[best_index(&tried)].clone();
    Ok(AimPlan {
        key,
        from,
        to,
        samples,
        best,
        candidates: tried,
    })
}

/// The candidate with the most hits; of several, the middle one.
fn best_index(c: &[Candidate]) -> usize {
    let most = c.iter().map(|c| c.hits).max().unwrap_or(0);
    let tied: Vec<usize> = (0..c.len()).filter(|&i| c[i].hits == most).collect();
    tied[tied.len() / 2]
}
