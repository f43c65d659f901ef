//! SVG line plots of sweep results (plotters, SVG backend, no font library: the SVG's text is
//! laid out by the viewer, its width only estimated here).

use crate::scene::PlotSpec;
use crate::study::SweepResults;
use crate::{Error, Model, Summary, summary_key};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

/// Picture size in pixels.
const SIZE: (u32, u32) = (900, 600);

/// Line colours, one per group value (cycled).
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// Units of the scene fields whose names do not carry one.
const FIELD_UNITS: [(&str, &str, &str); 14] = [
    ("maneuver.brake.torque", "brake torque", "N·m"),
    ("maneuver.spin_up", "spin-up torque", "N·m"),
    ("maneuver.hold_s", "hold", "s"),
    ("environment.gravity", "gravity", "m/s²"),
    ("environment.start_x", "start x", "m"),
    ("environment.contact.stiffness", "contact stiffness", "N/m"),
    ("environment.contact.damping", "contact damping", "N·s/m"),
    ("environment.contact.friction", "friction coefficient", ""),
    ("hopper.mass", "mass", "kg"),
    ("hopper.inertia", "inertia", "kg·m²"),
    ("hopper.flywheel_inertia", "flywheel inertia", "kg·m²"),
    ("hopper.spike_length", "spike length", "m"),
    ("simulation.initial_penetration", "initial penetration", "m"),
    ("simulation.dt", "time step", "s"),
];

/// Unit suffixes of scene field names (longest first, so `_mps` is not read as `_s`).
const SUFFIX_UNITS: [(&str, &str); 10] = [
    ("_radps", "rad/s"),
    ("_mps", "m/s"),
    ("_deg", "deg"),
    ("_rpm", "rpm"),
    ("_Nm", "N·m"),
    ("_J", "J"),
    ("_s", "s"),
    ("_m", "m"),
    ("_kg", "kg"),
    ("_N", "N"),
];

/// The axis label for a scene path or summary key: words and a unit in brackets, e.g.
/// `hop_angle_deg` → "hop angle \[deg\]", `maneuver.brake.torque` → "brake torque \[N·m\]".
pub fn axis_label(key: &str) -> String {
    let with_unit = |name: &str, unit: &str| {
        if unit.is_empty() {
            name.to_string()
        } else {
            format!("{name} [{unit}]")
        }
    };
    if let Some((_, name, unit)) = FIELD_UNITS.iter().find(|(path, _, _)| *path == key) {
        return with_unit(name, unit);
    }
    if let Some(k) = summary_key(key) {
        return with_unit(k.axis, k.unit);
    }
    let last = key.rsplit('.').next().unwrap_or(key);
    if last == "flywheel_rpm" {
        return with_unit("flywheel speed", "rpm");
    }
    for (suffix, unit) in SUFFIX_UNITS {
        if let Some(stem) = last.strip_suffix(suffix).filter(|s| !s.is_empty()) {
            return with_unit(&stem.replace('_', " "), unit);
        }
    }
    last.replace('_', " ")
}

/// One line of a plot: its legend text, colour index, model and points sorted by x.
struct Series {
    label: String,
    colour: usize,
    model: Model,
    points: Vec<(f64, f64)>,
}

fn plot_error(spec: &PlotSpec, message: impl Into<String>) -> Error {
    Error::Output {
        path: spec.file.clone(),
        message: message.into(),
    }
}

/// A compact tick label: plain decimals for moderate magnitudes, else scientific.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1.0e-3..1.0e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}

fn collect_series(spec: &PlotSpec, results: &SweepResults) -> Result<Vec<Series>, Error> {
    let xi = results
        .paths
        .iter()
        .position(|p| *p == spec.x)
        .ok_or_else(|| {
            plot_error(
                spec,
                format!(
                    "x = `{}` is not a varied path (the sweep varies: {})",
                    spec.x,
                    results.paths.join(", ")
                ),
            )
        })?;
    let plan = matches!(results.task, crate::scene::SweepTask::Plan { .. });
    let known = Summary::CSV_KEYS.contains(&spec.y.as_str()) || (plan && spec.y == "flywheel_rpm");
    if !known {
        return Err(plot_error(
            spec,
            format!(
                "y = `{}` is not a summary key ({}{})",
                spec.y,
                if plan { "flywheel_rpm, " } else { "" },
                Summary::CSV_KEYS.join(", ")
            ),
        ));
    }
    let gi =
        match &spec.group {
            None => None,
            Some(g) => {
                Some(results.paths.iter().position(|p| p == g).ok_or_else(|| {
                    plot_error(spec, format!("group = `{g}` is not a varied path"))
                })?)
            }
        };
    let models: Vec<Model> = spec
        .models
        .clone()
        .unwrap_or_else(|| results.models.clone());
    // The other varied paths split the series too, so no line mixes their values.
    let others: Vec<usize> = (0..results.paths.len())
        .filter(|&k| k != xi && Some(k) != gi)
        .collect();
    let mut series: Vec<(Vec<String>, Series)> = Vec::new();
    let mut group_values: Vec<String> = Vec::new();
    for case in &results.cases {
        let Some(x) = case.values[xi] else {
            return Err(plot_error(
                spec,
                format!("x = `{}` has a value that is not a number", spec.x),
            ));
        };
        let group_label = gi.map(|g| case.labels[g].clone()).unwrap_or_default();
        let colour = match group_values.iter().position(|v| *v == group_label) {
            Some(i) => i,
            None => {
                group_values.push(group_label.clone());
                group_values.len() - 1
            }
        };
        for (model, output) in results.models.iter().zip(&case.outputs) {
            if !models.contains(model) {
                continue;
            }
            let mut key = vec![model.name().to_string(), group_label.clone()];
            key.extend(others.iter().map(|&k| case.labels[k].clone()));
            let y = output.as_ref().ok().and_then(|o| o.value(&spec.y));
            let point = y.filter(|y| y.is_finite()).map(|y| (x, y));
            let points = match series.iter_mut().find(|(k, _)| *k == key) {
                Some((_, s)) => &mut s.points,
                None => {
                    let mut words: Vec<String> = gi
                        .into_iter()
                        .chain(others.iter().copied())
                        .map(|k| format!("{} = {}", short(&results.paths[k]), case.labels[k]))
                        .collect();
                    words.push(model.name().to_string());
                    series.push((
                        key,
                        Series {
                            label: words.join(", "),
                            colour,
                            model: *model,
                            points: Vec::new(),
                        },
                    ));
                    &mut series.last_mut().expect("just pushed").1.points
                }
            };
            points.extend(point);
        }
    }
    let mut out: Vec<Series> = series.into_iter().map(|(_, s)| s).collect();
    for s in &mut out {
        s.points.retain(|&(x, y)| {
            x.is_finite() && (!spec.log_x || x > 0.0) && (!spec.log_y || y > 0.0)
        });
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Ok(out)
}

/// The last part of a path, for legends: `environment.slope_deg` → `slope_deg`.
fn short(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

/// The data's span, widened a little on a linear axis and to whole decades' fractions on a
/// log axis, and made non-empty.
fn span(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        if hi / lo < 1.0 + 1e-9 {
            (lo / 2.0, hi * 2.0)
        } else {
            let pad = (hi / lo).powf(0.03);
            (lo / pad, hi * pad)
        }
    } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        (lo - d, hi + d)
    } else {
        let pad = 0.04 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// Draws the plot `spec` of `results` as an SVG document.
///
/// One line per model and value of the `group` path (and of any other varied path), the
/// models told apart by the line (reduced solid, analytic dashed, engine dotted), the groups
/// by colour; failed runs and non-finite values leave gaps, and values ≤ 0 are left out of a
/// log axis.
pub fn sweep_plot(spec: &PlotSpec, results: &SweepResults) -> Result<String, Error> {
    let series = collect_series(spec, results)?;
    let all = || series.iter().flat_map(|s| s.points.iter());
    let xs = span(all().map(|p| p.0), spec.log_x);
    let ys = span(all().map(|p| p.1), spec.log_y);
    let title = if spec.title.is_empty() {
        format!("{} vs {}", axis_label(&spec.y), axis_label(&spec.x))
    } else {
        spec.title.clone()
    };
    let labels = (axis_label(&spec.x), axis_label(&spec.y));
    let corner = legend_corner(&series, xs, ys, spec.log_x, spec.log_y);
    let mut svg = String::new();
    let drawn = match (spec.log_x, spec.log_y) {
        (false, false) => draw(
            &mut svg,
            &title,
            &labels,
            &series,
            corner,
            xs.0..xs.1,
            ys.0..ys.1,
        ),
        (true, false) => draw(
            &mut svg,
            &title,
            &labels,
            &series,
            corner,
            (xs.0..xs.1).log_scale(),
            ys.0..ys.1,
        ),
        (false, true) => draw(
            &mut svg,
            &title,
            &labels,
            &series,
            corner,
            xs.0..xs.1,
            (ys.0..ys.1).log_scale(),
        ),
        (true, true) => draw(
            &mut svg,
            &title,
            &labels,
            &series,
            corner,
            (xs.0..xs.1).log_scale(),
            (ys.0..ys.1).log_scale(),
        ),
    };
    drawn.map_err(|m| plot_error(spec, m))?;
    Ok(svg)
}

/// The corner of the plot where the legend hides the fewest points.
fn legend_corner(
    series: &[Series],
    xs: (f64, f64),
    ys: (f64, f64),
    log_x: bool,
    log_y: bool,
) -> SeriesLabelPosition {
    let unit = |v: f64, (lo, hi): (f64, f64), log: bool| {
        if log {
            (v / lo).ln() / (hi / lo).ln()
        } else {
            (v - lo) / (hi - lo)
        }
    };
    let points: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| &s.points)
        .map(|&(x, y)| (unit(x, xs, log_x), unit(y, ys, log_y)))
        .collect();
    let hidden = |right: bool, upper: bool| {
        points
            .iter()
            .filter(|&&(u, v)| {
                let in_x = if right { u > 0.55 } else { u < 0.45 };
                let in_y = if upper { v > 0.65 } else { v < 0.35 };
                in_x && in_y
            })
            .count()
    };
    [
        (SeriesLabelPosition::UpperRight, hidden(true, true)),
        (SeriesLabelPosition::UpperLeft, hidden(false, true)),
        (SeriesLabelPosition::LowerRight, hidden(true, false)),
        (SeriesLabelPosition::LowerLeft, hidden(false, false)),
    ]
    .into_iter()
    .min_by_key(|&(_, n)| n)
    .map(|(c, _)| c)
    .unwrap_or(SeriesLabelPosition::UpperRight)
}

fn draw<X, Y>(
    svg: &mut String,
    title: &str,
    (x_label, y_label): &(String, String),
    series: &[Series],
    corner: SeriesLabelPosition,
    x_range: X,
    y_range: Y,
) -> Result<(), String>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |e: &dyn std::fmt::Display| e.to_string();
    {
        let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range, y_range)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc(x_label.as_str())
            .y_desc(y_label.as_str())
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .axis_desc_style(("sans-serif", 18))
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|x| e(&x))?;
        for s in series.iter().filter(|s| !s.points.is_empty()) {
            let colour = COLOURS[s.colour % COLOURS.len()];
            let style = colour.stroke_width(2);
            let points = s.points.iter().copied();
            let drawn = match s.model {
                Model::Reduced => chart.draw_series(LineSeries::new(points, style)),
                Model::Analytic => chart.draw_series(DashedLineSeries::new(points, 8, 5, style)),
                Model::Engine => chart.draw_series(DashedLineSeries::new(points, 2, 4, style)),
            };
            // Three strokes in the legend, with the line's dash pattern.
            let strokes: [(i32, i32); 3] = match s.model {
                Model::Reduced => [(0, 9), (8, 17), (16, 24)],
                Model::Analytic => [(0, 6), (9, 15), (18, 24)],
                Model::Engine => [(0, 2), (10, 12), (20, 22)],
            };
            drawn
                .map_err(|x| e(&x))?
                .label(&s.label)
                .legend(move |(x, y)| {
                    let seg = |(a, b): (i32, i32)| PathElement::new(vec![(a, 0), (b, 0)], style);
                    EmptyElement::at((x, y)) + seg(strokes[0]) + seg(strokes[1]) + seg(strokes[2])
                });
            if s.points.len() <= 40 {
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(|x| e(&x))?;
            }
        }
        if series.iter().any(|s| !s.points.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(corner)
                .draw()
                .map_err(|x| e(&x))?;
        }
        root.present().map_err(|x| e(&x))?;
    }
    Ok(())
}
