//! hopsim: internally-actuated hopping rovers on low-gravity bodies.
//!
//! Three models of one scene, side by side: the paper's closed forms ([`analytic`]), its
//! reduced-order stride model ([`reduced`]) and a rapier multibody ([`engine`]). They share
//! the scene types ([`scene`]) and the [`Summary`]; [`study`] runs sweeps and comparisons,
//! [`output`] writes JSON, CSV and SVG. See ARCHITECTURE.md for the map.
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
