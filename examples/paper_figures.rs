//! Runs every figure sweep of `scenes/paper/`, writes its `results.csv` and SVG plots into
//! `out/paper/<sweep>/` (or the folder given as the first argument), and prints the figures
//! behind the findings: stride and hop angle of the impulsive brake, τ* (refined by
//! bisection on the stride model), the α = 30° gain, the longer spike's loss, and the
//! flywheel speeds of Fig 4.
//!
//! `cargo run --release --example paper_figures [OUT_DIR] [--only NAME]... [--set PATH=RON]...`
//!
//! `--set` adds a fixed override to every sweep, after its own (e.g.
//! `--set simulation.formulation=Coupled --set simulation.initial_penetration=None` for
//! hopsim's defaults instead of the paper's settings).

use hopsim::output::write_sweep;
use hopsim::scene::{Brake, Formulation, Scene, Sweep};
use hopsim::study::{SweepOptions, SweepResults, expand, run, run_sweep};
use hopsim::{Error, Model};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

const SWEEPS: [&str; 6] = ["fig2_3", "fig4", "fig5_8", "fig6_9", "fig7", "fig10"];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from("out/paper");
    let mut only = Vec::new();
    let mut extra = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--only" {
            only.push(args.next().ok_or("--only needs a sweep name")?);
        } else if a == "--set" {
            let spec = args.next().ok_or("--set needs PATH=RON")?;
            let (path, value) = spec.split_once('=').ok_or("--set needs PATH=RON")?;
            extra.push((path.to_string(), value.to_string()));
        } else {
            out = PathBuf::from(a);
        }
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/paper");
    let mut done = BTreeMap::new();
    for name in SWEEPS {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let loaded = Sweep::load(&dir.join(format!("{name}.ron")))?;
        let mut file = loaded.file().clone();
        file.set.extend(extra.iter().cloned());
        let sweep = Sweep::new(file, loaded.source_dir());
        let start = Instant::now();
        let results = run_sweep(
            &sweep,
            &SweepOptions {
                jobs: None,
                progress: true,
                ..Default::default()
            },
        )?;
        let runs = results.cases.len() * results.models.len();
        let seconds = start.elapsed().as_secs_f64();
        let files = write_sweep(&out.join(name), &sweep, &results)?;
        println!(
            "{name}: {} cases, {runs} runs ({} failed) in {seconds:.2} s -> {}",
            results.cases.len(),
            results.failures(),
            out.join(name).display()
        );
        for f in files {
            println!("    {}", f.display());
        }
        done.insert(name, (sweep, results));
    }
    println!();
    if let Some((_, r)) = done.get("fig2_3") {
        impulsive(r);
    }
    if let Some((_, r)) = done.get("fig4") {
        feasible_speeds(r);
    }
    for name in ["fig5_8", "fig6_9", "fig7", "fig10"] {
        if let Some((s, r)) = done.get(name) {
            switch_torques(name, s, r)?;
        }
    }
    if let (Some((_, a45)), Some((_, a30))) = (done.get("fig5_8"), done.get("fig6_9")) {
        compare("α = 30° over α = 45° (fig6_9 / fig5_8)", a45, a30);
    }
    if let (Some((_, short)), Some((_, long))) = (done.get("fig5_8"), done.get("fig10")) {
        compare("l = 0.226 m over l = 0.168 m (fig10 / fig5_8)", short, long);
    }
    if let (Some((_, fast)), Some((_, slow))) = (done.get("fig5_8"), done.get("fig7")) {
        compare("2000 rpm over 5000 rpm (fig7 / fig5_8)", fast, slow);
    }
    Ok(())
}

/// A key of one case and model, if it ran.
fn value(r: &SweepResults, case: usize, model: Model, key: &str) -> Option<f64> {
    let m = r.models.iter().position(|&x| x == model)?;
    r.cases[case].outputs[m].as_ref().ok()?.value(key)
}

fn impulsive(r: &SweepResults) {
    println!("(i) impulsive brake (fig2_3), reduced model:");
    let mut by_slope: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for (i, c) in r.cases.iter().enumerate() {
        by_slope.entry(c.labels[0].clone()).or_default().push(i);
    }
    for (beta, cases) in by_slope {
        let b: f64 = beta.parse().unwrap_or(f64::NAN);
        let mut worst_stride: (f64, f64) = (0.0, 0.0);
        let mut worst_angle: (f64, f64) = (0.0, 0.0);
        let mut first_within = None;
        for &i in &cases {
            let rpm = r.cases[i].values[1].unwrap_or(f64::NAN);
            let (Some(t), Some(a)) = (
                value(r, i, Model::Reduced, "stride_duration_s"),
                value(r, i, Model::Reduced, "hop_angle_deg"),
            ) else {
                continue;
            };
            if t > worst_stride.1 {
                worst_stride = (rpm, t);
            }
            let dev = a - (45.0 + b);
            if dev.abs() > worst_angle.1.abs() {
                worst_angle = (rpm, dev);
            }
            if dev.abs() < 0.1 && first_within.is_none() {
                first_within = Some(rpm);
            }
            if dev.abs() >= 0.1 {
                first_within = None;
            }
        }
        // The grid speed nearest 5000 rpm.
        let near = cases.iter().copied().min_by(|&x, &y| {
            let d = |k: usize| {
                (r.cases[k].values[1].unwrap_or(f64::NAN) / 5000.0)
                    .ln()
                    .abs()
            };
            d(x).total_cmp(&d(y))
        });
        let at_5000 = near.map(|k| {
            format!(
                "{:.1} rpm: stride {:.3e} s, hop angle {:.4}°",
                r.cases[k].values[1].unwrap_or(f64::NAN),
                value(r, k, Model::Reduced, "stride_duration_s").unwrap_or(f64::NAN),
                value(r, k, Model::Reduced, "hop_angle_deg").unwrap_or(f64::NAN)
            )
        });
        println!(
            "  β = {beta}°: longest stride {:.3e} s at {:.1} rpm; largest hop-angle deviation \
             from α + β {:+.4}° at {:.1} rpm; within 0.1° of α + β from {} rpm up; at {}",
            worst_stride.1,
            worst_stride.0,
            worst_angle.1,
            worst_angle.0,
            first_within.map_or("—".into(), |x| format!("{x:.1}")),
            at_5000.unwrap_or_default()
        );
    }
}

fn feasible_speeds(r: &SweepResults) {
    println!("(v) flywheel speed for a 50 m hop (fig4):");
    for (i, c) in r.cases.iter().enumerate() {
        let g = c.values[0].unwrap_or(f64::NAN);
        let decade = (g.log10() - g.log10().round()).abs() < 1e-9;
        if decade || (g - 5.8e-3).abs() < 1e-4 {
            println!(
                "  g = {g:<8.1e} m/s²: analytic {:>10.1} rpm, reduced {:>10.1} rpm",
                value(r, i, Model::Analytic, "flywheel_rpm").unwrap_or(f64::NAN),
                value(r, i, Model::Reduced, "flywheel_rpm").unwrap_or(f64::NAN)
            );
        }
    }
}

/// τ*: where `flywheel_stopped_before_liftoff` switches, per slope, refined by bisection.
fn switch_torques(name: &str, sweep: &Sweep, r: &SweepResults) -> Result<(), Error> {
    let scenes = expand(sweep)?;
    println!("(ii) τ* for {name} (reduced model, bisection on the switch):");
    // In the Paper formulation the brake acts for exactly Δt = I_f ω_f / τ̄ (Eq 14): the
    // flywheel stops before liftoff when Δt is shorter than the stride. This side test does
    // not depend on the stride model catching its flywheel-stop event; the Coupled
    // formulation has no such Δt and uses the model's flag.
    let stopped = |s: &Scene, torque: f64| -> Result<bool, Error> {
        let mut file = s.file().clone();
        file.maneuver.brake = Brake::Constant { torque };
        let s = s.revise(file, "τ* bisection")?;
        let summary = run(&s, Model::Reduced)?.summary;
        Ok(match s.simulation.formulation {
            Formulation::Paper => {
                hopsim::analytic::brake_duration(&s.params(), torque) < summary.stride_duration_s
            }
            Formulation::Coupled => summary.flywheel_stopped_before_liftoff,
        })
    };
    let mut i = 0;
    while i + 1 < r.cases.len() {
        let (a, b) = (&r.cases[i], &r.cases[i + 1]);
        if a.labels[0] == b.labels[0] {
            let sa = value(r, i, Model::Reduced, "flywheel_stopped_before_liftoff");
            let sb = value(r, i + 1, Model::Reduced, "flywheel_stopped_before_liftoff");
            if let (Some(sa), Some(sb)) = (sa, sb)
                && sa != sb
            {
                let (mut lo, mut hi) = (a.values[1].unwrap_or(0.0), b.values[1].unwrap_or(0.0));
                let lo_state = sa > 0.5;
                let mut failed = None;
                for _ in 0..40 {
                    let mid = (lo * hi).sqrt();
                    match stopped(&scenes[i], mid) {
                        Ok(state) if state == lo_state => lo = mid,
                        Ok(_) => hi = mid,
                        Err(e) => {
                            failed = Some(format!(
                                "bisection stopped at {mid:.7} N·m, bracket {lo:.7} … {hi:.7}: {e}"
                            ));
                            break;
                        }
                    }
                }
                let critical = hopsim::reduced::critical_torque(&scenes[i])
                    .map(|t| format!("{t:.6} N·m"))
                    .unwrap_or_else(|e| format!("— ({e})"));
                let at = |k: usize, key: &str| value(r, k, Model::Reduced, key).unwrap_or(f64::NAN);
                println!(
                    "  β = {}°: switch {} → {} at τ* = {:.7} N·m (grid {:.4} … {:.4}; \
                     reduced::critical_torque {critical}); hop angle {:.3}° → {:.3}°, range_flat \
                     {:.3} → {:.3} m{}",
                    a.labels[0],
                    lo_state,
                    !lo_state,
                    0.5 * (lo + hi),
                    a.values[1].unwrap_or(f64::NAN),
                    b.values[1].unwrap_or(f64::NAN),
                    at(i, "hop_angle_deg"),
                    at(i + 1, "hop_angle_deg"),
                    at(i, "range_flat_m"),
                    at(i + 1, "range_flat_m"),
                    failed.map(|f| format!(" [{f}]")).unwrap_or_default(),
                );
            }
        }
        i += 1;
    }
    Ok(())
}

/// The ratio of two torque sweeps' hop distances, case by case, per slope, over 6–100 N·m.
fn compare(title: &str, base: &SweepResults, other: &SweepResults) {
    println!("{title}, reduced model, torques 6–100 N·m:");
    for key in ["range_flat_m", "range_slope_m"] {
        let mut crossings = Vec::new();
        for i in 1..base.cases.len() {
            let c = &base.cases[i];
            if c.labels[0] != base.cases[i - 1].labels[0] {
                continue;
            }
            // Differences within 1e-6 relative are the same hop (below τ* the flywheel
            // speed does not enter the stride): no crossing.
            let d = |k: usize| {
                let (x, y) = (
                    value(base, k, Model::Reduced, key)?,
                    value(other, k, Model::Reduced, key)?,
                );
                Some(y - x).filter(|d| d.abs() > 1e-6 * x.abs())
            };
            if let (Some(a), Some(b)) = (d(i - 1), d(i))
                && (a < 0.0) != (b < 0.0)
            {
                crossings.push(format!(
                    "β = {}°: {} between {:.4} and {:.4} N·m",
                    c.labels[0],
                    if b > 0.0 { "gains" } else { "loses" },
                    base.cases[i - 1].values[1].unwrap_or(f64::NAN),
                    c.values[1].unwrap_or(f64::NAN)
                ));
            }
        }
        if !crossings.is_empty() {
            println!("  {key} changes sign: {}", crossings.join("; "));
        }
    }
    for key in ["range_flat_m", "range_slope_m"] {
        let mut by_slope: BTreeMap<String, (f64, f64, f64, f64)> = BTreeMap::new();
        for (i, c) in base.cases.iter().enumerate() {
            let tau = c.values[1].unwrap_or(f64::NAN);
            if !(6.0..=100.0 + 1e-9).contains(&tau) {
                continue;
            }
            let (Some(x), Some(y)) = (
                value(base, i, Model::Reduced, key),
                value(other, i, Model::Reduced, key),
            ) else {
                continue;
            };
            let gain = 100.0 * (y / x - 1.0);
            let e = by_slope.entry(c.labels[0].clone()).or_insert((
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NAN,
                f64::NAN,
            ));
            e.0 = e.0.min(gain);
            e.1 = e.1.max(gain);
            if e.2.is_nan() {
                e.2 = gain;
            }
            e.3 = gain;
        }
        for (beta, (lo, hi, first, last)) in by_slope {
            println!(
                "  {key}, β = {beta}°: change {lo:+.1} % to {hi:+.1} % (at 6 N·m {first:+.1} %, at \
                 100 N·m {last:+.1} %)"
            );
        }
    }
}
