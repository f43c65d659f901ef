//! Damped retractable spikes (`hopper.spike_suspension`): a drop on one spike against
//! a separately written RK4 integration of the series system, a tilted drop in stick against
//! one of the pinned spike, the stop, the ledger (in random landings too), and the fields'
//! validation.

use crate::util::{Edit, load};
use hopsim::engine::Engine;
use hopsim::scene::{Scene, SpikeSuspension};

const DROP: &str = "scenes/drop_suspension.ron";

/// One step's record: s, the centre's height and x (m), the body's angle (rad), the largest
/// spike travel (m).
struct Sample {
    time: f64,
    height: f64,
    x: f64,
    angle: f64,
    travel: f64,
}

/// Steps the engine to `until` s, recording every step, and returns the records with the
/// ledger's largest drift (J) from its start.
fn run(scene: &Scene, until: f64) -> (Vec<Sample>, f64) {
    let mut engine = Engine::new(scene).unwrap();
    let start = engine.ledger().total();
    let (mut samples, mut drift) = (Vec::new(), 0.0_f64);
    while engine.time() < until {
        engine.step().unwrap();
        samples.push(Sample {
            time: engine.time(),
            height: engine.state().position.y,
            x: engine.state().position.x,
            angle: engine.state().angle,
            travel: engine.spike_travel().iter().cloned().fold(0.0, f64::max),
        });
        drift = drift.max((engine.ledger().total() - start).abs());
    }
    (samples, drift)
}

/// The series system written out on its own: the body (m) on the down spike, whose massless
/// tip x behind full extension carries P + k x + c ẋ = F, the ground's K δ − C δ̇ (cut at
/// zero) with δ = l − x − y. Solving the two for ẋ: ẋ = (K δ − C ẏ − P − k x) / (C + c),
/// held at 0 and at the stroke while it would leave them, and relaxing as −(P + k x) / c when
/// the ground lets go. Returns the state's rate (ẏ, ÿ, ẋ).
fn series_rate(scene: &Scene, law: &SpikeSuspension, (y, v, x): (f64, f64, f64)) -> [f64; 3] {
    let h = &scene.hopper;
    let c = &scene.environment.contact;
    let g = scene.environment.gravity;
    let (k, cs, p, stroke) = (law.stiffness, law.damping, law.preload, law.stroke);
    let depth = h.spike_length - x - y;
    let relax = if x > 0.0 { -(p + k * x) / cs } else { 0.0 };
    let (force, rate) = if depth <= 0.0 {
        (0.0, relax)
    } else {
        let free = (c.stiffness * depth - c.damping * v - p - k * x) / (c.damping + cs);
        let held = (x <= 0.0 && free < 0.0) || (x >= stroke && free > 0.0);
        let (f, r) = if held {
            (c.stiffness * depth - c.damping * v, 0.0)
        } else {
            (p + k * x + cs * free, free)
        };
        if f < 0.0 { (0.0, relax) } else { (f, r) }
    };
    [v, -g + force / h.mass, rate]
}

/// Classic RK4 on [`series_rate`] at a fixed step `dt`, from `state` over `span` s.
fn rk4(scene: &Scene, law: &SpikeSuspension, state: [f64; 3], span: f64, dt: f64) -> [f64; 3] {
    let n = (span / dt).ceil().max(1.0) as usize;
    let dt = span / n as f64;
    let mut s = state;
    let f = |s: [f64; 3]| series_rate(scene, law, (s[0], s[1], s[2]));
    let add =
        |s: [f64; 3], d: [f64; 3], a: f64| [s[0] + a * d[0], s[1] + a * d[1], s[2] + a * d[2]];
    for _ in 0..n {
        let k1 = f(s);
        let k2 = f(add(s, k1, 0.5 * dt));
        let k3 = f(add(s, k2, 0.5 * dt));
        let k4 = f(add(s, k3, dt));
        s = std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        s[2] = s[2].clamp(0.0, law.stroke);
    }
    s
}

/// The largest differences (height, travel; m) of the engine's drop from the RK4 reference at
/// the engine's step ends, and the reference's largest travel.
fn against_reference(scene: &Scene, until: f64) -> (f64, f64, f64) {
    let law = scene.hopper.spike_suspension.unwrap();
    let e = &scene.environment;
    let mut state = [e.start_height.unwrap(), e.start_velocity.1, 0.0];
    let (samples, _) = run(scene, until);
    let (mut t, mut dy, mut dx, mut most) = (0.0, 0.0_f64, 0.0_f64, 0.0_f64);
    for s in &samples {
        state = rk4(scene, &law, state, s.time - t, 1e-5);
        t = s.time;
        dy = dy.max((s.height - state[0]).abs());
        dx = dx.max((s.travel - state[2]).abs());
        most = most.max(state[2]);
    }
    (dy, dx, most)
}

#[test]
fn a_drop_on_one_damped_spike_follows_the_series_systems_integration() {
    let scene = load(DROP, &[]);
    // Over the fall, the 0.3 s on the spike and the first 0.3 s of the rebound.
    let (dy, dx, most) = against_reference(&scene, 1.0);
    // The spring is compressed well inside its stroke (a drop that bottoms out is the next
    // test's): 15.5 mm of 40.
    assert!(most > 0.005 && most < 0.035, "travel {most} m");
    // Measured: travel within 7.9e-5 m (0.51 % of its peak), the height within 2.4e-4 m
    // (1.6 %, mostly the rebound speed's error carried over the flight after it), from the
    // engine's O(h) contact step. Bounds 1 % and 2.5 % (margin ×2 and ×1.6).
    assert!(dx < 1e-2 * most, "travel off by {dx} m of {most} m");
    assert!(dy < 2.5e-2 * most, "height off by {dy} m");
}

#[test]
fn a_fast_drop_bottoms_out_at_the_stroke_and_the_ledger_closes() {
    let scene = load(DROP, &["environment.start_velocity.1=-1.0"]);
    let law = scene.hopper.spike_suspension.unwrap();
    let (samples, drift) = run(&scene, 1.0);
    let most = samples.iter().map(|s| s.travel).fold(0.0, f64::max);
    let energy = 0.5 * scene.hopper.mass * 1.0;
    // Its kinetic energy is seven times what the spring holds over the stroke: it reaches
    // the stop and goes no further.
    assert!(
        (most - law.stroke).abs() < 1e-12,
        "travel {most} m, stroke {} m",
        law.stroke
    );
    // Measured 7.6e-6 J of 1.15 J (the springs' O(h) step error at the stop's impact);
    // bound 1e-5 of it, margin ×1.5.
    assert!(
        drift < 1e-5 * energy,
        "ledger drift {drift} J of {energy} J"
    );
}

/// The mechanical energy (kinetic, potential, springs; J) before a drop and after its
/// bounce, and the ledger's booked losses, with no damper in the spike or the ground.
fn undamped_bounce() -> (f64, f64, f64) {
    let scene = load(DROP, &[]).edit(|f| {
        if let Some(s) = &mut f.hopper.spike_suspension {
            s.damping = 0.0;
        }
        f.environment.contact.damping = 0.0;
    });
    let mut engine = Engine::new(&scene).unwrap();
    let mechanical = |e: &Engine| {
        let l = e.ledger();
        l.kinetic + l.potential + l.spring
    };
    let before = mechanical(&engine);
    let mut touched = false;
    while engine.time() < 2.0 {
        engine.step().unwrap();
        touched |= engine.spike_travel().iter().any(|x| *x > 0.0);
    }
    assert!(touched, "the spike never compressed");
    assert!(
        engine.tip_forces().iter().all(|f| f.normal == 0.0),
        "still in contact at 2 s"
    );
    let l = engine.ledger();
    let lost = l.damping_loss + l.friction_loss;
    (before, mechanical(&engine), lost)
}

#[test]
fn an_undamped_spike_conserves_the_energy_through_the_impact() {
    let (before, after, lost) = undamped_bounce();
    // Measured: 1.27 % of the drop's energy left it through the impact, the implicit step's
    // own loss (the springs move with the step's end velocity, the body with its mean),
    // within the ledger's 2 % instability tolerance; the ledger booked it to 4.8e-5 of the
    // energy. Bounds 2 % and 1e-4 (margin ×2.1 on the ledger).
    assert!((after / before - 1.0).abs() < 0.02, "{before} → {after} J");
    assert!(
        ((after + lost) / before - 1.0).abs() < 1e-4,
        "{before} → {after} J, booked {lost} J"
    );
}

/// A change that makes a suspension invalid.
type Spoil = fn(&mut SpikeSuspension);

#[test]
fn a_bad_suspension_is_refused_naming_its_field() {
    let scene = load(DROP, &[]);
    let good = scene.hopper.spike_suspension.unwrap();
    let cases: [(Spoil, &str); 4] = [
        (|s| s.stiffness = 0.0, "hopper.spike_suspension.stiffness"),
        (|s| s.damping = -1.0, "hopper.spike_suspension.damping"),
        (|s| s.stroke = 0.168, "hopper.spike_suspension.stroke"),
        (|s| s.preload = -0.5, "hopper.spike_suspension.preload"),
    ];
    for (bad, field) in cases {
        let mut file = scene.file().clone();
        let mut law = good;
        bad(&mut law);
        file.hopper.spike_suspension = Some(law);
        let e = scene.revise(file, "test").unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    // A stance start on a suspension is a scene of its own now (suspension_stance.rs).
    let mut file = scene.file().clone();
    file.environment.start_height = None;
    assert!(scene.revise(file, "test").is_ok());
}

/// β, the down spike's tilt from the vertical in the tilted drops.
const TILT_DEG: f64 = 20.0;
/// m/s, their approach speed along the spike.
const APPROACH: f64 = 0.2;

/// The drop turned so that its down spike leans β from the vertical (its tip ahead, +x),
/// released 1 mm above the ground moving at `APPROACH` along the spike, not turning, with
/// `sets` on it. Its tip holds by friction (tan β = 0.36 < μ = 1), and the ground's force has
/// a tangential part, b F_t = F sin² β along the spike: 12 % of its load.
fn tilted_drop(sets: &[&str]) -> Scene {
    let beta = TILT_DEG.to_radians();
    let l = load(DROP, &[]).hopper.spike_length;
    let mut all = vec![
        format!("environment.start_angle_deg={}", 45.0 + TILT_DEG),
        format!("environment.start_height=Some({})", l * beta.cos() + 1e-3),
        format!("environment.start_velocity.0={}", APPROACH * beta.sin()),
        format!("environment.start_velocity.1={}", -APPROACH * beta.cos()),
    ];
    all.extend(sets.iter().map(|s| s.to_string()));
    load(DROP, &all.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn a_tilted_suspended_spike_with_friction_does_not_gain_energy() {
    let (samples, drift) = run(&tilted_drop(&[]), 1.0);
    let most = samples.iter().map(|s| s.travel).fold(0.0, f64::max);
    assert!(most > 5e-3, "the spike compressed only {most} m");
    let energy = 0.5 * load(DROP, &[]).hopper.mass * APPROACH * APPROACH;
    // With friction's axial part carried by the spike's guide (the code before this test) the
    // ledger drifted 5.3e-3 J of the 0.046 J: the friction's work on the travel, sin² β of
    // the spring's. Measured now: 1.3e-6 J; bound 1e-4 of the energy (margin ×3.5).
    assert!(
        drift < 1e-4 * energy,
        "ledger drift {drift} J of {energy} J"
    );
}

/// The tilted drop's pin written out on its own: the body (m, I) on its spike, a massless
/// strut from the tip, pinned where it touched, to the centre at distance ρ = l − x, at angle
/// θ from the +x axis; the body turns with the strut. Lagrange's equations with the spring
/// P + k x + c ẋ pushing the centre out and gravity: m (ρ̈ − ρ θ̇²) = P + k x + c ẋ −
/// m g sin θ, d/dt((m ρ² + I) θ̇) = −m g ρ cos θ. The state (ρ, ρ̇, θ, θ̇) and its rate.
fn pinned_rate(scene: &Scene, [r, dr, th, dth]: [f64; 4]) -> [f64; 4] {
    let (h, g) = (&scene.hopper, scene.environment.gravity);
    let law = h.spike_suspension.unwrap();
    let (x, dx) = (h.spike_length - r, -dr);
    let spring = law.preload + law.stiffness * x + law.damping * dx;
    let ddr = r * dth * dth + spring / h.mass - g * th.sin();
    let ddth =
        (-h.mass * g * r * th.cos() - 2.0 * h.mass * r * dr * dth) / (h.mass * r * r + h.inertia);
    [dr, ddr, dth, ddth]
}

#[test]
fn a_tilted_drop_in_stick_follows_the_pinned_spikes_integration() {
    // A ground stiff enough (K = 1e6 N/m: 3e-6 m under the spike's peak load) for the tip to be
    // a pin, at a step that resolves it.
    let scene = tilted_drop(&["environment.contact.stiffness=1.0e6", "simulation.dt=1e-5"]);
    let (h, e, g) = (&scene.hopper, &scene.environment, scene.environment.gravity);
    let beta = TILT_DEG.to_radians();
    let l = h.spike_length;
    // The flight to the touchdown: the tip l cos β below the centre reaches the ground.
    let (y0, (vx, vy)) = (e.start_height.unwrap(), e.start_velocity);
    let fall = y0 - l * beta.cos();
    let t0 = (vy + (vy * vy + 2.0 * g * fall).sqrt()) / g;
    let (centre, velocity) = ((vx * t0, l * beta.cos()), (vx, vy - g * t0));
    let pin = (centre.0 + l * beta.sin(), 0.0);
    let th0 = std::f64::consts::FRAC_PI_2 + beta;
    let radial = velocity.0 * th0.cos() + velocity.1 * th0.sin();
    let mut state = [l, radial, th0, 0.0];
    let (samples, _) = run(&scene, t0 + 0.4);
    let angle0 = samples[0].angle;
    let (mut t, mut most) = (t0, 0.0_f64);
    let (mut dx, mut dp, mut da) = (0.0_f64, 0.0_f64, 0.0_f64);
    for s in samples.iter().filter(|s| s.time > t0) {
        let n = ((s.time - t) / 1e-6).ceil().max(1.0) as usize;
        let dt = (s.time - t) / n as f64;
        for _ in 0..n {
            let f = |s: [f64; 4]| pinned_rate(&scene, s);
            let add = |s: [f64; 4], d: [f64; 4], a: f64| std::array::from_fn(|i| s[i] + a * d[i]);
            let k1 = f(state);
            let k2 = f(add(state, k1, 0.5 * dt));
            let k3 = f(add(state, k2, 0.5 * dt));
            let k4 = f(add(state, k3, dt));
            state = std::array::from_fn(|i| {
                state[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        t = s.time;
        let [r, dr, th, _] = state;
        let law = h.spike_suspension.unwrap();
        // The pin holds while the spring pushes: compare up to its release.
        if law.preload + law.stiffness * (l - r) - law.damping * dr <= 0.0 {
            break;
        }
        most = most.max(l - r);
        dx = dx.max((s.travel - (l - r)).abs());
        let (px, py) = (pin.0 + r * th.cos(), pin.1 + r * th.sin());
        dp = dp.max((s.x - px).hypot(s.height - py));
        da = da.max((s.angle - angle0 - (th - th0)).abs());
    }
    assert!(most > 5e-3, "travel {most} m");
    // Measured over the 0.29 s on the spike: the travel within 3.4e-5 m of its 15.3 mm peak,
    // the centre within 3.1e-5 m, the angle within 1.9e-5 rad (the contact's O(h) step and
    // the ground's K and stick spring against the pin). With friction's axial part carried by
    // the guide (the code before) they were off by 3.1e-3 m, 3.2e-3 m and 1.6e-2 rad.
    // Bounds 1e-4 m, 1e-4 m and 1e-4 rad (margins ×3, ×3, ×5).
    assert!(dx < 1e-4, "travel off by {dx} m of {most} m");
    assert!(dp < 1e-4, "centre off by {dp} m");
    assert!(da < 1e-4, "angle off by {da} rad");
}

/// Random landings (attitude, spin, 0.1–1 m/s) on damped spikes, the study's first 20 draws:
/// with friction's axial part carried by the spike's guide, 71 of the 200 stopped as
/// unstable (the ledger grew 2 %), 7 expected in these 20; now each comes to rest.
#[test]
fn random_landings_on_damped_spikes_come_to_rest_with_the_ledger_closed() {
    use hopsim::montecarlo::{self as mc, McOptions, Study};
    let path = std::path::Path::new("scenes/studies/landing_drop_flat_damped.ron");
    let set = [hopsim::scene::Override::number(
        "hopper.spike_suspension.damping",
        10.0,
    )];
    let study = Study::load(path, &set).unwrap();
    let opts = McOptions {
        samples: Some(20),
        ..Default::default()
    };
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let out = mc::run_montecarlo(&study, &opts, None, &|_, _| {}, &cancel).unwrap();
    let failed: Vec<_> = out.rows.iter().filter(|r| r.failed()).collect();
    assert!(
        failed.is_empty(),
        "{} of 20 failed: {:?}",
        failed.len(),
        failed[0].cells.last()
    );
}

/// The trajectory's per-spike columns on a drop onto one suspended spike: the tip is the
/// spring's base at full extension less its travel, and the massless spike carries to the
/// ground what its spring and damper give, so at the deepest row (ẋ ≈ 0) the tip's force is
/// k x + P.
#[test]
fn the_spike_columns_show_a_suspended_spikes_length_travel_and_the_force_through_it() {
    let scene = load(DROP, &["simulation.output_interval=Some(1e-4)"]);
    let law = scene.hopper.spike_suspension.expect("a suspended scene");
    let out = hopsim::study::run(&scene, hopsim::Model::Engine).unwrap();
    let t = &out.trajectory;
    let col = |name: &str| -> Vec<f64> {
        t.column(name)
            .unwrap_or_else(|| panic!("no column {name}"))
            .collect()
    };
    let full = scene.hopper.spike_length;
    let (mut deepest, mut at) = (0.0_f64, 0);
    for i in 0..4 {
        let (length, travel) = (
            col(&format!("spike{i}_length_m")),
            col(&format!("spike{i}_travel_m")),
        );
        for (row, (l, x)) in length.iter().zip(&travel).enumerate() {
            // Rounding of the body-frame tip's length: measured 3e-17 m.
            assert!((l + x - full).abs() < 1e-12, "row {row}: {l} + {x} m");
            if i == 1 && *x > deepest {
                (deepest, at) = (*x, row);
            }
        }
    }
    assert!(deepest > 0.01, "the drop compresses spike 1: {deepest} m");
    let (fy, rows) = (col("spike1_fy_N"), col("t_s").len());
    assert!(at > 0 && at + 1 < rows);
    let spring = law.stiffness * deepest + law.preload;
    // Measured 0.11 % above k x + P: the damper's c ẋ at the sampled row (ẋ ≈ 1.7e-4 m/s,
    // 0.05 %) and the step's own lag; 0.5 % holds four times that.
    let miss = (fy[at] - spring).abs() / spring;
    assert!(
        miss < 5e-3,
        "{} N through the spike, k x + P = {spring} N",
        fy[at]
    );
}
