//! The engine's hop against independent figures: the rigid-pin impulsive hop (Eq 29), the
//! ballistic flight in closed form, and the reduced model in its Coupled formulation where the
//! assumptions coincide.

use crate::util::Edit;
use hopsim::scene::{Formulation, Override, Scene};
use hopsim::{EventKind, Model, RunOutput, study};
use std::path::Path;

fn scene(sets: &[&str]) -> Scene {
    let sets: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &sets).unwrap()
}

fn engine(scene: &Scene) -> RunOutput {
    hopsim::engine::simulate(scene).unwrap()
}

#[test]
fn impulsive_hop_matches_the_rigid_pin_and_lands_on_the_ballistic_path() {
    let s = scene(&["maneuver.brake=Impulsive"]);
    let p = s.params();
    let out = engine(&s);
    let sum = &out.summary;
    // Eq 29: speed l I_f ω_f / I_p at α + β. The compliant contact lets the body spin about its
    // centre of mass for the first milliseconds; at K = 1e4, C = 1e3 that costs 0.1 % (see
    // examples/engine_compliance.rs; measured −0.108 % at 44.9994°), so 0.2 % and 0.005° bound
    // it with a margin of about 2 in speed.
    let pin = p.spike_length * p.flywheel_inertia * p.flywheel_speed / p.inertia_about_tip();
    assert!(
        (sum.hop_speed_mps / pin - 1.0).abs() < 2e-3,
        "{} vs {pin}",
        sum.hop_speed_mps
    );
    assert!(
        (sum.hop_angle_deg - 45.0).abs() < 0.005,
        "{}",
        sum.hop_angle_deg
    );
    assert!(sum.stride_duration_s < 0.05, "{}", sum.stride_duration_s);

    // The first touchdown lies on the closed-form parabola from the launch state, at the height
    // where the lowest spike tip, turned by the flight's constant rate, meets the ground.
    let td = &sum.touchdowns.as_ref().unwrap()[0];
    let t = &out.trajectory;
    let launch = t
        .column("t_s")
        .unwrap()
        .position(|time| time >= sum.stride_duration_s + 0.5)
        .unwrap();
    let col = |n: &str| t.at(launch, n).unwrap();
    let (t0, x0, y0, vx, vy) = (
        col("t_s"),
        col("x_m"),
        col("y_m"),
        col("vx_mps"),
        col("vy_mps"),
    );
    let g = p.gravity;
    // Descending root of y0 + vy τ − ½ g τ² = y_td.
    let tau = (vy + (vy * vy + 2.0 * g * (y0 - td.y_m)).sqrt()) / g;
    assert!(
        (t0 + tau - td.time_s).abs() < 1e-6,
        "{} vs {}",
        t0 + tau,
        td.time_s
    );
    assert!(
        (x0 + vx * tau - td.x_m).abs() < 1e-6,
        "{} vs {}",
        x0 + vx * tau,
        td.x_m
    );
    let l = p.spike_length;
    // On the plane the start attitude is upright, so the body's angle is `angle_deg`; a tip at
    // a (from the down axis) sits l cos(a + θ) below the centre of mass.
    let theta = col("angle_deg").to_radians() + col("rate_radps") * (td.time_s - t0);
    let height = hopsim::engine::spike_angles(&s)
        .iter()
        .map(|a| l * (a + theta).cos())
        .fold(f64::NEG_INFINITY, f64::max);
    // Measured: 1e-9 m off (the touchdown is interpolated within a 1e-4 s step); 1e-6 m bound.
    assert!((td.y_m - height).abs() < 1e-6, "{} vs {height}", td.y_m);
    // Eq 20 back to launch height, within the touchdown geometry (a spike length or so).
    assert!(
        (td.x_m - sum.range_flat_m).abs() < 2.0 * l,
        "{} vs {}",
        td.x_m,
        sum.range_flat_m
    );
}

#[test]
fn engine_agrees_with_the_coupled_reduced_model_at_high_friction_above_tau_star() {
    for (torque, beta) in [(6.0, 0.0), (20.0, 0.0), (10.0, 15.0), (50.0, -15.0)] {
        let mut s = scene(&[
            "environment.contact.friction=10",
            &format!("environment.slope_deg={beta}"),
            &format!("maneuver.brake=Constant(torque: {torque})"),
            "simulation.stop=Liftoff",
        ]);
        s = s.edit(|sf| sf.simulation.formulation = Formulation::Coupled);
        let red = study::run(&s, Model::Reduced).unwrap().summary;
        let eng = study::run(&s, Model::Engine).unwrap().summary;
        let dv = eng.hop_speed_mps / red.hop_speed_mps - 1.0;
        let dg = eng.hop_angle_deg - red.hop_angle_deg;
        // README: at most 0.225 % and 0.304° apart over these cases; 0.3 % and 0.35° bound it.
        assert!(dv.abs() < 0.003, "τ̄ {torque} β {beta}: speed {dv:e}");
        assert!(dg.abs() < 0.35, "τ̄ {torque} β {beta}: angle {dg}°");
        assert!(eng.flywheel_stopped_before_liftoff);
        assert_eq!(eng.skips, Some(0));
    }
}

#[test]
fn constant_brake_above_tau_star_stops_the_flywheel_in_eq_14_time() {
    let s = scene(&["environment.contact.friction=10", "simulation.stop=Liftoff"]);
    let p = s.params();
    let out = engine(&s);
    let stop = out
        .events
        .iter()
        .find(|e| matches!(e.kind, EventKind::FlywheelStopped(_)))
        .unwrap();
    // The platform is nearly held by the stance, so Δt lies between I_f ω_f / τ̄ (Eq 14, body
    // held) and I_f (I_r − I_f) ω_f / (I_r τ̄) (body free).
    let held = p.flywheel_inertia * p.flywheel_speed / 6.0;
    let free = held * (p.inertia - p.flywheel_inertia) / p.inertia;
    assert!(
        stop.time_s <= held + 1e-4 && stop.time_s >= free,
        "{}",
        stop.time_s
    );
    assert!(out.summary.first_liftoff_s.unwrap() > stop.time_s);
}

#[test]
fn two_runs_give_identical_bytes() {
    let s = scene(&[
        "maneuver.brake=Constant(torque: 2.0)",
        "environment.contact.friction=0.7",
    ]);
    let a = engine(&s);
    let b = engine(&s);
    let bits = |o: &RunOutput| -> Vec<u64> {
        o.trajectory
            .rows
            .iter()
            .flatten()
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(
        serde_json::to_string(&a.summary).unwrap(),
        serde_json::to_string(&b.summary).unwrap()
    );
    assert_eq!(a.events, b.events);
}

#[test]
fn a_sliding_stance_tip_launches_along_the_friction_cone() {
    // μ < cot α: the stance tip slides through the stride; the ground's force then lies on the
    // edge of the friction cone, atan μ from the normal, and so does the hop: γ = 90° − atan μ + β.
    for (mu, beta) in [(0.5f64, 0.0), (0.7, 0.0), (0.7, 30.0)] {
        let s = scene(&[
            &format!("environment.contact.friction={mu}"),
            &format!("environment.slope_deg={beta}"),
            "maneuver.brake=Constant(torque: 2.0)",
            "simulation.stop=Liftoff",
        ]);
        let out = engine(&s);
        let sum = out.summary;
        let cone = 90.0 - mu.atan().to_degrees() + beta;
        assert!(
            (sum.hop_angle_deg - cone).abs() < 0.1,
            "μ {mu} β {beta}: {} vs {cone}",
            sum.hop_angle_deg
        );
        assert_eq!(sum.stance_slipped, Some(true));
        if beta == 0.0 {
            // The forward stance tip, from the trajectory's pose (upright start on the plane,
            // spike at +α from the down axis), slides back along the ground (the ground's
            // friction on it points forwards) by the first liftoff.
            let t = &out.trajectory;
            let p = s.params();
            let tip_x = |row: usize| {
                let theta = t.at(row, "angle_deg").unwrap().to_radians();
                let a = p.spike_angle + theta;
                t.at(row, "x_m").unwrap() + p.spike_length * a.sin()
            };
            let lift = sum.first_liftoff_s.unwrap();
            let last = t
                .column("t_s")
                .unwrap()
                .filter(|&time| time <= lift)
                .count()
                - 1;
            let slid = tip_x(last) - tip_x(0);
            // Measured: −40 mm (μ 0.5), a sticking tip stays within its stick spring's
            // μ F_n / K (micrometres): 1 mm tells them apart.
            assert!(slid < -1e-3, "μ {mu}: the stance tip slid {slid} m");
        }
    }
}
