//! `hopsim merge`: the shards of one study joined into the outputs of the unsharded run.
//!
//! A shard's folder is untrusted input: its manifest is checked field by field
//! ([`Manifest::check`]) before anything is sized from it, and every row of its `samples.csv`
//! cell by cell ([`Manifest::check_row`]), each error with the file, the line and the column.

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

/// One shard's manifest and rows, as its folder holds them, each checked.
fn read_shard(dir: &Path) -> Result<(Manifest, Vec<SampleRow>), Error> {
    let manifest_path = dir.join("manifest.json");
    let bad_manifest =
        |m: &dyn std::fmt::Display| Error::Merge(format!("{}: {m}", manifest_path.display()));
    let manifest: Manifest =
        serde_json::from_str(&read(dir, "manifest.json")?).map_err(|e| bad_manifest(&e))?;
    manifest.check().map_err(|e| bad_manifest(&e))?;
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
    let columns = manifest.columns();
    if header != columns {
        return Err(bad(format!(
            "line 1: its columns are not those its manifest.json names ({})",
            columns.join(",")
        )));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line());
        let field = |i: usize| record.get(i).unwrap_or_default();
        let sample = field(0).parse().map_err(|_| {
            bad(format!(
                "line {line}, column `sample`: `{}` is not a sample index",
                field(0)
            ))
        })?;
        let seed = field(1).parse().map_err(|_| {
            bad(format!(
                "line {line}, column `seed`: `{}` is not a seed",
                field(1)
            ))
        })?;
        let row = SampleRow::new(
            sample,
            seed,
            record.iter().skip(2).map(str::to_string).collect(),
        );
        manifest
            .check_row(&row)
            .map_err(|e| bad(format!("line {line}, {e}")))?;
        rows.push(row);
    }
    Ok((manifest, rows))
}

/// `path` made absolute with its links resolved as far as it exists (a missing output folder
/// is compared by the path it would have).
fn resolved(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut tail = Vec::new();
    let mut head = absolute.as_path();
    loop {
        if let Ok(real) = std::fs::canonicalize(head) {
            return tail.iter().rev().fold(real, |p, c| p.join(c));
        }
        match (head.parent(), head.file_name()) {
            (Some(parent), Some(name)) => {
                tail.push(name.to_os_string());
                head = parent;
            }
            _ => return absolute,
        }
    }
}

/// The manifest's fields, for naming the first in which two shards differ.
fn fields(m: &Manifest) -> serde_json::Map<String, serde_json::Value> {
    match serde_json::to_value(m) {
        Ok(serde_json::Value::Object(map)) => map,
        _ => serde_json::Map::new(),
    }
}

/// Joins the shards in `shard_dirs` (any order) into the outputs of the unsharded run,
/// written into `out` as one whole run (see [`crate::output::write_folder`]). Refuses shards of
/// different studies, seeds, sample counts, shard counts or hopsim versions (any manifest
/// field but `shard` that differs), a missing shard, a duplicated one, an incomplete one, a
/// manifest field or a cell out of range, and an `out` that is one of the shards or inside one.
pub fn merge(out: &Path, shard_dirs: &[PathBuf]) -> Result<McOutput, Error> {
    let target = resolved(out);
    for dir in shard_dirs {
        if target.starts_with(resolved(dir)) {
            return Err(Error::Merge(format!(
                "--out {} is the shard folder {} or inside it: the merge would replace a shard",
                out.display(),
                dir.display()
            )));
        }
    }
    crate::output::check_folder(out)?;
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
    // n ≤ samples ≤ MAX_SAMPLES: checked with the manifest.
    let mut seen: Vec<Option<&PathBuf>> = vec![None; n];
    let unsharded = |m: &Manifest| Manifest {
        shard: None,
        ..m.clone()
    };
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
        if unsharded(m) != unsharded(first) {
            let (a, b) = (fields(m), fields(first));
            let field = a
                .iter()
                .find(|(k, v)| *k != "shard" && b.get(*k) != Some(v))
                .map_or("?", |(k, _)| k.as_str());
            return Err(Error::Merge(format!(
                "{}: manifest.json differs from {}'s in `{field}`: they are not shards of one run",
                dir.display(),
                first_dir.display()
            )));
        }
        if let Some(other) = seen[k - 1].replace(dir) {
            return Err(Error::Merge(format!(
                "shard {k}/{n} is given twice: {} and {}",
                other.display(),
                dir.display()
            )));
        }
        let want = shard_range(m.samples, m.shard);
        if rows.iter().map(|r| r.sample).ne(want.clone()) {
            return Err(Error::Merge(format!(
                "{}: shard {k}/{n} should hold samples {}..{} in order; it holds {} rows",
                dir.display(),
                want.start,
                want.end,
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
