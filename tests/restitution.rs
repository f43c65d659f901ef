//! What `environment.contact.restitution` gives on one tip, two tips and a face under each law,
//! against the laws' closed forms; and the calibration recovering known contact fields from the
//! engine's own drops with stated noise.

use crate::util::load;
use hopsim::engine::contact::{damping_ratio_for_restitution, unilateral_restitution};
use hopsim::study::{Drop, FitParameter, calibrate, simulate_drop};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const LAWS: [&str; 2] = ["KelvinVoigt", "HuntCrossley"];

/// The Phobos Hedgehog with a law and a restitution.
fn scene(law: &str, e: f64, extra: &[&str]) -> hopsim::scene::Scene {
    let law = format!("environment.contact.law={law}");
    let e = format!("environment.contact.restitution=Some({e})");
    let mut sets = vec![law.as_str(), e.as_str()];
    sets.extend(extra);
    load("scenes/hedgehog_phobos.ron", &sets)
}

/// Vertical rebound ratio of a drop straight down at `speed` and `attitude_deg`.
fn vertical_ratio(s: &hopsim::scene::Scene, speed: f64, attitude_deg: f64) -> f64 {
    let d = simulate_drop(s, speed, 0.0, attitude_deg).unwrap();
    d.rebound_speed_mps * d.rebound_angle_deg.to_radians().cos() / speed
}

#[test]
fn one_tip_in_line_with_the_centre_of_mass_rebounds_at_the_requested_restitution() {
    // Attitude 45°: the forward spike (at −45° in the body) points straight down under the
    // centre of mass, one spring carrying the rover's mass. Measured: within 2.4e-3 of e
    // (Hunt–Crossley at e = 0.05 and 0.05 m/s: Phobos gravity acts over the contact's tens of
    // milliseconds, 1e-4 m/s of 0.05); 5e-3 is twice that. The former Hunt–Crossley mapping
    // gave 0.50 for 0.05: this fails it.
    for law in LAWS {
        for e in [0.05, 0.3, 0.83, 0.99] {
            let s = scene(law, e, &[]);
            for speed in [0.05, 0.3, 1.0] {
                let ratio = vertical_ratio(&s, speed, 45.0);
                assert!(
                    (ratio - e).abs() < 5e-3,
                    "{law}, e = {e} at {speed} m/s: rebound ratio {ratio}"
                );
            }
        }
    }
}

#[test]
fn two_tips_and_a_face_rebound_as_springs_in_parallel() {
    // Upright, both stance tips land together: the linear law's ζ is for one spring carrying
    // m, so N contacts in parallel give ζ √N and the rebound e(√N ζ) of the unilateral law.
    // Hunt–Crossley's rebound depends on C v₀ / K alone, whatever mass a contact carries:
    // e on any number of contacts landing together. The face: a disk of radius l cos α
    // touching with both tips (three contacts).
    let l_cos = 0.168 * 45f64.to_radians().cos();
    let face = format!("hopper.body_radius=Some({l_cos})");
    for e in [0.05, 0.3, 0.83] {
        let zeta = damping_ratio_for_restitution(e);
        for (contacts, extra) in [(2.0_f64, vec![]), (3.0, vec![face.as_str()])] {
            let kv = vertical_ratio(&scene("KelvinVoigt", e, &extra), 0.3, 0.0);
            let closed = unilateral_restitution(contacts.sqrt() * zeta);
            // Measured: within 2.6e-3 of the closed form (e = 0.3, the face); 5e-3 is twice that.
            assert!(
                (kv - closed).abs() < 5e-3,
                "Kelvin–Voigt e = {e}, {contacts} contacts: {kv} against {closed}"
            );
            let hc = vertical_ratio(&scene("HuntCrossley", e, &extra), 0.3, 0.0);
            assert!(
                (hc - e).abs() < 5e-3,
                "Hunt–Crossley e = {e}, {contacts} contacts: {hc}"
            );
        }
    }
}

#[test]
fn a_calibration_recovers_the_fields_the_drops_were_simulated_with() {
    // Drops at three speeds, straight and oblique, upright and tilted, simulated with K = 1e4,
    // e = 0.4 and μ = 0.3, and 2 mm/s of Gaussian noise (seed 7) on each velocity component;
    // the fit starts from e = 0.7, μ = 0.6. Each recovered value must lie within 3 of its
    // standard errors of the truth (each fails with probability 0.27 % under the noise alone),
    // and σ must be the noise's within its sampling spread for 22 degrees of freedom (±50 %).
    let truth = scene("KelvinVoigt", 0.4, &["environment.contact.friction=0.3"]);
    let cases = [
        (0.05, 0.0, 45.0),
        (0.3, 0.0, 45.0),
        (1.0, 0.0, 45.0),
        (0.3, 0.0, 0.0),
        (0.3, 30.0, 0.0),
        (1.0, 30.0, 20.0),
        (0.3, -40.0, 10.0),
        (1.0, 45.0, 0.0),
        (0.5, 20.0, 35.0),
        (0.5, -20.0, 0.0),
        (0.2, 50.0, 45.0),
        (0.8, 10.0, 30.0),
    ];
    let noise = 2e-3;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let gauss = Normal::new(0.0, noise).unwrap();
    let measured: Vec<Drop> = cases
        .iter()
        .map(|&(v, a, att)| {
            let d = simulate_drop(&truth, v, a, att).unwrap();
            let r = d.rebound_angle_deg.to_radians();
            let vx = d.rebound_speed_mps * r.sin() + gauss.sample(&mut rng);
            let vy = d.rebound_speed_mps * r.cos() + gauss.sample(&mut rng);
            Drop {
                rebound_speed_mps: vx.hypot(vy),
                rebound_angle_deg: vx.atan2(vy).to_degrees(),
                ..d
            }
        })
        .collect();
    let start = scene("KelvinVoigt", 0.7, &["environment.contact.friction=0.6"]);
    let fit = [
        FitParameter::new("environment.contact.restitution", 0.7),
        FitParameter::new("environment.contact.friction", 0.6),
    ];
    let c = calibrate(&start, &measured, &fit).unwrap();
    assert!(c.converged, "{c:?}");
    for (f, truth) in c.parameters.iter().zip([0.4, 0.3]) {
        assert!(
            (f.value - truth).abs() < 3.0 * f.standard_error && f.standard_error < 0.1 * truth,
            "{}: {} ± {} against {truth}",
            f.path,
            f.value,
            f.standard_error
        );
    }
    assert!(
        (c.sigma / noise - 1.0).abs() < 0.5,
        "σ = {} against the noise {noise}",
        c.sigma
    );
}
