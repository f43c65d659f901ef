//! The study's page (`replay.html` in its folder): the samples' rest points (or any two keys)
//! as a scatter over the study's targets, each sample's values on a click and the command
//! that reruns it alone with all of a single run's outputs (`hopsim montecarlo … --rerun N`).
//! The page holds `samples.csv`'s cells as written, nothing recomputed.

use super::Error;
use super::output::Manifest;
use super::run::SampleRow;
use super::study::Target;
use serde::Serialize;

/// The page's file name in the study's folder.
pub const PAGE: &str = "replay.html";

const SCRIPT: &str = include_str!("../../assets/replay/study.js");

/// The most samples the page holds (the first, by index): a page of a million samples would
/// weigh a gigabyte; `samples.csv` holds them all.
pub const PAGE_SAMPLES: usize = 20_000;

#[derive(Serialize)]
struct StudyData<'a> {
    format: u32,
    kind: &'static str,
    study: &'a str,
    model: &'a str,
    seed: u64,
    samples: usize,
    columns: Vec<String>,
    /// `samples.csv`'s rows (cells as written), the first [`PAGE_SAMPLES`].
    rows: Vec<Vec<&'a str>>,
    kept_rows: usize,
    source_rows: usize,
    targets: &'a [Target],
    /// The rerun command with `{N}` for the sample's index.
    rerun: String,
}

/// The page of a study's rows; the rerun command names `study_file` (a placeholder when
/// None).
pub(super) fn study_page(
    manifest: &Manifest,
    rows: &[SampleRow],
    study_file: Option<&str>,
) -> Result<String, Error> {
    let kept: Vec<Vec<&str>> = rows
        .iter()
        .take(PAGE_SAMPLES)
        .map(|r| r.cells.iter().map(String::as_str).collect())
        .collect();
    // The sample and seed columns are not cells: the page reads them from the row's index.
    let heads: Vec<String> = rows
        .iter()
        .take(PAGE_SAMPLES)
        .flat_map(|r| [r.sample.to_string(), r.seed.to_string()])
        .collect();
    let rows_out: Vec<Vec<&str>> = kept
        .into_iter()
        .enumerate()
        .map(|(i, cells)| {
            let mut row = vec![heads[2 * i].as_str(), heads[2 * i + 1].as_str()];
            row.extend(cells);
            row
        })
        .collect();
    let file = study_file.map_or_else(|| "STUDY_FILE".to_string(), quote);
    let rerun = format!(
        "hopsim montecarlo {file} --seed {} --samples {} --rerun {{N}} --out {}",
        manifest.seed,
        manifest.samples,
        quote(&format!("out/{}-sample-{{N}}", manifest.study))
    );
    let data = StudyData {
        format: crate::output::replay::REPLAY_FORMAT,
        kind: "study",
        study: &manifest.study,
        model: &manifest.model,
        seed: manifest.seed,
        samples: manifest.samples,
        columns: manifest.columns(),
        kept_rows: rows_out.len(),
        rows: rows_out,
        source_rows: rows.len(),
        targets: &manifest.targets,
        rerun,
    };
    let title = format!("hopsim study: {} ({})", manifest.study, manifest.model);
    Ok(crate::output::replay::page(&title, SCRIPT, &data)?)
}

/// `s` as one shell word: as is when it is plain, else in single quotes.
fn quote(s: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./{}=:+,".contains(c);
    if !s.is_empty() && s.chars().all(plain) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
