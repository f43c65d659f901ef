//! Outputs: atomic writes, results.csv columns, plots as SVG with labelled axes, JSON keys,
//! trajectory CSV, and nothing written when anything fails.

use crate::util::scenes_dir;
use hopsim::output::csv::{events_csv, results_columns, trajectory_csv};
use hopsim::output::json::{plan_json, summary_json};
use hopsim::output::plot::axis_label;
use hopsim::output::{write_atomic, write_sweep};
use hopsim::scene::{PlotSpec, Range, Scene, Sweep, SweepFile, SweepTask, Vary};
use hopsim::study::{SweepOptions, plan, run, run_sweep};
use hopsim::{Model, Trajectory};
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hopsim-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn plot(file: &str, y: &str, log_x: bool) -> PlotSpec {
    PlotSpec {
        file: file.into(),
        title: String::new(),
        x: "maneuver.brake.torque".into(),
        y: y.into(),
        group: Some("environment.slope_deg".into()),
        log_x,
        log_y: false,
        models: None,
    }
}

fn torque_sweep(plots: Vec<PlotSpec>) -> Sweep {
    let file = SweepFile {
        name: "outputs".into(),
        base: "hedgehog_phobos.ron".into(),
        set: Vec::new(),
        vary: vec![
            Vary {
                path: "environment.slope_deg".into(),
                values: Range::List(vec![0.0, 10.0]),
            },
            Vary {
                path: "maneuver.brake.torque".into(),
                values: Range::Log {
                    from: 5.0,
                    to: 100.0,
                    n: 6,
                },
            },
        ],
        models: vec![Model::Analytic],
        task: SweepTask::Run,
        plots,
    };
    Sweep::new(file, scenes_dir())
}

fn quiet() -> SweepOptions {
    SweepOptions {
        jobs: Some(1),
        progress: false,
        ..Default::default()
    }
}

/// The summary keys of the book's summary-keys reference, in the contract's order, written out here (not taken
/// from the code) so that the tests check the contract.
const SUMMARY_KEYS: [&str; 9] = [
    "tau_min_Nm",
    "efficiency",
    "stride_duration_s",
    "hop_angle_deg",
    "hop_speed_mps",
    "body_rate_radps",
    "range_flat_m",
    "range_slope_m",
    "flywheel_stopped_before_liftoff",
];

#[test]
fn write_atomic_replaces_the_file_and_leaves_no_temporary() {
    let dir = scratch("atomic");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("a.txt");
    write_atomic(&path, b"first").expect("writes");
    write_atomic(&path, b"second").expect("writes");
    assert_eq!(std::fs::read(&path).expect("reads"), b"second");
    let names: Vec<_> = std::fs::read_dir(&dir).expect("lists").collect();
    assert_eq!(names.len(), 1);
    assert!(write_atomic(&dir.join("missing/b.txt"), b"x").is_err());
}

#[test]
fn results_csv_has_the_contract_columns() {
    let sweep = torque_sweep(Vec::new());
    let results = run_sweep(&sweep, &quiet()).expect("runs");
    let contract = ["environment.slope_deg", "maneuver.brake.torque", "model"]
        .into_iter()
        .chain(SUMMARY_KEYS)
        .collect::<Vec<_>>();
    let cols = results_columns(&results);
    assert_eq!(&cols[..contract.len()], &contract[..]);
    assert_eq!(cols.last().map(String::as_str), Some("error"));
    let dir = scratch("csv");
    write_sweep(&dir, &sweep, &results).expect("writes");
    let text = std::fs::read_to_string(dir.join("results.csv")).expect("reads");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(cols.join(",").as_str()));
    let first: Vec<&str> = lines.next().expect("a row").split(',').collect();
    assert_eq!(first.len(), cols.len());
    assert_eq!(&first[..3], &["0", "5", "analytic"]);
    assert_eq!(first.last(), Some(&""));
}

#[test]
fn plan_results_carry_the_flywheel_speed() {
    let base = torque_sweep(Vec::new());
    let mut file = base.file().clone();
    file.set = vec![("maneuver.brake".into(), "Impulsive".into())];
    file.vary = vec![Vary {
        path: "environment.gravity".into(),
        values: Range::List(vec![1e-3, 4e-3]),
    }];
    file.task = SweepTask::Plan { distance: 50.0 };
    let sweep = Sweep::new(file, base.source_dir());
    let results = run_sweep(&sweep, &quiet()).expect("runs");
    assert_eq!(
        &results_columns(&results)[..3],
        &["environment.gravity", "model", "flywheel_rpm"]
    );
    let rpm = |i: usize| {
        results.cases[i].outputs[0]
            .as_ref()
            .expect("plans")
            .value("flywheel_rpm")
            .expect("a speed")
    };
    // Eq 30: ω_f ∝ √g.
    assert!((rpm(1) / rpm(0) - 2.0).abs() < 1e-12);
}

#[test]
fn plots_are_svg_with_labelled_axes_and_a_legend() {
    let sweep = torque_sweep(vec![
        plot("angle.svg", "hop_angle_deg", true),
        plot("range.svg", "range_flat_m", false),
    ]);
    let results = run_sweep(&sweep, &quiet()).expect("runs");
    let dir = scratch("plots");
    let files = write_sweep(&dir, &sweep, &results).expect("writes");
    assert_eq!(files.len(), 3);
    for (file, y_label) in [
        ("angle.svg", "hop angle [deg]"),
        ("range.svg", "hop distance to launch height (Eq 20) [m]"),
    ] {
        let svg = std::fs::read_to_string(dir.join(file)).expect("reads");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
        for label in [y_label, "brake torque [N·m]", "slope_deg = 10, analytic"] {
            assert!(svg.contains(label), "{file} lacks `{label}`");
        }
        // Two series of six points, each drawn as a polyline.
        assert!(svg.matches("<polyline").count() >= 2, "{file}");
    }
}

#[test]
fn nothing_is_written_when_a_plot_cannot_be_drawn() {
    let sweep = torque_sweep(vec![
        plot("good.svg", "hop_angle_deg", true),
        plot("bad.svg", "no_such_key", false),
    ]);
    let results = run_sweep(&sweep, &quiet()).expect("runs");
    let dir = scratch("nothing");
    let e = write_sweep(&dir, &sweep, &results).expect_err("bad key");
    assert!(e.to_string().contains("no_such_key"), "{e}");
    assert!(!dir.exists());
}

#[test]
fn outputs_are_the_same_bytes_wherever_they_go() {
    let sweep = torque_sweep(vec![plot("angle.svg", "hop_angle_deg", true)]);
    let results = run_sweep(&sweep, &quiet()).expect("runs");
    let (a, b) = (scratch("here"), scratch("there").join("deeper"));
    write_sweep(&a, &sweep, &results).expect("writes");
    write_sweep(&b, &sweep, &results).expect("writes");
    for f in ["results.csv", "angle.svg"] {
        assert_eq!(
            std::fs::read(a.join(f)).ok(),
            std::fs::read(b.join(f)).ok(),
            "{f}"
        );
    }
}

#[test]
fn axis_labels_carry_units_from_the_names() {
    for (key, label) in [
        ("hop_angle_deg", "hop angle [deg]"),
        ("maneuver.brake.torque", "brake torque [N·m]"),
        ("environment.gravity", "gravity [m/s²]"),
        ("hop_speed_mps", "hop speed [m/s]"),
        ("stride_duration_s", "stride duration [s]"),
        ("body_rate_radps", "body rate [rad/s]"),
        ("flywheel_rpm", "flywheel speed [rpm]"),
        ("maneuver.flywheel_rpm", "flywheel speed [rpm]"),
        ("environment.slope_deg", "slope [deg]"),
        ("hopper.spike_length", "spike length [m]"),
        ("efficiency", "efficiency"),
        ("range_slope_m", "hop distance along the slope [m]"),
    ] {
        assert_eq!(axis_label(key), label);
    }
}

#[test]
fn json_has_the_contract_keys() {
    let scene = Scene::load(&scenes_dir().join("hedgehog_phobos.ron"), &[]).expect("loads");
    let summary = run(&scene, Model::Analytic).expect("runs").summary;
    let v: serde_json::Value =
        serde_json::from_str(&summary_json(&summary).expect("json")).expect("parses");
    for key in std::iter::once("model").chain(SUMMARY_KEYS) {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["model"], "analytic");
    let p = plan(&scene, 50.0, Model::Analytic).expect("plans");
    let v: serde_json::Value = serde_json::from_str(&plan_json(&p).expect("json")).expect("parses");
    assert_eq!(v["flywheel_rpm"].as_f64(), Some(p.flywheel_rpm));
    assert_eq!(v["model"], "analytic");
    // The plan's notes, then the hop's, each once.
    let notes: Vec<&str> = v["notes"]
        .as_array()
        .expect("notes")
        .iter()
        .filter_map(|n| n.as_str())
        .collect();
    let expected: Vec<&str> = p
        .notes
        .iter()
        .chain(&p.summary.notes)
        .map(String::as_str)
        .collect();
    assert_eq!(notes, expected);
}

#[test]
fn trajectory_csv_starts_with_the_contract_columns() {
    let mut t = Trajectory::new(&["normal_force_N"]);
    t.rows
        .push(vec![0.0, 0.1, 0.2, 0.0, 0.5, 0.5, -1.0, 5000.0, 1.0]);
    let text = String::from_utf8(trajectory_csv(&t).expect("csv")).expect("utf-8");
    assert_eq!(
        text,
        "t_s,x_m,y_m,angle_deg,vx_mps,vy_mps,rate_radps,flywheel_rpm,normal_force_N\n\
         0,0.1,0.2,0,0.5,0.5,-1,5000,1\n"
    );
}

#[test]
fn summary_key_table_labels_show_their_units() {
    for k in hopsim::SUMMARY_KEYS {
        let text = k.unit.is_empty() || k.label.ends_with(&format!("[{}]", k.unit));
        assert!(text, "{}: label `{}`, unit `{}`", k.name, k.label, k.unit);
        let axis = axis_label(k.name);
        assert!(
            k.unit.is_empty() || axis.ends_with(&format!("[{}]", k.unit)),
            "{axis}"
        );
    }
}

#[test]
fn events_csv_names_each_event_once_with_its_detail() {
    let scene = Scene::load(&scenes_dir().join("hedgehog_phobos.ron"), &[]).expect("loads");
    let out = run(&scene, Model::Engine).expect("runs");
    let text = String::from_utf8(events_csv(&out.events).expect("csv")).expect("utf-8");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time_s,kind,detail"));
    let kinds: Vec<&str> = lines.map(|l| l.split(',').nth(1).unwrap_or("")).collect();
    // The stride above τ* (the book's models chapter): brake, stop, liftoff and launch, then the landing.
    assert_eq!(
        kinds,
        [
            "brake",
            "flywheel_stopped",
            "liftoff",
            "launch",
            "landing",
            "stop"
        ]
    );
    assert!(text.contains("constant torque 6 N·m") && text.contains("FirstTouchdown"));
}
