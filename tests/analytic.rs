//! The analytic model against hand-computed Table 1 figures and its own limits.

use hopsim::analytic::*;
use hopsim::scene::{Override, Params, Scene};
use std::path::Path;

fn params(sets: &[&str]) -> Params {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &o)
        .unwrap()
        .params()
}

// Table 1 by hand: I_p = 0.013 + 2.3 · 0.168² = 0.0779152 kg·m²; ω_f = 5000 rpm = 523.599 rad/s.
const IP: f64 = 0.0779152;
const OMEGA: f64 = 523.598_775_598_298_9;

#[test]
fn table1_figures() {
    let p = params(&[]);
    assert!((p.inertia_about_tip() - IP).abs() < 1e-12);
    // Eq 6: τ_min = 2.3 · 5.8e-3 · 0.168 · sin 45° = 1.584711e-3 N·m.
    assert!((tipping_torque(&p) - 1.584_711e-3).abs() < 1e-9);
    // Eq 13 corrected: η = I_f / I_p = 9.5e-4 / 0.0779152 = 0.0121927 (by hand, 6 digits: the
    // bound is the rounding of the last digit).
    assert!((energy_efficiency(&p) - 0.012_192_7).abs() < 1e-7);
    // Eq 9: θ̇₀ = 9.5e-4 · 523.599 / 0.0779152 = 6.38411 rad/s.
    assert!((impulsive_body_rate(&p) - 6.384_11).abs() < 1e-5);
    // Eq 14 at 6 N·m: Δt = 9.5e-4 · 523.599 / 6 = 0.0829031 s.
    assert!((brake_duration(&p, 6.0) - 0.082_903_1).abs() < 1e-7);
}

#[test]
fn impulsive_hop_on_flat_phobos_goes_198_m() {
    let s =
        summarize(&Scene::load(Path::new("scenes/hedgehog_phobos_impulsive.ron"), &[]).unwrap())
            .unwrap();
    let v = 0.168 * 9.5e-4 * OMEGA / IP;
    assert!((s.hop_speed_mps - v).abs() < 1e-12);
    assert!((s.hop_angle_deg - 45.0).abs() < 1e-12);
    assert_eq!(s.stride_duration_s, 0.0);
    // Eq 20 at 45°: v² / g = 1.07253² / 5.8e-3 = 198.33 m; flat ground: both ranges agree.
    assert!((s.range_flat_m - 198.33).abs() < 0.01, "{}", s.range_flat_m);
    assert!((s.range_slope_m - s.range_flat_m).abs() < 1e-9);
    // The efficiency is the kinetic energy ratio of Eq 11 and 12.
    let e_before = 0.5 * 9.5e-4 * OMEGA * OMEGA;
    let e_after = 0.5 * IP * (v / 0.168).powi(2);
    assert!((s.efficiency - e_after / e_before).abs() < 1e-15);
}

#[test]
fn eq30_inverts_eq20_with_eq29() {
    for sets in [
        &[][..],
        &["environment.slope_deg=15"],
        &["hopper.spike_angle_deg=30"],
    ] {
        let p = params(sets);
        for d in [1.0, 50.0, 400.0] {
            let mut q = p;
            q.flywheel_speed = required_flywheel_speed(&p, d);
            let (theta, rate) = impulsive_hop(&q);
            let range = ballistic_range(q.spike_length * rate, theta, q.gravity);
            assert!((range / d - 1.0).abs() < 1e-12, "{sets:?} {d}: {range}");
        }
    }
    // 50 m on Phobos: ω = √(50 · 5.8e-3) / (η l) = 262.9 rad/s ≈ 2510 rpm.
    let w = required_flywheel_speed(&params(&[]), 50.0);
    assert!(
        (w * 30.0 / std::f64::consts::PI - 2510.5).abs() < 1.0,
        "{w}"
    );
}

#[test]
fn aggressive_limit_is_the_integral_of_eq16() {
    let p = params(&[]);
    let torque = 50.0;
    let dt = brake_duration(&p, torque);
    // Integrate θ̈ = −τ̄ / I_p by the trapezoid rule (exact for constant acceleration).
    let (mut theta, mut rate) = (p.initial_stance_angle(), 0.0);
    let n = 1000;
    let h = dt / n as f64;
    for _ in 0..n {
        let acc = -torque / IP;
        theta += rate * h + 0.5 * acc * h * h;
        rate += acc * h;
    }
    assert!((aggressive_angle(&p, torque, dt) - theta).abs() < 1e-12);
    assert!((aggressive_rate(&p, torque, dt) - rate).abs() < 1e-12);
    // At Δt the body has all the flywheel's momentum about the tip: I_p θ̇ = −I_f ω_f.
    assert!((IP * rate + 9.5e-4 * OMEGA).abs() < 1e-12);
}

#[test]
fn eq19_reaction_is_newtons_law_on_the_centre_of_mass() {
    // Independent of Eq 19's closed form: the centre of mass sits at l cos(θ − β) along the
    // slope normal from the pinned tip; its normal acceleration, by a central second
    // difference along θ(t) = θ + θ̇ t + ½ θ̈ t², gives R_N = m (g cos β + a_n).
    let p = params(&["environment.slope_deg=15"]);
    let beta = 15f64.to_radians();
    let (m, g, l) = (2.3, 5.8e-3, 0.168);
    let h = 1e-4;
    for &(theta, rate, acc) in &[
        (0.9, 0.1, 0.0),
        (0.9, 0.3, -0.1),
        (1.0, 0.05, -2.0),
        (0.5, 0.6, 1.0),
        (1.2, 0.4, 0.02),
    ] {
        let height = |t: f64| l * (theta + rate * t + 0.5 * acc * t * t - beta).cos();
        let a_n = (height(h) - 2.0 * height(0.0) + height(-h)) / (h * h);
        let newton = m * (g * beta.cos() + a_n);
        let r = normal_reaction(&p, theta, rate, acc);
        // The second difference errs by O(h²) ≈ 1e-8 of the terms (measured ≤ 3e-9 N).
        assert!(
            (r - newton).abs() < 1e-7,
            "{theta} {rate} {acc}: {r} vs {newton}"
        );
        assert_eq!(
            hop_condition(&p, theta, rate, acc),
            newton < 0.0,
            "{theta} {rate} {acc}"
        );
    }
    // At rest the reaction is the weight's normal share m g cos β.
    let r = normal_reaction(&p, 1.0, 0.0, 0.0);
    assert!((r - m * g * beta.cos()).abs() < 1e-15);
}

#[test]
fn low_torque_gets_notes() {
    let scene = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[Override::parse("maneuver.brake.torque=0.01").unwrap()],
    )
    .unwrap();
    let s = summarize(&scene).unwrap();
    assert!(
        s.notes
            .iter()
            .any(|n| n.contains("aggressive-hop assumption")),
        "{:?}",
        s.notes
    );
    let strong = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[Override::parse("maneuver.brake.torque=100").unwrap()],
    )
    .unwrap();
    assert!(summarize(&strong).unwrap().notes.is_empty());
}

fn hops(model: hopsim::Model, rpm: f64) -> bool {
    let set = format!("maneuver.flywheel_rpm={rpm}");
    let scene = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[Override::parse(&set).unwrap()],
    )
    .unwrap();
    match hopsim::study::summary(&scene, model) {
        Ok(_) => true,
        Err(hopsim::Error::Sim(hopsim::SimError::NoHop { .. })) => false,
        Err(e) => panic!("{model} at {rpm} rpm: {e}"),
    }
}

#[test]
fn analytic_model_refuses_a_hop_that_eq19_forbids_at_50_rpm() {
    // The reduced model integrates the stance separately (Eqs 21–27): at 50 rpm the body stops
    // turning before liftoff (README: no hop below 100–140 rpm), at 1000 rpm it hops.
    for rpm in [50.0, 1000.0] {
        assert_eq!(
            hops(hopsim::Model::Analytic, rpm),
            hops(hopsim::Model::Reduced, rpm),
            "{rpm} rpm"
        );
    }
    assert!(!hops(hopsim::Model::Analytic, 50.0));
}
