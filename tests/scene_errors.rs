//! Scene errors: each invalid value names its field(s) and allowed range; malformed files give
//! line and column; overrides reach fields inside enum variants.

use hopsim::analytic;
use hopsim::scene::{Override, Scene, SceneError};
use std::path::Path;

const BASE: &str = "scenes/hedgehog_phobos.ron";

fn load_with(sets: &[&str]) -> Result<Scene, SceneError> {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Scene::load(Path::new(BASE), &overrides)
}

/// The fields an invalid scene names.
fn invalid_fields(sets: &[&str]) -> Vec<String> {
    match load_with(sets) {
        Err(SceneError::Invalid {
            fields, allowed, ..
        }) => {
            assert!(!allowed.is_empty());
            fields
        }
        other => panic!("{sets:?}: expected an Invalid error, got {other:?}"),
    }
}

#[test]
fn each_invalid_value_names_its_field() {
    let cases: &[(&str, &str)] = &[
        ("hopper.mass=0", "hopper.mass"),
        ("hopper.mass=-2.3", "hopper.mass"),
        ("hopper.inertia=0", "hopper.inertia"),
        ("hopper.flywheel_inertia=0.013", "hopper.flywheel_inertia"),
        ("hopper.flywheel_inertia=0.02", "hopper.inertia"),
        ("hopper.spike_length=0", "hopper.spike_length"),
        ("hopper.spike_length=-0.1", "hopper.spike_length"),
        ("environment.gravity=0", "environment.gravity"),
        (
            "environment.contact.stiffness=-1",
            "environment.contact.stiffness",
        ),
        (
            "environment.contact.damping=-1",
            "environment.contact.damping",
        ),
        (
            "environment.contact.friction=-0.5",
            "environment.contact.friction",
        ),
        (
            "environment.contact.restitution=Some(1.5)",
            "environment.contact.restitution",
        ),
        ("maneuver.flywheel_rpm=-1", "maneuver.flywheel_rpm"),
        ("maneuver.brake.torque=0", "maneuver.brake.torque"),
        ("simulation.dt=0", "simulation.dt"),
        ("simulation.dt=0.01", "simulation.dt"),
        ("simulation.rtol=0.5", "simulation.rtol"),
        ("simulation.stop=Time(-1)", "simulation.stop"),
        (
            "simulation.initial_penetration=Some(-1e-4)",
            "simulation.initial_penetration",
        ),
        (
            "environment.terrain=Polyline([(0, 0)])",
            "environment.terrain",
        ),
        (
            "environment.terrain=Polyline([(0, 0), (-1, 0)])",
            "environment.terrain",
        ),
    ];
    for (set, field) in cases {
        let fields = invalid_fields(&[set]);
        assert!(
            fields.iter().any(|f| f == field),
            "{set}: named {fields:?}, not {field}"
        );
    }
}

#[test]
fn stance_angle_out_of_range_names_both_fields() {
    for sets in [
        &["environment.slope_deg=45"][..],
        &["environment.slope_deg=-45"],
        &["hopper.spike_angle_deg=60", "environment.slope_deg=35"],
    ] {
        let fields = invalid_fields(sets);
        assert_eq!(
            fields,
            ["hopper.spike_angle_deg", "environment.slope_deg"],
            "{sets:?}"
        );
    }
    // Just inside the open interval is fine.
    assert!(load_with(&["environment.slope_deg=44.9"]).is_ok());
}

#[test]
fn spin_up_at_or_above_tau_min_is_refused() {
    let scene = load_with(&[]).unwrap();
    let tau_min = analytic::tipping_torque(&scene.params());
    // Eq 6 for Table 1 on flat Phobos: 2.3 · 5.8e-3 · 0.168 · sin 45° = 1.585e-3 N·m.
    assert!((tau_min - 1.585e-3).abs() < 5e-7, "τ_min = {tau_min}");
    let at = format!("maneuver.spin_up=Some({tau_min})");
    let fields = invalid_fields(&[&at]);
    assert!(fields.contains(&"maneuver.spin_up".to_string()));
    assert!(fields.contains(&"environment.slope_deg".to_string()));
    assert!(load_with(&["maneuver.spin_up=Some(1.5e-3)"]).is_ok());
    // On a 15° slope τ_min grows to m g l sin 60°, so 1.7e-3 N·m becomes allowed.
    assert!(load_with(&["maneuver.spin_up=Some(1.7e-3)"]).is_err());
    assert!(load_with(&["environment.slope_deg=15", "maneuver.spin_up=Some(1.7e-3)"]).is_ok());
}

#[test]
fn non_finite_values_are_refused() {
    let text = std::fs::read_to_string(BASE)
        .unwrap()
        .replace("mass: 2.3", "mass: NaN");
    let scene = Scene::from_ron(&text, "nan.ron").unwrap();
    match scene.prepare(&[], "nan.ron") {
        Err(SceneError::Invalid { fields, .. }) => assert_eq!(fields, ["hopper.mass"]),
        other => panic!("expected Invalid, got {other:?}"),
    }
    let text = std::fs::read_to_string(BASE)
        .unwrap()
        .replace("gravity: 5.8e-3", "gravity: inf");
    let scene = Scene::from_ron(&text, "inf.ron").unwrap();
    assert!(matches!(
        scene.prepare(&[], "inf.ron"),
        Err(SceneError::Invalid { .. })
    ));
    assert!(Override::parse("hopper.mass=NaN").is_err());
}

#[test]
fn malformed_file_gives_line_and_column() {
    let text = std::fs::read_to_string(BASE).unwrap();
    // A missing comma after the mass, on the line that holds it.
    let line_of_mass = text.lines().position(|l| l.contains("mass: 2.3")).unwrap() + 1;
    let broken = text.replacen("mass: 2.3,", "mass: 2.3", 1);
    match Scene::from_ron(&broken, "broken.ron") {
        Err(SceneError::Parse {
            file, line, col, ..
        }) => {
            assert_eq!(file, "broken.ron");
            assert!(
                line == line_of_mass || line == line_of_mass + 1,
                "line {line}"
            );
            assert!(col > 0);
        }
        other => panic!("expected a Parse error, got {other:?}"),
    }
}

#[test]
fn unknown_fields_are_errors() {
    let text = std::fs::read_to_string(BASE)
        .unwrap()
        .replace("mass: 2.3,", "mass: 2.3, colour: \"red\",");
    let err = Scene::from_ron(&text, "extra.ron").unwrap_err();
    assert!(err.to_string().contains("colour"), "{err}");
    assert!(matches!(err, SceneError::Parse { .. }));
}

#[test]
fn overrides_reach_into_enum_variants_and_name_bad_parts() {
    let s = load_with(&["maneuver.brake.torque=2.5"]).unwrap();
    assert_eq!(
        s.maneuver.brake,
        hopsim::scene::Brake::Constant { torque: 2.5 }
    );
    let s = load_with(&["maneuver.brake=Impulsive"]).unwrap();
    assert_eq!(s.maneuver.brake, hopsim::scene::Brake::Impulsive);
    let s = load_with(&[
        "maneuver.brake=Constant(torque: 2.0)",
        "simulation.stop=Time(30)",
    ])
    .unwrap();
    assert_eq!(s.simulation.stop, hopsim::scene::Stop::Time(30.0));
    let s = load_with(&["simulation.initial_penetration=Some(1.0e-4)"]).unwrap();
    assert_eq!(s.simulation.initial_penetration, Some(1.0e-4));

    let msg = |sets: &[&str]| match load_with(sets) {
        Err(e @ SceneError::Override { .. }) => e.to_string(),
        other => panic!("{sets:?}: expected an Override error, got {other:?}"),
    };
    let m = msg(&["hopper.colour=1"]);
    assert!(m.contains("`hopper` has no field `colour`"), "{m}");
    let m = msg(&["maneuver.brake=Impulsive", "maneuver.brake.torque=2"]);
    assert!(m.contains("Impulsive") && m.contains("torque"), "{m}");
    let m = msg(&["nosuch.field=1"]);
    assert!(m.contains("no field `nosuch`"), "{m}");
    let m = msg(&["maneuver.brake=Hammer"]);
    assert!(m.contains("Hammer"), "{m}");
}

#[test]
fn shipped_scenes_all_load() {
    let mut n = 0;
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            Scene::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 6);
}

#[test]
fn constant_brake_below_tau_min_is_refused_at_load() {
    // τ_min = 1.585e-3 N·m for the Hedgehog on Phobos (Table 1, by hand): 1e-9 N·m never tips it.
    let fields = invalid_fields(&["maneuver.brake=Constant(torque: 1e-9)"]);
    assert_eq!(fields[0], "maneuver.brake.torque");
    assert!(load_with(&["maneuver.brake=Constant(torque: 2e-3)"]).is_ok());
}

#[test]
fn stop_time_beyond_max_time_is_refused() {
    let fields = invalid_fields(&["simulation.stop=Time(1e6)", "simulation.max_time=10"]);
    assert_eq!(fields, ["simulation.stop", "simulation.max_time"]);
}

#[test]
fn overflowing_gravity_and_rpm_are_refused_with_short_values() {
    for (set, field) in [
        ("environment.gravity=1e308", "environment.gravity"),
        ("maneuver.flywheel_rpm=1e308", "maneuver.flywheel_rpm"),
    ] {
        let err = load_with(&[set]).unwrap_err();
        let text = err.to_string();
        assert!(text.contains(field), "{text}");
        assert!(text.contains("1e308") && text.len() < 300, "{text}");
    }
}

#[test]
fn negative_zero_rpm_is_normalised_to_zero() {
    let scene = load_with(&["maneuver.flywheel_rpm=-0.0"]).unwrap();
    assert!(scene.maneuver.flywheel_rpm.is_sign_positive());
}

#[test]
fn penetration_beyond_a_tenth_of_the_spike_or_zero_is_refused() {
    // spike_length = 0.168 m: 1 m is below the spike's root.
    let fields = invalid_fields(&["simulation.initial_penetration=Some(1.0)"]);
    assert_eq!(fields[0], "simulation.initial_penetration");
    invalid_fields(&["simulation.initial_penetration=Some(0.0)"]);
    assert!(load_with(&["simulation.initial_penetration=Some(1e-4)"]).is_ok());
}

#[test]
fn stable_step_limit_is_finite_for_tiny_stiffness_and_refused_for_extreme_values() {
    // Tiny K: the limit tends to 1/c = m_eff / C, not the cancelled 0 of (−c + √(c² + 2k)) / k.
    let scene = load_with(&["environment.contact.stiffness=1e-20"]).unwrap();
    let m_eff = scene.params().tip_effective_mass();
    let damping = scene.environment.contact.damping;
    let limit = hopsim::scene::contact_step_limit(&scene).unwrap();
    assert!((limit * damping / m_eff - 1.0).abs() < 1e-9, "{limit}");
    // K = 1e308 overflows c² + 2k: no stable step exists in f64, an error naming K, C, m.
    let fields = invalid_fields(&["environment.contact.stiffness=1e308"]);
    assert!(fields.contains(&"environment.contact.stiffness".to_string()));
}

#[test]
fn set_value_shape_must_match_the_field_type() {
    for set in [
        "hopper.mass=Some(3)",
        "hopper.mass=None",
        "hopper.mass=Foo(3)",
        "simulation.initial_penetration=Some(Some(1e-4))",
    ] {
        match load_with(&[set]) {
            Err(SceneError::Override { .. }) => {}
            other => panic!("{set}: expected an Override error, got {other:?}"),
        }
    }
    // The right shapes still apply.
    let scene = load_with(&["simulation.initial_penetration=Some(2e-4)", "hopper.mass=3"]).unwrap();
    assert_eq!(scene.simulation.initial_penetration, Some(2e-4));
    assert_eq!(scene.hopper.mass, 3.0);
    assert!(load_with(&["simulation.initial_penetration=None"]).is_ok());
}
