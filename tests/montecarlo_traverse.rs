//! Monte Carlo of traverses: a tiny traverse study run whole and as two shard
//! processes, its keys against the spike pitch 2 l sin α, P(reach within N hops) recounted
//! from samples.csv, and the study errors of the model's options.

use crate::util::{hopsim, load};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A study of `model` on the flat scene, with friction and the start drawn.
fn study(dir: &Path, model: &str) -> String {
    let base = std::fs::canonicalize("scenes/landing_flat.ron").unwrap();
    let text = format!(
        "MonteCarlo(\n    name: \"tiny_traverse\",\n    base: {:?},\n    model: {model},\n    \
         samples: 4,\n    seed: 3,\n    vary: [\n        (path: \"environment.contact.friction\", \
         dist: Uniform(from: 0.8, to: 1.2)),\n        (path: \"environment.start_x\", dist: \
         Uniform(from: -0.02, to: 0.02)),\n    ],\n)\n",
        base.display().to_string()
    );
    let file = dir.join("study.ron");
    std::fs::write(&file, text).unwrap();
    file.display().to_string()
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut f: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        // A merge's study page cannot name the study file its rerun command reads (a shard's
        // manifest holds the study's name, not its path); every other file is compared.
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n != "journal.jsonl" && n != "replay.html")
        })
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    f.sort();
    f
}

#[test]
fn a_traverse_study_keys_its_samples_and_merges_into_the_unsharded_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = load("scenes/landing_flat.ron", &[]);
    let p = scene.params();
    let (pitch, lead) = (
        2.0 * p.spike_length * p.spike_angle.sin(),
        p.spike_length * p.spike_angle.sin(),
    );
    // The goal one pitch ahead of the centre of mass at start_x = 0: one tumble, no hop.
    let goal = pitch - lead;
    let file = study(
        tmp.path(),
        &format!("Traverse(goal: {goal}, tolerance: Some(0.05), max_hops: 2)"),
    );
    let whole = tmp.path().join("whole");
    let run = hopsim(&["montecarlo", &file, "--jobs", "2", "--out", s(&whole)]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("reach within 2 hops"), "{text}");
    let shards: Vec<_> = (1..=2).map(|k| tmp.path().join(format!("s{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        let out = hopsim(&[
            "montecarlo",
            &file,
            "--jobs",
            "1",
            "--shard",
            &shard,
            "--out",
            s(dir),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let merged = tmp.path().join("merged");
    let out = hopsim(&["merge", "--out", s(&merged), s(&shards[1]), s(&shards[0])]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(files(&merged), files(&whole));

    let csv = std::fs::read_to_string(whole.join("samples.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let want = [
        "sample",
        "seed",
        "environment.contact.friction",
        "environment.start_x",
        "reached",
        "hops",
        "tumbles",
        "self_rights",
        "time_s",
        "motor_energy_J",
        "final_x_m",
        "final_distance_m",
        "reason",
        "error",
        "error_kind",
        "error_field",
    ];
    assert_eq!(header, want);
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    let mut reached_within = [0usize; 2];
    for r in &rows {
        let num = |i: usize| r[i].parse::<f64>().unwrap();
        assert_eq!(&r[13], "", "{r:?}");
        let (hops, tumbles) = (num(5) as usize, num(6) as usize);
        assert_eq!((hops, tumbles), (0, 1), "{r:?}");
        // One tumble moves the centre of mass by the pitch 2 l sin α (0.2376 m); the tumble
        // test's 5e-4 m for the landing on the next pair.
        let start = num(3) - lead;
        assert!((num(10) - start - pitch).abs() < 5e-4, "{r:?}");
        assert!((num(11) - (goal - num(10)).abs()).abs() < 1e-12);
        let reached = &r[4] == "true";
        assert_eq!(reached, num(11) <= 0.05);
        for (n, c) in reached_within.iter_mut().enumerate() {
            *c += usize::from(reached && hops <= n + 1);
        }
    }
    let stats: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("statistics.json")).unwrap()).unwrap();
    let reach = stats["reach_within_hops"].as_array().unwrap();
    assert_eq!(reach.len(), 2);
    for (n, r) in reach.iter().enumerate() {
        assert_eq!(r["hops"], n + 1);
        assert_eq!(r["hits"], reached_within[n]);
        let (hits, total) = (reached_within[n] as f64, 4.0);
        assert_eq!(r["probability"].as_f64().unwrap(), hits / total);
    }
    for key in [
        "reached",
        "hops",
        "time_s",
        "motor_energy_J",
        "final_distance_m",
    ] {
        assert!(stats["keys"].get(key).is_some(), "{key}");
    }
}

#[test]
fn traverse_study_options_out_of_range_are_refused_before_any_sample() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (
            "Traverse(goal: 10.0, tolerance: None, max_hops: 0)",
            "--max-hops",
        ),
        (
            "Traverse(goal: 10.0, tolerance: Some(-1.0), max_hops: 2)",
            "--tolerance",
        ),
        (
            "Traverse(goal: 10.0, tolerance: None, max_hops: 2, aim: Dispersion(landings: 3))",
            "landings: 3",
        ),
        (
            "Traverse(goal: 10.0, tolerance: None, max_hops: 2, aim: Dispersion(landings: 10, quantile: 1.5))",
            "quantile: 1.5",
        ),
    ];
    for (model, needle) in cases {
        let file = study(tmp.path(), model);
        let out_dir = tmp.path().join("out");
        let out = hopsim(&["montecarlo", &file, "--out", s(&out_dir)]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle),
            "{model}: {err}"
        );
        assert!(!out_dir.exists(), "nothing written on a bad study");
    }
    let file = study(
        tmp.path(),
        "Traverse(goal: 10.0, tolerance: None, max_hops: 2)",
    );
    let out = hopsim(&["plan", &file, "--target-from", "1", "--target-to", "2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("traverse study"));
}
