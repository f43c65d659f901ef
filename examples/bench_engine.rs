//! Times the engine: one impulsive hop at 5000 rpm on flat Phobos from the brake to the first
//! touchdown (≈ 262 s of flight, ≈ 198 m), and the same hop through landing to rest; checks that
//! the default steps are converged against a quarter of `simulation.dt`.
//!
//! `cargo run --release --example bench_engine [-- --fixed]` (`--fixed` adds a run at a fixed
//! 1e-4 s step throughout, which takes half a minute)
//!
//! For scale: MuJoCo on this kind of machine takes 0.07–0.11 s for the hop with a
//! coarse flight step, 6.0 s at a fixed 1e-4 s step; the target is at least 3× faster than 0.07 s.
use hopsim::engine::Engine;
use hopsim::scene::{Override, Scene};
use std::path::Path;
use std::time::Instant;

fn scene(sets: &[&str]) -> Result<Scene, Box<dyn std::error::Error>> {
    let sets: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<_, _>>()?;
    Ok(Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &sets)?)
}

struct Timing {
    wall: f64,
    steps: usize,
    flight_steps: usize,
    simulated: f64,
    speed: f64,
    x_touchdown: f64,
    rest: Option<f64>,
}

/// The median of `repeats` runs.
fn time(scene: &Scene, repeats: usize) -> Result<Timing, Box<dyn std::error::Error>> {
    let mut walls = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let mut engine = Engine::new(scene)?;
        engine.run_to_stop()?;
        walls.push(start.elapsed().as_secs_f64());
        last = Some(engine);
    }
    walls.sort_by(f64::total_cmp);
    let engine = last.ok_or("no run")?;
    let (steps, flight_steps, simulated) = (engine.steps(), engine.flight_steps(), engine.time());
    let out = engine.into_output();
    let x_touchdown = out
        .summary
        .touchdowns
        .as_ref()
        .and_then(|t| t.first())
        .map_or(f64::NAN, |t| t.x_m);
    Ok(Timing {
        wall: walls[walls.len() / 2],
        steps,
        flight_steps,
        simulated,
        speed: out.summary.hop_speed_mps,
        x_touchdown,
        rest: out.summary.rest_time_s,
    })
}

fn print(label: &str, t: &Timing) {
    println!(
        "{label:<44} {:>9.4} s wall {:>8} steps ({:>6} flight) {:>10.0} sim s/wall s  v {:.6} m/s  x_td {:.4} m{}",
        t.wall,
        t.steps,
        t.flight_steps,
        t.simulated / t.wall,
        t.speed,
        t.x_touchdown,
        t.rest
            .map(|r| format!("  rest at {r:.2} s"))
            .unwrap_or_default()
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let hop = ["maneuver.brake=Impulsive", "simulation.stop=FirstTouchdown"];
    let default = time(&scene(&hop)?, 21)?;
    print("impulsive hop, brake → first touchdown", &default);
    let fine = time(&scene(&[hop[0], hop[1], "simulation.dt=2.5e-5"])?, 5)?;
    print("  same, dt = 2.5e-5 s (a quarter)", &fine);
    let coarse_flight = time(&scene(&[hop[0], hop[1], "simulation.flight_dt=0.01"])?, 5)?;
    print("  same, flight_dt = 0.01 s", &coarse_flight);
    if std::env::args().any(|a| a == "--fixed") {
        let fixed = time(&scene(&[hop[0], hop[1], "simulation.flight_dt=1e-4"])?, 1)?;
        print("  same, fixed 1e-4 s step throughout", &fixed);
    }
    println!(
        "convergence (default vs dt/4): hop speed {:+.4} %, first-touchdown x {:+.4} %",
        100.0 * (default.speed / fine.speed - 1.0),
        100.0 * (default.x_touchdown / fine.x_touchdown - 1.0)
    );
    println!(
        "vs MuJoCo's 0.07 s (coarse flight step): {:.1}× faster",
        0.07 / default.wall
    );
    let rest = time(&scene(&[hop[0], "simulation.stop=Rest"])?, 3)?;
    print("impulsive hop, brake → landing → rest", &rest);
    Ok(())
}
