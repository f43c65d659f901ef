//! Planning the flywheel speed for a hop distance: Eq 30 by hand, and its round trip through
//! the stride model.

use crate::util::{self, Edit};
use hopsim::Model;
use hopsim::scene::Scene;
use hopsim::study::{plan, run};

fn scene(sets: &[&str]) -> Scene {
    util::load("scenes/hedgehog_phobos.ron", sets)
}

#[test]
fn analytic_plan_is_eq_30_with_table_1() {
    let s = scene(&["maneuver.brake=Impulsive"]);
    let p = plan(&s, 50.0, Model::Analytic).expect("plans");
    // Eq 30 with η = I_f / (I_r + m l²), α + β = 45°, by hand.
    let eta = 9.5e-4 / (0.013 + 2.3 * 0.168f64.powi(2));
    let w = (50.0 * 5.8e-3 / (eta * eta * 0.168f64.powi(2))).sqrt();
    assert!((p.flywheel_rpm - w * 30.0 / std::f64::consts::PI).abs() < 1e-9);
    assert!((p.summary.range_flat_m - 50.0).abs() < 1e-9);
}

#[test]
fn analytic_plan_notes_the_impulsive_assumption_for_a_constant_brake() {
    let s = scene(&["maneuver.brake=Constant(torque: 6.0)"]);
    let p = plan(&s, 50.0, Model::Analytic).expect("plans");
    assert!(
        p.notes.iter().any(|n| n.contains("impulsive")),
        "{:?}",
        p.notes
    );
}

#[test]
fn a_distance_that_is_not_positive_is_refused() {
    let s = scene(&[]);
    assert!(plan(&s, 0.0, Model::Analytic).is_err());
    assert!(plan(&s, f64::NAN, Model::Reduced).is_err());
}

/// Eq 30 round trip: plan 50 m analytically, run the stride model at that speed with an
/// impulsive brake, and get the distance back within 0.5 %.
#[test]
fn eq_30_round_trips_through_the_stride_model() {
    for sets in [
        &["maneuver.brake=Impulsive"][..],
        &["maneuver.brake=Impulsive", "environment.slope_deg=15"][..],
        &[
            "maneuver.brake=Impulsive",
            "simulation.initial_penetration=Some(1.0e-4)",
        ][..],
    ] {
        let s = scene(sets);
        let p = plan(&s, 50.0, Model::Analytic).expect("plans");
        let mut at = s.clone();
        at = at.edit(|sf| sf.maneuver.flywheel_rpm = p.flywheel_rpm);
        let hop = run(&at, Model::Reduced)
            .expect("the stride model runs")
            .summary;
        // Measured: 0.002 % from static equilibrium (README), 0.043 % with the paper's 1 N
        // preload, whose released spring adds to the push; the bounds keep a factor 2–5.
        let preload = sets
            .iter()
            .any(|s| s.starts_with("simulation.initial_penetration"));
        let bound = if preload { 1e-3 } else { 1e-4 };
        assert!(
            (hop.range_flat_m - 50.0).abs() < bound * 50.0,
            "{sets:?}: {} m at {} rpm",
            hop.range_flat_m,
            p.flywheel_rpm
        );
    }
}

#[test]
fn reduced_plan_hits_the_distance_near_the_eq_30_speed() {
    let s = scene(&["maneuver.brake=Impulsive"]);
    let analytic = plan(&s, 50.0, Model::Analytic).expect("plans");
    let reduced = plan(&s, 50.0, Model::Reduced).expect("plans");
    assert!((reduced.summary.range_flat_m - 50.0).abs() <= 50.0 * 1.0e-6);
    // Its own run at that speed gives the same hop (the plan reports the run it found).
    let mut at = s.clone();
    at = at.edit(|sf| sf.maneuver.flywheel_rpm = reduced.flywheel_rpm);
    let hop = run(&at, Model::Reduced).expect("runs").summary;
    assert!((hop.range_flat_m - 50.0).abs() <= 50.0 * 1.0e-6);
    assert!((reduced.flywheel_rpm / analytic.flywheel_rpm - 1.0).abs() < 0.005);
}

#[test]
fn reduced_plan_with_a_constant_brake_hits_the_distance() {
    // Above τ*: the brake ends before liftoff and the hop grows with the speed.
    let s = scene(&["maneuver.brake=Constant(torque: 20.0)"]);
    let p = plan(&s, 30.0, Model::Reduced).expect("plans");
    assert!((p.summary.range_flat_m - 30.0).abs() <= 30.0 * 1.0e-6);
}

#[test]
fn plan_distance_beyond_the_rpm_limit_names_distance_and_range() {
    let scene = hopsim::scene::Scene::load(
        std::path::Path::new("scenes/hedgehog_phobos_impulsive.ron"),
        &[],
    )
    .unwrap();
    match hopsim::study::plan(&scene, 1e308, hopsim::Model::Analytic) {
        Err(hopsim::Error::Scene(hopsim::scene::SceneError::Invalid { fields, .. })) => {
            assert_eq!(fields, ["--distance"])
        }
        other => panic!("{other:?}"),
    }
}
