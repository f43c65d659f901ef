//! A landing study from Rust: how the surface's restitution changes the bounces and where the
//! rover comes to rest, on the shipped flat landing scene.
//!
//! `cargo run --release --example landing_study`

use hopsim::prelude::*;
use std::path::Path;

fn main() -> Result<(), Error> {
    let base = Scene::load(Path::new("scenes/landing_flat.ron"), &[])?;
    println!(
        "restitution  bounces  first touchdown [m/s]  energy lost at 1st impact [J]  rest x [m]  rest t [s]"
    );
    for e in [0.1, 0.2, 0.3, 0.45, 0.6] {
        let scene = base.clone().prepare(
            &[Override::number("environment.contact.restitution", e)],
            "landing study",
        )?;
        let s = run(&scene, Model::Engine)?.summary;
        let first = s.touchdowns.as_ref().and_then(|t| t.first());
        println!(
            "{e:>11.2}  {:>7}  {:>21.4}  {:>29.4e}  {:>10.3}  {:>10.1}",
            s.bounces.unwrap_or(0),
            first.map_or(f64::NAN, |t| t.speed_mps),
            first.and_then(|t| t.energy_lost_J).unwrap_or(f64::NAN),
            s.rest_x_m.unwrap_or(f64::NAN),
            s.rest_time_s.unwrap_or(f64::NAN),
        );
    }
    Ok(())
}
