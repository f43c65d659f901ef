//! Monte Carlo runs as separate processes: shards merged into the unsharded bytes, a killed
//! run resumed into the uninterrupted bytes, and the errors a user meets.

use crate::util::hopsim;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const STUDY: &str = "scenes/studies/reduced_stride.ron";

fn ok(args: &[&str]) -> Output {
    let out = hopsim(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// The final files of a run folder (not the journal, which records finishing order).
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        // A merge's study page cannot name the study file its rerun command reads (a shard's
        // manifest holds the study's name, not its path); every other file is compared.
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n != "journal.jsonl" && n != "replay.html")
        })
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn shards_run_as_processes_merge_into_the_unsharded_bytes() {
    let tmp = scratch();
    let whole = tmp.path().join("whole");
    ok(&["montecarlo", STUDY, "--samples", "90", "--out", s(&whole)]);
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| tmp.path().join(format!("shard{k}")))
        .collect();
    let children: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(k, dir)| {
            Command::new(env!("CARGO_BIN_EXE_hopsim"))
                .args(["montecarlo", STUDY, "--samples", "90", "--jobs", "1"])
                .args(["--shard", &format!("{}/3", k + 1), "--out", s(dir)])
                .output()
        })
        .collect();
    for c in children {
        assert!(c.unwrap().status.success());
    }
    let merged = tmp.path().join("merged");
    let mut args = vec!["merge", "--out", s(&merged)];
    args.extend(shards.iter().rev().map(|p| s(p)));
    ok(&args);
    assert_eq!(outputs(&merged), outputs(&whole));
    for file in ["range.svg", "convergence.csv", "convergence_panels.svg"] {
        assert!(outputs(&whole).iter().any(|(n, _)| n == file), "{file}");
    }

    // A missing shard, a duplicated one, and a shard of another seed are refused.
    let out = hopsim(&[
        "merge",
        "--out",
        s(&tmp.path().join("m2")),
        s(&shards[0]),
        s(&shards[2]),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing shard(s) 2/3"));
    let out = hopsim(&[
        "merge",
        "--out",
        s(&tmp.path().join("m3")),
        s(&shards[0]),
        s(&shards[0]),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("given twice"));
    let other = tmp.path().join("other");
    ok(&[
        "montecarlo",
        STUDY,
        "--samples",
        "90",
        "--seed",
        "4",
        "--shard",
        "2/3",
        "--out",
        s(&other),
    ]);
    let out = hopsim(&[
        "merge",
        "--out",
        s(&tmp.path().join("m4")),
        s(&shards[0]),
        s(&other),
        s(&shards[2]),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("has seed 4"));
    assert!(
        !tmp.path().join("m4").exists(),
        "nothing written on a refused merge"
    );
}

#[test]
fn a_killed_run_resumes_into_the_uninterrupted_bytes() {
    let tmp = scratch();
    let (samples, dir) = ("20000", tmp.path().join("killed"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args([
            "montecarlo",
            STUDY,
            "--samples",
            samples,
            "--jobs",
            "1",
            "--out",
            s(&dir),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once part of the samples are journalled (not all: the run takes seconds). The
    // journal lives beside the folder while the run goes on.
    let journal = tmp.path().join(".killed.hopsim-journal.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 500 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no progress in the journal"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run was killed before its end");
    let kept = std::fs::read_to_string(&journal).unwrap().lines().count() - 1;
    assert!(kept < 20000, "killed mid-way ({kept} samples journalled)");
    assert!(!dir.exists(), "no output of a killed run");
    ok(&[
        "montecarlo",
        STUDY,
        "--samples",
        samples,
        "--resume",
        "--out",
        s(&dir),
    ]);
    let whole = tmp.path().join("whole");
    ok(&[
        "montecarlo",
        STUDY,
        "--samples",
        samples,
        "--out",
        s(&whole),
    ]);
    assert_eq!(outputs(&dir), outputs(&whole));
}

#[test]
fn a_resume_refuses_the_journal_of_another_seed() {
    let tmp = scratch();
    let dir = tmp.path().join("run");
    ok(&["montecarlo", STUDY, "--samples", "10", "--out", s(&dir)]);
    let out = hopsim(&[
        "montecarlo",
        STUDY,
        "--samples",
        "10",
        "--seed",
        "9",
        "--resume",
        "--out",
        s(&dir),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("written by another run"));
}

fn study_error(tmp: &Path, body: &str) -> String {
    let file = tmp.join("bad.ron");
    let base = std::fs::canonicalize("scenes/landing_flat.ron").unwrap();
    let text = format!(
        "MonteCarlo(\n    name: \"bad\",\n    base: {:?},\n    model: Analytic,\n    samples: 10,\n    seed: 1,\n{body}\n)\n",
        base.display().to_string()
    );
    std::fs::write(&file, text).unwrap();
    let out = hopsim(&["montecarlo", s(&file), "--out", s(&tmp.join("out"))]);
    assert!(!out.status.success());
    assert!(!tmp.join("out").exists(), "nothing written on a bad study");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn bad_studies_name_the_path_and_the_distribution() {
    let tmp = scratch();
    let e = study_error(
        tmp.path(),
        "    vary: [(path: \"maneuver.flywheel_rmp\", dist: Normal(mean: 1.0, sd: 1.0))],",
    );
    assert!(
        e.contains("maneuver.flywheel_rmp") && e.contains("Normal") && e.contains("flywheel_rpm"),
        "{e}"
    );
    let e = study_error(
        tmp.path(),
        "    vary: [(path: \"maneuver.brake\", dist: Uniform(from: 1.0, to: 2.0))],",
    );
    assert!(e.contains("maneuver.brake") && e.contains("Uniform"), "{e}");
    let e = study_error(
        tmp.path(),
        "    vary: [(path: \"maneuver.brake.torque\", dist: Uniform(from: 2.0, to: 1.0))],",
    );
    assert!(e.contains("from < to"), "{e}");
    // A misspelt field is located: line 7 of the file, its column.
    let e = study_error(
        tmp.path(),
        "    vary: [(path: \"maneuver.brake.torque\", dist: Uniform(from: 1.0, too: 2.0))],",
    );
    assert!(e.contains("bad.ron:7:"), "{e}");
    let e = study_error(tmp.path(), "    vray: [],");
    assert!(e.contains("bad.ron:7:") && e.contains("vray"), "{e}");
}

#[test]
fn plan_tells_a_study_from_a_scene() {
    let out = ok(&["plan", "scenes/landing_flat.ron", "--distance", "17.8"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("rpm"));
    // On the analytic study the aim is found where the range's distribution best fills the
    // site: for range = c ω², ω ~ N(a, 150), the aim maximizing P(15 ≤ range ≤ 20).
    let out = ok(&[
        "plan",
        "scenes/studies/analytic_range.ron",
        "--target-from",
        "15",
        "--target-to",
        "20",
        "--samples",
        "2000",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let aim = v["best"]["flywheel_rpm"].as_f64().unwrap();
    let c = crate::montecarlo_stats::range_per_rpm_squared();
    let p = |a: f64| {
        let (lo, hi) = ((15.0 / c).sqrt(), (20.0 / c).sqrt());
        let phi = crate::montecarlo_stats::phi;
        phi((hi - a) / 150.0) - phi((lo - a) / 150.0)
    };
    // The best aim's true probability is within 0.01 of the optimum's (the curve is flat
    // there; 2000 samples resolve about ±0.02).
    let best = (1300..1700).map(|a| p(a as f64)).fold(0.0, f64::max);
    assert!(
        best - p(aim) < 0.01,
        "aim {aim}: P {} vs best {best}",
        p(aim)
    );
}
