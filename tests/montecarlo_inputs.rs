//! What a study reads is untrusted: a shard's manifest and table, a journal, a study file.
//! Every field and cell out of range is an error naming the file, the line and the column,
//! never a panic, an abort or a silently different result.

use hopsim::montecarlo::{self as mc, McOptions, Study};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

const STUDY: &str = "scenes/studies/analytic_range.ron";
/// Samples of the shard studies: ten analytic samples take about a millisecond.
const SAMPLES: usize = 10;

fn study(sets: &[&str]) -> Result<Study, mc::Error> {
    let overrides: Vec<_> = sets
        .iter()
        .map(|s| hopsim::scene::Override::parse(s).expect("override"))
        .collect();
    Study::load(Path::new(STUDY), &overrides)
}

/// Runs `study` (or shard `shard` of it) with [`SAMPLES`] samples into `out`.
fn run_into(study: &Study, shard: Option<(usize, usize)>, out: &Path) -> mc::McOutput {
    let opts = McOptions {
        samples: Some(SAMPLES),
        jobs: Some(1),
        shard,
        ..Default::default()
    };
    mc::run_montecarlo(study, &opts, Some(out), &|_, _| {}, &AtomicBool::new(false))
        .expect("the study runs")
}

/// A whole run and its two shards' folders, in `tmp`.
fn whole_and_shards(tmp: &Path) -> (PathBuf, [PathBuf; 2]) {
    let study = study(&[]).expect("study");
    let whole = tmp.join("whole");
    run_into(&study, None, &whole);
    let shards = [tmp.join("s1"), tmp.join("s2")];
    for (k, dir) in shards.iter().enumerate() {
        run_into(&study, Some((k + 1, 2)), dir);
    }
    (whole, shards)
}

/// Every file of `dir` (the marker and the journal too) and its bytes, by name.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("lists")
        .map(|e| {
            let p = e.expect("entry").path();
            let name = p.file_name().expect("name").to_string_lossy().into_owned();
            (name, std::fs::read(&p).expect("reads"))
        })
        .collect();
    v.sort();
    v
}

/// A copy of shard folder `from` at `to` whose manifest has had `edit` applied.
fn edited_manifest(from: &Path, to: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    copy_dir(from, to);
    let path = to.join("manifest.json");
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("reads")).expect("json");
    edit(&mut m);
    std::fs::write(&path, serde_json::to_string_pretty(&m).expect("json")).expect("writes");
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("dir");
    for (name, bytes) in files(from) {
        std::fs::write(to.join(name), bytes).expect("writes");
    }
}

fn merge_error(out: &Path, shards: &[&Path]) -> String {
    let dirs: Vec<PathBuf> = shards.iter().map(|p| p.to_path_buf()).collect();
    let e = mc::merge(out, &dirs).expect_err("refused").to_string();
    assert!(!out.exists(), "nothing written on a refused merge: {e}");
    e
}

#[test]
fn merged_shards_are_the_whole_runs_folder_byte_for_byte_journal_included() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (whole, [s1, s2]) = whole_and_shards(tmp.path());
    let merged = tmp.path().join("merged");
    mc::merge(&merged, &[s2, s1]).expect("merges");
    // The study page of a merge cannot name the study file its rerun command reads (a shard's
    // manifest holds the study's name, not its path): every other file is the same bytes.
    let without_page = |dir: &Path| {
        let mut all = files(dir);
        all.retain(|(name, _)| name != "replay.html");
        all
    };
    assert_eq!(without_page(&merged), without_page(&whole));
    assert!(merged.join("replay.html").exists());
    assert!(
        without_page(&whole)
            .iter()
            .any(|(name, _)| name == "convergence.csv")
    );
}

#[test]
fn a_shard_manifest_whose_shard_is_out_of_range_is_an_error_not_an_index_panic() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (_, [s1, s2]) = whole_and_shards(tmp.path());
    for shard in [[0, 2], [3, 2], [1, 0]] {
        let bad = tmp.path().join(format!("bad{}{}", shard[0], shard[1]));
        edited_manifest(&s1, &bad, |m| m["shard"] = serde_json::json!(shard));
        let e = merge_error(&tmp.path().join("m"), &[&bad, &s2]);
        assert!(
            e.contains("manifest.json") && e.contains("shard") && e.contains("out of range"),
            "{e}"
        );
    }
}

#[test]
fn a_shard_manifest_claiming_1e18_shards_or_samples_is_an_error_not_an_allocation_abort() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (_, [s1, s2]) = whole_and_shards(tmp.path());
    let huge = 1_000_000_000_000_000_000u64;
    let edits: [(&str, serde_json::Value); 2] = [
        ("shard", serde_json::json!([1, huge])),
        ("samples", serde_json::json!(huge)),
    ];
    for (field, value) in edits {
        let bad = tmp.path().join(format!("bad_{field}"));
        edited_manifest(&s1, &bad, |m| m[field] = value);
        let e = merge_error(&tmp.path().join("m"), &[&bad, &s2]);
        assert!(e.contains(field) && e.contains("out of range"), "{e}");
    }
}

#[test]
fn a_plot_a_shard_names_outside_the_out_folder_is_refused_and_nothing_written_there() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (_, [s1, s2]) = whole_and_shards(tmp.path());
    let evil = tmp.path().join("EVIL.svg");
    for name in ["../EVIL.svg".to_string(), evil.display().to_string()] {
        let bad = tmp.path().join("bad");
        let _ = std::fs::remove_dir_all(&bad);
        edited_manifest(&s1, &bad, |m| m["plots"][0]["file"] = name.clone().into());
        let e = merge_error(&tmp.path().join("m"), &[&bad, &s2]);
        assert!(e.contains("plain file name"), "{e}");
        assert!(!evil.exists(), "{name} written");
    }
}

#[test]
fn a_shard_manifest_with_a_billion_histogram_bins_is_refused() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (_, [s1, s2]) = whole_and_shards(tmp.path());
    let bad = tmp.path().join("bad");
    edited_manifest(&s1, &bad, |m| {
        m["plots"][0]["kind"]["Histogram"]["bins"] = 1_000_000_000u64.into()
    });
    let e = merge_error(&tmp.path().join("m"), &[&bad, &s2]);
    assert!(e.contains("bins = 1000000000 is out of range"), "{e}");
}

#[test]
fn shards_whose_manifests_differ_in_their_plots_are_not_one_run() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (_, [s1, s2]) = whole_and_shards(tmp.path());
    let bad = tmp.path().join("bad");
    edited_manifest(&s1, &bad, |m| m["plots"][0]["file"] = "other.svg".into());
    let e = merge_error(&tmp.path().join("m"), &[&bad, &s2]);
    assert!(e.contains("differs") && e.contains("`plots`"), "{e}");
}

#[test]
fn a_merge_into_one_of_its_shards_is_refused_and_the_shard_kept() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (_, [s1, s2]) = whole_and_shards(tmp.path());
    let before = files(&s1);
    for out in [s1.clone(), s1.join("inner")] {
        let e = mc::merge(&out, &[s1.clone(), s2.clone()])
            .expect_err("refused")
            .to_string();
        assert!(e.contains("would replace a shard"), "{e}");
        assert_eq!(files(&s1), before);
    }
}

/// A copy of shard `from` at `to` with the cell at (row, column) of `samples.csv` set to `cell`.
fn edited_cell(from: &Path, to: &Path, row: usize, column: usize, cell: &str) {
    copy_dir(from, to);
    let path = to.join("samples.csv");
    let text = std::fs::read_to_string(&path).expect("reads");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<&str> = lines[row].split(',').collect();
    cells[column] = cell;
    lines[row] = cells.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").expect("writes");
}

#[test]
fn a_cell_abc_in_a_shard_is_an_error_at_its_line_and_column_not_a_missing_value() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (_, [s1, s2]) = whole_and_shards(tmp.path());
    // Line 3 of the file (the second sample), column 4: tau_min_Nm.
    let bad = tmp.path().join("bad");
    edited_cell(&s1, &bad, 2, 3, "abc");
    let e = merge_error(&tmp.path().join("m"), &[&bad, &s2]);
    assert!(
        e.contains("samples.csv: line 3, column `tau_min_Nm`: `abc`"),
        "{e}"
    );
    // A varied value, a seed and a flag that are not the sample's own are refused too.
    for (column, cell, name) in [
        (2, "1500", "maneuver.flywheel_rpm"),
        (1, "12", "seed"),
        (11, "yes", "flywheel_stopped_before_liftoff"),
    ] {
        let bad = tmp.path().join(format!("bad{column}"));
        edited_cell(&s1, &bad, 1, column, cell);
        let e = merge_error(&tmp.path().join("m"), &[&bad, &s2]);
        assert!(e.contains(&format!("line 2, column `{name}`")), "{e}");
    }
}

#[test]
fn a_truncated_journal_row_is_refused_at_the_resume_naming_the_journal_and_its_line() {
    let tmp = tempfile::tempdir().expect("tmp");
    let study = study(&[]).expect("study");
    let out = tmp.path().join("run");
    run_into(&study, None, &out);
    // The journal of an interrupted run beside the folder, its fourth line cut short.
    let text = std::fs::read_to_string(out.join("journal.jsonl")).expect("reads");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut row: serde_json::Value = serde_json::from_str(&lines[3]).expect("json");
    row["cells"].as_array_mut().expect("cells").truncate(2);
    lines[3] = row.to_string();
    lines.truncate(5);
    let journal = tmp.path().join(".run.hopsim-journal.jsonl");
    std::fs::write(&journal, lines.join("\n") + "\n").expect("writes");
    let opts = McOptions {
        samples: Some(SAMPLES),
        resume: true,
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
    assert!(
        e.contains(".run.hopsim-journal.jsonl") && e.contains("line 4") && e.contains("cells"),
        "{e}"
    );
    assert_eq!(ran.into_inner(), 0, "refused before any sample ran");
}

#[test]
fn a_set_on_a_path_the_study_varies_is_refused_not_ignored() {
    let e = study(&["maneuver.flywheel_rpm=100"])
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("--set maneuver.flywheel_rpm") && e.contains("varies"),
        "{e}"
    );
    // A part of a varied value is as ignored as the whole.
    assert!(study(&["maneuver.flywheel_rpm.x=1"]).is_err());
    // A field around a varied one is not: the variant it picks stays.
    let reduced = Study::load(
        Path::new("scenes/studies/reduced_stride.ron"),
        &[hopsim::scene::Override::parse("maneuver.brake=Constant(torque: 5.0)").expect("set")],
    );
    assert!(reduced.is_ok(), "{:?}", reduced.err());
}

/// The error of loading a study of the analytic model with `body` for its fields after
/// `seed`.
fn study_file_error(tmp: &Path, body: &str) -> String {
    let file = tmp.join("bad.ron");
    let base = std::fs::canonicalize("scenes/landing_flat.ron").expect("base");
    let text = format!(
        "MonteCarlo(\n    name: \"bad\",\n    base: {:?},\n    model: Analytic,\n    samples: 10,\n    seed: 1,\n{body}\n)\n",
        base.display().to_string()
    );
    std::fs::write(&file, text).expect("writes");
    Study::load(&file, &[]).expect_err("refused").to_string()
}

const RPM: &str =
    "    vary: [(path: \"maneuver.flywheel_rpm\", dist: Normal(mean: 1500.0, sd: 10.0))],";

#[test]
fn a_study_files_own_set_on_a_varied_path_is_located() {
    let tmp = tempfile::tempdir().expect("tmp");
    let e = study_file_error(
        tmp.path(),
        &format!("    set: [(\"maneuver.flywheel_rpm\", \"1000\")],\n{RPM}"),
    );
    assert!(e.contains("bad.ron:7:") && e.contains("varies"), "{e}");
}

#[test]
fn a_plot_named_like_the_table_or_the_journal_or_twice_is_refused() {
    let tmp = tempfile::tempdir().expect("tmp");
    for name in [
        "samples.csv",
        "journal.jsonl",
        "manifest.json",
        ".hopsim-run",
    ] {
        let e = study_file_error(
            tmp.path(),
            &format!("{RPM}\n    plots: [(file: \"{name}\", kind: Cdf(key: \"range_flat_m\"))],"),
        );
        assert!(e.contains("the study writes itself"), "{name}: {e}");
    }
    let e = study_file_error(
        tmp.path(),
        &format!(
            "{RPM}\n    plots: [(file: \"a.svg\", kind: Cdf(key: \"range_flat_m\")), \
             (file: \"a.svg\", kind: Cdf(key: \"hop_angle_deg\"))],"
        ),
    );
    assert!(e.contains("two plots have this file name"), "{e}");
}

#[test]
fn a_histogram_of_a_billion_bins_is_refused_at_load_not_after_every_sample_ran() {
    let tmp = tempfile::tempdir().expect("tmp");
    let e = study_file_error(
        tmp.path(),
        &format!(
            "{RPM}\n    plots: [(file: \"h.svg\", kind: Histogram(key: \"range_flat_m\", bins: 1000000000))],"
        ),
    );
    assert!(
        e.contains("bins = 1000000000 is out of range: 1 … 1000"),
        "{e}"
    );
}

#[test]
fn choice_weights_of_infinite_sum_and_a_uniform_of_infinite_span_are_refused_at_load() {
    let tmp = tempfile::tempdir().expect("tmp");
    let e = study_file_error(
        tmp.path(),
        "    vary: [(path: \"maneuver.flywheel_rpm\", dist: Choice(values: [\"1000\", \"1200\"], weights: [1e308, 1e308]))],",
    );
    assert!(e.contains("finite sum"), "{e}");
    let e = study_file_error(
        tmp.path(),
        "    vary: [(path: \"maneuver.flywheel_rpm\", dist: Uniform(from: -1e308, to: 1e308))],",
    );
    assert!(e.contains("finite span") && e.contains("-1e308"), "{e}");
    assert!(!e.contains("--set"), "{e}");
}

#[test]
fn the_manifest_records_the_studys_base_set_and_distributions() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = run_into(&study(&[]).expect("study"), None, &tmp.path().join("run"));
    let m: serde_json::Value = serde_json::from_str(&out.manifest_json).expect("json");
    assert_eq!(m["base"], "../landing_flat.ron");
    assert_eq!(
        m["set"],
        serde_json::json!([["maneuver.brake", "Impulsive"]])
    );
    assert_eq!(
        m["distributions"],
        serde_json::json!([{"Normal": {"mean": 1500.0, "sd": 150.0}}])
    );
}

/// One corruption of a shard folder: a file, a byte position (as a fraction of its length)
/// and what happens there.
#[derive(Debug, Clone)]
enum Corruption {
    /// The byte at the position replaced.
    Byte(bool, f64, u8),
    /// The file cut at the position.
    Cut(bool, f64),
    /// A digit inserted at the position.
    Digit(bool, f64, u8),
}

fn corrupt(dir: &Path, c: &Corruption) {
    let (manifest, at) = match c {
        Corruption::Byte(m, at, _) | Corruption::Cut(m, at) | Corruption::Digit(m, at, _) => {
            (*m, *at)
        }
    };
    let path = dir.join(if manifest {
        "manifest.json"
    } else {
        "samples.csv"
    });
    let mut bytes = std::fs::read(&path).expect("reads");
    let i = ((bytes.len() as f64 * at) as usize).min(bytes.len() - 1);
    match c {
        Corruption::Byte(_, _, b) => bytes[i] = *b,
        Corruption::Cut(..) => bytes.truncate(i),
        Corruption::Digit(_, _, d) => bytes.insert(i, b'0' + d % 10),
    }
    std::fs::write(&path, bytes).expect("writes");
}

fn corruption() -> impl Strategy<Value = Corruption> {
    prop_oneof![
        (any::<bool>(), 0.0..1.0f64, any::<u8>()).prop_map(|(m, a, b)| Corruption::Byte(m, a, b)),
        (any::<bool>(), 0.0..1.0f64).prop_map(|(m, a)| Corruption::Cut(m, a)),
        (any::<bool>(), 0.0..1.0f64, any::<u8>()).prop_map(|(m, a, d)| Corruption::Digit(m, a, d)),
    ]
}

proptest! {
    // 64 cases of up to three corruptions each: about 3 s of merges in release.
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// A corrupted shard folder is refused with nothing written, or merges into the whole
    /// run's manifest and draws: never a panic.
    #[test]
    fn a_corrupted_shard_folder_is_refused_or_merges_into_the_whole_runs_bytes(
        corruptions in proptest::collection::vec(corruption(), 1..4),
        second in any::<bool>(),
    ) {
        let tmp = tempfile::tempdir().expect("tmp");
        let (whole, shards) = whole_and_shards(tmp.path());
        let target = &shards[usize::from(second)];
        for c in &corruptions {
            corrupt(target, c);
        }
        let out = tmp.path().join("merged");
        match mc::merge(&out, &shards) {
            // A summary key's cell changed into another valid value (an empty `rest_time_s`
            // into `0`) is a result no check can tell from the model's; everything else is
            // the whole run's: the manifest, and each row's sample, seed and draws.
            Ok(_) => {
                let read = |dir: &Path, f: &str| std::fs::read_to_string(dir.join(f)).expect("reads");
                prop_assert_eq!(read(&out, "manifest.json"), read(&whole, "manifest.json"));
                let head = |t: String| -> Vec<String> {
                    t.lines().map(|l| l.split(',').take(3).collect::<Vec<_>>().join(",")).collect()
                };
                prop_assert_eq!(head(read(&out, "samples.csv")), head(read(&whole, "samples.csv")));
            }
            Err(e) => {
                prop_assert!(!out.exists());
                prop_assert!(!e.to_string().is_empty());
            }
        }
    }

    /// A study file with a byte replaced loads or is refused with a message: never a panic.
    #[test]
    fn a_corrupted_study_file_is_refused_or_loads(at in 0.0..1.0f64, byte in any::<u8>()) {
        let tmp = tempfile::tempdir().expect("tmp");
        let base = std::fs::canonicalize("scenes/landing_flat.ron").expect("base");
        let text = std::fs::read_to_string(STUDY)
            .expect("reads")
            .replace("../landing_flat.ron", &base.display().to_string());
        let mut bytes = text.into_bytes();
        let i = ((bytes.len() as f64 * at) as usize).min(bytes.len() - 1);
        bytes[i] = byte;
        let file = tmp.path().join("study.ron");
        std::fs::write(&file, bytes).expect("writes");
        if let Ok(study) = Study::load(&file, &[]) {
            let opts = McOptions { samples: Some(3), jobs: Some(1), ..Default::default() };
            let _ = mc::run_montecarlo(&study, &opts, None, &|_, _| {}, &AtomicBool::new(false));
        }
    }
}
