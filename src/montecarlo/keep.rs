//! Kept samples: after a study's samples have run, those its `keep` rules choose are run again
//! alone (the rerun of [`super::rerun_sample`]), each with a single run's files, into
//! `kept/sample_NNNN/` of the output folder, with `kept/kept.csv` saying which rule kept each.

use super::Error;
use super::output::{Manifest, cell_index};
use super::run::SampleRow;
use super::study::{Keep, Study};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The folder of the kept samples in the study's folder.
pub const KEPT: &str = "kept";

/// The ChaCha8 stream of the `i`-th rule of `keep`'s draws (no sample's: those are 0 … 10⁶).
pub fn keep_stream(i: usize) -> u64 {
    u64::MAX - i as u64
}

/// The samples `keep` chooses among `rows` (sample order), each with the indices of the rules
/// that chose it, in sample order. `Largest`, `Smallest` and `Nearest` rank the successful
/// samples with a value of their output (ties to the lower index); `Random(k)` draws k of the
/// successful samples without replacement: a partial Fisher–Yates shuffle of their indices,
/// position j swapped with one drawn uniformly from j … m − 1 (`random_range`), by ChaCha8
/// seeded with the study's seed on stream [`keep_stream`] of the rule's position.
pub fn kept_samples(
    manifest: &Manifest,
    rows: &[SampleRow],
    keep: &[Keep],
) -> Vec<(usize, Vec<usize>)> {
    let ok: Vec<&SampleRow> = rows.iter().filter(|r| !r.failed()).collect();
    let mut chosen: Vec<(usize, usize)> = Vec::new();
    for (i, rule) in keep.iter().enumerate() {
        let k = rule.k();
        let valued = |output: &str| -> Vec<(usize, f64)> {
            let Some(at) = cell_index(manifest, output) else {
                return Vec::new();
            };
            ok.iter()
                .filter_map(|r| Some((r.sample, r.number(at)?)))
                .collect()
        };
        let mut ranked = match rule {
            Keep::Largest { output, .. } => {
                let mut v = valued(output);
                v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
                v
            }
            Keep::Smallest { output, .. } => {
                let mut v = valued(output);
                v.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
                v
            }
            Keep::Nearest { output, target, .. } => {
                let mut v = valued(output);
                let off = |x: f64| (x - target).abs();
                v.sort_by(|a, b| off(a.1).total_cmp(&off(b.1)).then(a.0.cmp(&b.0)));
                v
            }
            Keep::Random { .. } => {
                let mut all: Vec<(usize, f64)> = ok.iter().map(|r| (r.sample, 0.0)).collect();
                let mut rng = ChaCha8Rng::seed_from_u64(manifest.seed);
                rng.set_stream(keep_stream(i));
                let m = all.len();
                for j in 0..k.min(m) {
                    let pick = rng.random_range(j..m);
                    all.swap(j, pick);
                }
                all
            }
        };
        ranked.truncate(k);
        chosen.extend(ranked.into_iter().map(|(s, _)| (s, i)));
    }
    chosen.sort();
    let mut out: Vec<(usize, Vec<usize>)> = Vec::new();
    for (s, i) in chosen {
        match out.last_mut() {
            Some((last, rules)) if *last == s => {
                if !rules.contains(&i) {
                    rules.push(i);
                }
            }
            _ => out.push((s, vec![i])),
        }
    }
    out
}

/// The folder name of kept sample `index`.
pub fn kept_folder(index: usize) -> String {
    format!("{KEPT}/sample_{index:04}")
}

/// The files of the kept samples of a finished study (its `manifest` and `rows`): each
/// chosen sample run again, on `pool`, its run's files under [`kept_folder`], and
/// `kept/kept.csv` (`sample,folder,keep`: the rules, as written in the study file, that chose
/// it). Empty without `keep`.
pub(crate) fn kept_files(
    study: &Study,
    manifest: &Manifest,
    rows: &[SampleRow],
    pool: &rayon::ThreadPool,
) -> Result<Vec<(String, Vec<u8>)>, Error> {
    use rayon::prelude::*;
    let keep = &study.file.keep;
    if keep.is_empty() {
        return Ok(Vec::new());
    }
    let chosen = kept_samples(manifest, rows, keep);
    let opts = super::McOptions {
        samples: Some(manifest.samples),
        seed: Some(manifest.seed),
        ..Default::default()
    };
    let runs = pool.install(|| {
        chosen
            .par_iter()
            .map(|(index, _)| {
                let (scene, run) = super::rerun_sample(study, &opts, *index)?;
                let files = crate::output::run_files(&scene, &run)?;
                Ok(files
                    .into_iter()
                    .map(|(name, bytes)| (format!("{}/{name}", kept_folder(*index)), bytes))
                    .collect::<Vec<_>>())
            })
            .collect::<Result<Vec<_>, Error>>()
    })?;
    let e = |e: &dyn std::fmt::Display| {
        Error::Output(crate::Error::Output {
            path: format!("{KEPT}/kept.csv"),
            message: e.to_string(),
        })
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["sample", "folder", "keep"])
        .map_err(|x| e(&x))?;
    for (index, rules) in &chosen {
        let why = rules
            .iter()
            .map(|&i| ron::to_string(&keep[i]).map_err(|x| e(&x)))
            .collect::<Result<Vec<_>, _>>()?
            .join("; ");
        w.write_record([index.to_string(), kept_folder(*index), why])
            .map_err(|x| e(&x))?;
    }
    let csv = w.into_inner().map_err(|x| e(&x))?;
    let mut files = vec![(format!("{KEPT}/kept.csv"), csv)];
    files.extend(runs.into_iter().flatten());
    Ok(files)
}
