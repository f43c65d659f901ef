//! The reduced stride model against the paper's analytic limits (Eqs 9, 17, 18, 19, 29), the
//! conservation of angular momentum, and its own guards.

use crate::util::{self, Edit};
use hopsim::prelude::*;
use hopsim::reduced::{self, model};
use hopsim::{BrakeEngagement, EventKind, FlywheelStop, analytic};

fn base(overrides: &[&str]) -> Scene {
    util::load("scenes/hedgehog_phobos.ron", overrides)
}

fn stiff(s: &mut Scene, k: f64) {
    // Keep the damping ratio of K = 1e4, C = 1e3 as K grows (C ∝ √K).
    *s = s.edit(|sf| {
        sf.environment.contact.stiffness = k;
        sf.environment.contact.damping = 1e3 * (k / 1e4).sqrt();
        // Within the engine's stable contact step, which validation checks; the reduced
        // model does not use dt.
        sf.simulation.dt = 1e-9;
    });
}

#[test]
fn impulsive_hop_tends_to_eq29_as_the_contact_stiffens() {
    for beta in [0.0, 15.0, 30.0] {
        let mut s = base(&["maneuver.brake=Impulsive"]);
        s = s.edit(|sf| sf.environment.slope_deg = beta);
        let p = s.params();
        let speed = p.spike_length * analytic::impulsive_body_rate(&p);
        let mut prev = f64::INFINITY;
        for k in [1e4, 1e6, 1e8] {
            stiff(&mut s, k);
            let st = reduced::stride(&s).expect("stride");
            let angle_err = (st.launch.hop_angle_deg - (45.0 + beta)).abs();
            let speed_err = (st.launch.hop_speed_mps / speed - 1.0).abs();
            // Stride ≈ 0: well below the contact's own time scale √(m/K).
            assert!(
                st.liftoff_s < 0.01 * (p.mass / k).sqrt(),
                "stride {}",
                st.liftoff_s
            );
            assert!(
                angle_err < 1e-3 && speed_err < 1e-5,
                "K {k}: {angle_err} {speed_err}"
            );
            assert!(
                angle_err < prev,
                "the hop angle must approach α + β as K grows"
            );
            prev = angle_err;
        }
    }
    // With the paper's own settings (K = 1e4, 1e-4 m preload) too, to 0.01° and 2e-4.
    let s = base(&[
        "maneuver.brake=Impulsive",
        "simulation.initial_penetration=Some(1.0e-4)",
    ]);
    let p = s.params();
    let st = reduced::stride(&s).expect("stride");
    assert!((st.launch.hop_angle_deg - 45.0).abs() < 0.01);
    let speed = p.spike_length * analytic::impulsive_body_rate(&p);
    assert!((st.launch.hop_speed_mps / speed - 1.0).abs() < 2e-4);
    assert!(st.liftoff_s < 1e-3);
}

#[test]
fn aggressive_brake_follows_eqs_17_and_18_at_the_flywheel_stop() {
    // 100 N·m is 6e4 τ_min; a stiff contact makes the tip a pin, as Eqs 16–18 assume.
    let mut s = base(&["maneuver.brake.torque=100", "simulation.formulation=Paper"]);
    stiff(&mut s, 1e10);
    let p = s.params();
    let st = reduced::stride(&s).expect("stride");
    let dt = analytic::brake_duration(&p, 100.0);
    let t_stop = st
        .flywheel_stop_s
        .expect("the flywheel stops before liftoff");
    assert!((t_stop - dt).abs() < 1e-12, "Eq 14: {t_stop} vs {dt}");
    let y = st.flywheel_stop_state.expect("state");
    let theta = analytic::aggressive_angle(&p, 100.0, dt);
    assert!((y[model::TH] - theta).abs().to_degrees() < 1e-4, "Eq 18");
    // Eq 17 plus the gravity impulse m g l sin θ Δt / I_p that Eq 16 neglects.
    let gravity = p.mass * p.gravity * p.spike_length * theta.sin() * dt / p.inertia_about_tip();
    let rate = analytic::aggressive_rate(&p, 100.0, dt) + gravity;
    assert!(
        (y[model::W] / rate - 1.0).abs() < 1e-6,
        "Eq 17: {} vs {rate}",
        y[model::W]
    );

    // Coupled: the brake works on the relative speed of the platform (I_p − I_f about the tip)
    // and the flywheel: it stops at Δt (1 − I_f / I_p), at the same body rate.
    s = s.edit(|sf| sf.simulation.formulation = Formulation::Coupled);
    let st = reduced::stride(&s).expect("stride");
    let i_p = p.inertia_about_tip();
    let expected = dt * (1.0 - p.flywheel_inertia / i_p);
    let t_stop = st.flywheel_stop_s.expect("stop");
    assert!(
        (t_stop / expected - 1.0).abs() < 1e-4,
        "{t_stop} vs {expected}"
    );
    let y = st.flywheel_stop_state.expect("state");
    assert!((y[model::W] / analytic::aggressive_rate(&p, 100.0, dt) - 1.0).abs() < 1e-4);
}

/// Angular momentum about the tip's initial contact point: m (x v_y − y v_x) + I_r θ̇ − I_f s.
fn angular_momentum(p: &hopsim::scene::Params, y: &[f64; 5]) -> f64 {
    let (sb, cb) = p.slope.sin_cos();
    let l = p.spike_length;
    let (st, ct) = y[model::TH].sin_cos();
    let x = [-sb * y[model::YC] - l * st, cb * y[model::YC] + l * ct];
    let v = [
        -sb * y[model::VC] - l * y[model::W] * ct,
        cb * y[model::VC] - l * y[model::W] * st,
    ];
    p.mass * (x[0] * v[1] - x[1] * v[0]) + p.inertia * y[model::W]
        - p.flywheel_inertia * y[model::S]
}

#[test]
fn angular_momentum_about_the_tip_is_conserved_through_the_brake() {
    // The impulsive brake's start (Eq 28) carries the flywheel's momentum, I_p θ̇₀ = −I_f ω_f.
    let s = base(&["maneuver.brake=Impulsive"]);
    let p = s.params();
    let rate0 = -p.flywheel_inertia * p.flywheel_speed / p.inertia_about_tip();
    assert!((rate0 / -analytic::impulsive_body_rate(&p) - 1.0).abs() < 1e-15);
    // A fast constant brake on a stiff contact, both formulations: the only external moment
    // about the contact point is gravity's, m g x, whose impulse over the brake is m g l sin θ t.
    for formulation in [Formulation::Paper, Formulation::Coupled] {
        let mut s = base(&["maneuver.brake.torque=100"]);
        s = s.edit(|sf| sf.simulation.formulation = formulation);
        stiff(&mut s, 1e10);
        let st = reduced::stride(&s).expect("stride");
        let (t, y) = (
            st.flywheel_stop_s.expect("stop"),
            st.flywheel_stop_state.expect("state"),
        );
        let l0 = -p.flywheel_inertia * p.flywheel_speed;
        let theta_mid = 0.5 * (y[model::TH] + p.initial_stance_angle());
        let gravity = p.mass * p.gravity * p.spike_length * theta_mid.sin() * t;
        let l1 = angular_momentum(&p, &y);
        assert!(
            ((l1 - l0 - gravity) / l0).abs() < 1e-6,
            "{formulation:?}: L {l1} vs {} ",
            l0 + gravity
        );
        // After the stop the body alone carries it: θ̇ → −I_f ω_f / I_p (Eq 9).
        assert!((y[model::W] / rate0 - 1.0).abs() < 1e-4);
    }
}

#[test]
fn coupled_and_paper_agree_exactly_for_the_impulsive_brake() {
    for beta in [0.0, 15.0, 30.0] {
        let mut s = base(&["maneuver.brake=Impulsive"]);
        s = s.edit(|sf| sf.environment.slope_deg = beta);
        s = s.edit(|sf| sf.simulation.formulation = Formulation::Paper);
        let a = reduced::stride(&s).expect("paper");
        s = s.edit(|sf| sf.simulation.formulation = Formulation::Coupled);
        let b = reduced::stride(&s).expect("coupled");
        assert_eq!(a.liftoff_s, b.liftoff_s);
        assert_eq!(a.state, b.state);
    }
}

#[test]
fn eq19_reaction_vanishes_with_the_contact_force_at_liftoff() {
    // Above and below τ*: the liftoff comes after or before the flywheel stop.
    for (torque, formulation) in [
        (10.0, Formulation::Paper),
        (1.0, Formulation::Paper),
        (10.0, Formulation::Coupled),
        (0.05, Formulation::Coupled),
    ] {
        let mut s = base(&[]);
        s = s.edit(|sf| sf.maneuver.brake = Brake::Constant { torque });
        s = s.edit(|sf| sf.simulation.formulation = formulation);
        s = s.edit(|sf| sf.environment.slope_deg = 15.0);
        let p = s.params();
        let st = reduced::stride(&s).expect("stride");
        let y = st.state;
        assert!((p.stiffness * y[model::YC] + p.damping * y[model::VC]).abs() < 1e-9);
        // The pin's reaction of Eq 19 with the model's own θ̈ equals −m ÿ_c: F_n = 0 there.
        let constants = model::Constants {
            mass: p.mass,
            spike_length: p.spike_length,
            stiffness: p.stiffness,
            damping: p.damping,
            gravity: p.gravity,
            slope: p.slope,
            flywheel_inertia: p.flywheel_inertia,
        };
        let braking = st.flywheel_stop_s.is_none();
        let sys = match (braking, formulation) {
            (false, _) => model::Stance::new(&constants, p.inertia_about_tip(), 0.0, false),
            (true, Formulation::Paper) => {
                model::Stance::new(&constants, p.inertia_about_tip(), torque, false)
            }
            (true, Formulation::Coupled) => model::Stance::new(
                &constants,
                p.inertia_about_tip() - p.flywheel_inertia,
                torque,
                true,
            ),
        };
        let (a, b) = sys.acceleration(&y);
        let r_n = analytic::normal_reaction(&p, y[model::TH], y[model::W], b);
        let weight = p.mass * p.gravity;
        assert!(
            (r_n + p.mass * a).abs() < 1e-9 * weight,
            "τ {torque}: R_N {r_n} vs −m ÿ_c {}",
            -p.mass * a
        );
        // Eq 19's condition is at its threshold: R_N is small beside the weight.
        // Eq 19's hop condition holds there (R_N ≤ 0). The compliant contact lets go later
        // than the pin would: R_N ≈ 0 only for a slow brake; a fast one leaves the tip
        // accelerating away from the ground (R_N of many times the weight).
        assert!(
            analytic::hop_condition(&p, y[model::TH], y[model::W], b),
            "τ {torque}"
        );
        assert!(r_n < 0.0, "τ {torque}: R_N {r_n}");
        if torque < 0.1 {
            assert!(
                r_n.abs() < 0.05 * weight,
                "τ {torque}: R_N {r_n}, m g {weight}"
            );
        }
    }
}

#[test]
fn guards_give_clear_errors() {
    // A brake just above the tipping torque of Eq 6 (1.585e-3 N·m) tips the body too slowly:
    // it vaults over its tip without leaving the ground (below τ_min, or at 1.6e-3 N·m where
    // α = 45° is below the least stance angle α* = 47.6°, the scene is refused at load; at
    // 1.8e-3 N·m α* = 41.9°, and the gravity torque the bound leaves out still holds it down).
    let s = base(&["maneuver.brake.torque=1.8e-3"]);
    match reduced::stride(&s) {
        Err(SimError::NoHop { reason: m }) => {
            assert!(m.contains("without leaving the ground"), "{m}")
        }
        other => panic!("expected a fall-back error, got {other:?}"),
    }
    let s = base(&["simulation.max_time=0.01", "maneuver.brake.torque=0.1"]);
    assert!(matches!(reduced::stride(&s), Err(SimError::Timeout { .. })));
    let s = base(&["environment.contact.law=HuntCrossley"]);
    match reduced::stride(&s) {
        Err(SimError::NotApplicable(m)) => assert!(m.contains("environment.contact.law"), "{m}"),
        other => panic!("expected NotApplicable, got {other:?}"),
    }
}

#[test]
fn simulate_reports_the_contract() {
    let s = base(&["simulation.stop=FirstTouchdown", "environment.slope_deg=15"]);
    let p = s.params();
    let out = reduced::simulate(&s).expect("run");
    let st = reduced::stride(&s).expect("stride");
    let sum = &out.summary;
    assert_eq!(sum.model, Model::Reduced);
    assert_eq!(sum.stride_duration_s, st.liftoff_s);
    assert!((sum.tau_min_Nm - analytic::tipping_torque(&p)).abs() < 1e-18);
    assert_eq!(sum.body_rate_radps, -st.state[model::W]);
    assert!(sum.flywheel_stopped_before_liftoff);
    let kinds: Vec<&EventKind> = out.events.iter().map(|e| &e.kind).collect();
    assert!(
        matches!(
            kinds.as_slice(),
            [
                EventKind::Brake(BrakeEngagement::Constant { .. }),
                EventKind::FlywheelStopped(FlywheelStop::BeforeLiftoff),
                EventKind::Liftoff(Some(_)),
                EventKind::LaunchPlane,
            ]
        ),
        "{kinds:?}"
    );
    let tr = &out.trajectory;
    assert_eq!(&tr.columns[..8], &hopsim::Trajectory::BASE_COLUMNS);
    // The last row is back on the launch plane, at the slope range from the launch point.
    let (x, y) = (tr.index("x_m").unwrap(), tr.index("y_m").unwrap());
    let lift = tr
        .rows
        .iter()
        .position(|r| r[0] == st.liftoff_s)
        .expect("a row at liftoff");
    let (a, b) = (&tr.rows[lift], tr.rows.last().unwrap());
    let (dx, dy) = (b[x] - a[x], b[y] - a[y]);
    let beta = p.slope;
    assert!((dy * beta.cos() - dx * beta.sin()).abs() < 1e-9 * sum.range_slope_m);
    assert!((dx.hypot(dy) / sum.range_slope_m - 1.0).abs() < 1e-9);
    // Times increase; the first row is the start at rest.
    assert!(tr.rows.windows(2).all(|w| w[1][0] > w[0][0]));
    assert_eq!(tr.rows[0][0], 0.0);
    // Same scene, same bytes.
    assert_eq!(
        reduced::simulate(&s).expect("again").trajectory,
        out.trajectory
    );

    let s = base(&["simulation.stop=Liftoff"]);
    let out = reduced::simulate(&s).expect("run");
    assert_eq!(
        out.trajectory.rows.last().unwrap()[0],
        out.summary.stride_duration_s
    );
    let s = base(&["simulation.stop=Rest"]);
    let out = reduced::simulate(&s).expect("run");
    assert!(out.summary.notes.iter().any(|n| n.contains("no landing")));
}

#[test]
fn critical_torque_agrees_between_methods() {
    // τ*: the flywheel stops just at liftoff. The stiff default at default tolerances against
    // Dormand–Prince at 1e-12 / 1e-14; the liftoff and stop times cross with a slope of about
    // 8e-3 s per N·m there, so 1e-9 s in the events is 1e-7 N·m in τ*.
    for beta in [0.0, 15.0, 30.0] {
        let mut s = base(&[
            "simulation.formulation=Paper",
            "simulation.initial_penetration=Some(1.0e-4)",
        ]);
        s = s.edit(|sf| sf.environment.slope_deg = beta);
        let a = reduced::critical_torque(&s).expect("τ*");
        s = s.edit(|sf| sf.simulation.integrator = hopsim::scene::Integrator::DormandPrince);
        s = s.edit(|sf| sf.simulation.rtol = 1e-12);
        s = s.edit(|sf| sf.simulation.atol = 1e-14);
        let b = reduced::critical_torque(&s).expect("τ*");
        assert!((a / b - 1.0).abs() < 1e-6, "β {beta}: τ* {a} vs {b}");
        // Eq 14 at τ* lasts as long as the stride.
        s = s.edit(|sf| sf.maneuver.brake = Brake::Constant { torque: b * 1.001 });
        let st = reduced::stride(&s).expect("stride");
        assert!(st.flywheel_stop_s.is_some(), "β {beta}: τ* {b}, {st:?}");
        s = s.edit(|sf| sf.maneuver.brake = Brake::Constant { torque: b * 0.999 });
        assert!(
            reduced::stride(&s)
                .expect("stride")
                .flywheel_stop_s
                .is_none()
        );
    }
}

#[test]
fn flywheel_stop_at_the_liftoff_instant_is_a_liftoff() {
    // At τ* the stop and F_n = 0 coincide to round-off; the stride must end in liftoff there,
    // not miss it and vault over the tip.
    let mut s = base(&[
        "simulation.formulation=Paper",
        "simulation.initial_penetration=Some(1.0e-4)",
        "environment.slope_deg=15",
    ]);
    let tau = reduced::critical_torque(&s).expect("τ*");
    for f in [1.0 - 1e-9, 1.0, 1.0 + 1e-9] {
        s = s.edit(|sf| sf.maneuver.brake = Brake::Constant { torque: tau * f });
        let st = reduced::stride(&s).expect("stride at τ*");
        let dt = analytic::brake_duration(&s.params(), tau * f);
        assert!((st.liftoff_s - dt).abs() < 1e-8, "{} vs {dt}", st.liftoff_s);
    }
}

#[test]
fn summarize_gives_the_summary_of_simulate_without_sampling() {
    // The sweep's summary-only path and the full run integrate the same stride; sampling the
    // dense output must not move a digit. Above and below τ*, on a slope, every stop.
    for sets in [
        &["maneuver.brake=Constant(torque: 20.0)"][..],
        &[
            "maneuver.brake=Constant(torque: 0.3)",
            "environment.slope_deg=30",
        ][..],
        &["maneuver.brake=Impulsive", "simulation.stop=Rest"][..],
        &["simulation.stop=Liftoff"][..],
    ] {
        let s = base(sets);
        let full = reduced::simulate(&s).expect("simulate").summary;
        assert_eq!(reduced::summarize(&s).expect("summarize"), full, "{sets:?}");
    }
}
