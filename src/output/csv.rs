//! CSV tables: a run's trajectory and a sweep's `results.csv` (the book's *Summary keys*).
//!
//! Numbers are written in their shortest round-trip form ([`short`]: `1e308`, never 309
//! digits), so the same results give the same bytes.

use crate::common::short;
use crate::scene::SweepTask;
use crate::study::SweepResults;
use crate::{Error, Summary, Trajectory};

fn csv_error(e: impl std::fmt::Display) -> Error {
    Error::Output {
        path: "<csv>".into(),
        message: e.to_string(),
    }
}

fn table(header: &[String], rows: impl Iterator<Item = Vec<String>>) -> Result<Vec<u8>, Error> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(csv_error)?;
    for row in rows {
        w.write_record(&row).map_err(csv_error)?;
    }
    w.into_inner().map_err(csv_error)
}

/// The trajectory as CSV: a header of its column names, one line per sample.
pub fn trajectory_csv(trajectory: &Trajectory) -> Result<Vec<u8>, Error> {
    table(
        &trajectory.columns,
        trajectory
            .rows
            .iter()
            .map(|r| r.iter().copied().map(short).collect()),
    )
}

/// A profile sampled every `spacing` m from x = 0 as CSV with columns `x_m,y_m`.
pub fn profile_csv(spacing: f64, heights: &[f64]) -> Result<Vec<u8>, Error> {
    table(
        &["x_m".into(), "y_m".into()],
        heights
            .iter()
            .enumerate()
            .map(|(i, h)| vec![short(i as f64 * spacing), short(*h)]),
    )
}

/// The column names of `results.csv`: the varied paths, `model`, `flywheel_rpm` for a plan,
/// [`Summary::CSV_KEYS`], then `error`.
pub fn results_columns(results: &SweepResults) -> Vec<String> {
    let mut cols = results.paths.clone();
    cols.push("model".into());
    if matches!(results.task, SweepTask::Plan { .. }) {
        cols.push("flywheel_rpm".into());
    }
    cols.extend(Summary::CSV_KEYS.iter().map(|k| k.to_string()));
    cols.push("error".into());
    cols
}

/// A sweep's `results.csv`: one row per case and model, in case order. A failed run, or one
/// whose summary holds a non-finite number ([`Summary::check_finite`]), keeps its varied
/// values and model, empty result cells and the message in `error`.
pub fn results_csv(results: &SweepResults) -> Result<Vec<u8>, Error> {
    let plan = matches!(results.task, SweepTask::Plan { .. });
    let rows = results.cases.iter().flat_map(|case| {
        results
            .models
            .iter()
            .zip(&case.outputs)
            .map(move |(model, output)| {
                let mut row = case.labels.clone();
                row.push(model.name().into());
                let checked = output.as_ref().map_err(Clone::clone).and_then(|out| {
                    out.summary()
                        .check_finite()
                        .map(|()| out)
                        .map_err(|e| e.to_string())
                });
                match checked {
                    Ok(out) => {
                        if plan {
                            row.push(short(out.value("flywheel_rpm").unwrap_or(f64::NAN)));
                        }
                        row.extend(out.summary().csv_row());
                        row.push(String::new());
                    }
                    Err(message) => {
                        let blanks = Summary::CSV_KEYS.len() + usize::from(plan);
                        row.extend(std::iter::repeat_n(String::new(), blanks));
                        row.push(message);
                    }
                }
                row
            })
    });
    table(&results_columns(results), rows)
}

/// A run's events as CSV: `time_s,kind,detail`.
pub fn events_csv(events: &[crate::Event]) -> Result<Vec<u8>, Error> {
    table(
        &["time_s".into(), "kind".into(), "detail".into()],
        events
            .iter()
            .map(|e| vec![short(e.time_s), e.kind.name().into(), e.kind.detail()]),
    )
}
