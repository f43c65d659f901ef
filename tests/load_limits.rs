//! Costs refused at load with the field and the figure, a stance
//! angle too small to launch, the last finiteness guard, and messages (short numbers, causes
//! once, the right line, a byte-order mark, `--set` escapes). Each test is named after what
//! broke.

use crate::util;
use hopsim::output::csv::{events_csv, trajectory_csv};
use hopsim::output::json::summary_json;
use hopsim::output::text::summary_text;
use hopsim::prelude::*;
use hopsim::scene::{
    MAX_SPIKES, MAX_TERRAIN_SAMPLES, MAX_TRAJECTORY_ROWS, SceneError, SpikeLayout,
};
use hopsim::{Event, EventKind, Launch, Trajectory};
use std::path::Path;

fn hopsim_cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_hopsim"))
        .args(args)
        .output()
        .expect("hopsim runs")
}

fn invalid(result: Result<Scene, SceneError>) -> (Vec<String>, String) {
    match result {
        Err(e @ SceneError::Invalid { .. }) => {
            let text = e.to_string();
            let SceneError::Invalid { fields, .. } = e else {
                unreachable!()
            };
            (fields, text)
        }
        other => panic!("expected a range error, got {other:?}"),
    }
}

fn with(sets: &[&str]) -> Result<Scene, SceneError> {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &overrides)
}

// ---- Class 2: cost at validation ----

#[test]
fn output_interval_1e_7_is_refused_at_load_instead_of_holding_2_6e9_rows() {
    let (fields, text) = invalid(with(&["simulation.output_interval=Some(1e-7)"]));
    assert_eq!(
        fields,
        ["simulation.output_interval", "simulation.max_time"]
    );
    // 3600 s / 1e-7 s: the figure and the limit, both short.
    assert!(text.contains("3.6e10 trajectory rows"), "{text}");
    assert!(text.contains("≤ 1e6 rows"), "{text}");
    // A Time stop is the span: 2 s at 1e-4 s is 2e4 rows, well inside.
    with(&[
        "simulation.output_interval=Some(1e-4)",
        "simulation.stop=Time(2.0)",
    ])
    .expect("a short window at a fine interval loads");
    let (fields, _) = invalid(with(&[
        "simulation.output_interval=Some(1e-6)",
        "simulation.stop=Time(2.0)",
    ]));
    assert_eq!(fields, ["simulation.output_interval", "simulation.stop"]);
}

#[test]
fn the_load_time_row_limit_is_the_recorders() {
    assert_eq!(MAX_TRAJECTORY_ROWS, hopsim::engine::MAX_ROWS as f64);
}

#[test]
fn custom_layout_of_100000_spikes_is_refused_at_load_not_run_for_seconds() {
    let base = util::load("scenes/hedgehog_phobos.ron", &[]);
    let layout = |n: usize| {
        let mut angles = vec![45.0, -45.0];
        angles.extend((2..n).map(|i| 90.0 + 90.0 * i as f64 / n as f64));
        SpikeLayout::Custom(angles)
    };
    let mut file = base.file().clone();
    file.hopper.spikes = layout(100_000);
    let (fields, text) = invalid(base.revise(file.clone(), "test"));
    assert_eq!(fields, ["hopper.spikes"]);
    assert!(
        text.contains("100000 spikes") && text.contains("≤ 1000 spikes"),
        "{text}"
    );
    file.hopper.spikes = layout(MAX_SPIKES);
    base.revise(file, "test").expect("the limit itself loads");
}

#[test]
fn polyline_past_the_terrain_sample_limit_is_refused_before_its_profile_is_built() {
    let base = util::load("scenes/hedgehog_phobos.ron", &[]);
    let mut file = base.file().clone();
    let points = (0..=MAX_TERRAIN_SAMPLES)
        .map(|i| (i as f64 * 1e-3, 0.0))
        .collect();
    file.environment.terrain = Terrain::Polyline(points);
    let (fields, text) = invalid(base.revise(file, "test"));
    assert_eq!(fields, ["environment.terrain"]);
    assert!(text.contains("4000002 points"), "{text}");
}

#[test]
fn heightfield_past_the_sample_limit_is_refused_at_the_line_that_passes_it() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("h.csv");
    let mut text = String::with_capacity(2 * MAX_TERRAIN_SAMPLES + 8);
    for _ in 0..=MAX_TERRAIN_SAMPLES {
        text.push_str("0\n");
    }
    std::fs::write(&csv, text).unwrap();
    let over = format!(
        "environment.terrain=Heightfield(file: \"{}\", spacing: 0.01)",
        csv.display()
    );
    match with(&[&over]) {
        Err(SceneError::TerrainFile { line, message, .. }) => {
            assert_eq!(line, MAX_TERRAIN_SAMPLES + 1);
            assert!(message.contains("4000001"), "{message}");
        }
        other => panic!("expected a terrain file error, got {other:?}"),
    }
    // A file past the byte limit is refused unread (a sparse file: no disk is used).
    let big = dir.path().join("big.csv");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(hopsim::scene::MAX_TERRAIN_FILE_BYTES + 1)
        .unwrap();
    let over = format!(
        "environment.terrain=Heightfield(file: \"{}\", spacing: 0.01)",
        big.display()
    );
    let (fields, text) = invalid(with(&[&over]));
    assert_eq!(fields, ["environment.terrain.file"]);
    assert!(text.contains("268435457 bytes"), "{text}");
}

// ---- Class 5: results that are not results ----

/// α* = g cos β (I_p − I_f) / (2 l τ̄) for Table 1 on flat Phobos with the 6 N·m brake, from
/// the table's figures (not from the crate).
fn least_alpha_deg() -> f64 {
    let (m, i_r, i_f, l, g, tau): (f64, f64, f64, f64, f64, f64) =
        (2.3, 0.013, 9.5e-4, 0.168, 5.8e-3, 6.0);
    let i_b = i_r + m * l * l - i_f;
    (g * i_b / (2.0 * l * tau)).to_degrees()
}

#[test]
fn spike_angle_1e_9_is_refused_at_load_not_launched_into_the_ground_at_minus_26_7_deg() {
    for model in ["engine", "reduced", "analytic"] {
        let out = hopsim_cli(&[
            "run",
            "scenes/hedgehog_phobos.ron",
            "--model",
            model,
            "--set",
            "hopper.spike_angle_deg=1e-9",
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{model}: {stderr}");
        assert!(out.stdout.is_empty(), "{model}");
        assert!(stderr.contains("hopper.spike_angle_deg"), "{stderr}");
        assert!(stderr.contains("surface normal"), "{stderr}");
    }
    let least = least_alpha_deg();
    invalid(with(&[&format!("hopper.spike_angle_deg={}", 0.99 * least)]));
    with(&[&format!("hopper.spike_angle_deg={}", 1.01 * least)]).expect("loads above α*");
}

/// The bound against the geometry of a rigid pin. Under the brake's |θ̈| = a = τ̄ / I_b from
/// rest, φ = α − a t²/2 and θ̇² = 2 a (α − φ); Eq 19 for small angles reads
/// R_N / m ≈ g − 2 l a α + 3 l a φ, which first reaches 0 at φ_L = ⅔ (α − α*) with
/// α* = g / (2 l a). So a stiff contact (the reduced model at K = 1e9 N/m, the coupled
/// formulation whose I_b = I_p − I_f) launches at ⅔ (α − α*) above the ground, and no angle
/// below α* launches. Measured: the reduced model lies 1.1e-4° above ⅔ (α − α*) at every α
/// (the contact's own give); the tolerance is 3e-4°. The shipped compliant contact (K = 1e4,
/// C = 1e3) needs more than α*: its damper holds the tip down, and it still vaults at 3 α*
/// (measured boundary 0.05°–0.07°, 4–5.5 α*), so the rule refuses only what no model launches.
#[test]
fn least_spike_angle_is_where_a_stiff_contact_first_launches() {
    let least = least_alpha_deg();
    let stiff = [
        "simulation.formulation=Coupled",
        "environment.contact.stiffness=1e9",
        "environment.contact.damping=3e4",
        "simulation.dt=1e-9",
        "simulation.flight_dt=1e-9",
        "simulation.stop=Liftoff",
    ];
    for factor in [1.02, 1.2, 2.0, 8.0] {
        let alpha = factor * least;
        let angle = format!("hopper.spike_angle_deg={alpha}");
        let mut sets = stiff.to_vec();
        sets.push(&angle);
        let scene = with(&sets).expect("valid");
        let s = run(&scene, Model::Reduced).expect("launches").summary;
        let expected = 2.0 / 3.0 * (alpha - least);
        assert!(
            (s.hop_angle_deg - expected).abs() < 3e-4,
            "α = {factor} α*: hop angle {} against ⅔ (α − α*) = {expected}",
            s.hop_angle_deg
        );
    }
    for factor in [1.02, 3.0] {
        let scene = with(&[
            "simulation.formulation=Coupled",
            &format!("hopper.spike_angle_deg={}", factor * least),
        ])
        .expect("valid");
        match run(&scene, Model::Reduced) {
            Err(Error::Sim(SimError::NoHop { reason })) => {
                assert!(reason.contains("surface normal"), "{reason}")
            }
            other => panic!("α = {factor} α* on the compliant contact: {other:?}"),
        }
    }
}

#[test]
fn flywheel_rpm_1e_200_is_refused_at_load_not_an_8_gb_abort() {
    let (fields, text) = invalid(with(&["maneuver.flywheel_rpm=1e-200"]));
    assert_eq!(fields, ["maneuver.flywheel_rpm"]);
    assert!(text.contains("0 or ≥ 1e-6 rpm"), "{text}");
    // Zero stays a clear no-hop, and the analytic model's reason names a small speed short.
    let scene = with(&["maneuver.flywheel_rpm=1e-5"]).expect("valid");
    let err = run(&scene, Model::Analytic).unwrap_err().to_string();
    assert!(err.contains("at 1e-5 rpm"), "{err}");
}

fn nan_summary() -> Summary {
    let launch = Launch::from_velocity(1.0, 1.0, 5.8e-3, 0.0);
    let mut s = Summary::from_launch(Model::Engine, 1e-3, &launch);
    s.rest_x_m = Some(f64::NAN);
    s
}

#[test]
fn a_non_finite_summary_is_an_error_naming_the_key_not_a_null_with_exit_0() {
    let s = nan_summary();
    for text in [
        summary_json(&s).unwrap_err().to_string(),
        summary_text(&s).unwrap_err().to_string(),
    ] {
        assert!(text.contains("rest_x_m = NaN"), "{text}");
        assert!(text.contains("not a finite number"), "{text}");
    }
    let mut s = nan_summary();
    s.rest_x_m = Some(2.0);
    s.touchdowns = Some(vec![hopsim::Touchdown {
        time_s: 1.0,
        x_m: 1.0,
        y_m: 0.0,
        speed_mps: f64::INFINITY,
        part: hopsim::ContactPart::Tip,
        energy_lost_J: None,
    }]);
    let text = summary_json(&s).unwrap_err().to_string();
    assert!(text.contains("touchdowns[0].speed_mps = inf"), "{text}");
    s.touchdowns.as_mut().unwrap()[0].speed_mps = 0.1;
    assert!(summary_json(&s).is_ok());
}

// ---- Class 7: messages ----

#[test]
fn trajectory_and_event_csv_write_1e308_not_309_digits() {
    let mut t = Trajectory::new(&[]);
    t.rows.push(vec![
        1e308, 1e-308, 0.25, 1500.0, -2.5e-7, 1e6, 0.0, 123.456,
    ]);
    let text = String::from_utf8(trajectory_csv(&t).unwrap()).unwrap();
    let row = text.lines().nth(1).unwrap();
    assert_eq!(row, "1e308,1e-308,0.25,1500,-2.5e-7,1e6,0,123.456");
    for (cell, v) in row.split(',').zip(&t.rows[0]) {
        assert_eq!(cell.parse::<f64>().unwrap(), *v, "round trip of {cell}");
    }
    let events = [Event {
        time_s: 1e308,
        kind: EventKind::Rest,
    }];
    let text = String::from_utf8(events_csv(&events).unwrap()).unwrap();
    assert!(text.contains("1e308,rest"), "{text}");
}

#[test]
fn allowed_limits_print_short_not_1000000_0() {
    for (set, short) in [
        ("maneuver.flywheel_rpm=1e308", "≥ 0 and < 1e6"),
        ("environment.gravity=1e308", "> 0 and < 1000"),
        ("maneuver.brake.torque=1e-308", "1e-308 N·m"),
    ] {
        let (_, text) = invalid(with(&[set]));
        assert!(text.contains(short), "{set}: {text}");
        assert!(!text.contains("000000") && !text.contains(".0 "), "{text}");
    }
}

#[test]
fn io_errors_print_their_cause_once_and_name_the_path_and_field() {
    let out = hopsim_cli(&["check", "/nonexistent/scene.ron"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(stderr.matches("No such file").count(), 1, "{stderr}");
    assert!(stderr.contains("/nonexistent/scene.ron"), "{stderr}");
    let out = hopsim_cli(&[
        "check",
        "scenes/landing_heightfield.ron",
        "--set",
        "environment.terrain.file=\"nowhere.csv\"",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.matches("No such file").count(), 1, "{stderr}");
    assert!(
        stderr.contains("nowhere.csv (environment.terrain.file of scenes/landing_heightfield.ron)"),
        "{stderr}"
    );
}

#[test]
fn trailing_garbage_is_reported_on_its_own_line_not_one_early() {
    let text = std::fs::read_to_string("scenes/hedgehog_phobos.ron").unwrap();
    let lines = text.lines().count();
    for (tail, line, col) in [
        ("\n\nxyz\n", lines + 2, 1),
        ("\n// a comment\n  )\n", lines + 2, 3),
        (" /* note */ ,", lines, 14),
    ] {
        match Scene::from_ron(&format!("{}{tail}", text.trim_end()), "t.ron") {
            Err(SceneError::Parse {
                line: l, col: c, ..
            }) => assert_eq!((l, c), (line, col), "{tail:?}"),
            other => panic!("{tail:?}: expected a parse error, got {other:?}"),
        }
    }
}

#[test]
fn utf8_byte_order_mark_in_a_scene_file_is_skipped() {
    let text = std::fs::read_to_string("scenes/hedgehog_phobos.ron").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bom.ron");
    std::fs::write(&path, format!("\u{feff}{text}")).unwrap();
    let scene = Scene::load(&path, &[]).expect("a BOM is skipped");
    assert_eq!(
        scene.file(),
        util::load("scenes/hedgehog_phobos.ron", &[]).file()
    );
    // A parse error after the mark keeps its column as an editor shows it.
    match Scene::from_ron("\u{feff}Scene(x", "bom.ron") {
        Err(SceneError::Parse { line, col, .. }) => assert_eq!((line, col), (1, 7)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn set_strings_take_ron_escapes() {
    let o = Override::parse(r#"name="a\"b\\c\n\u{e9}\t""#).expect("escapes parse");
    let scene = util::load("scenes/hedgehog_phobos.ron", &[])
        .with_overrides(&[o], "test")
        .unwrap();
    assert_eq!(scene.name, "a\"b\\c\né\t");
    let err = Override::parse(r#"name="a\q""#).unwrap_err().to_string();
    assert!(err.contains("escape"), "{err}");
    assert!(Override::parse(r#"name="open\""#).is_err());
}

#[test]
fn sweep_cases_share_the_heightfield_instead_of_rereading_it_per_case() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("h.csv");
    std::fs::write(&csv, "0\n0.01\n0\n-0.01\n0\n").unwrap();
    let scene = util::scenes_dir().join("landing_heightfield.ron");
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("../assets/rough_boulders.csv", &csv.display().to_string())
        // The five-sample field spans 0.04 m: a start must lie on it.
        .replace("start_x: 20.0,", "start_x: 0.02,");
    let path = dir.path().join("scene.ron");
    std::fs::write(&path, text).unwrap();
    let base = Scene::load(&path, &[]).expect("loads");
    std::fs::remove_file(&csv).unwrap();
    // A case is the base with its overrides (what a sweep builds): the file is gone, so a case
    // that loads has shared the base's profile, not read the file again.
    for rpm in [1000.0, 1500.0, 2000.0] {
        let o = Override::parse(&format!("maneuver.flywheel_rpm={rpm}")).unwrap();
        let case = base
            .with_overrides(&[o], "case")
            .expect("shares the terrain");
        assert_eq!(case.profile(), base.profile());
    }
}

/// Sweep and study files were parsed without the scene files' handling: a byte-order mark
/// was an error and trailing characters were placed one line early.
#[test]
fn sweep_and_study_files_skip_a_byte_order_mark_and_place_trailing_garbage() {
    let dir = tempfile::tempdir().unwrap();
    let load = |name: &str, text: String| -> Result<(), String> {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        if name.starts_with("sweep") {
            hopsim::scene::Sweep::load(&path)
                .map(drop)
                .map_err(|e| e.to_string())
        } else {
            hopsim::montecarlo::Study::load(&path, &[])
                .map(drop)
                .map_err(|e| e.to_string())
        }
    };
    for (name, shipped) in [
        ("sweep", "scenes/paper/fig5_8.ron"),
        ("study", "scenes/studies/analytic_range.ron"),
    ] {
        let text = std::fs::read_to_string(shipped).unwrap();
        // The shipped file's relative base, resolved from the temporary folder.
        let base_dir = std::fs::canonicalize(Path::new(shipped).parent().unwrap()).unwrap();
        let text = text.replace(
            "base: \"../",
            &format!("base: \"{}/../", base_dir.display()),
        );
        load(&format!("{name}_bom.ron"), format!("\u{feff}{text}")).expect("a BOM is skipped");
        let lines = text.trim_end().lines().count();
        let err = load(
            &format!("{name}_tail.ron"),
            format!("{}\n\nxyz\n", text.trim_end()),
        )
        .expect_err("trailing characters");
        assert!(
            err.contains(&format!("_tail.ron:{}:1:", lines + 2)),
            "{name}: {err}"
        );
    }
}
