//! A study's kept samples: the ones its `keep` rules choose (chosen again here from
//! `samples.csv`), each run again into `kept/sample_NNNN/` with the summary of its row.

use crate::util::read_csv;
use hopsim::montecarlo::{self as mc, McOptions, Study};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

const KEEP: &str = "[Largest(k: 3, output: \"rest_x_m\"), Nearest(k: 2, output: \"rest_x_m\", \
                    target: 21.5), Random(k: 2), Smallest(k: 1, output: \"environment.contact.friction\")]";

/// The engine landing study with `keep`, written beside a copy of its base scene.
fn study_with(dir: &Path, keep: &str) -> PathBuf {
    let text = std::fs::read_to_string("scenes/studies/landing_flat.ron").expect("reads");
    let text = text
        .replace("    plots: [", &format!("    keep: {keep},\n    plots: ["))
        .replace("\"../landing_flat.ron\"", "\"landing_flat.ron\"");
    std::fs::copy("scenes/landing_flat.ron", dir.join("landing_flat.ron")).expect("copies");
    let path = dir.join("keep.ron");
    std::fs::write(&path, text).expect("writes");
    path
}

fn run(study: &Study, samples: usize, shard: Option<(usize, usize)>, out: &Path) {
    let opts = McOptions {
        samples: Some(samples),
        jobs: Some(2),
        shard,
        ..Default::default()
    };
    mc::run_montecarlo(study, &opts, Some(out), &|_, _| {}, &AtomicBool::new(false)).expect("runs");
}

/// The top-level scalar values of a pretty-printed summary.json, as written.
fn summary_values(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("  \"")?;
            let (key, value) = rest.split_once("\": ")?;
            let value = value.trim_end_matches(',');
            (!value.starts_with(['{', '['])).then(|| (key.to_string(), value.to_string()))
        })
        .collect()
}

#[test]
fn the_kept_samples_are_the_chosen_ones_and_each_reruns_into_its_row() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = Study::load(&study_with(tmp.path(), KEEP), &[]).expect("loads");
    let out = tmp.path().join("out");
    run(&study, 16, None, &out);
    let (header, rows) = read_csv(&out.join("samples.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let ok: Vec<&Vec<String>> = rows.iter().filter(|r| r[col("error")].is_empty()).collect();
    let index = |r: &Vec<String>| r[0].parse::<usize>().expect("sample");
    let value = |r: &Vec<String>, c: &str| r[col(c)].parse::<f64>().expect("number");

    // The choice, from the table: the three farthest rests, the two nearest 21.5 m, the
    // lowest friction; two at random by the documented draw.
    let ranked = |key: &dyn Fn(&Vec<String>) -> f64, k: usize| -> Vec<usize> {
        let mut v: Vec<&Vec<String>> = ok.clone();
        v.sort_by(|a, b| key(a).total_cmp(&key(b)).then(index(a).cmp(&index(b))));
        v.iter().take(k).map(|r| index(r)).collect()
    };
    let largest = ranked(&|r| -value(r, "rest_x_m"), 3);
    let nearest = ranked(&|r| (value(r, "rest_x_m") - 21.5).abs(), 2);
    let smallest = ranked(&|r| value(r, "environment.contact.friction"), 1);
    let mut pool: Vec<usize> = ok.iter().map(|r| index(r)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(study.file.seed);
    rng.set_stream(u64::MAX - 2);
    for j in 0..2 {
        let pick = rng.random_range(j..pool.len());
        pool.swap(j, pick);
    }
    let random = pool[..2].to_vec();
    let want: BTreeSet<usize> = [&largest, &nearest, &random, &smallest]
        .into_iter()
        .flatten()
        .copied()
        .collect();
    let kept: BTreeSet<usize> = std::fs::read_dir(out.join("kept"))
        .expect("kept/")
        .filter_map(|e| {
            let name = e.expect("entry").file_name().to_string_lossy().into_owned();
            name.strip_prefix("sample_")
                .map(|n| n.parse().expect("index"))
        })
        .collect();
    assert_eq!(kept, want);
    let (kh, kr) = read_csv(&out.join("kept").join("kept.csv"));
    assert_eq!(kh, ["sample", "folder", "keep"]);
    let listed: BTreeSet<usize> = kr.iter().map(|r| r[0].parse().expect("sample")).collect();
    assert_eq!(listed, want);
    for r in &kr {
        let s: usize = r[0].parse().expect("sample");
        assert_eq!(r[1], format!("kept/sample_{s:04}"));
        assert_eq!(largest.contains(&s), r[2].contains("Largest"), "{r:?}");
        assert_eq!(random.contains(&s), r[2].contains("Random"), "{r:?}");
    }

    // Each kept run's summary is its sample's row, and it has the single run's files.
    for &s in &want {
        let dir = out.join(format!("kept/sample_{s:04}"));
        for f in [
            "summary.json",
            "events.csv",
            "trajectory.csv",
            "replay.html",
        ] {
            assert!(dir.join(f).exists(), "{s}: {f}");
        }
        let text = std::fs::read_to_string(dir.join("summary.json")).expect("reads");
        let row = &rows[s];
        let mut compared = 0;
        for (key, v) in summary_values(&text) {
            let Some(c) = header.iter().position(|h| *h == key) else {
                continue;
            };
            let cell = &row[c];
            let same = match (v.parse::<f64>(), cell.parse::<f64>()) {
                (Ok(a), Ok(b)) => a == b,
                _ => v.trim_matches('"') == cell || (v == "null" && cell.is_empty()),
            };
            assert!(same, "sample {s}, {key}: summary {v}, samples.csv {cell}");
            compared += 1;
        }
        assert!(compared >= 15, "{compared} keys compared");
    }
}

#[test]
fn a_shard_keeps_nothing_and_a_bad_rule_is_refused_naming_its_field() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = Study::load(&study_with(tmp.path(), KEEP), &[]).expect("loads");
    let shard = tmp.path().join("shard");
    run(&study, 4, Some((1, 2)), &shard);
    assert!(!shard.join("kept").exists());
    for (keep, field, what) in [
        ("[Random(k: 0)]", "keep[0].k", "1 … 1000"),
        (
            "[Largest(k: 2, output: \"rest\")]",
            "keep[0].output",
            "`rest`",
        ),
        (
            "[Random(k: 1), Nearest(k: 1, output: \"rest_x_m\", target: inf)]",
            "keep[1].target",
            "finite",
        ),
    ] {
        let e = Study::load(&study_with(tmp.path(), keep), &[])
            .expect_err("refused")
            .to_string();
        assert!(
            e.contains("keep.ron") && e.contains(field) && e.contains(what),
            "{e}"
        );
    }
}
