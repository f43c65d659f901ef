//! `hopsim merge`: the shards of one study joined into the outputs of the unsharded run.

use super::output::{Manifest, finish};
use super::run::{SampleRow, shard_range};
use super::{Error, McOutput};
use std::path::{Path, PathBuf};

fn read(dir: &Path, name: &str) -> Result<String, Error> {
    let path = dir.join(name);
    std::fs::read_to_string(&path).map_err(|e| {
        Error::Merge(format!(
            "{}: {e} (is this a finished shard's folder?)",
            path.display()
        ))
    })
}

/// One shard's manifest and rows, as its folder holds them.
fn read_shard(dir: &Path) -> Result<(Manifest, Vec<SampleRow>), Error> {
    let manifest: Manifest = serde_json::from_str(&read(dir, "manifest.json")?)
        .map_err(|e| Error::Merge(format!("{}: {e}", dir.join("manifest.json").display())))?;
    let text = read(dir, "samples.csv")?;
    let path = dir.join("samples.csv");
    let bad = |m: String| Error::Merge(format!("{}: {m}", path.display()));
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    if header != manifest.columns() {
        return Err(bad(
            "its columns are not those its manifest.json names".into()
        ));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        let field = |i: usize| record.get(i).unwrap_or_default();
        let line = record.position().map_or(0, |p| p.line());
        let sample = field(0)
            .parse()
            .map_err(|_| bad(format!("line {line}: bad sample index")))?;
        let seed = field(1)
            .parse()
            .map_err(|_| bad(format!("line {line}: bad seed")))?;
        rows.push(SampleRow::new(
            sample,
            seed,
            record.iter().skip(2).map(str::to_string).collect(),
        ));
    }
    Ok((manifest, rows))
}

/// Joins the shards in `shard_dirs` (any order) into the outputs of the unsharded run,
/// written into `out`. Refuses shards of different studies, seeds, sample counts, shard
/// counts or hopsim versions, a missing shard, a duplicated one, and an incomplete one.
pub fn merge(out: &Path, shard_dirs: &[PathBuf]) -> Result<McOutput, Error> {
    let mut shards = Vec::with_capacity(shard_dirs.len());
    for dir in shard_dirs {
        shards.push((dir, read_shard(dir)?));
    }
    let Some((first_dir, (first, _))) = shards.first() else {
        return Err(Error::Merge("no shard folders given".into()));
    };
    let Some((_, n)) = first.shard else {
        return Err(Error::Merge(format!(
            "{} is a whole run, not a shard",
            first_dir.display()
        )));
    };
    let mut seen: Vec<Option<&PathBuf>> = vec![None; n];
    for (dir, (m, rows)) in &shards {
        let differs = |what: &str, a: &dyn std::fmt::Display, b: &dyn std::fmt::Display| {
            Error::Merge(format!(
                "{} has {what} {a} but {} has {b}: they are not shards of one run",
                dir.display(),
                first_dir.display()
            ))
        };
        if m.hopsim != first.hopsim {
            return Err(differs("hopsim version", &m.hopsim, &first.hopsim));
        }
        if m.study_sha256 != first.study_sha256 || m.study != first.study {
            return Err(differs(
                "study",
                &format!("`{}` (sha256 {})", m.study, m.study_sha256),
                &format!("`{}` (sha256 {})", first.study, first.study_sha256),
            ));
        }
        if m.seed != first.seed {
            return Err(differs("seed", &m.seed, &first.seed));
        }
        if m.samples != first.samples {
            return Err(differs("samples", &m.samples, &first.samples));
        }
        let Some((k, nk)) = m.shard else {
            return Err(Error::Merge(format!(
                "{} is a whole run, not a shard",
                dir.display()
            )));
        };
        if nk != n {
            return Err(differs("shard count", &nk, &n));
        }
        if let Some(other) = seen[k - 1].replace(dir) {
            return Err(Error::Merge(format!(
                "shard {k}/{n} is given twice: {} and {}",
                other.display(),
                dir.display()
            )));
        }
        let want: Vec<usize> = shard_range(m.samples, m.shard).collect();
        if rows.iter().map(|r| r.sample).ne(want.iter().copied()) {
            return Err(Error::Merge(format!(
                "{}: shard {k}/{n} should hold samples {}..{} in order; it holds {} rows",
                dir.display(),
                want.first().copied().unwrap_or(0),
                want.last().map_or(0, |l| l + 1),
                rows.len()
            )));
        }
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| format!("{}/{n}", k + 1))
        .collect();
    if !missing.is_empty() {
        return Err(Error::Merge(format!(
            "missing shard(s) {}",
            missing.join(", ")
        )));
    }
    let mut manifest = first.clone();
    manifest.shard = None;
    let mut rows: Vec<SampleRow> = shards.into_iter().flat_map(|(_, (_, rows))| rows).collect();
    rows.sort_by_key(|r| r.sample);
    finish(&manifest, rows, Some(out))
}
