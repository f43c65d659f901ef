//! What several models and the outputs share: the scene's physics in SI units ([`Params`] and
//! its derived quantities), which model to run ([`Model`]), one bracketed root finder
//! ([`roots`]), the terrain's geometry ([`terrain`]) and how numbers read in text
//! ([`fmt_value`], [`short`]). Depends on no model and on no rapier type: the engine, the reduced
//! model, the analytic model, the studies and the SVG output all read it.

mod format;
mod model;
mod params;
mod program;
pub mod restitution;
pub mod roots;
pub mod terrain;

pub use format::{fmt_value, short};
pub use model::Model;
pub use params::{Params, radps_to_rpm, rpm_to_radps};
pub use program::{AttitudeGoal, Extension, MotorLimits, ProgramPhase};
