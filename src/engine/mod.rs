//! The rapier multibody model: hopper, brake controller, contact law, terrain, stepping.

pub mod terrain;

use crate::scene::Scene;
use crate::{RunOutput, SimError};

/// Simulates `scene` from the brake (or the build-up) to the stop condition.
pub fn simulate(_scene: &Scene) -> Result<RunOutput, SimError> {
    Err(SimError::NotApplicable(
        "the engine model is not built yet".into(),
    ))
}
