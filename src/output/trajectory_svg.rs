//! An SVG picture of one trajectory: the centre-of-mass path, the body drawn at intervals and
//! the terrain.
//!
//! A 200 m hop of a 0.17 m rover cannot show the body at one scale, so the picture has three
//! panels, each with equal x and y scales: the whole path with time markers (the body is a
//! dot there), and two true-scale zooms, on the stride and launch and on the landing (the
//! first return of the centre of mass to within a spike length of the ground; the end of the
//! run when there is none), where the body is drawn to scale at intervals.
//!
//! The body is drawn as a disk, of `hopper.body_radius` when the scene gives one (the disk the
//! engine's whole-body contact uses) and a schematic 0.55 l otherwise, with its spikes to scale
//! (length l, at the scene's layout), rotated by the trajectory's `angle_deg` from the initial attitude,
//! which is read off the first row (the forward stance spike points from the origin, the
//! forward tip's initial contact point, to the centre of mass).

use super::svg_geometry::{Window, clip_polygon, clip_polyline, thin};
use crate::common::terrain::Ground;
use crate::scene::Scene;
use crate::{Error, Trajectory};
use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// px, the whole picture.
const WIDTH: u32 = 1200;
const HEIGHT: u32 = 960;
/// px, the full-path panel's height; the zooms share the rest.
const TOP_HEIGHT: u32 = 440;
/// px, chart margins and label areas (used to size the windows for equal scales).
const MARGIN: u32 = 12;
const X_LABELS: u32 = 40;
const Y_LABELS: u32 = 64;
const CAPTION: u32 = 28;
/// Disk radius over spike length, for the schematic body (no `hopper.body_radius`).
const SCHEMATIC_BODY_RADIUS: f64 = 0.55;
/// Zoom half-width in spike lengths.
const ZOOM_HALF_WIDTH: f64 = 4.0;

const GROUND_FILL: RGBColor = RGBColor(215, 205, 190);
const GROUND_EDGE: RGBColor = RGBColor(120, 100, 80);
const PATH: RGBColor = RGBColor(30, 90, 180);
const BODY: RGBColor = RGBColor(200, 60, 40);
/// The body after the deepest point of the landing impact.
const REBOUND: RGBColor = RGBColor(20, 130, 110);

/// Writes the SVG of `traj` (a run of `scene` on `ground`) to `path`, through a temporary file
/// renamed into place, so a failure leaves no half-written file.
///
/// `origin` is the world point of the trajectory's origin (the forward stance tip's initial
/// contact point), so the ground can be drawn in the trajectory's frame.
pub fn write_trajectory_svg(
    path: &Path,
    scene: &Scene,
    traj: &Trajectory,
    ground: &Ground,
    origin: DVec2,
) -> Result<(), Error> {
    let fail = |message: String| Error::Output {
        path: path.display().to_string(),
        message,
    };
    let svg = render(scene, traj, ground, origin).map_err(fail)?;
    super::write_atomic(path, svg.as_bytes())
}

/// The SVG text that [`write_trajectory_svg`] writes.
pub fn trajectory_svg(
    scene: &Scene,
    traj: &Trajectory,
    ground: &Ground,
    origin: DVec2,
) -> Result<String, Error> {
    render(scene, traj, ground, origin).map_err(|message| Error::Output {
        path: "trajectory SVG".into(),
        message,
    })
}

/// The base columns the picture needs, checked finite.
struct Path2 {
    t: Vec<f64>,
    pos: Vec<DVec2>,
    angle: Vec<f64>,
}

impl Path2 {
    fn from(traj: &Trajectory) -> Result<Path2, String> {
        let col = |name: &str| {
            traj.index(name)
                .ok_or_else(|| format!("the trajectory has no column `{name}`"))
        };
        let (it, ix, iy, ia) = (col("t_s")?, col("x_m")?, col("y_m")?, col("angle_deg")?);
        if traj.rows.is_empty() {
            return Err("the trajectory has no rows".into());
        }
        let mut p = Path2 {
            t: Vec::with_capacity(traj.rows.len()),
            pos: Vec::with_capacity(traj.rows.len()),
            angle: Vec::with_capacity(traj.rows.len()),
        };
        for (r, row) in traj.rows.iter().enumerate() {
            let get = |i: usize| {
                row.get(i)
                    .copied()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        format!("row {r}: `{}` is missing or not finite", traj.columns[i])
                    })
            };
            p.t.push(get(it)?);
            p.pos.push(DVec2::new(get(ix)?, get(iy)?));
            p.angle.push(get(ia)?.to_radians());
        }
        Ok(p)
    }
}

/// Pixel size of a panel's plotting area (the panel less margins, labels and caption).
fn plot_px(w: u32, h: u32) -> (f64, f64) {
    (
        (w - 2 * MARGIN - Y_LABELS) as f64,
        (h - 2 * MARGIN - X_LABELS - CAPTION) as f64,
    )
}

fn render(
    scene: &Scene,
    traj: &Trajectory,
    ground: &Ground,
    origin: DVec2,
) -> Result<String, String> {
    let path = Path2::from(traj)?;
    let l = scene.hopper.spike_length;
    let alpha = scene.params().spike_angle;
    let spikes = scene.spike_directions();
    let p0 = path.pos[0];
    let attitude0 = initial_attitude(p0, alpha, ground);
    let body = Body {
        l,
        radius: scene
            .hopper
            .body_radius
            .unwrap_or(SCHEMATIC_BODY_RADIUS * l),
        spikes,
        attitude0,
    };

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, bottom) = root.split_vertically(TOP_HEIGHT);
        let (left, right) = bottom.split_horizontally(WIDTH / 2);

        // Full path: the bounding box of the path and a body's reach around it.
        let (mut lo, mut hi) = (path.pos[0], path.pos[0]);
        for &p in &path.pos {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let reach = DVec2::splat(2.0 * l);
        let (w, h) = plot_px(WIDTH, TOP_HEIGHT);
        let full = Window::equal_scale(lo - reach, hi + reach, w, h);
        let step = marker_step(path.t[path.t.len() - 1] - path.t[0]);
        let markers = time_markers(&path.t, step);
        let caption = format!(
            "Centre-of-mass path, equal scales; dots every {step} s (t from the brake), ▲ start, ■ end"
        );
        draw_panel(
            &top,
            &caption,
            full,
            &path,
            ground,
            origin,
            &body,
            &[],
            &markers,
            2400,
            usize::MAX,
        )?;

        // The zooms, at true scale.
        let clearance: Vec<f64> = path
            .pos
            .iter()
            .map(|&p| ground.query(origin + p).distance)
            .collect();
        let (w, h) = plot_px(WIDTH / 2, HEIGHT - TOP_HEIGHT);
        let half = DVec2::new(ZOOM_HALF_WIDTH * l, ZOOM_HALF_WIDTH * l * h / w);
        let launch_centre = p0 + DVec2::new(1.5 * l, 1.5 * l);
        let launch = Window::equal_scale(launch_centre - half, launch_centre + half, w, h);
        let (bodies, _) = body_frames(&path, launch, l, &clearance);
        draw_panel(
            &left,
            "Stride and launch, true scale",
            launch,
            &path,
            ground,
            origin,
            &body,
            &bodies,
            &[],
            usize::MAX,
            usize::MAX,
        )?;

        let (centre, title) = match landing_index(&path, &clearance, l) {
            // The descent comes in from the upper left: keep the ground low in the window.
            Some(i) => (
                path.pos[i] + DVec2::new(1.0 * l, 1.5 * l),
                format!("Landing from t = {:.2} s, true scale", path.t[i]),
            ),
            None => (
                path.pos[path.pos.len() - 1],
                "End of the run, true scale".to_string(),
            ),
        };
        let landing = Window::equal_scale(centre - half, centre + half, w, h);
        let (bodies, deepest) = body_frames(&path, landing, l, &clearance);
        let title = format!("{title} (red: to the deepest point, green: after)");
        draw_panel(
            &right,
            &title,
            landing,
            &path,
            ground,
            origin,
            &body,
            &bodies,
            &[],
            usize::MAX,
            deepest.map_or(usize::MAX, |i| i + 1),
        )?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// rad, the body's attitude at the start of a trajectory whose first centre of mass is `p0`
/// (trajectory frame), for spikes at ±`alpha` (rad) from the down axis: the forward stance
/// spike points from the centre of mass to the origin, the forward tip's initial contact
/// point; a start at the origin (in flight) is upright on the slope.
pub(super) fn initial_attitude(p0: DVec2, alpha: f64, ground: &Ground) -> f64 {
    if p0.length() > 0.0 {
        p0.y.atan2(p0.x) - (std::f64::consts::FRAC_PI_2 + alpha)
    } else {
        ground.slope()
    }
}

/// The rover's outline in the trajectory frame.
struct Body {
    l: f64,
    /// m, the disk's radius.
    radius: f64,
    /// rad, spike directions from the body's down axis, counterclockwise.
    spikes: Vec<f64>,
    /// rad, the body's attitude at the start.
    attitude0: f64,
}

/// 1, 2 or 5 × 10^k seconds, for at most about 25 markers over `duration`.
fn marker_step(duration: f64) -> f64 {
    let raw = (duration / 25.0).max(1e-6);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * decade)
}

/// Row indices at the first row at or after each multiple of `step`.
fn time_markers(t: &[f64], step: f64) -> Vec<usize> {
    let mut out = Vec::new();
    let mut next = (t[0] / step).ceil() * step;
    for (i, &ti) in t.iter().enumerate() {
        if ti >= next {
            out.push(i);
            next = (ti / step).floor() * step + step;
        }
    }
    out
}

/// The first row after the centre of mass has been clear of the ground by 2 l where it comes
/// back within 1.1 l of it (`clearance`: the centre's distance to the ground per row): the
/// first touchdown, give or take a row.
fn landing_index(path: &Path2, clearance: &[f64], l: f64) -> Option<usize> {
    let lift = clearance.iter().position(|&c| c > 2.0 * l)?;
    (lift..path.pos.len()).find(|&i| clearance[i] < 1.1 * l)
}

/// Rows to draw the body at, wholly inside `window`: the first, then one whenever the centre
/// has moved by 1.1 l (the disks just apart), the last, and the row where the centre comes
/// closest to the ground (the deepest point of an impact, also returned); at most 40.
fn body_frames(
    path: &Path2,
    window: Window,
    l: f64,
    clearance: &[f64],
) -> (Vec<usize>, Option<usize>) {
    let mut out: Vec<usize> = Vec::new();
    let mut last_inside = None;
    let mut lowest: Option<usize> = None;
    for i in 0..path.pos.len() {
        if !window.contains(path.pos[i], -l) {
            continue;
        }
        last_inside = Some(i);
        if lowest.is_none_or(|j| clearance[i] < clearance[j]) {
            lowest = Some(i);
        }
        let draw = out
            .last()
            .is_none_or(|&j| (path.pos[i] - path.pos[j]).length() >= 1.1 * l);
        if draw && out.len() < 38 {
            out.push(i);
        }
    }
    out.extend(last_inside);
    out.extend(lowest);
    out.sort_unstable();
    out.dedup();
    (out, lowest)
}

#[allow(clippy::too_many_arguments)]
fn draw_panel(
    area: &DrawingArea<SVGBackend, Shift>,
    caption: &str,
    win: Window,
    path: &Path2,
    ground: &Ground,
    origin: DVec2,
    body: &Body,
    bodies: &[usize],
    markers: &[usize],
    max_outline: usize,
    rebound_from: usize,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<std::io::Error>| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(win.x0..win.x1, win.y0..win.y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m), from the forward stance tip at the start")
        .y_desc("y (m), up")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;

    // The ground in the trajectory frame, filled down to the bottom of the window.
    let mut outline: Vec<(f64, f64)> = ground
        .outline(origin.x + win.x0, origin.x + win.x1)
        .iter()
        .map(|&p| (p.x - origin.x, p.y - origin.y))
        .collect();
    if outline.len() > max_outline {
        let k = outline.len().div_ceil(max_outline);
        let last = outline[outline.len() - 1];
        outline = outline.iter().copied().step_by(k).collect();
        outline.push(last);
    }
    // Plotters clamps what lies outside the plotting area onto its edge: clip first.
    let below = win.y0 - (win.y1 - win.y0);
    let mut fill = outline.clone();
    if let (Some(&first), Some(&last)) = (outline.first(), outline.last()) {
        fill.push((last.0, below));
        fill.push((first.0, below));
    }
    let fill = clip_polygon(&fill, &win);
    if fill.len() >= 3 {
        chart
            .draw_series(std::iter::once(Polygon::new(fill, GROUND_FILL.filled())))
            .map_err(err)?;
    }
    let pts: Vec<DVec2> = outline.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
    chart
        .draw_series(
            clip_polyline(&pts, &win)
                .into_iter()
                .map(|run| PathElement::new(run, GROUND_EDGE.stroke_width(2))),
        )
        .map_err(err)?;

    // The centre-of-mass path.
    chart
        .draw_series(
            clip_polyline(&thin(&path.pos, (win.x1 - win.x0) / 4000.0), &win)
                .into_iter()
                .map(|run| PathElement::new(run, PATH.stroke_width(1))),
        )
        .map_err(err)?;

    for &i in bodies {
        let colour = if i >= rebound_from { REBOUND } else { BODY };
        draw_body(&mut chart, body, path.pos[i], path.angle[i], colour).map_err(err)?;
    }
    for &i in markers {
        let p = path.pos[i];
        if !win.contains(p, 0.0) {
            continue;
        }
        chart
            .draw_series(std::iter::once(Circle::new((p.x, p.y), 3, PATH.filled())))
            .map_err(err)?;
    }
    if !markers.is_empty() {
        let (s, e) = (path.pos[0], path.pos[path.pos.len() - 1]);
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (s.x, s.y),
                7,
                RGBColor(30, 150, 60).filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((e.x, e.y)) + Rectangle::new([(-5, -5), (5, 5)], BODY.filled()),
            ))
            .map_err(err)?;
    }
    Ok(())
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The schematic body at centre `c`, turned by `angle` (rad) from its initial attitude.
fn draw_body(
    chart: &mut Chart,
    body: &Body,
    c: DVec2,
    angle: f64,
    colour: RGBColor,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let psi = body.attitude0 + angle;
    // The disk as a polygon: a Circle's radius is in pixels, not metres.
    let r = body.radius;
    let disk: Vec<(f64, f64)> = (0..48)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 48.0;
            (c.x + r * a.cos(), c.y + r * a.sin())
        })
        .collect();
    chart.draw_series(std::iter::once(Polygon::new(
        disk.clone(),
        colour.mix(0.12),
    )))?;
    let mut ring = disk;
    ring.push(ring[0]);
    chart.draw_series(std::iter::once(PathElement::new(ring, colour.mix(0.8))))?;
    for &s in &body.spikes {
        // Down axis (0, −1) turned by s, then by the attitude ψ.
        let a = psi + s;
        let tip = c + DVec2::new(a.sin(), -a.cos()) * body.l;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(c.x, c.y), (tip.x, tip.y)],
            colour.stroke_width(2),
        )))?;
    }
    Ok(())
}
