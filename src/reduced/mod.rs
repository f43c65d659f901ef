//! The paper's reduced-order stride model (Eq 27, corrected on slopes).

use crate::scene::Scene;
use crate::{RunOutput, SimError};

/// Integrates the stride of `scene` to liftoff and reports the hop.
pub fn simulate(_scene: &Scene) -> Result<RunOutput, SimError> {
    Err(SimError::NotApplicable(
        "the reduced model is not built yet".into(),
    ))
}
