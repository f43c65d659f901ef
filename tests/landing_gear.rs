//! Landing gear: starts in flight against the free fall's closed form and the
//! energy ledger, and the whole body's contact against the static and impact closed forms.

use crate::util::{Edit, largest_damping_giveback, load};
use hopsim::montecarlo::{self as mc, McOptions, Study};
use hopsim::output::json::summary_json;
use hopsim::prelude::*;
use hopsim::{ContactPart, EventKind, SUMMARY_KEYS};
use std::path::Path;
use std::sync::atomic::AtomicBool;

const DROP: &str = "scenes/drop_flat.ron";

/// A vertical drop from h lands when the lowest tips (±α from the down axis, l cos α below the
/// centre) reach the plane: at t = √(2 (h − l cos α) / g), at speed √(2 g (h − l cos α)).
#[test]
fn a_vertical_drop_lands_at_the_free_falls_time_and_speed() {
    for h in [0.2, 0.5, 2.0] {
        let scene = load(DROP, &[&format!("environment.start_height=Some({h})")]);
        let p = scene.params();
        let fall = h - p.spike_length * p.spike_angle.cos();
        let t = (2.0 * fall / p.gravity).sqrt();
        let v = (2.0 * p.gravity * fall).sqrt();
        let out = hopsim::engine::simulate(&scene).unwrap();
        let td = &out.summary.touchdowns.as_ref().unwrap()[0];
        // The touchdown is interpolated within its contact step, on the ballistic path the
        // gravity half kicks make exact: measured within 1e-15 s. The speed is the step's end's,
        // which the contact has begun to slow over the part of the step inside the ground:
        // measured 1.9e-5 relative at most (h = 0.2 m). Bounds 1e-10 s and 5e-5 (margin ×2.6).
        assert!(
            (td.time_s - t).abs() < 1e-10,
            "h = {h}: {} vs {t} s",
            td.time_s
        );
        assert!(
            (td.speed_mps / v - 1.0).abs() < 5e-5,
            "h = {h}: {} vs {v} m/s",
            td.speed_mps
        );
        assert_eq!(td.part, ContactPart::Tip);
        assert!(
            td.x_m.abs() < 1e-12,
            "a vertical drop stays on its vertical"
        );
    }
}

/// The ledger's sum (kinetic + potential + springs + losses) holds its start value, m g h
/// above the ground's, through the fall, the impacts and the bounces to rest.
#[test]
fn the_ledger_closes_through_a_drop_to_rest() {
    let scene = load(DROP, &[]);
    let p = scene.params();
    let out = hopsim::engine::simulate(&scene).unwrap();
    let at = |i: usize, name: &str| {
        let c = out.trajectory.index(name).unwrap();
        out.trajectory.rows[i][c]
    };
    let rows = out.trajectory.rows.len();
    let fall = p.mass * p.gravity * (0.5 - p.spike_length * p.spike_angle.cos());
    let drift = (0..rows)
        .map(|i| (at(i, "energy_total_J") - at(0, "energy_total_J")).abs())
        .fold(0.0, f64::max);
    // Measured 1.48e-3 of the fall's energy at the deepest point of an impact, and 7.3e-4 at
    // dt / 2: the normal spring's O(h) step error while it is compressed (rows inside the
    // impacts show it; before they did, the rows read 1.5e-4); margin ×2.
    assert!(drift < 3e-3 * fall, "drift {drift} J of {fall} J");
    // At rest the fall's energy is gone to the dampers and to friction.
    let last = rows - 1;
    let lost = at(last, "damping_loss_J") + at(last, "friction_loss_J");
    assert!(
        (lost / fall - 1.0).abs() < 0.01,
        "lost {lost} J of {fall} J"
    );
    assert!(out.summary.rest_time_s.is_some());
    assert!(
        !out.events
            .iter()
            .any(|e| matches!(e.kind, EventKind::Brake(_) | EventKind::Launch { .. })),
        "a drop has no brake and no launch"
    );
}

/// A drop has no launch: the launch keys are absent from the JSON and empty in the CSV row,
/// not zeros; the landing keys are there.
#[test]
fn a_drops_summary_has_no_launch_keys() {
    let out = hopsim::engine::simulate(&load(DROP, &[])).unwrap();
    let s = &out.summary;
    let json = summary_json(s).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    // The launch keys: efficiency to the flywheel flag (the contract's order), then the
    // stride's own.
    let launch = SUMMARY_KEYS[1..9].iter().map(|k| k.name).chain([
        "first_liftoff_s",
        "skips",
        "stance_slipped",
    ]);
    let row = s.csv_row();
    for key in launch {
        assert!(v.get(key).is_none(), "{key} in {json}");
        let i = SUMMARY_KEYS.iter().position(|k| k.name == key).unwrap();
        assert_eq!(row[i], "", "{key}");
    }
    for key in [
        "touchdowns",
        "bounces",
        "rest_time_s",
        "rest_x_m",
        "contacts_by_part",
    ] {
        assert!(v.get(key).is_some(), "{key} missing from {json}");
    }
    assert_eq!(v["touchdowns"][0]["part"], "tip");
    assert_eq!(v["contacts_by_part"]["body"], 0);
}

/// The least start height: upright, the stance tips at l cos α below the centre; turned by
/// α, one spike points straight down, l below it. An error names the field and that height.
#[test]
fn a_start_below_the_ground_is_refused_with_the_least_height() {
    let l: f64 = 0.168;
    for (angle, least) in [(0.0, l * 45f64.to_radians().cos()), (45.0, l)] {
        let set = |h: f64| {
            let h = format!("environment.start_height=Some({h})");
            let a = format!("environment.start_angle_deg={angle}");
            let o: Vec<Override> = [h, a].iter().map(|s| Override::parse(s).unwrap()).collect();
            Scene::load(Path::new(DROP), &o)
        };
        assert!(set(least * 1.001).is_ok(), "{angle}°");
        let e = set(least * 0.999).unwrap_err().to_string();
        assert!(e.contains("environment.start_height"), "{e}");
        let shown: f64 = e
            .split("≥ ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("no least height in {e}"));
        // The bisection's 60 halvings leave far below 1e-9 m.
        assert!((shown - least).abs() < 1e-9, "{angle}°: {shown} vs {least}");
    }
    let e = load(DROP, &[])
        .file()
        .clone()
        .prepare(
            &[Override::parse("maneuver.flywheel_rpm=1500").unwrap()],
            "test",
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("maneuver.flywheel_rpm"), "{e}");
}

#[test]
fn the_stance_models_refuse_a_start_in_flight() {
    let scene = load(DROP, &[]);
    for model in [Model::Analytic, Model::Reduced] {
        let e = run(&scene, model).unwrap_err().to_string();
        assert!(e.contains("environment.start_height"), "{model}: {e}");
    }
}

/// A Monte Carlo study of drops gives the statistics of the keys a drop has, and none of the
/// launch keys (their cells are empty, not zeros).
#[test]
fn a_monte_carlo_study_of_drops_gives_the_landing_keys_statistics() {
    let study = Study::load(Path::new("scenes/studies/drop_flat.ron"), &[]).unwrap();
    let opts = McOptions {
        samples: Some(8),
        ..Default::default()
    };
    let out = mc::run_montecarlo(&study, &opts, None, &|_, _| {}, &AtomicBool::new(false)).unwrap();
    let stats = &out.statistics;
    assert_eq!(stats.failed, 0);
    let has = |k: &str| stats.keys.iter().any(|(name, _)| name == k);
    for key in ["touchdowns", "bounces", "rest_x_m", "contacts_by_part.tip"] {
        assert!(has(key), "{key}");
    }
    for key in ["hop_speed_mps", "range_flat_m", "efficiency", "skips"] {
        assert!(!has(key), "{key}");
    }
}

const BOULDER: &str = "scenes/drop_body_boulder.ron";

/// The deepest point of `part` over the engine's latest evaluation: its depth (m) and force
/// (N), or zeros when that part has no point in the ground.
fn deepest(engine: &hopsim::engine::Engine, part: ContactPart) -> (f64, f64) {
    engine
        .tip_forces()
        .iter()
        .zip(engine.contact_parts())
        .filter(|(_, p)| **p == part)
        .map(|(f, _)| (f.depth, f.normal))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}

/// Dropped flat onto a boulder taller than its spikes' clearance below the disk, the body
/// lands on the disk and rests there: the disk carries the weight, m g, at the static sag
/// m g / K, and no tip touches.
#[test]
fn the_body_dropped_flat_on_a_boulder_rests_on_its_disk_at_the_static_sag() {
    let scene = load(BOULDER, &[]);
    let p = scene.params();
    let mut engine = hopsim::engine::Engine::new(&scene).unwrap();
    engine.run_to_stop().unwrap();
    let weight = p.mass * p.gravity;
    let (depth, force) = deepest(&engine, ContactPart::Body);
    // At rest: measured 2.4e-14 off in force and 1.5e-11 in depth; bounds 1e-9.
    assert!(
        (force / weight - 1.0).abs() < 1e-9,
        "{force} N vs m g = {weight} N"
    );
    let sag = weight / p.stiffness;
    assert!(
        (depth / sag - 1.0).abs() < 1e-9,
        "{depth} m vs m g / K = {sag} m"
    );
    assert_eq!(deepest(&engine, ContactPart::Tip), (0.0, 0.0));
    assert_eq!(deepest(&engine, ContactPart::Shaft), (0.0, 0.0));
    let out = engine.into_output();
    assert_eq!(
        out.summary.touchdowns.as_ref().unwrap()[0].part,
        ContactPart::Body
    );
    let by_part = out.summary.contacts_by_part.unwrap();
    assert!(
        by_part.body >= 1 && by_part.tip == 0 && by_part.shaft == 0,
        "{by_part:?}"
    );
}

/// Without damping the disk's impact is the spring's: from a fall of d onto it, energy
/// conservation m g (d + δ) = ½ K δ² gives the peak compression δ = (m g + √((m g)² +
/// 2 K m g d)) / K and force K δ.
#[test]
fn the_disks_undamped_impact_peaks_at_the_energy_balances_force() {
    let scene = load(
        BOULDER,
        &[
            "environment.contact.restitution=None",
            "environment.contact.damping=0",
            "simulation.stop=Time(2.0)",
        ],
    );
    let p = scene.params();
    let (mg, k) = (p.mass * p.gravity, p.stiffness);
    let d = 0.01;
    let peak = mg + (mg * mg + 2.0 * k * mg * d).sqrt();
    // The largest force of the steps: the adaptive landing step samples the peak of the
    // contact's cosine (ω = √(K / m) = 66 rad/s) at steps of a few ms. Measured 1.9e-3 below
    // the closed form at dt = 1e-4 s, 6.6e-4 at 2.5e-5 s (2.8e-4 at 1e-5 s); bounds ×2.5.
    for (dt, bound) in [(1e-4, 5e-3), (2.5e-5, 1.6e-3)] {
        let scene = scene.edit(|f| f.simulation.dt = dt);
        let mut engine = hopsim::engine::Engine::new(&scene).unwrap();
        let mut highest: f64 = 0.0;
        while engine.time() < 2.0 {
            engine.step().unwrap();
            highest = highest.max(deepest(&engine, ContactPart::Body).1);
        }
        let error = highest / peak - 1.0;
        assert!(error.abs() < bound, "dt {dt}: {highest} N vs {peak} N");
    }
}

/// `hop_boulders` with a body: through the stride, the flight, the landing on boulders and the
/// bounces to rest, no point sinks deeper than a spring can store the hop's energy
/// (½ K δ² ≤ E, E the launch's kinetic energy and the fall below the start), and at rest none
/// deeper than the static sag of the whole weight on one point, m g / K.
#[test]
fn hop_boulders_with_a_body_interpenetrates_no_deeper_than_its_sag_allows() {
    let scene = load(
        "scenes/hop_boulders.ron",
        &["hopper.body_radius=Some(0.0924)", "simulation.stop=Rest"],
    );
    let p = scene.params();
    let mut engine = hopsim::engine::Engine::new(&scene).unwrap();
    let y0 = engine.state().position.y;
    let (mut deepest_any, mut lowest_y): (f64, f64) = (0.0, y0);
    while engine.summary().rest_time_s.is_none() {
        engine.step().unwrap();
        lowest_y = lowest_y.min(engine.state().position.y);
        for f in engine.tip_forces() {
            deepest_any = deepest_any.max(f.depth);
        }
    }
    let s = engine.summary();
    let energy = 0.5 * p.mass * s.hop_speed_mps.powi(2)
        + 0.5 * p.inertia * s.body_rate_radps.powi(2)
        + p.mass * p.gravity * (y0 - lowest_y);
    let bound = (2.0 * energy / p.stiffness).sqrt();
    let at_rest = engine
        .tip_forces()
        .iter()
        .map(|f| f.depth)
        .fold(0.0, f64::max);
    let sag = p.mass * p.gravity / p.stiffness;
    // Measured: 9.2e-4 m deepest in the run, 9.7× below the energy's bound 8.9e-3 m; 6.7e-7 m
    // at rest (two tips share the weight), 2× below the sag 1.33e-6 m.
    assert!(deepest_any < bound, "{deepest_any} m vs {bound} m");
    assert!(at_rest < sag, "{at_rest} m vs {sag} m");
}

/// A body whose disk and shafts touch nothing hops exactly as the tips alone do, on the plane
/// (parry's half-space) and on a polyline through the same line.
#[test]
fn a_body_that_touches_nothing_changes_nothing() {
    for terrain in ["Plane", "Polyline([(-5, 0), (5, 0)])"] {
        let tips = load(
            "scenes/landing_flat.ron",
            &[
                "simulation.stop=Liftoff",
                &format!("environment.terrain={terrain}"),
            ],
        );
        let body = tips.edit(|f| f.hopper.body_radius = Some(0.0924));
        let (a, b) = (
            hopsim::engine::simulate(&tips).unwrap(),
            hopsim::engine::simulate(&body).unwrap(),
        );
        assert_eq!(a.summary, b.summary, "{terrain}");
        assert_eq!(a.trajectory, b.trajectory, "{terrain}");
    }
}

/// Dropped upright over a sharp peak under the middle of its forward stance spike, the body
/// first touches with that shaft, when the shaft's point 0.092 m out along it (0.092 m below
/// and beside the centre) meets the peak: after the free fall of the 1 cm gap.
#[test]
fn a_shaft_over_a_peak_touches_first_after_the_gaps_free_fall() {
    let scene = load(
        BOULDER,
        &[
            "environment.terrain=Polyline([(-1, 0), (0.087, 0), (0.092, 0.05), (0.097, 0), (1, 0)])",
            "environment.start_height=Some(0.152)",
            "simulation.stop=FirstTouchdown",
        ],
    );
    let g = scene.params().gravity;
    let out = hopsim::engine::simulate(&scene).unwrap();
    let td = &out.summary.touchdowns.as_ref().unwrap()[0];
    assert_eq!(td.part, ContactPart::Shaft);
    let t = (2.0 * 0.01 / g).sqrt();
    // Interpolated within the contact step on parry's segment distances: measured 4.6e-10 s
    // off; bound 2e-9 s (×4).
    assert!((td.time_s - t).abs() < 2e-9, "{} vs {t} s", td.time_s);
}

#[test]
fn an_upright_undamped_drop_peaks_at_the_energy_balances_deceleration() {
    // Upright, both stance tips land together on springs K each (restitution 1: no damper);
    // energy ½ m v² + m g δ = ½ (2K) δ² gives the deepest δ, and the peak deceleration is
    // 2 K δ / m (the contact force over the mass, gravity aside): 6.2068 m/s² here. Measured
    // 5.5e-4 below it at dt (the adaptive step samples the peak), 1.8e-4 at dt/4; the bounds
    // keep 3× of margin and ask the error to shrink with the step.
    let mut errors = Vec::new();
    for dt in ["1e-4", "2.5e-5"] {
        let s = load(
            "scenes/drop_flat.ron",
            &[
                "environment.contact.restitution=Some(1.0)",
                "simulation.stop=Time(11.8)",
                &format!("simulation.dt={dt}"),
            ],
        );
        let p = s.params();
        let (m, g, k) = (p.mass, p.gravity, 2.0 * p.stiffness);
        let fall = s.environment.start_height.unwrap() - p.spike_length * p.spike_angle.cos();
        let v2 = 2.0 * g * fall;
        let depth = (m * g + ((m * g).powi(2) + k * m * v2).sqrt()) / k;
        let expect = k * depth / m;
        let out = hopsim::engine::simulate(&s).unwrap();
        let peak = out.summary.peak_deceleration_mps2.unwrap();
        errors.push((peak / expect - 1.0).abs());
    }
    assert!(
        errors[0] < 1.7e-3 && errors[1] < 0.5 * errors[0],
        "{errors:?}"
    );
}

#[test]
fn a_stick_beyond_the_cone_slides_before_it_is_cut_so_a_sliding_tip_never_sinks_unpushed() {
    // A fast, spinning landing (0.53 m/s along the ground, −0.43 rad/s): held by its stick, the
    // first tip down turned the body so that its normal law pulled; the solve cut it before
    // trying a slide, and the tip sank with no force while the ledger booked the dampers giving
    // energy back, until the check stopped the run (energy grew 2.2 % at t = 1.66 s, the same
    // at dt/4 and dt/10). Sliding first, it lands, bounces and rests; the dampers only take
    // energy (per-step give-back measured below 1e-9 J; the bound keeps 100×).
    let s = load(
        "scenes/drop_flat.ron",
        &[
            "environment.start_height=0.3945724275916903",
            "environment.start_angle_deg=42.34070533022579",
            "environment.start_rate_radps=-0.4331990653831055",
            "environment.start_velocity=(0.5323286923286599, -0.1619050013933322)",
        ],
    );
    let worst = largest_damping_giveback(&mut hopsim::engine::Engine::new(&s).unwrap());
    assert!(
        worst < 1e-7,
        "the dampers gave back {worst:e} J in one step"
    );
}

/// The ledger's largest drift (J) over the first 5 s of the boulder drop with a body at these
/// settings, and its energy at the start.
fn boulder_drop_drift(sets: &[&str]) -> (f64, f64) {
    boulder_drop_drift_until(sets, 5.0)
}

/// The ledger's largest drift (J) over the first `until` s of the boulder drop with a body at
/// these settings, and its energy at the start.
fn boulder_drop_drift_until(sets: &[&str], until: f64) -> (f64, f64) {
    let mut all = vec!["hopper.body_radius=Some(0.0924)"];
    all.extend_from_slice(sets);
    let scene = load("scenes/drop_boulders.ron", &all);
    let mut engine = hopsim::engine::Engine::new(&scene).unwrap();
    let start = engine.ledger().total();
    let mut drift = 0.0_f64;
    while engine.time() < until {
        engine.step().unwrap();
        drift = drift.max((engine.ledger().total() - start).abs());
    }
    (drift, start)
}

/// A tip leaving the ground on a boulder's flank while the shaft behind it still lay on the
/// crest, 1.3 mm in: the crest vertex had been the tip's, unpushed, and became the shaft's
/// contact at once, ½ K δ² = 8.4 mJ (2.3 %) in one step at t = 1.22 s (the last of 200 such
/// landings that stopped as unstable). The stretch is one contact at its deepest point now.
#[test]
fn a_tip_leaving_a_boulders_flank_hands_the_crest_behind_it_over_without_a_jump() {
    let (drift, start) = boulder_drop_drift(&[
        "environment.terrain.seed=9271419083178892817",
        "environment.start_x=46.471210437175216",
        "environment.start_velocity=(0.3637892147132478,-0.36643908696781335)",
        "environment.start_angle_deg=-17.710351294588865",
        "environment.start_rate_radps=0.42771933524559136",
    ]);
    // Measured 2.8e-4 J of the 0.31 J at the start (the engine stopped this landing as
    // unstable before); bound 2e-3 J (×7), as the two tests below.
    assert!(drift < 2e-3, "ledger drift {drift} J of {start} J");
}

/// The disk in a hollow between a boulder and the ground took parry's deepest point and the
/// ground's depth at that point: the depth rose while the law read the disk leaving, so it sank
/// 20 µm with no force and the landing grew 1.3 mJ (2.0 %) over 1 s to t = 58.4 s (3 of 1000
/// such landings stopped as unstable). The disk's contact is the ground's closest point to its
/// centre now, whose depth is a potential's.
#[test]
fn a_disk_in_a_hollow_is_pushed_as_it_sinks_not_left_unpushed() {
    let (drift, start) = boulder_drop_drift_until(
        &[
            "environment.terrain.seed=58145908545957288",
            "environment.start_x=40.89702253004188",
            "environment.start_velocity=(0.07355803511266978,-0.19898674234920644)",
            "environment.start_angle_deg=27.210279794566006",
            "environment.start_rate_radps=-0.33410507582528515",
        ],
        60.0,
    );
    // Measured 1.1e-4 J of the 0.052 J at the start; bound 5e-4 J (×4.7), below the 1.3 mJ the
    // disk gained before.
    assert!(drift < 5e-4, "ledger drift {drift} J of {start} J");
}

/// A suspended spike's shaft ran to its full extension, x beyond its tip, so the tip's stretch
/// found boulder vertices where no spike was and pushed there through the spike's spring:
/// 0.135 J (24.8 %) by t = 0.69 s (60 of 200 damped landings with a body stopped as
/// unstable). The shafts end at the tips now.
#[test]
fn a_suspended_spikes_shaft_ends_at_its_tip_not_at_full_extension() {
    let (drift, start) = boulder_drop_drift(&[
        "hopper.spike_suspension=Some((stiffness: 200.0, damping: 85.8, stroke: 0.04, preload: 0.1))",
        "environment.terrain.seed=12713801593478149990",
        "environment.start_x=26.303349707967737",
        "environment.start_velocity=(0.042056788132946686,-0.6808341535748583)",
        "environment.start_angle_deg=-14.642071193847485",
        "environment.start_rate_radps=-0.013396755442730557",
    ]);
    // Measured 1.2e-5 J of the 0.54 J at the start; bound 1e-4 J (×8).
    assert!(drift < 1e-4, "ledger drift {drift} J of {start} J");
}

/// A shaft pressed just below a boulder field's polyline took parry's answer whole: a point
/// below a curve with no inside got a neighbouring segment's sideways normal, and the landing
/// grew 16 mJ (3.9 %) in a step at t = 1.0 s, at any dt (one of the 12 in 30 such landings
/// that stopped as unstable). A shaft's contact is now a terrain vertex piercing it.
#[test]
fn a_shaft_below_a_boulder_fields_polyline_is_pushed_along_the_grounds_outward_normal() {
    let (drift, start) = boulder_drop_drift(&[
        "environment.terrain.seed=12038457528104678720",
        "environment.start_x=38.736144896319715",
        "environment.start_velocity=(0.399574059635785,-0.43980832376543216)",
        "environment.start_angle_deg=-17.397762805532523",
        "environment.start_rate_radps=-0.3207252315267375",
    ]);
    // Measured 4.3e-4 J of the 0.41 J at the start (0.1 %, the contact's step error over the
    // impacts); bound 2e-3 J (×4.6).
    assert!(drift < 2e-3, "ledger drift {drift} J of {start} J");
}

/// A vertex over the stretch of shaft an embedded tip holds in the ground with it was a
/// second contact beside the tip's, entering at the tip's end 2.4 mm deep: 29 mJ (5.8 %) in
/// one step at t = 0.90 s (13 of 200 such landings stopped as unstable). Those vertices are
/// the tip's now, handed to the shaft where it comes out of the ground.
#[test]
fn a_vertex_over_an_embedded_tips_stretch_is_the_tips_not_a_second_contact() {
    let (drift, start) = boulder_drop_drift(&[
        "environment.terrain.seed=14493817061722124338",
        "environment.start_x=32.21634552111047",
        "environment.start_velocity=(0.3796189744093143,-0.5276207179690212)",
        "environment.start_angle_deg=-5.785220906446632",
        "environment.start_rate_radps=0.20861833126854035",
    ]);
    // Measured 4.4e-4 J of the 0.49 J at the start; bound 2e-3 J (×4.5).
    assert!(drift < 2e-3, "ledger drift {drift} J of {start} J");
}
