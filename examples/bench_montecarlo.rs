//! What the Monte Carlo machinery costs on top of the model: the analytic study of 100,000
//! samples through `run_montecarlo` (draws, overrides, validation, rows, statistics, plots),
//! against the bare analytic calls on the same draws, both on one thread.
//!
//! `cargo run --release --example bench_montecarlo`

use hopsim::analytic;
use hopsim::study::montecarlo::{self as mc, Draw, McOptions, Study, sample_rng};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn main() -> Result<(), mc::Error> {
    let study = Study::load(Path::new("scenes/studies/analytic_range.ron"), &[])?;
    let samples = 100_000;
    let opts = McOptions {
        samples: Some(samples),
        jobs: Some(1),
        ..Default::default()
    };
    let start = Instant::now();
    let out = mc::run_montecarlo(&study, &opts, None, &|_, _| {}, &AtomicBool::new(false))?;
    let machinery = start.elapsed().as_secs_f64();

    let start = Instant::now();
    let mut sum = 0.0;
    let mut scene = study.base.clone();
    for i in 0..samples {
        let (_, mut rng) = sample_rng(study.file.seed, i);
        if let Draw::Number(rpm) = study.file.vary[0].dist.draw(&mut rng) {
            scene.maneuver.flywheel_rpm = rpm;
        }
        sum += analytic::summarize(&scene).range_flat_m;
    }
    let bare = start.elapsed().as_secs_f64();
    let mean = out.statistics.keys.iter().find(|(k, _)| k == "range_flat_m").map(|(_, s)| s.mean);
    println!("{samples} analytic samples on one thread");
    println!("  run_montecarlo: {machinery:.3} s ({:.0} samples/s)", samples as f64 / machinery);
    println!("  bare calls:     {bare:.3} s ({:.0} samples/s)", samples as f64 / bare);
    println!("  machinery per sample: {:.2} µs", (machinery - bare) / samples as f64 * 1e6);
    println!(
        "  mean range: {:?} (study) vs {} (bare)",
        mean,
        sum / samples as f64
    );
    Ok(())
}
