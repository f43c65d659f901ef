//! Errors at the simulation and study boundaries; scene errors live in [`crate::scene`].

use crate::scene::SceneError;
use thiserror::Error;

/// A simulation that cannot go on or whose result would be garbage.
#[derive(Debug, Error)]
pub enum SimError {
    /// NaN, infinity or energy growing beyond the ledger.
    #[error("simulation unstable at t = {time_s:.6} s: {reason}")]
    Unstable {
        /// s of simulated time.
        time_s: f64,
        /// What was seen.
        reason: String,
    },
    /// The integrator could not meet its tolerance.
    #[error("step size fell to {step_s:.3e} s at t = {time_s:.6} s: the tolerances cannot be met")]
    StepSize {
        /// s of simulated time.
        time_s: f64,
        /// s, the rejected step.
        step_s: f64,
    },
    /// The run reached `simulation.max_time` before its stop condition.
    #[error(
        "no {what} by t = {} s (simulation.max_time)",
        crate::common::short(*time_s)
    )]
    Timeout {
        /// What did not happen.
        what: String,
        /// s of simulated time.
        time_s: f64,
    },
    /// The rover does not launch, in any model: the reason names the rule (Eq 6, Eq 19) or
    /// what the engine saw, and the figures.
    #[error("the rover does not hop: {reason}")]
    NoHop {
        /// Why it stays on the ground.
        reason: String,
    },
    /// The model does not apply to this scene (the reason says which field).
    #[error("{0}")]
    NotApplicable(String),
    /// A rapier user's loop called the hopper's plugin out of order or with a step that is
    /// no positive time (`engine::Hopper`).
    #[error("hopper plugin: {0}")]
    PluginCall(String),
    /// A result holds a number that is not finite (overflow, 0/0): the last guard every
    /// output passes ([`crate::Summary::check_finite`]), so no `null` or `NaN` leaves with
    /// exit 0.
    #[error(
        "the {model} model's result has {key} = {value}, not a finite number: nothing is \
         printed or written"
    )]
    NonFinite {
        /// The model.
        model: String,
        /// The summary key (`touchdowns[i].field` for a touchdown).
        key: String,
        /// The value, `NaN` or `±inf`.
        value: String,
    },
    /// A phase of the maneuver program cannot be carried out (the reason says why and what
    /// it would need).
    #[error("the maneuver cannot go on at t = {time_s:.6} s: {reason}")]
    Maneuver {
        /// s of simulated time.
        time_s: f64,
        /// Why, with the figures.
        reason: String,
    },
    /// The run would pass one of the engine's stated limits (steps, trajectory rows).
    #[error("stopped at t = {time_s:.6} s: {reason}")]
    Limit {
        /// s of simulated time.
        time_s: f64,
        /// Which limit, its figure and what to change.
        reason: String,
    },
}

/// Any error of the library's public calls.
#[derive(Debug, Error)]
pub enum Error {
    /// A scene or sweep file is wrong.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A study was cancelled through its cancel flag before it finished; nothing was written.
    #[error("interrupted after {done} of {total} runs; nothing was written")]
    Interrupted {
        /// Runs finished.
        done: usize,
        /// Runs the study has.
        total: usize,
    },
    /// An output could not be written.
    #[error("{path}: {message}")]
    Output {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}
