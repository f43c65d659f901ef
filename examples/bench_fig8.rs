//! Times the Fig 8 sweep of the reduced model: 600 strides = 200 constant brake torques
//! log-spaced over 0.01–100 N·m × β ∈ {0°, 15°, 30°}, 5000 rpm, the Table 1 hopper on Phobos,
//! the paper's settings (formulation Paper, initial penetration 1e-4 m), rtol 1e-8, atol 1e-10.
//! Runs the Rosenbrock method and the Dormand–Prince baseline in the same process, checks both
//! against a Dormand–Prince run at rtol 1e-12 / atol 1e-14, and prints τ* for each slope.
//!
//! `cargo run --release --example bench_fig8` (add `-- --quick` for one repetition).

use hopsim::prelude::*;
use hopsim::reduced::integrator::{DormandPrince, Method, Rodas5P};
use hopsim::reduced::{self, Stats, Stride};
use hopsim::scene::Integrator;
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

/// The scenes of the sweep for one integrator and tolerance pair.
fn scenes(integrator: Integrator, rtol: f64, atol: f64) -> Vec<Scene> {
    let base = Scene::load(
        Path::new("scenes/hedgehog_phobos.ron"),
        &[
            Override::parse("simulation.formulation=Paper").expect("override"),
            Override::parse("simulation.initial_penetration=Some(1.0e-4)").expect("override"),
            Override::parse("maneuver.flywheel_rpm=5000").expect("override"),
        ],
    )
    .expect("scenes/hedgehog_phobos.ron");
    let mut out = Vec::new();
    for beta in [0.0, 15.0, 30.0] {
        for i in 0..200 {
            let torque = 10f64.powf(-2.0 + 4.0 * i as f64 / 199.0);
            let mut s = base.file().clone();
            s.environment.slope_deg = beta;
            s.maneuver.brake = Brake::Constant { torque };
            s.simulation.integrator = integrator;
            s.simulation.rtol = rtol;
            s.simulation.atol = atol;
            out.push(base.revise(s, "bench").expect("valid scene"));
        }
    }
    out
}

fn sweep<M: Method<5> + Default>(scenes: &[Scene]) -> Vec<Stride> {
    scenes
        .iter()
        .map(|s| reduced::stride_with::<M>(s).expect("stride"))
        .collect()
}

/// This thread's CPU time in seconds (Linux), which other processes on a shared machine do not
/// inflate; None elsewhere.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Best wall time and best CPU time of `reps` runs of the sweep, in seconds, and the last results.
fn time<M: Method<5> + Default>(scenes: &[Scene], reps: usize) -> (f64, f64, Vec<Stride>) {
    let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
    let mut last = Vec::new();
    for _ in 0..reps {
        let c0 = thread_cpu_s();
        let t0 = Instant::now();
        last = sweep::<M>(scenes);
        wall = wall.min(t0.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (c0, thread_cpu_s()) {
            cpu = cpu.min(b - a);
        }
    }
    (wall, cpu, last)
}

fn total(strides: &[Stride]) -> Stats {
    let mut s = Stats::default();
    for st in strides {
        s += st.stats;
    }
    s
}

/// Largest deviations from the reference: relative in stride duration, hop speed and slope
/// range, absolute in hop angle (degrees).
fn deviation(a: &[Stride], reference: &[Stride]) -> [f64; 4] {
    let rel = |x: f64, r: f64| ((x - r) / r).abs();
    let mut d = [0.0f64; 4];
    for (x, r) in a.iter().zip(reference) {
        d[0] = d[0].max(rel(x.liftoff_s, r.liftoff_s));
        d[1] = d[1].max(rel(x.launch.hop_speed_mps, r.launch.hop_speed_mps));
        d[2] = d[2].max(rel(x.launch.range_slope_m, r.launch.range_slope_m));
        d[3] = d[3].max((x.launch.hop_angle_deg - r.launch.hop_angle_deg).abs());
    }
    d
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let reps = if quick { 1 } else { 20 };
    let reference = sweep::<DormandPrince<5>>(&scenes(Integrator::DormandPrince, 1e-12, 1e-14));
    println!("Fig 8 sweep: 600 strides (200 torques 0.01–100 N·m × β 0/15/30°), 5000 rpm,");
    println!("Paper formulation, initial penetration 1e-4 m, rtol 1e-8, atol 1e-10.");
    println!("Reference for scale: scipy solve_ivp RK45, 5.7 s, 735,840 RHS evaluations.");
    println!("Best of {reps} runs; strides/s and x scipy from the wall time; cpu ms");
    println!(
        "is this thread's CPU time, which other processes on a shared machine do not inflate.\n"
    );
    println!(
        "{:<22} {:>8} {:>8} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} | max dev. from DP5 at 1e-12/1e-14: stride, speed, range (rel), angle (°)",
        "method", "wall ms", "cpu ms", "strides/s", "RHS", "Jac", "steps", "rejected", "vs scipy"
    );
    let sc = scenes(Integrator::Rosenbrock, 1e-8, 1e-10);
    let print = |name: &str, (wall, cpu, res): (f64, f64, Vec<Stride>)| {
        let st = total(&res);
        let d = deviation(&res, &reference);
        println!(
            "{:<22} {:>8.2} {:>8.2} {:>10.0} {:>10} {:>9} {:>9} {:>9} {:>7.0}x | {:.1e} {:.1e} {:.1e} {:.1e}",
            name,
            wall * 1e3,
            cpu * 1e3,
            600.0 / wall,
            st.rhs,
            st.jacobians,
            st.steps,
            st.rejected,
            5.7 / wall,
            d[0],
            d[1],
            d[2],
            d[3]
        );
    };
    print("Rodas5P", time::<Rodas5P<5>>(&sc, reps));
    print("Dormand-Prince 5(4)", time::<DormandPrince<5>>(&sc, reps));
    // The same accuracy as the baseline (DP5, and so scipy's RK45, at 1e-8 / 1e-10) at looser
    // tolerances: the fifth-order Rosenbrock method is more accurate per tolerance.
    for (rtol, atol) in [(1e-7, 1e-9), (1e-6, 1e-8)] {
        let loose = scenes(Integrator::Rosenbrock, rtol, atol);
        print(
            &format!("Rodas5P {rtol:.0e}/{atol:.0e}"),
            time::<Rodas5P<5>>(&loose, reps),
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("thread pool");
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t0 = Instant::now();
        let n = pool.install(|| {
            sc.par_iter()
                .map(|s| {
                    reduced::stride_with::<Rodas5P<5>>(s)
                        .map(|_| 1usize)
                        .unwrap_or(0)
                })
                .sum::<usize>()
        });
        assert_eq!(n, 600);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    println!(
        "{:<22} {:>8.2} {:>8} {:>10.0}   (rayon, 2 threads, shared machine)",
        "Rodas5P, 2 threads",
        best * 1e3,
        "",
        600.0 / best
    );

    println!("\nτ* (the flywheel stops just at liftoff), 5000 rpm, α = 45°, Paper settings:");
    for beta in [0.0, 15.0, 30.0] {
        let mut s = sc[0].file().clone();
        s.environment.slope_deg = beta;
        let s = sc[0].revise(s, "τ*").expect("valid scene");
        let tau = reduced::critical_torque(&s).expect("τ*");
        println!("  β = {beta:>4}°: τ* = {tau:.6} N·m");
    }
}
