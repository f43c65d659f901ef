//! What the engine shows that the paper's pinned model cannot: below τ* and at realistic
//! friction the stance tip slips and the launch leaves at another angle. Reduced model (Coupled,
//! pinned tip) beside it. No skips on Phobos: the brake spins the body after the first liftoff,
//! but the next spike sweeps past 22–40 mm above the ground (the centre has risen faster than
//! the spin brings it round; gravity takes back ~0.1 mm meanwhile); `tests/engine_skips.rs`
//! has scenes at 0.3–1 m/s² where it strikes.
//!
//! `cargo run --release --example engine_slip`
use hopsim::scene::{Override, Scene};
use hopsim::{Model, study};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "{:>5} {:>6} | {:>8} {:>8} {:>5} {:>8} {:>8} {:>6} {:>5} {:>5} | {:>8} {:>8}",
        "μ",
        "τ̄",
        "1st lift",
        "launch",
        "skips",
        "v m/s",
        "γ°",
        "|Ft/Fn|",
        "slip",
        "stop<",
        "v pin",
        "γ pin°"
    );
    for mu in [0.5, 0.7, 1.0, 10.0] {
        for torque in [0.5, 1.0, 2.0, 4.0, 5.5, 8.0] {
            let sets = [
                format!("environment.contact.friction={mu}"),
                format!("maneuver.brake=Constant(torque: {torque})"),
                "simulation.stop=Liftoff".to_string(),
            ];
            let mut sets: Vec<Override> = sets
                .iter()
                .map(|s| Override::parse(s))
                .collect::<Result<_, _>>()?;
            sets.push(Override::parse("simulation.formulation=Coupled")?);
            let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &sets)?;
            let e = study::run(&scene, Model::Engine)?.summary;
            let r = study::run(&scene, Model::Reduced)?.summary;
            println!(
                "{mu:>5} {torque:>6} | {:>8.4} {:>8.4} {:>5} {:>8.4} {:>8.2} {:>6.2} {:>5} {:>5} | {:>8.4} {:>8.2}",
                e.first_liftoff_s.unwrap_or(f64::NAN),
                e.stride_duration_s,
                e.skips.unwrap_or(0),
                e.hop_speed_mps,
                e.hop_angle_deg,
                e.max_friction_ratio.unwrap_or(f64::NAN),
                if e.stance_slipped == Some(true) {
                    "yes"
                } else {
                    "no"
                },
                if e.flywheel_stopped_before_liftoff {
                    "yes"
                } else {
                    "no"
                },
                r.hop_speed_mps,
                r.hop_angle_deg
            );
        }
    }
    Ok(())
}
