//! Monte Carlo of traverses: `model: Traverse(goal, tolerance, max_hops, aim)`,
//! each sample a whole traverse on its drawn scene; its keys, P(reach the goal within N
//! hops), and the landing study that measures the dispersion aim's travel ratio.

use super::output::{Manifest, cell_index};
use super::run::{SampleRow, run_montecarlo};
use super::stats::{quantile, wilson95};
use super::study::{Study, StudyAim, StudyModel, Vary, scene_with};
use super::{Dist, Error, McOptions};
use crate::scene::{Override, radps_to_rpm};
use crate::study::{Aim, MAX_HOPS, Traverse, TraverseOptions};
use crate::summary::KeyKind;
use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicBool;

/// A traverse study's options as run: the aim resolved (the dispersion's ratio measured).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraverseSpec {
    /// m.
    pub goal: f64,
    /// m; None: one spike pitch.
    pub tolerance: Option<f64>,
    /// The most hops tried.
    pub max_hops: usize,
    /// The aim every sample uses.
    pub aim: Aim,
    /// The engine landings the dispersion aim's ratio was measured from (None otherwise).
    pub landings: Option<usize>,
    /// The quantile of their travel ratio it takes (None otherwise).
    pub quantile: Option<f64>,
}

impl TraverseSpec {
    /// The options of each sample's traverse.
    pub fn options(&self) -> TraverseOptions {
        TraverseOptions {
            goal: self.goal,
            tolerance: self.tolerance,
            max_hops: self.max_hops,
            aim: self.aim,
        }
    }
}

/// A traverse sample's numeric keys (the `--json` keys of the book's *Traverses*), then the text column
/// `reason` (why it was not reached; empty when it was).
pub const TRAVERSE_KEYS: [&str; 8] = [
    "reached",
    "hops",
    "tumbles",
    "self_rights",
    "time_s",
    "motor_energy_J",
    "final_x_m",
    "final_distance_m",
];

const KINDS: [KeyKind; 8] = {
    use KeyKind::{Count, Flag, Number};
    [Flag, Count, Count, Count, Number, Number, Number, Number]
};

fn values(t: &Traverse) -> [f64; 8] {
    [
        if t.reached { 1.0 } else { 0.0 },
        t.hops as f64,
        t.tumbles as f64,
        t.self_rights as f64,
        t.time_s,
        t.motor_energy_J,
        t.final_x_m,
        t.final_distance_m,
    ]
}

/// The numeric summary keys of a sample: the traverse's or the landing models'.
pub fn numeric_keys(traverse: bool) -> &'static [&'static str] {
    if traverse {
        &TRAVERSE_KEYS
    } else {
        &crate::Summary::CSV_KEYS
    }
}

/// The kind of each of [`numeric_keys`]`(traverse)`, how its cells are written.
pub(crate) fn key_kinds(traverse: bool) -> &'static [KeyKind] {
    const LANDING: [KeyKind; crate::summary::SUMMARY_KEYS.len()] = {
        let mut kinds = [KeyKind::Number; crate::summary::SUMMARY_KEYS.len()];
        let mut i = 0;
        while i < kinds.len() {
            kinds[i] = crate::summary::SUMMARY_KEYS[i].kind;
            i += 1;
        }
        kinds
    };
    if traverse { &KINDS } else { &LANDING }
}

/// A traverse's cells (its keys and `reason`) and their numbers.
pub(crate) fn cells(t: &Traverse) -> (Vec<String>, Vec<Option<f64>>) {
    let v = values(t);
    let mut cells: Vec<String> = KINDS.iter().zip(v).map(|(k, x)| k.cell(x)).collect();
    let mut numbers: Vec<Option<f64>> = KINDS.iter().zip(v).map(|(k, x)| k.number(x)).collect();
    cells.push(t.reason.clone().unwrap_or_default());
    numbers.push(None);
    (cells, numbers)
}

/// The study's traverse options, checked against its base scene, the dispersion aim
/// measured; None for a landing study.
pub(crate) fn spec(study: &Study) -> Result<Option<TraverseSpec>, Error> {
    let StudyModel::Traverse {
        goal,
        tolerance,
        max_hops,
        aim,
    } = study.file.model
    else {
        return Ok(None);
    };
    let invalid = |message: String| Error::Study {
        origin: study.origin.clone(),
        message: format!("model: {message}"),
    };
    let (aim, landings) = match aim {
        StudyAim::Predicted => (Aim::Predicted, None),
        StudyAim::Ballistic => (Aim::Ballistic, None),
        StudyAim::Dispersion { landings, quantile } => {
            if !(quantile > 0.0 && quantile < 1.0) {
                return Err(invalid(format!(
                    "Dispersion(quantile: {quantile}) is out of range: 0 < q < 1"
                )));
            }
            if !(MIN_LANDINGS..=super::MAX_SAMPLES).contains(&landings) {
                return Err(invalid(format!(
                    "Dispersion(landings: {landings}) is out of range: {MIN_LANDINGS} … {}",
                    super::MAX_SAMPLES
                )));
            }
            let travel_ratio = measure_travel_ratio(study, landings, quantile, goal)?;
            (Aim::Dispersion { travel_ratio }, Some((landings, quantile)))
        }
    };
    let spec = TraverseSpec {
        goal,
        tolerance,
        max_hops,
        aim,
        landings: landings.map(|l| l.0),
        quantile: landings.map(|l| l.1),
    };
    let p = study.base.params();
    let pitch = 2.0 * p.spike_length * p.spike_angle.sin();
    crate::study::check_options(&spec.options(), pitch)
        .map_err(|e| invalid(format!("{e} (max_hops: 1 … {MAX_HOPS})")))?;
    Ok(Some(spec))
}

/// The fewest landings a dispersion aim is measured from (the median's order-statistic
/// interval needs 6).
const MIN_LANDINGS: usize = 6;

const FLYWHEEL: &str = "maneuver.flywheel_rpm";

/// r of [`Aim::Dispersion`]: the q-quantile (`quantile`) over `landings` engine landings to
/// rest of travel_after_landing_m / range_flat_m, the travel after first touchdown per metre
/// of ballistic range.
///
/// The landings are this study's: its base scene run to rest, its `vary` draws (friction,
/// start, terrain seed, ...) with the flywheel speed drawn uniformly between the Eq 30 speeds
/// of a quarter of and of the whole distance to the goal (the hops a traverse makes), seeded
/// with the study's seed + 1 (draws apart from the traverses' own). A landing that fails counts
/// in no ratio; fewer than `MIN_LANDINGS` left is an error.
pub fn measure_travel_ratio(
    study: &Study,
    landings: usize,
    q: f64,
    goal: f64,
) -> Result<f64, Error> {
    let invalid = |message: String| Error::Study {
        origin: study.origin.clone(),
        message: format!("model: Dispersion aim: {message}"),
    };
    let p = study.base.params();
    let distance = goal - study.base.environment.start_x;
    let rpm = |d: f64| radps_to_rpm(crate::analytic::required_flywheel_speed(&p, d));
    let (from, to) = (rpm(0.25 * distance), rpm(distance));
    if !(distance > 0.0 && from.is_finite() && to.is_finite() && from < to) {
        return Err(invalid(format!(
            "the goal {goal} m must lie ahead of environment.start_x = {} m, with 0° < α + β < 90° (Eq 30)",
            study.base.environment.start_x
        )));
    }
    let mut file = study.file.clone();
    file.model = StudyModel::Engine;
    file.samples = landings;
    file.seed = study.file.seed.wrapping_add(1);
    file.targets.clear();
    file.plots.clear();
    file.vary.retain(|v| v.path != FLYWHEEL);
    file.vary.push(Vary {
        path: FLYWHEEL.into(),
        dist: Dist::Uniform { from, to },
    });
    let origin = format!("{} (the dispersion aim's landings)", study.origin);
    let base = scene_with(
        &study.base,
        &[Override::new("simulation.stop", "Rest")?],
        &origin,
    )?;
    let landing = Study {
        file,
        base,
        origin,
        sha256: study.sha256.clone(),
        traverse: None,
    };
    let out = run_montecarlo(
        &landing,
        &McOptions::default(),
        None,
        &|_, _| {},
        &AtomicBool::new(false),
    )?;
    let at = |key| cell_index(&out.manifest, key);
    let (Some(travel), Some(range)) = (at("travel_after_landing_m"), at("range_flat_m")) else {
        return Err(invalid("the engine's keys are missing".into()));
    };
    let mut ratios: Vec<f64> = out
        .rows
        .iter()
        .filter(|r| !r.failed())
        .filter_map(|r| Some(r.number(travel)? / r.number(range)?))
        .filter(|x| x.is_finite())
        .collect();
    if ratios.len() < MIN_LANDINGS {
        return Err(invalid(format!(
            "{} of {landings} landings came to rest (at least {MIN_LANDINGS} are needed)",
            ratios.len()
        )));
    }
    ratios.sort_by(f64::total_cmp);
    Ok(quantile(&ratios, q))
}

/// P(reach the goal within `hops` hops), over the successful samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachWithin {
    /// N.
    pub hops: usize,
    /// Successful samples.
    pub n: usize,
    /// Of those, how many reached the goal in at most N hops.
    pub hits: usize,
    /// hits / n (None when n = 0).
    pub probability: Option<f64>,
    /// The Wilson score 95 % interval.
    pub ci95: Option<[f64; 2]>,
}

/// P(reach within N hops) for N = 1 … max_hops; None for a landing study.
pub fn reach_within(manifest: &Manifest, rows: &[SampleRow]) -> Option<Vec<ReachWithin>> {
    let spec = manifest.traverse.as_ref()?;
    let (reached, hops) = (
        cell_index(manifest, "reached")?,
        cell_index(manifest, "hops")?,
    );
    let done: Vec<(bool, f64)> = rows
        .iter()
        .filter(|r| !r.failed())
        .filter_map(|r| Some((r.number(reached)? == 1.0, r.number(hops)?)))
        .collect();
    let n = done.len();
    Some(
        (1..=spec.max_hops)
            .map(|k| {
                let hits = done.iter().filter(|(ok, h)| *ok && *h <= k as f64).count();
                ReachWithin {
                    hops: k,
                    n,
                    hits,
                    probability: (n > 0).then(|| hits as f64 / n as f64),
                    ci95: wilson95(hits, n),
                }
            })
            .collect(),
    )
}
