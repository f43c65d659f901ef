//! The summary JSON object of the book's *Summary keys* (keys in [`Summary`]'s order, units in the names).

use crate::study::Plan;
use crate::{Error, Summary};
use serde::Serialize;

fn render(value: &impl Serialize) -> Result<String, Error> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| Error::Output {
        path: "<json>".into(),
        message: e.to_string(),
    })?;
    text.push('\n');
    Ok(text)
}

/// The summary as one pretty-printed JSON object, ending with a newline. Keys a model does
/// not compute are left out; a non-finite number is an error ([`Summary::check_finite`]).
pub fn summary_json(summary: &Summary) -> Result<String, Error> {
    summary.check_finite()?;
    render(summary)
}

/// `Ok` when the plan's flywheel speed is a finite number.
pub(crate) fn finite_rpm(plan: &Plan) -> Result<(), Error> {
    if plan.flywheel_rpm.is_finite() {
        return Ok(());
    }
    Err(crate::SimError::NonFinite {
        model: plan.summary.model.to_string(),
        key: "flywheel_rpm".into(),
        value: crate::common::short(plan.flywheel_rpm),
    }
    .into())
}

#[derive(Serialize)]
struct PlanJson<'a> {
    flywheel_rpm: f64,
    #[serde(flatten)]
    summary: &'a Summary,
}

/// A plan as one JSON object: `flywheel_rpm`, then the summary keys of the hop at that speed,
/// with the plan's notes before the hop's.
pub fn plan_json(plan: &Plan) -> Result<String, Error> {
    plan.summary.check_finite()?;
    finite_rpm(plan)?;
    let mut summary = plan.summary.clone();
    summary.notes = plan
        .notes
        .iter()
        .chain(&plan.summary.notes)
        .cloned()
        .collect();
    render(&PlanJson {
        flywheel_rpm: plan.flywheel_rpm,
        summary: &summary,
    })
}

/// A traverse's summary (the book's *Monte Carlo studies*) as one pretty-printed JSON object, ending with a
/// newline.
pub fn traverse_json(traverse: &crate::study::Traverse) -> Result<String, Error> {
    render(traverse)
}
