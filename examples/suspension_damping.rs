//! The spike damping that minimizes the median travel after the first touchdown: the
//! damped landing studies run at each damping c of a log-spaced grid with the study's seed, so
//! every c lands the same draws (common random numbers), against the rigid spikes' study.
//! Prints each c's median travel with its 95 % interval, and the paired (same draw) median
//! difference with its interval against the rigid spikes and against the best c, and writes
//! `damping.svg` (the medians and their intervals against c, both terrains, the rigid medians
//! as dashed lines).
//!
//! `cargo run --release --example suspension_damping [-- OUT_DIR]` (default
//! `out/suspension_damping`; about 11 minutes on 2 cores)

use hopsim::montecarlo::{self as mc, McOptions, Study, run_montecarlo};
use hopsim::prelude::*;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// N·s/m, the dampings swept: 0.5 to 200 log-spaced, and 1000 towards the rigid limit.
const GRID: [f64; 9] = [0.5, 1.18, 2.78, 6.55, 15.4, 36.4, 85.8, 200.0, 1000.0];
const KEY: &str = "travel_after_landing_m";

/// A study's median travel after the first touchdown with its 95 % interval, its failures,
/// and each draw's travel (None where it failed).
struct Point {
    median: f64,
    ci: [f64; 2],
    failed: usize,
    travel: Vec<Option<f64>>,
}

/// The median of the draws' differences b − a (m), its 95 % interval, and in how many of the
/// draws b travels less.
fn paired(a: &Point, b: &Point) -> String {
    let d: Vec<f64> = a
        .travel
        .iter()
        .zip(&b.travel)
        .filter_map(|(a, b)| Some((*b)? - (*a)?))
        .collect();
    let less = d.iter().filter(|d| **d < 0.0).count();
    match mc::key_stats(&d) {
        Some(s) => {
            let ci = s.p50_ci95.unwrap_or([f64::NAN; 2]);
            format!(
                "{:+.2} [{:+.2}, {:+.2}] ({less}/{})",
                s.p50,
                ci[0],
                ci[1],
                d.len()
            )
        }
        None => "–".into(),
    }
}

fn median_travel(path: &str, sets: &[Override]) -> Result<Point, mc::Error> {
    let study = Study::load(Path::new(path), sets)?;
    let opts = McOptions::default();
    let out = run_montecarlo(&study, &opts, None, &|_, _| {}, &AtomicBool::new(false))?;
    let at = mc::cell_index(&out.manifest, KEY);
    let stats = out.statistics;
    let travel = stats.keys.iter().find(|(k, _)| k == KEY).map(|(_, s)| s);
    Ok(Point {
        median: travel.map_or(f64::NAN, |s| s.p50),
        ci: travel.and_then(|s| s.p50_ci95).unwrap_or([f64::NAN; 2]),
        failed: stats.failed,
        travel: out
            .rows
            .iter()
            .map(|r| at.and_then(|i| r.number(i)))
            .collect(),
    })
}

/// One terrain's sweep: the rigid study's point and each c's.
struct Sweep {
    name: &'static str,
    rigid: Point,
    damped: Vec<Point>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or("out/suspension_damping".into()),
    );
    std::fs::create_dir_all(&out)?;
    let mut sweeps = Vec::new();
    for (name, rigid, damped) in [
        ("flat", "landing_drop_flat", "landing_drop_flat_damped"),
        (
            "boulders",
            "landing_drop_boulders",
            "landing_drop_boulders_damped",
        ),
    ] {
        let study = |s: &str| format!("scenes/studies/{s}.ron");
        let rigid = median_travel(&study(rigid), &[])?;
        println!("{name}: rigid spikes, median travel {} m", interval(&rigid));
        let mut points = Vec::new();
        for c in GRID {
            let set = [Override::number("hopper.spike_suspension.damping", c)];
            points.push(median_travel(&study(damped), &set)?);
        }
        let best = (0..GRID.len())
            .min_by(|&a, &b| points[a].median.total_cmp(&points[b].median))
            .unwrap_or(0);
        println!(
            "  c [N·s/m]  failed  median travel after first touchdown [m] (95 % CI)  \
             paired: − rigid (draws shorter)  − c = {} (draws shorter)",
            GRID[best]
        );
        for (c, p) in GRID.iter().zip(&points) {
            println!(
                "  {c:>9}  {:>6}  {:<48}  {:<30}  {}",
                p.failed,
                interval(p),
                paired(&rigid, p),
                paired(&points[best], p)
            );
        }
        // The grid values the best one's interval does not set apart: their intervals overlap.
        let alike: Vec<f64> = (0..GRID.len())
            .filter(|&i| points[i].ci[0] <= points[best].ci[1])
            .map(|i| GRID[i])
            .collect();
        println!(
            "  least median travel at c = {} N·s/m: {} m; the intervals overlap at c in {alike:?}",
            GRID[best],
            interval(&points[best]),
        );
        sweeps.push(Sweep {
            name,
            rigid,
            damped: points,
        });
    }
    let file = out.join("damping.svg");
    std::fs::write(&file, plot(&sweeps)?)?;
    println!("wrote {}", file.display());
    Ok(())
}

fn interval(p: &Point) -> String {
    format!("{:.2} [{:.2}, {:.2}]", p.median, p.ci[0], p.ci[1])
}

/// The medians against c (log) with their intervals as bars; the rigid medians dashed.
fn plot(sweeps: &[Sweep]) -> Result<String, Box<dyn std::error::Error>> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let top = sweeps
            .iter()
            .flat_map(|s| s.damped.iter().chain([&s.rigid]))
            .map(|p| p.ci[1])
            .filter(|v| v.is_finite())
            .fold(1.0, f64::max);
        let (lo, hi) = (GRID[0] / 1.5, GRID[GRID.len() - 1] * 1.5);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "median travel after first touchdown vs spike damping (95 % CI)",
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.05 * top)?;
        chart
            .configure_mesh()
            .x_desc("spike damping c [N·s/m]")
            .y_desc("median travel after first touchdown [m]")
            .draw()?;
        for (s, colour) in sweeps.iter().zip([BLUE, RED]) {
            let pts: Vec<(f64, f64)> = GRID
                .iter()
                .copied()
                .zip(s.damped.iter().map(|p| p.median))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?
                .label(format!("{}, damped (k = 200 N/m)", s.name))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
            chart.draw_series(GRID.iter().zip(&s.damped).map(|(&c, p)| {
                PathElement::new(vec![(c, p.ci[0]), (c, p.ci[1])], colour.stroke_width(1))
            }))?;
            chart
                .draw_series(DashedLineSeries::new(
                    [(lo, s.rigid.median), (hi, s.rigid.median)],
                    6,
                    4,
                    colour.stroke_width(1),
                ))?
                .label(format!("{}, rigid spikes", s.name))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], colour));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}
