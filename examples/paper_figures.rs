//! Runs every figure sweep of `scenes/paper/` and writes its `results.csv` and SVG plots into
//! `out/paper/<sweep>/` (or the folder given as the first argument).
//!
//! `cargo run --release --example paper_figures [OUT_DIR] [--only NAME]...`

use hopsim::output::write_sweep;
use hopsim::scene::Sweep;
use hopsim::study::{SweepOptions, run_sweep};
use std::path::{Path, PathBuf};
use std::time::Instant;

const SWEEPS: [&str; 6] = ["fig2_3", "fig4", "fig5_8", "fig6_9", "fig7", "fig10"];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from("out/paper");
    let mut only = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--only" {
            only.push(args.next().ok_or("--only needs a sweep name")?);
        } else {
            out = PathBuf::from(a);
        }
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/paper");
    for name in SWEEPS {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let sweep = Sweep::load(&dir.join(format!("{name}.ron")))?;
        let start = Instant::now();
        let results = run_sweep(
            &sweep,
            &SweepOptions {
                jobs: None,
                progress: true,
            },
        )?;
        let runs = results.cases.len() * results.models.len();
        let files = write_sweep(&out.join(name), &sweep, &results)?;
        println!(
            "{name}: {} cases, {runs} runs ({} failed) in {:.2} s -> {}",
            results.cases.len(),
            results.failures(),
            start.elapsed().as_secs_f64(),
            files
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}
