//! Every sweep of scenes/paper loads, carries the paper's settings and expands to the
//! number of cases its figure needs (without running them).

use hopsim::Model;
use hopsim::scene::{Brake, Formulation, Sweep, SweepTask};
use hopsim::study::{case_count, expand};
use std::path::PathBuf;

fn load(name: &str) -> Sweep {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/paper/{name}.ron"));
    Sweep::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn every_paper_sweep_expands_with_the_paper_settings() {
    for (name, cases) in [
        ("fig2_3", 3 * 61),
        ("fig4", 41),
        ("fig5_8", 600),
        ("fig6_9", 600),
        ("fig7", 600),
        ("fig10", 600),
    ] {
        let sweep = load(name);
        assert_eq!(
            sweep.models,
            vec![Model::Analytic, Model::Reduced],
            "{name}"
        );
        assert_eq!(case_count(&sweep).expect("counts"), cases, "{name}");
        let scenes = expand(&sweep).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(scenes.len(), cases, "{name}");
        for s in &scenes {
            assert_eq!(s.simulation.formulation, Formulation::Paper, "{name}");
            assert_eq!(s.simulation.initial_penetration, Some(1.0e-4), "{name}");
            assert_eq!(s.hopper.mass, 2.3, "{name}");
        }
        assert!(!sweep.plots.is_empty(), "{name}");
    }
}

#[test]
fn the_torque_figures_sweep_200_log_spaced_torques_on_three_slopes() {
    for (name, rpm, alpha, length) in [
        ("fig5_8", 5000.0, 45.0, 0.168),
        ("fig6_9", 5000.0, 30.0, 0.168),
        ("fig7", 2000.0, 45.0, 0.168),
        ("fig10", 5000.0, 45.0, 0.226),
    ] {
        let scenes = expand(&load(name)).expect("expands");
        let torque = |i: usize| match scenes[i].maneuver.brake {
            Brake::Constant { torque } => torque,
            Brake::Impulsive => panic!("{name}: a constant brake"),
        };
        assert!((torque(0) - 0.01).abs() < 1e-12 && (torque(199) - 100.0).abs() < 1e-9);
        assert!((torque(1) / torque(0) - 1e4f64.powf(1.0 / 199.0)).abs() < 1e-9);
        for (k, beta) in [0.0, 15.0, 30.0].into_iter().enumerate() {
            assert_eq!(scenes[200 * k].environment.slope_deg, beta, "{name}");
        }
        for s in &scenes {
            assert_eq!(s.maneuver.flywheel_rpm, rpm, "{name}");
            assert_eq!(s.hopper.spike_angle_deg, alpha, "{name}");
            assert_eq!(s.hopper.spike_length, length, "{name}");
        }
    }
}

#[test]
fn the_impulsive_figures_use_the_impulsive_brake() {
    for name in ["fig2_3", "fig4"] {
        for s in expand(&load(name)).expect("expands") {
            assert_eq!(s.maneuver.brake, Brake::Impulsive, "{name}");
        }
    }
    assert_eq!(load("fig4").task, SweepTask::Plan { distance: 50.0 });
    let g: Vec<f64> = expand(&load("fig4"))
        .expect("expands")
        .iter()
        .map(|s| s.environment.gravity)
        .collect();
    assert!((g[0] - 1e-5).abs() < 1e-18 && (g[40] - 1e-1).abs() < 1e-14);
}
