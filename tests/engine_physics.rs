//! The engine against conservation laws and closed forms: free flight, the energy ledger, the
//! linear contact's restitution, Coulomb friction on a slope, the build-up, and its guards.

use hopsim::RunOutput;
use hopsim::engine::{BrakePhase, Engine, HopperState, StepKind};
use hopsim::scene::{Override, Scene};
use hopsim::{Event, EventKind};
use rapier2d_f64::math::Vector;
use std::path::Path;

fn load(path: &str, sets: &[&str]) -> Scene {
    let sets: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Scene::load(Path::new(path), &sets).unwrap()
}

fn scene(sets: &[&str]) -> Scene {
    load("scenes/hedgehog_phobos.ron", sets)
}

fn column(out: &RunOutput, name: &str) -> Vec<f64> {
    out.trajectory.column(name).unwrap().collect()
}

/// The hopper high above the ground, moving and spinning, flywheel spinning relative to it.
fn airborne(engine: &mut Engine, rate: f64, flywheel_rate: f64) -> HopperState {
    let state = HopperState {
        position: Vector::new(3.0, 100.0),
        angle: 0.4,
        velocity: Vector::new(1.0, 0.5),
        rate,
        flywheel_rate,
    };
    engine.set_state(state);
    state
}

#[test]
fn free_flight_through_the_brake_conserves_angular_momentum_and_the_ledger() {
    let s = scene(&[]);
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    // The brake engages at the first step and stops the flywheel's -300 rad/s in flight.
    let start = airborne(&mut engine, 2.0, -300.0);
    let h = engine.hopper();
    let (l0, e0) = (h.spin_momentum(&start), engine.ledger().total());
    let mut flight_steps = 0;
    while engine.time() < 150.0 {
        if engine.step().unwrap() == StepKind::Flight {
            flight_steps += 1;
        }
    }
    let end = engine.state();
    let l1 = engine.hopper().spin_momentum(&end);
    let e1 = engine.hopper().kinetic_energy(&end) + p.mass * p.gravity * (end.position.y - 100.0);
    let e_start = engine.hopper().kinetic_energy(&start);
    assert!((l1 / l0 - 1.0).abs() < 1e-6, "L {l0} → {l1}");
    assert!((engine.ledger().total() / e0 - 1.0).abs() < 1e-6);
    // Locked: one body of I_r at L / I_r, having lost the relative motion's energy
    // ½ (I_r − I_f) I_f / I_r ω_rel² to the brake.
    let i_plat = p.inertia - p.flywheel_inertia;
    let relative = 0.5 * i_plat * p.flywheel_inertia / p.inertia * 300.0 * 300.0;
    assert!(end.flywheel_rate.abs() < 1e-9 && (end.rate / (l0 / p.inertia) - 1.0).abs() < 1e-9);
    let lost = e_start - e1;
    assert!(
        (lost / relative - 1.0).abs() < 1e-6,
        "lost {lost} J, {relative} J"
    );
    assert!((engine.ledger().brake_loss / relative - 1.0).abs() < 1e-6);
    // Steps at dt only while the brake acts, for 300 rad/s at 6 N·m on I_f and I_r − I_f.
    let braking = 300.0 / (6.0 * (1.0 / p.flywheel_inertia + 1.0 / i_plat));
    let contact_steps = engine.steps() - flight_steps;
    let limit = (braking / s.simulation.dt).ceil() as usize + 2;
    assert!(flight_steps > 100 && flight_steps < 200, "{flight_steps}");
    assert!(contact_steps <= limit, "{contact_steps} > {limit}");
}

#[test]
fn ballistic_flight_follows_the_closed_form_and_touches_down_where_a_tip_meets_the_plane() {
    let s = scene(&[]);
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let start = HopperState {
        position: Vector::new(0.0, 5.0),
        angle: 0.0,
        velocity: Vector::new(0.3, 0.2),
        rate: 0.0,
        flywheel_rate: 0.0,
    };
    engine.set_state(start);
    let g = p.gravity;
    let mut checked = false;
    // Dropped, not launched: the strike comes before any launch, a skip.
    let strike = |e: &Event| e.kind == EventKind::Skip;
    while !engine.events().iter().any(strike) {
        engine.step().unwrap();
        let t = engine.time();
        if !checked && t > 20.0 {
            let s = engine.state();
            let x = 0.3 * t;
            let y = 5.0 + 0.2 * t - 0.5 * g * t * t;
            assert!((s.position.x - x).abs() < 1e-9 && (s.position.y - y).abs() < 1e-9);
            assert!((s.velocity.y - (0.2 - g * t)).abs() < 1e-12);
            checked = true;
        }
    }
    // The lowest tips (±α from the down axis) meet y = 0 when the centre is at l cos α.
    let low = p.spike_length * p.spike_angle.cos();
    let t_hit = (0.2 + (0.04 + 2.0 * g * (5.0 - low)).sqrt()) / g;
    let td = engine.events().iter().find(|e| strike(e)).unwrap();
    assert!(checked);
    assert!((td.time_s - t_hit).abs() < 1e-6, "{} vs {t_hit}", td.time_s);
}

#[test]
fn energy_ledger_sum_stays_constant_through_stride_brake_flight_and_landing() {
    let out = hopsim::engine::simulate(&load("scenes/landing_flat.ron", &[])).unwrap();
    let total = column(&out, "energy_total_J");
    let p = load("scenes/landing_flat.ron", &[]).params();
    let fly = 0.5 * p.flywheel_inertia * p.flywheel_speed * p.flywheel_speed;
    let drift = total
        .iter()
        .map(|e| (e - total[0]).abs())
        .fold(0.0, f64::max);
    assert!(drift < 2e-4 * fly, "ledger drift {drift} J of {fly} J");
    let at = |n: &str| out.trajectory.last(n).unwrap();
    // Everything the flywheel had ends dissipated, the rover at rest.
    assert!(at("kinetic_J") < 1e-6 && at("brake_loss_J") > 0.5 * fly);
    assert!(at("damping_loss_J") > 0.0 && at("friction_loss_J") > 0.0);
    let sum = out.summary;
    assert!(sum.rest_time_s.is_some() && sum.bounces.unwrap() >= 1);
    for td in sum.touchdowns.as_ref().unwrap() {
        assert!(td.energy_lost_J.unwrap() > -1e-6, "{td:?}");
    }
}

#[test]
fn impulsive_brake_dissipates_the_relative_energy_and_keeps_the_spin_momentum() {
    let s = scene(&["maneuver.brake=Impulsive", "simulation.stop=Liftoff"]);
    let p = s.params();
    let out = hopsim::engine::simulate(&s).unwrap();
    let loss = column(&out, "brake_loss_J");
    // ½ I_f ω_f² (I_r − I_f) / I_r: the relative motion's energy at the reduced inertia.
    let expect =
        0.5 * p.flywheel_inertia * p.flywheel_speed.powi(2) * (p.inertia - p.flywheel_inertia)
            / p.inertia;
    assert!((loss.last().unwrap() / expect - 1.0).abs() < 1e-6);
    // In the air the brake's internal impulse keeps the spin momentum exactly.
    let mut engine = Engine::new(&s).unwrap();
    let start = airborne(&mut engine, 0.0, -p.flywheel_speed);
    let l0 = engine.hopper().spin_momentum(&start);
    engine.step().unwrap();
    let after = engine.state();
    assert_eq!(engine.phase(), BrakePhase::Locked);
    assert!(after.flywheel_rate.abs() < 1e-9);
    let spin = p.flywheel_inertia * p.flywheel_speed / p.inertia;
    assert!(
        (after.rate + spin).abs() < 1e-9 * spin,
        "{} vs {}",
        after.rate,
        -spin
    );
    assert!((engine.hopper().spin_momentum(&after) / l0 - 1.0).abs() < 1e-12);
}

/// Steps a falling hopper through one impact: −(vertical speed after) / (vertical speed before),
/// the speeds taken at the steps where the first tip starts and the last tip stops pushing.
fn vertical_rebound(engine: &mut Engine) -> f64 {
    let touching = |e: &Engine| e.tip_forces().iter().any(|f| f.normal > 0.0);
    let mut v_in = None;
    for _ in 0..20_000 {
        let before = engine.state().velocity.y;
        engine.step().unwrap();
        if touching(engine) && v_in.is_none() {
            v_in = Some(before);
        }
        if let Some(v_in) = v_in
            && !touching(engine)
        {
            return -engine.state().velocity.y / v_in;
        }
    }
    panic!("no rebound within 20 000 steps");
}

#[test]
fn flat_drop_rebounds_with_the_restitution_of_the_unilateral_linear_law() {
    // Two tips land together: m ẍ = −2 K x − 2 C ẋ, so ζ = C / √(2 K m).
    let zeta = 0.2;
    let probe = scene(&[]);
    let (k, m) = (probe.environment.contact.stiffness, probe.hopper.mass);
    let c = zeta * (2.0 * k * m).sqrt();
    let s = scene(&[
        &format!("environment.contact.damping={c}"),
        "maneuver.flywheel_rpm=0",
        "maneuver.brake=Impulsive",
    ]);
    let p = s.params();
    let mut engine = Engine::new(&s).unwrap();
    let low = p.spike_length * p.spike_angle.cos();
    engine.set_state(HopperState {
        position: Vector::new(0.0, low + 1e-4),
        angle: 0.0,
        velocity: Vector::new(0.0, -0.2),
        rate: 0.0,
        flywheel_rate: 0.0,
    });
    let e = vertical_rebound(&mut engine);
    // The cut-off ends the contact when K x + C ẋ = 0, before the spring's rest length: the
    // damper never pulls, so e is that of the unilateral oscillator, above the linear law's
    // exp(−π ζ / √(1 − ζ²)) (by 8.6 % at ζ = 0.2, 2 % at ζ = 0.1).
    let unilateral = unilateral_restitution(zeta);
    let linear = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    assert!(
        (e / unilateral - 1.0).abs() < 0.01,
        "e = {e}, unilateral {unilateral}"
    );
    assert!(
        e > linear && e / linear - 1.0 < 0.1,
        "e = {e}, linear law {linear}"
    );
    assert!(engine.state().rate.abs() < 1e-9);
}

#[test]
fn hopper_slides_down_a_slope_steeper_than_atan_mu_and_stays_on_a_shallower_one() {
    let mu: f64 = 0.3; // atan μ = 16.7°
    let run = |beta: f64| {
        let s = scene(&[
            &format!("environment.contact.friction={mu}"),
            &format!("environment.slope_deg={beta}"),
            "maneuver.flywheel_rpm=0",
            "simulation.stop=Time(3.0)",
        ]);
        let out = hopsim::engine::simulate(&s).unwrap();
        let b = beta.to_radians();
        let along: Vec<f64> = column(&out, "x_m")
            .iter()
            .zip(column(&out, "y_m"))
            .map(|(x, y)| x * b.cos() + y * b.sin())
            .collect();
        let t = column(&out, "t_s");
        (s.params().gravity, t, along)
    };
    // 10°: no creep once the start-up transient (micrometres) has settled.
    let (_, t, along) = run(10.0);
    let i = t.iter().position(|&t| t >= 1.0).unwrap();
    let creep = (along.last().unwrap() - along[i]).abs();
    assert!(creep < 1e-9, "crept {creep} m");
    // 25°: a block sliding with a = g (sin β − μ cos β) down the slope.
    let (g, t, along) = run(25.0);
    let b = 25f64.to_radians();
    let a = g * (b.sin() - mu * b.cos());
    let slid = along[0] - along.last().unwrap();
    let expect = 0.5 * a * t.last().unwrap().powi(2);
    assert!(
        (slid / expect - 1.0).abs() < 0.05,
        "slid {slid} m, block {expect} m"
    );
}

#[test]
fn spin_up_is_quasi_static_in_closed_form_and_gives_the_same_hop() {
    let s = scene(&[
        "maneuver.spin_up=Some(1.0e-3)",
        "environment.contact.friction=10",
        "simulation.stop=Liftoff",
    ]);
    let p = s.params();
    let out = hopsim::engine::simulate(&s).unwrap();
    let kinds: Vec<&EventKind> = out.events.iter().map(|e| &e.kind).collect();
    let has = |f: fn(&EventKind) -> bool| kinds.iter().any(|k| f(k));
    assert!(has(
        |k| matches!(k, EventKind::SpinUp { torque, .. } if *torque == 1.0e-3)
    ));
    assert!(has(|k| matches!(k, EventKind::QuasiStatic { .. })));
    assert!(has(|k| matches!(k, EventKind::Hold { .. })));
    assert!(has(|k| matches!(k, EventKind::Brake(_))));
    assert!(
        has(|k| matches!(k, EventKind::Launch { skips: 0, .. })),
        "{kinds:?}"
    );
    let spin = p.flywheel_inertia * p.flywheel_speed / 1.0e-3;
    assert!((out.events[0].time_s + spin + s.maneuver.hold_s).abs() < 1e-9);
    let fly = 0.5 * p.flywheel_inertia * p.flywheel_speed * p.flywheel_speed;
    let work = column(&out, "motor_work_J");
    assert!((work.last().unwrap() / fly - 1.0).abs() < 1e-6);
    let direct = hopsim::engine::simulate(&scene(&[
        "environment.contact.friction=10",
        "simulation.stop=Liftoff",
    ]))
    .unwrap();
    let dv = out.summary.hop_speed_mps / direct.summary.hop_speed_mps - 1.0;
    assert!(dv.abs() < 1e-4, "{dv}");
    assert!(out.trajectory.rows.len() < 20_000);
}

#[test]
fn a_spin_up_at_tau_min_and_an_unstable_step_are_refused_before_any_model_runs() {
    // A validated scene is the only kind a model takes: both are scene errors naming the field.
    let text = std::fs::read_to_string("scenes/hedgehog_phobos.ron").unwrap();
    let file = Scene::from_ron(&text, "test").unwrap();
    let mut tipping = file.clone();
    tipping.maneuver.spin_up = Some(2.0e-3);
    let err = tipping.prepare(&[], "test").unwrap_err().to_string();
    assert!(
        err.contains("maneuver.spin_up") && err.contains("Eq 6"),
        "{err}"
    );
    let mut coarse = file;
    coarse.simulation.dt = 5e-3; // 2 dt C / m_eff ≈ 28: explicit damping diverges
    let err = coarse.prepare(&[], "test").unwrap_err().to_string();
    assert!(err.contains("simulation.dt"), "{err}");
}

/// Restitution of ẍ = −ω² x − 2 ζ ω ẋ entered at unit speed and left where K x + C ẋ = 0, from
/// the closed-form solution x = e^(−ζωt) sin(ω_d t) / ω_d (ω = 1), by bisection.
fn unilateral_restitution(zeta: f64) -> f64 {
    let wd = (1.0 - zeta * zeta).sqrt();
    let x = |t: f64| (-zeta * t).exp() * (wd * t).sin() / wd;
    let v = |t: f64| (-zeta * t).exp() * (wd * (wd * t).cos() - zeta * (wd * t).sin()) / wd;
    let force = |t: f64| x(t) + 2.0 * zeta * v(t);
    let (mut lo, mut hi) = (0.5 * std::f64::consts::PI / wd, std::f64::consts::PI / wd);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if force(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    -v(hi)
}

#[test]
fn restitution_setting_gives_that_rebound_on_one_tip() {
    for e in [0.3, 0.6] {
        let s = scene(&[
            &format!("environment.contact.restitution=Some({e})"),
            "maneuver.flywheel_rpm=0",
            "maneuver.brake=Impulsive",
        ]);
        let p = s.params();
        let mut engine = Engine::new(&s).unwrap();
        // The forward spike straight down under the centre of mass: one spring carrying m.
        engine.set_state(HopperState {
            position: Vector::new(0.0, p.spike_length + 1e-4),
            angle: -p.spike_angle,
            velocity: Vector::new(0.0, -0.2),
            rate: 0.0,
            flywheel_rate: 0.0,
        });
        let measured = vertical_rebound(&mut engine);
        assert!(
            (measured / e - 1.0).abs() < 0.02,
            "e = {e}: rebound {measured}"
        );
    }
}

/// The ledger once had room for the lever arms of 8 spikes only: the damping loss of a ninth or
/// tenth tip was booked as if it sat at the centre of mass, and its sum drifted.
#[test]
fn ledger_total_stays_constant_when_a_ninth_or_tenth_spike_lands() {
    let s = scene(&[
        "hopper.spikes=Custom([45, -45, 0, 90, 135, 180, -135, -90, 20, -20])",
        "maneuver.flywheel_rpm=0",
        "maneuver.brake=Impulsive",
    ]);
    let p = s.params();
    let angles = hopsim::engine::spike_angles(&s);
    assert_eq!(angles.len(), 10);
    assert!((angles[8].to_degrees() - 20.0).abs() < 1e-9);
    let mut engine = Engine::new(&s).unwrap();
    // Turned by −15°: the 20° spike (the ninth tip) is the lowest, 5° off the vertical, so it
    // lands first and the impact spins the body.
    engine.set_state(HopperState {
        position: Vector::new(0.0, p.spike_length + 1e-3),
        angle: -15f64.to_radians(),
        velocity: Vector::new(0.0, -0.2),
        rate: 0.0,
        flywheel_rate: 0.0,
    });
    let e0 = engine.ledger().total();
    let mut drift: f64 = 0.0;
    let mut ninth = false;
    while engine.time() < 0.5 {
        engine.step().unwrap();
        ninth |= engine.tip_forces()[8].normal > 0.0;
        drift = drift.max((engine.ledger().total() - e0).abs());
    }
    assert!(ninth, "the ninth tip never touched");
    // Measured: 3.9e-4 of the drop's energy (the springs' O(dt²)); the eight-lever ledger
    // drifted 8.1e-3. 1e-3 bounds the first with a margin of 2.5.
    assert!(drift < 1e-3 * e0, "ledger drift {drift} J of {e0} J");
}
