//! hopsim: internally-actuated hopping rovers on low-gravity bodies.
//!
//! The rover is the Hedgehog of the paper *Mobility Characterization and Dynamical Analysis of
//! a Surface Hopper for Low-gravity Environments*: a body with corner spikes that hops by
//! braking an internal flywheel. hopsim models one scene three ways, side by side:
//!
//! - [`analytic`]: the paper's closed forms (its §3), one function per equation, corrected
//!   where the printed ones are wrong (Eqs 13, 27, 28);
//! - [`reduced`]: the paper's stride model (Eq 27 corrected on slopes), integrated to liftoff
//!   with located events;
//! - [`engine`]: a rapier2d-f64 multibody with its own contact law, friction and landing
//!   gear, through the flight, the landing and the rebounds to rest.
//!
//! They share the scene types ([`scene`]: a RON file read into a [`scene::SceneFile`] and
//! validated once into a [`scene::Scene`]) and produce one [`Summary`], so every study runs any
//! model: [`study`] runs one model, plans a hop, compares the models, sweeps parameters and
//! chains traverses; [`montecarlo`] runs landing-dispersion studies; [`output`] writes JSON,
//! CSV and SVG. SI units inside; scene files give angles in degrees and the flywheel speed in
//! rpm. The library never prints: progress is a callback, cancellation a flag.
//!
//! The user guide, the physics and the validation are in the book (`docs/`, `mdbook build
//! docs`); `ARCHITECTURE.md` is the map of the code.
//!
//! # Example
//!
//! ```
//! use hopsim::prelude::*;
//! use std::path::Path;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[])?;
//! let pin = run(&scene, Model::Analytic)?.summary;
//! let stride = run(&scene, Model::Reduced)?.summary;
//! // Both models tip the rover with the same Eq 6 torque and hop over 150 m on Phobos.
//! assert_eq!(pin.tau_min_Nm, stride.tau_min_Nm);
//! assert!(stride.range_flat_m > 150.0);
//! # Ok(())
//! # }
//! ```
#![warn(missing_docs)]

pub mod analytic;
pub mod common;
pub mod engine;
mod error;
pub mod montecarlo;
pub mod output;
pub mod reduced;
pub mod scene;
pub mod study;
mod summary;

pub use error::{Error, SimError};
pub use summary::{
    BrakeEngagement, ContactPart, ContactsByPart, Event, EventKind, FlywheelStop, KeyKind, Launch,
    Model, PinLiftoff, RestPose, RunOutput, SUMMARY_KEYS, Summary, SummaryKey, Touchdown,
    Trajectory, summary_key,
};

/// What a Rust user needs to build and run a scene.
pub mod prelude {
    pub use crate::scene::{
        Brake, Contact, Environment, Formulation, Hopper, Maneuver, Override, Scene, SceneFile,
        Simulation, Stop, Terrain,
    };
    pub use crate::study::run;
    pub use crate::{Error, Model, RunOutput, SimError, Summary};
}

/// The README's and the book's Rust examples, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
#[doc = include_str!("../docs/src/api.md")]
pub struct DocumentationExamples;
