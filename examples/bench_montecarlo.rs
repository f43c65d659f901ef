//! What the Monte Carlo machinery costs on top of the model: the analytic study of 100,000
//! samples through `run_montecarlo` (draws, overrides, validation, rows, statistics, CSV, the
//! four plots), against the analytic model's own calls (`analytic::summarize` on the same
//! drawn scenes, made outside the timer), both on one thread.
//!
//! `cargo run --release --example bench_montecarlo`

use hopsim::analytic;
use hopsim::montecarlo::{self as mc, Draw, McOptions, Study, sample_rng};
use hopsim::scene::{Override, Scene};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[])?;
    let samples = 100_000;
    let opts = McOptions {
        samples: Some(samples),
        jobs: Some(1),
        ..Default::default()
    };
    let start = Instant::now();
    let out = mc::run_montecarlo(&study, &opts, None, &|_, _| {}, &AtomicBool::new(false))?;
    let total = start.elapsed().as_secs_f64();

    // The same draws as scenes, made before the clock starts; the study varies one speed.
    let vary = &study.file.vary[0];
    let drawn: Vec<Override> = (0..samples)
        .map(|i| {
            let (_, mut rng) = sample_rng(study.file.seed, i);
            match vary.dist.draw(&mut rng) {
                Draw::Number(x) => Override::number(&vary.path, x),
                other => panic!("a number distribution, not {other:?}"),
            }
        })
        .collect();
    let start = Instant::now();
    let scenes: Vec<Scene> = drawn
        .iter()
        .map(|o| study.base.with_overrides(std::slice::from_ref(o), "bench"))
        .collect::<Result<_, _>>()?;
    let scene_side = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let mut sum = 0.0;
    let mut n = 0;
    for s in &scenes {
        if let Ok(summary) = analytic::summarize(s) {
            sum += summary.range_flat_m;
            n += 1;
        }
    }
    let model = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let rows: usize = scenes
        .iter()
        .filter_map(|s| analytic::summarize(s).ok())
        .map(|s| s.csv_row().len())
        .sum();
    let formatting = start.elapsed().as_secs_f64() - model;
    let start = Instant::now();
    let again = mc::finish(&out.manifest, out.rows.clone(), None)?;
    let finish = start.elapsed().as_secs_f64();
    assert_eq!(again.samples_csv, out.samples_csv);

    let us = |s: f64| s / samples as f64 * 1e6;
    let mean = out
        .statistics
        .keys
        .iter()
        .find(|(k, _)| k == "range_flat_m")
        .map(|(_, s)| s.mean);
    println!("{samples} analytic samples on one thread (µs a sample)");
    println!("  run_montecarlo, all of it:        {:8.2}", us(total));
    println!("  the model (analytic::summarize):  {:8.2}", us(model));
    println!(
        "  machinery:                        {:8.2}  ({:.0} % of the model)",
        us(total - model),
        (total - model) / model * 100.0
    );
    println!("    scene override + validation:    {:8.2}", us(scene_side));
    println!(
        "    summary cells formatted:        {:8.2}  ({rows} cells)",
        us(formatting)
    );
    println!("    statistics, CSV, plots:         {:8.2}", us(finish));
    println!(
        "  mean range: {:?} (study) vs {} (model calls, {n} hops)",
        mean,
        sum / n as f64
    );
    Ok(())
}
