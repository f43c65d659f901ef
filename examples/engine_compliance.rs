//! How far the engine's impulsive hop is from the rigid pin (Eq 29: speed l I_f ω_f / I_p at
//! α + β), and how it tends to it as the contact stiffens or the brake slows.
//!
//! An impulsive brake is far faster than the contact's own time scale √(m/K): it first spins
//! the body about its centre of mass at I_f ω_f / I_r, and the spike can only then push; the
//! compliant contact gives the tip the time to sink and slide instead of pivoting at once, and
//! an impact that is not plastic lets the tip rebound.
//!
//! `cargo run --release --example engine_compliance`
use hopsim::scene::{Override, Scene};
use std::path::Path;

/// Runs the engine to liftoff with `sets` and the given K, C, at a step within the explicit
/// stability bound of that K and C (2 dt C / m_eff + dt² K / m_eff ≤ 2, as the scene checks).
fn run(
    sets: &[String],
    k: f64,
    c: f64,
) -> Result<(Scene, hopsim::Summary), Box<dyn std::error::Error>> {
    let path = Path::new("scenes/hedgehog_phobos.ron");
    let p = Scene::load(path, &[])?.params();
    let m_eff = 1.0 / (1.0 / p.mass + p.spike_length.powi(2) / (p.inertia - p.flywheel_inertia));
    let (a, b) = (k / m_eff, c / m_eff);
    let limit = (-b + (b * b + 2.0 * a).sqrt()) / a;
    let dt = (0.5 * limit).min(1e-4);
    let mut all: Vec<String> = sets.to_vec();
    all.push(format!("environment.contact.stiffness={k}"));
    all.push(format!("environment.contact.damping={c}"));
    all.push(format!("simulation.dt={dt}"));
    all.push("simulation.stop=Liftoff".into());
    let parsed: Vec<Override> = all
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<_, _>>()?;
    let scene = Scene::load(path, &parsed)?;
    let out = hopsim::engine::simulate(&scene)?;
    Ok((scene, out.summary))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let base = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[])?;
    let p = base.params();
    let pin = p.spike_length * p.flywheel_inertia * p.flywheel_speed / p.inertia_about_tip();
    println!(
        "rigid pin (Eq 29): {pin:.6} m/s at 45°; contact time scale √(m/K) at K = 1e4: {:.1} ms",
        1e3 * (p.mass / p.stiffness).sqrt()
    );
    println!("\n(a) impulsive brake, stiffer and stiffer contact");
    println!(
        "{:>8} {:>9} {:>5} {:>8} | {:>9} {:>8} {:>8} {:>8} {:>8}",
        "K N/m", "C N·s/m", "μ", "dt s", "v m/s", "v/pin-1%", "γ°", "γ-45°", "stride s"
    );
    for mu in [1.0, 10.0] {
        for k in [1e3f64, 1e4, 1e5, 1e6] {
            // The scene's C, whose damping ratio falls as K grows (the impact turns elastic and
            // the tip rebounds), and C ∝ √K, which keeps the scene's ratio (ζ ≈ 8 on m_eff: a
            // plastic impact, as the pin's).
            let mut dampings = vec![1e3, 1e3 * (k / 1e4).sqrt()];
            dampings.dedup();
            for c in dampings {
                let sets = vec![
                    "maneuver.brake=Impulsive".to_string(),
                    format!("environment.contact.friction={mu}"),
                ];
                let (scene, s) = run(&sets, k, c)?;
                println!(
                    "{k:>8.0e} {c:>9.1} {mu:>5} {:>8.1e} | {:>9.6} {:>8.3} {:>8.3} {:>8.3} {:>8.4}",
                    scene.simulation.dt,
                    s.hop_speed_mps,
                    100.0 * (s.hop_speed_mps / pin - 1.0),
                    s.hop_angle_deg,
                    s.hop_angle_deg - 45.0,
                    s.stride_duration_s
                );
            }
        }
    }
    println!(
        "\n(b) a slower brake (constant torque) at K = 1e4, C = 1e3, μ = 10: speed → pin, angle → Eq 18 at Δt"
    );
    println!(
        "{:>8} {:>8} | {:>9} {:>8} {:>8} {:>8} {:>8}",
        "τ̄ N·m", "Δt ms", "v m/s", "v/pin-1%", "γ°", "Eq18 γ°", "diff°"
    );
    for torque in [3000.0, 1000.0, 300.0, 100.0, 50.0, 20.0] {
        let sets = vec![
            format!("maneuver.brake=Constant(torque: {torque})"),
            "environment.contact.friction=10".to_string(),
        ];
        let (_, s) = run(&sets, p.stiffness, p.damping)?;
        let dt = p.flywheel_inertia * p.flywheel_speed / torque;
        let eq18 = (p.spike_angle - 0.5 * torque * dt * dt / p.inertia_about_tip()).to_degrees();
        println!(
            "{torque:>8} {:>8.3} | {:>9.6} {:>8.3} {:>8.3} {:>8.3} {:>8.3}",
            1e3 * dt,
            s.hop_speed_mps,
            100.0 * (s.hop_speed_mps / pin - 1.0),
            s.hop_angle_deg,
            eq18,
            s.hop_angle_deg - eq18
        );
    }
    Ok(())
}
