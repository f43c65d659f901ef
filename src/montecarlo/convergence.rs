//! The convergence of a study's statistics (`convergence.csv`): every statistic
//! `statistics.json` gives with an interval — each key's mean and median, each target's, rest
//! pose's and reach-within-N's probability — recomputed over the first n samples, at a ladder
//! of n that ends at the study's own N, where each value is the one `statistics.json` holds.

use super::Error;
use super::output::{Manifest, cell_index, independent};
use super::run::SampleRow;
use super::stats::{sorted_stats, wilson95};
use serde::Serialize;

/// Every n up to here is on the ladder; above it n grows by a tenth at each step.
pub const LADDER_DENSE: usize = 50;

/// The statistic names of `convergence.csv`'s `statistic` column: a key's mean (Student-t
/// interval), a key's median (order-statistic interval), a share (Wilson interval).
pub const STATISTICS: [&str; 3] = ["mean", "p50", "probability"];

/// One row of `convergence.csv`: a statistic of `output` over the first `n` samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergencePoint {
    /// A summary key (`rest_x_m`), or a share: `target:NAME`, `rest_pose:POSE`,
    /// `reach_within_hops:N`.
    pub output: String,
    /// One of [`STATISTICS`].
    pub statistic: &'static str,
    /// Samples counted, failed ones included (in a Sobol design, its A and B rows).
    pub n: usize,
    /// The estimate over them.
    pub estimate: f64,
    /// Its 95 % interval (None where `statistics.json` has none: a mean of one value, a
    /// median of fewer than six).
    pub ci95: Option<[f64; 2]>,
}

/// The n at which the statistics are recomputed for `total` samples: 1 … 50, then each n
/// the last plus a tenth of it (rounded up), and always `total` last.
pub fn ladder(total: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (1..=LADDER_DENSE.min(total)).collect();
    let mut n = LADDER_DENSE;
    while n < total {
        n = (n + n.div_ceil(10)).min(total);
        out.push(n);
    }
    out
}

/// A key's mean and median over the first n rows, at each n of `ladder` with a value.
fn key_series(key: &str, at: usize, rows: &[SampleRow], ladder: &[usize]) -> Vec<ConvergencePoint> {
    let (mut values, mut sorted, mut fresh) = (Vec::new(), Vec::<f64>::new(), Vec::new());
    let mut out = Vec::new();
    let mut steps = ladder.iter().peekable();
    for (i, r) in rows.iter().enumerate() {
        if !r.failed()
            && let Some(x) = r.number(at)
        {
            values.push(x);
            fresh.push(x);
        }
        if steps.next_if_eq(&&(i + 1)).is_none() || values.is_empty() {
            continue;
        }
        // The sorted values so far: the new ones sorted and merged in (a total order, so
        // the same sequence a sort of all of them gives).
        fresh.sort_by(f64::total_cmp);
        let mut merged = Vec::with_capacity(sorted.len() + fresh.len());
        let (mut a, mut b) = (sorted.iter().peekable(), fresh.drain(..).peekable());
        while let (Some(x), Some(y)) = (a.peek(), b.peek()) {
            if x.total_cmp(y).is_le() {
                merged.extend(a.next().copied());
            } else {
                merged.extend(b.next());
            }
        }
        merged.extend(a.copied());
        merged.extend(b);
        sorted = merged;
        let s = sorted_stats(&values, &sorted);
        let point = |statistic, estimate, ci95| ConvergencePoint {
            output: key.to_string(),
            statistic,
            n: i + 1,
            estimate,
            ci95,
        };
        out.push(point("mean", s.mean, s.mean_ci95));
        out.push(point("p50", s.p50, s.p50_ci95));
    }
    out
}

/// A share's probability over the first n rows: `hit` says whether a row counts (Some) and
/// whether it is a hit.
fn share_series(
    output: String,
    rows: &[SampleRow],
    ladder: &[usize],
    hit: impl Fn(&SampleRow) -> Option<bool>,
) -> Vec<ConvergencePoint> {
    let (mut n, mut hits) = (0, 0);
    let mut out = Vec::new();
    let mut steps = ladder.iter().peekable();
    for (i, r) in rows.iter().enumerate() {
        if let Some(h) = hit(r).filter(|_| !r.failed()) {
            n += 1;
            hits += usize::from(h);
        }
        if steps.next_if_eq(&&(i + 1)).is_some() && n > 0 {
            out.push(ConvergencePoint {
                output: output.clone(),
                statistic: "probability",
                n: i + 1,
                estimate: hits as f64 / n as f64,
                ci95: wilson95(hits, n),
            });
        }
    }
    out
}

/// The outputs whose statistics converge, in the order of `statistics.json`: the keys, then
/// the targets, the rest poses and the reach-within-N shares.
pub fn outputs(manifest: &Manifest) -> Vec<(String, &'static str)> {
    let mut out: Vec<(String, &'static str)> = Vec::new();
    for k in manifest.keys() {
        out.push((k.to_string(), "mean"));
        out.push((k.to_string(), "p50"));
    }
    for t in &manifest.targets {
        out.push((format!("target:{}", t.name), "probability"));
    }
    if manifest.rest_pose() {
        for p in crate::RestPose::ALL {
            out.push((format!("rest_pose:{}", p.name()), "probability"));
        }
    }
    if let Some(spec) = &manifest.traverse {
        for h in 1..=spec.max_hops {
            out.push((format!("reach_within_hops:{h}"), "probability"));
        }
    }
    out
}

/// The series of one output (a key's mean and median, or a share) over `rows` at `ladder`;
/// empty when the study has no such output.
fn series(
    manifest: &Manifest,
    output: &str,
    rows: &[SampleRow],
    ladder: &[usize],
) -> Vec<ConvergencePoint> {
    let number = |name: &str| cell_index(manifest, name);
    if let Some(name) = output.strip_prefix("target:") {
        let Some(t) = manifest.targets.iter().find(|t| t.name == name) else {
            return Vec::new();
        };
        let Some(at) = number(&t.key) else {
            return Vec::new();
        };
        return share_series(output.into(), rows, ladder, |r| {
            r.number(at).map(|x| t.from <= x && x <= t.to)
        });
    }
    if let Some(pose) = output.strip_prefix("rest_pose:") {
        let Some(at) = number("rest_pose").filter(|_| manifest.rest_pose()) else {
            return Vec::new();
        };
        return share_series(output.into(), rows, ladder, |r| {
            let cell = r.cells[at].as_str();
            (!cell.is_empty()).then_some(cell == pose)
        });
    }
    if let Some(hops) = output.strip_prefix("reach_within_hops:") {
        let (Some(k), Some(reached), Some(at)) = (
            hops.parse::<usize>().ok(),
            number("reached"),
            number("hops"),
        ) else {
            return Vec::new();
        };
        return share_series(output.into(), rows, ladder, |r| {
            Some(r.number(reached)? == 1.0 && r.number(at)? <= k as f64)
        });
    }
    match number(output).filter(|_| manifest.keys().contains(&output)) {
        Some(at) => key_series(output, at, rows, ladder),
        None => Vec::new(),
    }
}

/// Every statistic with an interval (each key's mean and median, each share) at each n of
/// [`ladder`] over the rows (sample order) that `statistics.json` reads.
pub fn convergence(manifest: &Manifest, all: &[SampleRow]) -> Vec<ConvergencePoint> {
    use rayon::prelude::*;
    let rows = &independent(manifest, all)[..];
    let steps = ladder(rows.len());
    let mut names: Vec<String> = outputs(manifest).into_iter().map(|(o, _)| o).collect();
    names.dedup();
    names
        .par_iter()
        .flat_map_iter(|o| series(manifest, o, rows, &steps))
        .collect()
}

/// `statistic` of `output` over all the rows: the last point of its convergence, None when
/// no sample has a value.
pub fn final_point(
    manifest: &Manifest,
    all: &[SampleRow],
    output: &str,
    statistic: &str,
) -> Option<ConvergencePoint> {
    let rows = &independent(manifest, all)[..];
    series(manifest, output, rows, &[rows.len()])
        .into_iter()
        .find(|p| p.statistic == statistic)
}

/// `convergence.csv`: `output,statistic,n,estimate,low,high`, numbers in shortest round-trip
/// form, the interval's cells empty where it has none.
pub fn convergence_csv(points: &[ConvergencePoint]) -> Result<String, Error> {
    let e = |e: &dyn std::fmt::Display| {
        Error::Output(crate::Error::Output {
            path: CONVERGENCE_CSV.into(),
            message: e.to_string(),
        })
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["output", "statistic", "n", "estimate", "low", "high"])
        .map_err(|x| e(&x))?;
    for p in points {
        let (low, high) = p.ci95.map_or((String::new(), String::new()), |[a, b]| {
            (crate::common::short(a), crate::common::short(b))
        });
        w.write_record([
            p.output.as_str(),
            p.statistic,
            &p.n.to_string(),
            &crate::common::short(p.estimate),
            &low,
            &high,
        ])
        .map_err(|x| e(&x))?;
    }
    let bytes = w.into_inner().map_err(|x| e(&x))?;
    String::from_utf8(bytes).map_err(|x| e(&x))
}

/// The table's file name in the study folder.
pub const CONVERGENCE_CSV: &str = "convergence.csv";
/// The plot's file name (a study's own plots may already be called `convergence.svg`).
pub const CONVERGENCE_SVG: &str = "convergence_panels.svg";

/// Why a study with a stop rule stopped (`statistics.json` `stop`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StopOutcome {
    /// The rule's output.
    pub output: String,
    /// The rule's statistic.
    pub statistic: String,
    /// The rule's width.
    pub width: f64,
    /// The interval's width over the samples run (None when it has none).
    pub width_reached: Option<f64>,
    /// The samples run.
    pub samples: usize,
    /// `width` (the interval is narrower than the rule's width) or `max_samples` (the study
    /// ran its `samples`, its cap, without).
    pub stopped_by: &'static str,
}

/// The width of the rule's interval over `rows` (None before it has one).
pub(crate) fn reached_width(
    manifest: &Manifest,
    rows: &[SampleRow],
    rule: &super::StopRule,
) -> Option<f64> {
    let (output, statistic, _) = rule.width();
    final_point(manifest, rows, output, statistic)?
        .ci95
        .map(|[lo, hi]| hi - lo)
}

/// Whether the rule stops a study after `rows`.
pub(crate) fn narrow_enough(
    manifest: &Manifest,
    rows: &[SampleRow],
    rule: &super::StopRule,
) -> bool {
    reached_width(manifest, rows, rule).is_some_and(|w| w < rule.width().2)
}

/// The outcome of a finished study's stop rule, None without one.
pub fn stop_outcome(manifest: &Manifest, rows: &[SampleRow]) -> Option<StopOutcome> {
    let rule = manifest.stop.as_ref()?;
    let (output, statistic, width) = rule.width();
    Some(StopOutcome {
        output: output.to_string(),
        statistic: statistic.to_string(),
        width,
        width_reached: reached_width(manifest, rows, rule),
        samples: rows.len(),
        stopped_by: if narrow_enough(manifest, rows, rule) {
            "width"
        } else {
            "max_samples"
        },
    })
}
