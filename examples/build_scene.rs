//! Build a scene in Rust, without a file, and run every model on it.
//!
//! `cargo run --release --example build_scene`

use hopsim::prelude::*;
use hopsim::scene::{ContactLaw, Formulation, Integrator, Motor, SpikeLayout};

fn main() -> Result<(), Error> {
    let scene = SceneFile {
        name: "hedgehog-on-a-comet".into(),
        hopper: Hopper {
            mass: 2.3,
            inertia: 0.013,
            flywheel_inertia: 9.5e-4,
            spike_length: 0.168,
            spike_angle_deg: 45.0,
            spikes: SpikeLayout::Rhombus,
            body_radius: None,
            spike_suspension: None,
        },
        environment: Environment {
            gravity: 1.0e-4, // a small comet nucleus
            slope_deg: 10.0,
            terrain: Terrain::Plane,
            contact: Contact {
                stiffness: 1.0e4,
                damping: 1.0e3,
                friction: 1.0,
                law: ContactLaw::KelvinVoigt,
                restitution: None,
            },
            start_x: 0.0,
            start_height: None,
            start_velocity: (0.0, 0.0),
            start_angle_deg: 0.0,
            start_rate_radps: 0.0,
        },
        maneuver: Maneuver {
            flywheel_rpm: 800.0,
            brake: Brake::Constant { torque: 3.0 },
            spin_up: None,
            hold_s: 1.0,
            motor: Motor::default(),
            program: None,
        },
        simulation: Simulation {
            formulation: Formulation::Coupled,
            integrator: Integrator::Rosenbrock,
            ..Simulation::default()
        },
    }
    // The same checks as a scene file gets, and `--set`-style overrides.
    .prepare(
        &[Override::parse("environment.slope_deg=5")?],
        "build_scene",
    )?;

    for model in [Model::Analytic, Model::Reduced, Model::Engine] {
        let run = run(&scene, model)?;
        let s = &run.summary;
        println!(
            "{model:>8}: hop angle {:7.3}°, speed {:.5} m/s, range {:9.3} m",
            s.hop_angle_deg, s.hop_speed_mps, s.range_flat_m
        );
    }
    Ok(())
}
