//! A study's or a merge's --out folder holds one whole run, as `run`'s does: a second study
//! leaves none of the first's files, a folder of the user's own files is refused before any
//! sample runs, and an interrupted rerun leaves the earlier results whole.

use crate::util::{folder_names as names, hopsim};
use hopsim::montecarlo::{self as mc, McOptions, Study};
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn run(study: &str, samples: usize, out: &Path) -> Result<mc::McOutput, mc::Error> {
    let study = Study::load(Path::new(study), &[]).expect("study");
    let opts = McOptions {
        samples: Some(samples),
        jobs: Some(1),
        ..Default::default()
    };
    mc::run_montecarlo(
        &study,
        &opts,
        Some(out),
        &|_, _| {},
        &AtomicBool::new(false),
    )
}

#[test]
fn a_second_study_into_the_same_folder_leaves_none_of_the_firsts_plots() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("out");
    run("scenes/studies/analytic_range.ron", 10, &out).expect("runs");
    assert!(out.join("range_cdf.svg").exists());
    run("scenes/studies/reduced_stride.ron", 10, &out).expect("runs");
    assert_eq!(
        names(&out),
        [
            ".hopsim-run",
            "angle_vs_torque.svg",
            "convergence.csv",
            "convergence_panels.svg",
            "journal.jsonl",
            "manifest.json",
            "range.svg",
            "replay.html",
            "samples.csv",
            "statistics.json"
        ]
    );
    // Nothing beside the folder: no staging, no journal of the run.
    assert_eq!(names(tmp.path()), ["out"]);
}

#[test]
fn a_study_into_a_folder_of_the_users_own_files_is_refused_before_any_sample_runs() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("mine");
    std::fs::create_dir(&out).expect("dir");
    std::fs::write(out.join("thesis.tex"), "precious").expect("writes");
    let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[]).expect("study");
    let opts = McOptions {
        samples: Some(10),
        ..Default::default()
    };
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let progress = |done: usize, _: usize| ran.store(done, std::sync::atomic::Ordering::Relaxed);
    let e = mc::run_montecarlo(
        &study,
        &opts,
        Some(&out),
        &progress,
        &AtomicBool::new(false),
    )
    .expect_err("refused")
    .to_string();
    assert!(e.contains("thesis.tex"), "{e}");
    assert_eq!(ran.into_inner(), 0);
    assert_eq!(names(&out), ["thesis.tex"]);
    assert_eq!(names(tmp.path()), ["mine"]);
}

#[test]
fn a_merge_into_a_folder_of_the_users_own_files_is_refused() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[]).expect("study");
    let shards: Vec<_> = (1..=2)
        .map(|k| {
            let dir = tmp.path().join(format!("s{k}"));
            let opts = McOptions {
                samples: Some(10),
                shard: Some((k, 2)),
                ..Default::default()
            };
            mc::run_montecarlo(
                &study,
                &opts,
                Some(&dir),
                &|_, _| {},
                &AtomicBool::new(false),
            )
            .expect("runs");
            dir
        })
        .collect();
    let out = tmp.path().join("mine");
    std::fs::create_dir(&out).expect("dir");
    std::fs::write(out.join("thesis.tex"), "precious").expect("writes");
    let e = mc::merge(&out, &shards).expect_err("refused").to_string();
    assert!(e.contains("thesis.tex"), "{e}");
    assert_eq!(names(&out), ["thesis.tex"]);
}

/// Ctrl-C during a rerun over a finished folder: the earlier results stay whole (no new
/// journal beside them), the finished samples are journalled beside the folder, the exit
/// code is 130, and `--resume` then finishes the run.
#[test]
fn ctrl_c_during_a_rerun_keeps_the_earlier_results_whole_and_exits_130() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("out");
    let study = "scenes/studies/reduced_stride.ron";
    run(study, 10, &out).expect("runs");
    let before: Vec<(String, Vec<u8>)> = names(&out)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(out.join(&n)).expect("reads");
            (n, bytes)
        })
        .collect();
    let samples = "20000";
    let child = Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args(["montecarlo", study, "--samples", samples, "--jobs", "1"])
        .args(["--out", s(&out)])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawns");
    let journal = tmp.path().join(".out.hopsim-journal.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 500 {
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let done = child.wait_with_output().expect("waits");
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("--resume"), "{stderr}");
    let after: Vec<(String, Vec<u8>)> = names(&out)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(out.join(&n)).expect("reads");
            (n, bytes)
        })
        .collect();
    assert!(after == before, "the earlier run's folder changed");
    let kept = std::fs::read_to_string(&journal)
        .expect("journal")
        .lines()
        .count()
        - 1;
    assert!((500..20000).contains(&kept), "{kept} samples journalled");
    let resumed = hopsim(&[
        "montecarlo",
        study,
        "--samples",
        samples,
        "--resume",
        "--out",
        s(&out),
    ]);
    assert!(resumed.status.success());
    assert!(!journal.exists(), "the journal moved into the folder");
    let table = std::fs::read_to_string(out.join("samples.csv")).expect("table");
    assert_eq!(table.lines().count(), 20001);
}

#[test]
fn two_studies_on_one_folder_at_once_are_refused_by_the_journals_lock() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("out");
    let study = "scenes/studies/reduced_stride.ron";
    let mut first = Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args(["montecarlo", study, "--samples", "20000", "--jobs", "1"])
        .args(["--out", s(&out)])
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawns");
    let journal = tmp.path().join(".out.hopsim-journal.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 2 {
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(10));
    }
    let second = hopsim(&["montecarlo", study, "--samples", "10", "--out", s(&out)]);
    first.kill().expect("kills");
    let _ = first.wait();
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert!(!second.status.success());
    assert!(stderr.contains("another hopsim is running"), "{stderr}");
}
