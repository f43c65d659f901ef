//! Damped retractable spikes (issue 9, `hopper.spike_suspension`): a drop on one spike against
//! a separately written RK4 integration of the series system, the stop, the ledger, and the
//! fields' validation.

use crate::util::{Edit, load};
use hopsim::engine::Engine;
use hopsim::scene::{Scene, SpikeSuspension};

const DROP: &str = "scenes/drop_suspension.ron";

/// One step's record: s, the centre's height (m), the largest spike travel (m).
struct Sample {
    time: f64,
    height: f64,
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
    // within the ledger's 2 % instability tolerance; the ledger booked it to 4.3e-5 of the
    // energy. Bounds 2 % and 1e-4 (margin ×2.3 on the ledger).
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
    let mut file = scene.file().clone();
    file.environment.start_height = None;
    let e = scene.revise(file, "test").unwrap_err().to_string();
    assert!(e.contains("environment.start_height"), "{e}");
}
