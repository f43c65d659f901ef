//! `replay.html`: one self-contained page (no network, no external script) that plays a run
//! to scale: the body and its spikes, the flywheel's speed, the terrain, the contact forces and
//! the events on a timeline.
//!
//! The page holds the run's own trajectory rows and events, nothing recomputed: the rows are
//! a subset of `trajectory.csv`'s, thinned by the motion ([`thin_rows`]: a row is dropped only
//! where the straight line between its kept neighbours stays within [`Tolerances`] of it), so a
//! minutes-long rest costs a few rows and an impact keeps every kink. The player (its script
//! and style are `assets/replay/`, included here) interpolates linearly between kept rows.

use super::trajectory_svg::initial_attitude;
use crate::common::terrain::Ground;
use crate::scene::Scene;
use crate::{Error, Event, RunOutput, Trajectory};
use glam::DVec2;
use serde::Serialize;

const SCRIPT: &str = include_str!("../../assets/replay/replay.js");
const STYLE: &str = include_str!("../../assets/replay/replay.css");

/// The version of the page's data layout (`format` in its JSON).
pub const REPLAY_FORMAT: u32 = 1;

/// The most rows one kept segment spans: bounds the thinning's cost (each candidate is checked
/// against every row it would drop) and the gap between kept rows at rest.
const MAX_SPAN: usize = 256;

/// Disk radius over spike length for the schematic body (no `hopper.body_radius`), as in the
/// trajectory SVG.
const SCHEMATIC_BODY_RADIUS: f64 = 0.55;

/// How far a dropped row may lie from the straight line between the kept rows around it, per
/// column the page shows; a column not named here is carried along but not tested.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerances {
    /// m, on `x_m` and `y_m` each.
    pub position_m: f64,
    /// degrees, on `angle_deg`.
    pub angle_deg: f64,
    /// rpm, on `flywheel_rpm`.
    pub flywheel_rpm: f64,
    /// N, on `normal_force_N` and `tangential_force_N`.
    pub force_n: f64,
}

impl Tolerances {
    /// The page's tolerances for `traj` of a rover with spikes `spike_length` m long: a
    /// five-hundredth of a spike length (under a pixel at the page's default zoom of eight spike
    /// lengths across), 0.2°, and 0.2 % of the run's largest flywheel speed and of its largest
    /// contact force.
    pub fn for_run(traj: &Trajectory, spike_length: f64) -> Tolerances {
        let peak = |name: &str| {
            traj.column(name)
                .map_or(0.0, |c| c.fold(0.0f64, |m, v| m.max(v.abs())))
        };
        let force = peak("normal_force_N").max(peak("tangential_force_N"));
        Tolerances {
            position_m: spike_length / 500.0,
            angle_deg: 0.2,
            flywheel_rpm: (2e-3 * peak("flywheel_rpm")).max(1e-9),
            force_n: (2e-3 * force).max(1e-9),
        }
    }
}

/// Indices of the rows of `traj` the page keeps, in order: the first and the last; both rows
/// around every change of the number of `contacts` (a touchdown or a liftoff); and otherwise the fewest
/// rows (greedily, at most 256 rows apart) such that every dropped row lies within `tol`
/// of the straight line in time between the kept rows around it, on each tolerated column.
pub fn thin_rows(traj: &Trajectory, tol: &Tolerances) -> Vec<usize> {
    let rows = &traj.rows;
    let n = rows.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let checked: Vec<(usize, f64)> = [
        ("x_m", tol.position_m),
        ("y_m", tol.position_m),
        ("angle_deg", tol.angle_deg),
        ("flywheel_rpm", tol.flywheel_rpm),
        ("normal_force_N", tol.force_n),
        ("tangential_force_N", tol.force_n),
    ]
    .into_iter()
    .filter_map(|(name, t)| Some((traj.index(name)?, t)))
    .collect();
    // Not `slipping`: at rest a tip's stick–slip flag chatters from row to row, and keeping
    // each flip would keep every row of a long rest.
    let steps: Vec<usize> = traj.index("contacts").into_iter().collect();
    let t = |i: usize| rows[i][0];
    // Whether every row strictly between a and b lies within tolerance of the chord a–b.
    let fits = |a: usize, b: usize| {
        let span = t(b) - t(a);
        (a + 1..b).all(|i| {
            let f = if span > 0.0 {
                (t(i) - t(a)) / span
            } else {
                0.0
            };
            checked.iter().all(|&(c, tol)| {
                let line = rows[a][c] + f * (rows[b][c] - rows[a][c]);
                (rows[i][c] - line).abs() <= tol
            })
        })
    };
    let mut kept = vec![0];
    let mut anchor = 0;
    for j in 1..n {
        let changed = steps.iter().any(|&c| rows[j][c] != rows[j - 1][c]);
        if changed {
            if j - 1 != anchor {
                kept.push(j - 1);
            }
            kept.push(j);
            anchor = j;
        } else if j - anchor > MAX_SPAN || !fits(anchor, j) {
            // The segment to j − 1 fitted (a segment of one step always does): j − 1, past
            // the anchor, ends it and starts the next.
            kept.push(j - 1);
            anchor = j - 1;
        }
    }
    if anchor != n - 1 {
        kept.push(n - 1);
    }
    kept
}

/// One event as the page lists it: the columns of `events.csv`.
#[derive(Serialize)]
struct EventRow {
    time_s: f64,
    kind: &'static str,
    detail: String,
}

/// The rover's outline, as the trajectory SVG draws it.
#[derive(Serialize)]
struct BodyOutline {
    /// m.
    spike_length_m: f64,
    /// m, the disk's radius.
    radius_m: f64,
    /// Whether the disk is only a picture (the scene has no `hopper.body_radius`).
    schematic: bool,
    /// rad, spike directions in the body frame, counterclockwise from its down axis.
    spike_directions_rad: Vec<f64>,
    /// rad, the body's attitude at the start: a row's attitude is this plus its `angle_deg`.
    attitude0_rad: f64,
}

#[derive(Serialize)]
struct RunData<'a> {
    format: u32,
    kind: &'static str,
    scene: &'a str,
    model: String,
    columns: &'a [String],
    /// Rows of `trajectory.csv` kept, and how many it has.
    rows: Vec<&'a [f64]>,
    kept_rows: usize,
    source_rows: usize,
    tolerances: Option<Tolerances>,
    events: Vec<EventRow>,
    body: BodyOutline,
    /// m, the ground's outline in the trajectory frame.
    terrain: Vec<[f64; 2]>,
    gravity_mps2: f64,
}

/// The page of one run of `scene` on `ground`; `origin` is the world point of the
/// trajectory's origin. A run without a trajectory (the analytic model) gets a page that says
/// so and lists its events.
pub fn replay_html(
    scene: &Scene,
    run: &RunOutput,
    ground: &Ground,
    origin: DVec2,
) -> Result<String, Error> {
    let traj = &run.trajectory;
    let l = scene.hopper.spike_length;
    let (tolerances, kept) = if traj.rows.is_empty() {
        (None, Vec::new())
    } else {
        let tol = Tolerances::for_run(traj, l);
        (Some(tol), thin_rows(traj, &tol))
    };
    let pos = |i: usize| {
        let (x, y) = (traj.at(i, "x_m"), traj.at(i, "y_m"));
        DVec2::new(x.unwrap_or(0.0), y.unwrap_or(0.0))
    };
    let (mut lo, mut hi) = (DVec2::ZERO, DVec2::ZERO);
    for i in 0..traj.rows.len() {
        lo = lo.min(pos(i));
        hi = hi.max(pos(i));
    }
    let reach = 8.0 * l;
    let terrain = terrain_outline(ground, origin, lo.x - reach, hi.x + reach, l / 500.0);
    let p0 = if traj.rows.is_empty() {
        DVec2::ZERO
    } else {
        pos(0)
    };
    let data = RunData {
        format: REPLAY_FORMAT,
        kind: "run",
        scene: &scene.name,
        model: run.summary.model.to_string(),
        columns: &traj.columns,
        rows: kept.iter().map(|&i| traj.rows[i].as_slice()).collect(),
        kept_rows: kept.len(),
        source_rows: traj.rows.len(),
        tolerances,
        events: event_rows(&run.events),
        body: BodyOutline {
            spike_length_m: l,
            radius_m: scene
                .hopper
                .body_radius
                .unwrap_or(SCHEMATIC_BODY_RADIUS * l),
            schematic: scene.hopper.body_radius.is_none(),
            spike_directions_rad: scene.spike_directions(),
            attitude0_rad: initial_attitude(p0, scene.params().spike_angle, ground),
        },
        terrain,
        gravity_mps2: scene.environment.gravity,
    };
    let title = format!("hopsim replay: {} ({})", scene.name, data.model);
    page(&title, SCRIPT, &data)
}

/// The events as `events.csv` lists them.
fn event_rows(events: &[Event]) -> Vec<EventRow> {
    events
        .iter()
        .map(|e| EventRow {
            time_s: e.time_s,
            kind: e.kind.name(),
            detail: e.kind.detail(),
        })
        .collect()
}

/// The ground between trajectory-frame x0 and x1, in the trajectory frame, with vertices that
/// lie within `tol` of the line between their kept neighbours dropped (a generated terrain's
/// centimetre samples would otherwise dominate the page).
fn terrain_outline(ground: &Ground, origin: DVec2, x0: f64, x1: f64, tol: f64) -> Vec<[f64; 2]> {
    let pts: Vec<DVec2> = ground
        .outline(origin.x + x0, origin.x + x1)
        .into_iter()
        .map(|p| p - origin)
        .collect();
    let mut out: Vec<DVec2> = Vec::with_capacity(pts.len().min(4096));
    let mut anchor = 0;
    if let Some(&first) = pts.first() {
        out.push(first);
    }
    let off_chord = |a: DVec2, b: DVec2, p: DVec2| {
        let d = b - a;
        let len = d.length();
        if len == 0.0 {
            (p - a).length()
        } else {
            d.perp_dot(p - a).abs() / len
        }
    };
    for j in 1..pts.len() {
        let fits = (anchor + 1..j).all(|i| off_chord(pts[anchor], pts[j], pts[i]) <= tol);
        if !fits || j - anchor > MAX_SPAN {
            out.push(pts[j - 1]);
            anchor = j - 1;
        }
    }
    if let (Some(&last), Some(&kept)) = (pts.last(), out.last())
        && kept != last
    {
        out.push(last);
    }
    out.into_iter().map(|p| [p.x, p.y]).collect()
}

/// The HTML of a page titled `title` holding `data` as JSON, played by `script`. The notice that the data did not
/// load comes first, so a file cut short anywhere after it still says what is wrong; the
/// script hides it once the data has loaded.
pub(crate) fn page(title: &str, script: &str, data: &impl Serialize) -> Result<String, Error> {
    let json = serde_json::to_string(data).map_err(|e| Error::Output {
        path: "replay.html".into(),
        message: e.to_string(),
    })?;
    // `<` only occurs inside JSON strings, where its escape reads the same: the data cannot
    // close its script element.
    let json = json.replace('<', "\\u003c");
    let title = escape(title);
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n</head>\n<body>\n\
         <div id=\"message\">This replay did not load: the file is empty or truncated, or \
         JavaScript is off. Write it again with <code>hopsim run</code> or <code>hopsim montecarlo</code> \
         and <code>--out DIR</code>.</div>\n\
         <style>\n{STYLE}</style>\n<script>\n{script}</script>\n\
         <script id=\"replay-data\" type=\"application/json\">{json}</script>\n\
         </body>\n</html>\n"
    ))
}

/// `text` with the characters HTML gives a meaning escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
