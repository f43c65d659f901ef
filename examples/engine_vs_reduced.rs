//! The engine against the reduced model in its `Coupled` formulation where their assumptions
//! coincide: high friction, a constant brake above τ*, flat and sloped planes.
//!
//! `cargo run --release --example engine_vs_reduced [-- SCENE]`
use hopsim::scene::{Override, Scene};
use hopsim::{Model, study};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "scenes/hedgehog_phobos.ron".into());
    let base = Scene::load(Path::new(&path), &[])?;
    println!(
        "{:>6} {:>6} {:>8} | {:>10} {:>10} {:>8} | {:>9} {:>9} {:>7} | {:>7} {:>8}",
        "μ", "β°", "τ̄ N·m", "v_red", "v_eng", "dv %", "γ_red°", "γ_eng°", "dγ°", "T_red", "T_eng"
    );
    let (mut worst_v, mut worst_g) = (0.0f64, 0.0f64);
    for mu in [10.0, 100.0] {
        for beta in [-15.0, 0.0, 15.0, 30.0] {
            for torque in [6.0, 10.0, 20.0, 50.0, 100.0] {
                let sets = [
                    format!("environment.contact.friction={mu}"),
                    format!("environment.slope_deg={beta}"),
                    format!("maneuver.brake=Constant(torque: {torque})"),
                    "simulation.stop=Liftoff".to_string(),
                ];
                let sets: Vec<Override> = sets
                    .iter()
                    .map(|s| Override::parse(s))
                    .collect::<Result<_, _>>()?;
                let mut sets = sets;
                sets.push(Override::parse("simulation.formulation=Coupled")?);
                let scene = base.with_overrides(&sets, &path)?;
                let red = study::run(&scene, Model::Reduced)?.summary;
                let eng = study::run(&scene, Model::Engine)?.summary;
                let dv = 100.0 * (eng.hop_speed_mps / red.hop_speed_mps - 1.0);
                let dg = eng.hop_angle_deg - red.hop_angle_deg;
                worst_v = worst_v.max(dv.abs());
                worst_g = worst_g.max(dg.abs());
                println!(
                    "{mu:>6} {beta:>6} {torque:>8} | {:>10.6} {:>10.6} {dv:>8.3} | {:>9.4} {:>9.4} {dg:>7.3} | {:>7.4} {:>8.4}",
                    red.hop_speed_mps,
                    eng.hop_speed_mps,
                    red.hop_angle_deg,
                    eng.hop_angle_deg,
                    red.stride_duration_s,
                    eng.stride_duration_s
                );
            }
        }
    }
    println!("largest difference: {worst_v:.3} % in hop speed, {worst_g:.3}° in hop angle");
    Ok(())
}
