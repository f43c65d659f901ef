//! SVG plots of a study's samples (plotters, SVG backend): histogram, empirical CDF, scatter,
//! the convergence of a running mean with its 95 % band, and the panels of every statistic's
//! convergence (`convergence.csv` drawn).

use super::Error;
use super::convergence::{CONVERGENCE_SVG, ConvergencePoint};
use super::output::{Manifest, cell_index, column_values};
use super::run::SampleRow;
use super::stats::running_mean;
use super::study::{McPlot, McPlotKind};
use crate::output::plot::axis_label;
use plotters::coord::Shift;
use plotters::prelude::*;

const SIZE: (u32, u32) = (900, 600);
const BLUE: RGBColor = RGBColor(31, 119, 180);
const GREY: RGBColor = RGBColor(150, 150, 150);

/// Points of the convergence plot (spaced evenly in log n).
const CONVERGENCE_POINTS: usize = 400;
/// The convergence plot starts at this many samples: the band of the first few
/// (t₀.₉₇₅,₁ = 12.7) would flatten the rest.
const BAND_FROM: usize = 10;

fn plot_error(plot: &McPlot, message: impl std::fmt::Display) -> Error {
    plot_error_file(&plot.file, message.to_string())
}

/// [lo, hi] of the values, padded by 4 % and never empty.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.05 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// What a plot draws, in data coordinates.
enum Shape {
    /// Bars: (left, right, height).
    Bars(Vec<(f64, f64, f64)>),
    /// A staircase through the points.
    Steps(Vec<(f64, f64)>),
    /// Unconnected points.
    Points(Vec<(f64, f64)>),
    /// Lines and the two edges of each one's band, one series a colour.
    Bands(Vec<Band>),
    /// Estimates with their intervals at x = 0, 1, …, one series a colour: (x, value, [lo, hi]).
    Intervals(Vec<Vec<(f64, f64, [f64; 2])>>),
}

/// A line and the lower and upper edges of its band.
type Band = (Vec<(f64, f64)>, Vec<(f64, f64)>, Vec<(f64, f64)>);

/// The colours of [`Shape::Intervals`]' and [`Shape::Bands`]' series.
const SERIES: [RGBColor; 3] = [BLUE, RGBColor(214, 39, 40), RGBColor(44, 160, 44)];

/// The SVG document of `plot` over the successful rows.
pub fn render_plot(
    plot: &McPlot,
    manifest: &Manifest,
    rows: &[SampleRow],
    statistics: &super::Statistics,
) -> Result<String, Error> {
    let values = |key: &str| column_values(manifest, rows, key).unwrap_or_default();
    let (title, x_label, y_label, shape) = match &plot.kind {
        McPlotKind::Histogram { key, bins } => {
            let v = values(key);
            let (lo, hi) = span(v.iter().copied());
            let width = (hi - lo) / *bins as f64;
            let mut counts = vec![0usize; *bins];
            for x in &v {
                counts[(((x - lo) / width) as usize).min(bins - 1)] += 1;
            }
            let bars = counts
                .iter()
                .enumerate()
                .map(|(i, &c)| (lo + i as f64 * width, lo + (i + 1) as f64 * width, c as f64))
                .collect();
            (
                format!("{} samples", v.len()),
                axis_label(key),
                "samples per bin".to_string(),
                Shape::Bars(bars),
            )
        }
        McPlotKind::Cdf { key } => {
            let mut v = values(key);
            v.sort_by(f64::total_cmp);
            let n = v.len() as f64;
            let steps = v
                .iter()
                .enumerate()
                .map(|(i, &x)| (x, (i + 1) as f64 / n))
                .collect();
            (
                format!("empirical CDF, {} samples", v.len()),
                axis_label(key),
                "fraction of samples ≤ x".to_string(),
                Shape::Steps(steps),
            )
        }
        McPlotKind::Scatter { x, y } => {
            let (xi, yi) = (cell_index(manifest, x), cell_index(manifest, y));
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| !r.failed())
                .filter_map(|r| {
                    let at = |i: Option<usize>| i.and_then(|i| r.number(i));
                    Some((at(xi)?, at(yi)?))
                })
                .collect();
            (
                format!("{} samples", points.len()),
                axis_label(x),
                axis_label(y),
                Shape::Points(points),
            )
        }
        McPlotKind::Convergence { key } => {
            let v = values(key);
            let first = BAND_FROM.min(v.len());
            let mut run = running_mean(&v, CONVERGENCE_POINTS);
            run.retain(|&(n, _, _)| n >= first);
            let line = run.iter().map(|&(n, m, _)| (n as f64, m)).collect();
            let band = |k: usize| {
                run.iter()
                    .filter_map(|&(n, _, b)| Some((n as f64, b?[k])))
                    .collect()
            };
            (
                "running mean and its 95 % band (Student t)".to_string(),
                "samples n".to_string(),
                format!("mean of {}", axis_label(key)),
                Shape::Bands(vec![(line, band(0), band(1))]),
            )
        }
        McPlotKind::Sensitivity { key } => {
            let stats = &statistics.sensitivity;
            let rank = stats.rank_correlation.0.iter().find(|(k, _)| k == key);
            let inputs: Vec<String> = manifest.vary.clone();
            let at = |path: &str| inputs.iter().position(|p| p == path).unwrap_or(0) as f64;
            let mut series = vec![
                rank.map(|(_, per)| {
                    per.0
                        .iter()
                        .filter_map(|(p, r)| Some((at(p) - 0.15, r.rho?, r.ci95?)))
                        .collect()
                })
                .unwrap_or_default(),
            ];
            if let Some(sobol) = &stats.sobol
                && let Some((_, per)) = sobol.indices.0.iter().find(|(k, _)| k == key)
            {
                series.push(
                    per.0
                        .iter()
                        .map(|(p, i)| (at(p), i.first_order, i.first_order_ci95))
                        .collect(),
                );
                series.push(
                    per.0
                        .iter()
                        .map(|(p, i)| (at(p) + 0.15, i.total, i.total_ci95))
                        .collect(),
                );
            }
            let names = inputs
                .iter()
                .enumerate()
                .map(|(i, p)| format!("{i}: {p}"))
                .collect::<Vec<_>>()
                .join(", ");
            (
                format!(
                    "{}: Spearman ρ (blue){}, 95 % intervals",
                    key,
                    if stats.sobol.is_some() {
                        ", first-order S (red), total S_T (green)"
                    } else {
                        ""
                    }
                ),
                format!("input ({names})"),
                "ρ, S, S_T".to_string(),
                Shape::Intervals(series),
            )
        }
    };
    let (xs, ys) = match &shape {
        Shape::Bars(b) => (
            span(b.iter().flat_map(|&(l, r, _)| [l, r])),
            (0.0, b.iter().map(|b| b.2).fold(1.0, f64::max) * 1.05),
        ),
        Shape::Steps(p) => (span(p.iter().map(|p| p.0)), (0.0, 1.02)),
        Shape::Points(p) => (span(p.iter().map(|p| p.0)), span(p.iter().map(|p| p.1))),
        Shape::Bands(bands) => bands_span(bands),
        Shape::Intervals(series) => (
            (-0.5, manifest.vary.len() as f64 - 0.5),
            span(
                series
                    .iter()
                    .flatten()
                    .flat_map(|&(_, _, [lo, hi])| [lo, hi])
                    .chain([0.0]),
            ),
        ),
    };
    let mut svg = String::new();
    draw(&mut svg, &title, (&x_label, &y_label), &shape, xs, ys)
        .map_err(|e| plot_error(plot, e))?;
    Ok(svg)
}

/// The x and y spans of bands.
fn bands_span(bands: &[Band]) -> ((f64, f64), (f64, f64)) {
    let lines = || bands.iter().flat_map(|(l, _, _)| l);
    let edges = bands
        .iter()
        .flat_map(|(l, lo, hi)| l.iter().chain(lo).chain(hi));
    (span(lines().map(|p| p.0)), span(edges.map(|p| p.1)))
}

fn draw(
    svg: &mut String,
    title: &str,
    labels: (&str, &str),
    shape: &Shape,
    xs: (f64, f64),
    ys: (f64, f64),
) -> Result<(), String> {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    draw_on(&root, title, labels, shape, xs, ys)?;
    root.present().map_err(|x| x.to_string())
}

/// Draws one chart of `shape` on `area` (the whole picture or one panel of it).
fn draw_on(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    shape: &Shape,
    xs: (f64, f64),
    ys: (f64, f64),
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    area.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|x| e(&x))?;
    match shape {
        Shape::Bars(bars) => {
            chart
                .draw_series(
                    bars.iter().map(|&(l, r, h)| {
                        Rectangle::new([(l, 0.0), (r, h)], BLUE.mix(0.7).filled())
                    }),
                )
                .map_err(|x| e(&x))?;
        }
        Shape::Steps(points) => {
            let mut path = Vec::with_capacity(2 * points.len());
            let mut last = 0.0;
            for &(x, y) in points {
                path.push((x, last));
                path.push((x, y));
                last = y;
            }
            chart
                .draw_series(LineSeries::new(path, BLUE.stroke_width(2)))
                .map_err(|x| e(&x))?;
        }
        Shape::Points(points) => {
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&p| Circle::new(p, 3, BLUE.mix(0.6).filled())),
                )
                .map_err(|x| e(&x))?;
        }
        Shape::Bands(bands) => {
            for (i, ((line, lo, hi), colour)) in bands.iter().zip(SERIES).enumerate() {
                // The first band's edges grey, as the single running mean has always had.
                let edge_style = if i == 0 {
                    GREY.stroke_width(1)
                } else {
                    colour.mix(0.5).stroke_width(1)
                };
                for edge in [lo, hi] {
                    chart
                        .draw_series(LineSeries::new(edge.iter().copied(), edge_style))
                        .map_err(|x| e(&x))?;
                }
                chart
                    .draw_series(LineSeries::new(
                        line.iter().copied(),
                        colour.stroke_width(2),
                    ))
                    .map_err(|x| e(&x))?;
            }
        }
        Shape::Intervals(series) => {
            for (points, colour) in series.iter().zip(SERIES) {
                for &(x, y, [lo, hi]) in points {
                    chart
                        .draw_series(LineSeries::new([(x, lo), (x, hi)], colour.stroke_width(2)))
                        .map_err(|x| e(&x))?;
                    chart
                        .draw_series([Circle::new((x, y), 4, colour.filled())])
                        .map_err(|x| e(&x))?;
                }
            }
        }
    }
    Ok(())
}

/// The size of one panel of the convergence plot, and the most panels side by side.
const PANEL: (u32, u32) = (600, 400);
const PANEL_COLUMNS: usize = 3;

/// `convergence_panels.svg`: one panel per output whose samples vary (a key with a spread, a
/// share strictly between 0 and 1 at the last n), its statistics against n with their 95 %
/// intervals (a key's mean blue, its median red), from n = 10 on.
pub fn convergence_svg(points: &[ConvergencePoint]) -> Result<String, Error> {
    let mut panels: Vec<(&str, Vec<&ConvergencePoint>)> = Vec::new();
    for p in points {
        match panels.last_mut() {
            Some((o, v)) if *o == p.output => v.push(p),
            _ => panels.push((&p.output, vec![p])),
        }
    }
    panels.retain(|(_, v)| {
        v.iter()
            .rev()
            .find(|p| p.statistic != "p50")
            .is_some_and(|p| match p.statistic {
                "probability" => 0.0 < p.estimate && p.estimate < 1.0,
                // A constant's interval is its rounding: [x − ε, x + ε].
                _ => p
                    .ci95
                    .is_some_and(|[lo, hi]| hi - lo > 1e-9 * p.estimate.abs()),
            })
    });
    let columns = panels.len().clamp(1, PANEL_COLUMNS);
    let lines = panels.len().div_ceil(columns).max(1);
    let size = (PANEL.0 * columns as u32, PANEL.1 * lines as u32);
    let mut svg = String::new();
    let fail = |m: String| plot_error_file(CONVERGENCE_SVG, m);
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let areas = root.split_evenly((lines, columns));
        if panels.is_empty() {
            draw_on(
                &areas[0],
                "no statistic varies over the samples",
                ("samples n", ""),
                &Shape::Bands(Vec::new()),
                (0.0, 1.0),
                (0.0, 1.0),
            )
            .map_err(fail)?;
        }
        for ((output, v), area) in panels.iter().zip(&areas) {
            let last = v.iter().map(|p| p.n).max().unwrap_or(0);
            let first = BAND_FROM.min(last);
            let band = |statistic: &str| -> Band {
                let on: Vec<_> = v
                    .iter()
                    .filter(|p| p.statistic == statistic && p.n >= first)
                    .collect();
                let edge = |k: usize| {
                    on.iter()
                        .filter_map(|p| Some((p.n as f64, p.ci95?[k])))
                        .collect()
                };
                let line = on.iter().map(|p| (p.n as f64, p.estimate)).collect();
                (line, edge(0), edge(1))
            };
            let (title, y_label, bands) = if v[0].statistic == "probability" {
                (
                    format!("{output}: probability, Wilson 95 %"),
                    "probability".to_string(),
                    vec![band("probability")],
                )
            } else {
                (
                    format!("{output}: mean (blue), median (red), 95 %"),
                    axis_label(output),
                    vec![band("mean"), band("p50")],
                )
            };
            let (xs, ys) = bands_span(&bands);
            draw_on(
                area,
                &title,
                ("samples n", &y_label),
                &Shape::Bands(bands),
                xs,
                ys,
            )
            .map_err(fail)?;
        }
        root.present().map_err(|x| fail(x.to_string()))?;
    }
    Ok(svg)
}

fn plot_error_file(file: &str, message: String) -> Error {
    Error::Output(crate::Error::Output {
        path: file.to_string(),
        message,
    })
}
