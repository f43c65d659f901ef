//! An --out folder is one whole run: written together or not at all, an earlier run's files
//! replaced whole, a foreign folder refused, no staging folder left behind.

use crate::util::folder_names as names;
use hopsim::output::report::write_comparison;
use hopsim::output::{MARKER, write_folder, write_run};
use hopsim::prelude::*;
use std::path::{Path, PathBuf};

fn scene() -> Scene {
    Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[Override::parse("simulation.stop=Liftoff").expect("override")],
    )
    .expect("scene")
}

fn files(list: &[(&str, &str)]) -> Vec<(String, Vec<u8>)> {
    list.iter()
        .map(|(n, b)| (n.to_string(), b.as_bytes().to_vec()))
        .collect()
}

/// Nothing but `dir` itself in its parent: no staging or set-aside folder survives.
fn only(parent: &Path, dir: &str) {
    assert_eq!(names(parent), vec![dir.to_string()]);
}

#[test]
fn compare_out_creates_a_missing_folder_and_its_parents() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("new/deeper");
    let scene = scene();
    let comparison = hopsim::study::compare(&scene).expect("compares");
    write_comparison(&dir, &scene, &comparison).expect("writes");
    let got = names(&dir);
    for f in ["comparison.json", "summary.json", "trajectory.csv", MARKER] {
        assert!(got.iter().any(|n| n == f), "{f} missing in {got:?}");
    }
    only(&tmp.path().join("new"), "deeper");
}

#[test]
fn a_run_into_an_earlier_runs_folder_leaves_none_of_its_files() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("out");
    let scene = scene();
    write_run(&dir, &scene, &run(&scene, Model::Engine).expect("runs")).expect("writes");
    assert!(dir.join("trajectory.csv").exists());
    write_run(&dir, &scene, &run(&scene, Model::Analytic).expect("runs")).expect("writes");
    assert_eq!(
        names(&dir),
        vec![MARKER, "events.csv", "replay.html", "summary.json"]
    );
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("reads");
    assert!(summary.contains("\"model\": \"analytic\""), "{summary}");
    only(tmp.path(), "out");
}

#[test]
fn a_folder_no_run_wrote_is_refused_and_left_alone() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("mine");
    std::fs::create_dir(&dir).expect("dir");
    std::fs::write(dir.join("thesis.tex"), "precious").expect("writes");
    let e = write_folder(&dir, &files(&[("summary.json", "{}")])).expect_err("refused");
    assert!(e.to_string().contains("thesis.tex"), "{e}");
    assert_eq!(names(&dir), vec!["thesis.tex"]);
    only(tmp.path(), "mine");
}

#[test]
fn a_write_that_fails_midway_leaves_the_earlier_run_whole() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("out");
    write_folder(&dir, &files(&[("a.csv", "old a"), ("b.csv", "old b")])).expect("writes");
    // The second file's name is longer than any file system takes: the write fails after the
    // first file is staged.
    let long = format!("{}.csv", "x".repeat(300));
    let e = write_folder(&dir, &files(&[("a.csv", "new a"), (&long, "new")]))
        .expect_err("name too long");
    assert!(e.to_string().contains("xxx"), "{e}");
    assert_eq!(
        std::fs::read_to_string(dir.join("a.csv")).expect("a"),
        "old a"
    );
    assert_eq!(names(&dir), vec![MARKER, "a.csv", "b.csv"]);
    only(tmp.path(), "out");
}

#[test]
fn two_outputs_with_one_file_name_are_refused() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("out");
    for list in [
        files(&[("results.csv", "table"), ("results.csv", "<svg/>")]),
        files(&[("p.svg", "1"), ("p.svg", "2")]),
        files(&[(MARKER, "forged")]),
        files(&[("../escape.csv", "x")]),
    ] {
        assert!(write_folder(&dir, &list).is_err(), "{:?}", list[0].0);
        assert!(!dir.exists());
    }
}

#[test]
fn a_staging_folder_of_a_killed_run_is_removed_by_the_next_write() {
    let tmp = tempfile::tempdir().expect("tmp");
    // A process that has exited: its pid names no live process (unless reused at once).
    let mut child = std::process::Command::new("true").spawn().expect("spawns");
    let dead = child.id();
    child.wait().expect("exits");
    let stale = tmp.path().join(format!(".out.hopsim-{dead}.tmp"));
    std::fs::create_dir(&stale).expect("dir");
    std::fs::write(stale.join("summary.json"), "half").expect("writes");
    let dir: PathBuf = tmp.path().join("out");
    write_folder(&dir, &files(&[("summary.json", "{}")])).expect("writes");
    only(tmp.path(), "out");
}

#[test]
fn an_out_that_is_a_symlink_to_a_folder_writes_into_that_folder() {
    let tmp = tempfile::tempdir().expect("tmp");
    let real = tmp.path().join("real");
    write_folder(&real, &files(&[("old.csv", "old")])).expect("writes");
    let link = tmp.path().join("link");
    std::os::unix::fs::symlink(&real, &link).expect("links");
    let written = write_folder(&link, &files(&[("summary.json", "{}")])).expect("writes");
    assert_eq!(written, vec![link.join("summary.json")]);
    assert!(
        std::fs::symlink_metadata(&link)
            .expect("link")
            .file_type()
            .is_symlink()
    );
    assert_eq!(names(&real), vec![MARKER, "summary.json"]);
    // A link to nothing is named as such, not as a file.
    let dangling = tmp.path().join("dangling");
    std::os::unix::fs::symlink(tmp.path().join("gone"), &dangling).expect("links");
    let e = write_folder(&dangling, &files(&[("a", "1")])).expect_err("refused");
    assert!(e.to_string().contains("symbolic link to nothing"), "{e}");
}

#[test]
fn an_earlier_runs_folder_with_a_file_added_since_is_refused_and_the_file_kept() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("out");
    write_folder(&dir, &files(&[("a.csv", "a")])).expect("writes");
    std::fs::write(dir.join("notes.txt"), "mine").expect("writes");
    let e = write_folder(&dir, &files(&[("a.csv", "new")])).expect_err("refused");
    assert!(e.to_string().contains("notes.txt"), "{e}");
    assert_eq!(names(&dir), vec![MARKER, "a.csv", "notes.txt"]);
    std::fs::remove_file(dir.join("notes.txt")).expect("removes");
    std::fs::create_dir(dir.join("sub")).expect("dir");
    assert!(write_folder(&dir, &files(&[("a.csv", "new")])).is_err());
}
