//! A study's page and `montecarlo --rerun N`: the rerun of a sample gives its row of
//! `samples.csv`, and in headless Chromium the page shows a selected sample's cells and the
//! command that reruns it, which does.

use crate::util::{browse, chromium, element_text, hopsim, read_csv};
use hopsim::montecarlo as mc;
use std::path::Path;

const STUDY: &str = "scenes/studies/landing_flat.ron";

/// `samples.csv` of `dir`: header and rows of cells.
fn samples(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    read_csv(&dir.join("samples.csv"))
}

/// Three samples of the landing study by the engine, written to `dir`.
fn run_study(dir: &Path) {
    let out = hopsim(&[
        "montecarlo",
        STUDY,
        "--samples",
        "3",
        "--jobs",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn rerun_of_a_sample_gives_its_row_of_samples_csv() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("study");
    run_study(&dir);
    let (header, rows) = samples(&dir);
    let study = mc::Study::load(Path::new(STUDY), &[]).expect("study");
    let opts = mc::McOptions {
        samples: Some(3),
        ..Default::default()
    };
    let first_key = header.iter().position(|c| c == "tau_min_Nm").expect("keys");
    for (index, row) in rows.iter().enumerate() {
        let (_, run) = mc::rerun_sample(&study, &opts, index).expect("reruns");
        let cells = run.summary.csv_row();
        assert_eq!(
            cells,
            row[first_key..first_key + cells.len()],
            "sample {index}: the rerun's summary differs from its row"
        );
    }
    // Past the last sample: an error naming the range.
    let err = mc::rerun_sample(&study, &opts, 3).unwrap_err().to_string();
    assert!(err.contains("0 … 2"), "{err}");
}

#[test]
fn study_page_shows_a_samples_values_and_the_command_that_reruns_it() {
    let Some(chromium) = chromium() else { return };
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("study");
    run_study(&dir);
    let (header, rows) = samples(&dir);
    let out = browse(&chromium, &dir.join(mc::PAGE), "select=1", &["--dump-dom"]);
    let dom = String::from_utf8(out.stdout).expect("utf-8");
    assert!(
        dom.contains("<div id=\"message\" hidden"),
        "the page did not load"
    );
    // Each non-empty cell of row 1, as the page's table shows it.
    for (column, cell) in header.iter().zip(&rows[1]).filter(|(_, c)| !c.is_empty()) {
        let at = dom
            .find(&format!("<tr data-column=\"{column}\">"))
            .unwrap_or_else(|| panic!("no row for {column}"));
        let shown = format!("<td>{column}</td><td>{cell}</td>");
        assert!(
            dom[at..].starts_with(&format!("<tr data-column=\"{column}\">{shown}")),
            "{column}"
        );
    }
    let command = element_text(&dom, "code", "rerun").expect("the rerun command");
    assert_eq!(
        command,
        format!(
            "hopsim montecarlo {STUDY} --seed 7 --samples 3 --rerun 1 \
             --out out/landing_flat_dispersion-sample-1"
        )
    );
    // The command, run (into a temporary folder), gives the run of row 1.
    let rerun_dir = tmp.path().join("sample-1");
    let mut args: Vec<&str> = command.split(' ').skip(1).collect();
    let n = args.len();
    args[n - 1] = rerun_dir.to_str().unwrap();
    let out = hopsim(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "summary.json",
        "events.csv",
        "trajectory.csv",
        "replay.html",
    ] {
        assert!(rerun_dir.join(f).is_file(), "{f} not written");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(rerun_dir.join("summary.json")).expect("summary"))
            .expect("json");
    let rest = header
        .iter()
        .position(|c| c == "rest_x_m")
        .expect("rest_x_m");
    assert_eq!(
        summary["rest_x_m"].as_f64(),
        Some(rows[1][rest].parse::<f64>().expect("number"))
    );
}
