//! The massless damped spike as the limit of the two-mass system: a vertical drop
//! on one spike against a separately written RK4 integration of the body on the spike's
//! spring–damper above a tip of mass m_t on the ground's spring–damper, as m_t shrinks; and
//! how far a real tip's mass moves the figures.

use crate::util::load;
use hopsim::engine::Engine;
use hopsim::scene::Scene;

const DROP: &str = "scenes/drop_suspension.ron";
/// s, when the figures' rebound speed is read: in flight after the bounce (the spike leaves
/// the ground near 0.71 s and is back near 0.8 m above it later).
const READ_AT: f64 = 1.0;

/// s after the touchdown: the ground's force at impact is its peak over this window, its
/// peak on the spring its peak after it (the tip's own transient, m_t / (C + c) and
/// √(m_t / K), is at most 1.4 ms for the tips below; the spring's peak comes near 0.15 s).
const IMPACT: f64 = 0.005;

/// A drop's figures: the spike's peak travel (m), the ground's peak force (N) at impact and
/// on the spring after it, the body's peak force (N, what its deceleration reads) and the
/// centre of mass's vertical velocity at [`READ_AT`] (m/s).
#[derive(Debug, Clone, Copy)]
struct Figures {
    travel: f64,
    impact: f64,
    force: f64,
    body: f64,
    rebound: f64,
}

/// s and m/s: the touchdown of `scene`'s free fall, the down spike's tip reaching the
/// ground (the spike l below the centre).
fn touchdown(scene: &Scene) -> (f64, f64) {
    let e = &scene.environment;
    let (g, l) = (e.gravity, scene.hopper.spike_length);
    let (h, v) = (e.start_height.unwrap(), e.start_velocity.1);
    let t0 = (v + (v * v + 2.0 * g * (h - l)).sqrt()) / g;
    (t0, v - g * t0)
}

/// The engine's drop at step `dt`: the travel from the engine, the ground's force from the
/// body's momentum, M (v⁺ − v) / Δt + M g over each step (the massless tip carries none).
fn engine(scene: &Scene, dt: f64) -> Figures {
    let mut file = scene.file().clone();
    file.simulation.dt = dt;
    let scene = scene.revise(file, "two-mass").unwrap();
    let (m, g) = (scene.hopper.mass, scene.environment.gravity);
    let (t0, _) = touchdown(&scene);
    let mut engine = Engine::new(&scene).unwrap();
    let (mut travel, mut impact, mut force, mut body) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut before = (engine.time(), engine.state().velocity.y);
    while engine.time() < READ_AT {
        engine.step().unwrap();
        let (t, v) = (engine.time(), engine.state().velocity.y);
        let f = m * (v - before.1) / (t - before.0) + m * g;
        if t < t0 + IMPACT {
            impact = impact.max(f);
        } else {
            force = force.max(f);
        }
        body = body.max(f);
        travel = engine.spike_travel().iter().cloned().fold(travel, f64::max);
        before = (t, v);
    }
    assert!(
        engine.tip_forces().iter().all(|f| f.normal == 0.0),
        "still on the ground at {READ_AT} s"
    );
    Figures {
        travel,
        impact,
        force,
        body,
        // In flight, back from the step's end to READ_AT: v + g (t − READ_AT).
        rebound: before.1 + g * (before.0 - READ_AT),
    }
}

/// The spike's state in the two-mass system.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Spike {
    /// The tip moves on its own against the spring–damper.
    Free,
    /// Held at this travel (0: full extension under the preload; the stroke: the stop), the
    /// two masses moving as one.
    Held(f64),
}

/// The two-mass system, written apart from the engine: the body (m − m_t, centre at y) on the
/// spike's spring–damper P + k x + c ẋ (x = l − (y − y_t), 0 ≤ x ≤ stroke) above the tip
/// (m_t at y_t) on the ground's K (−y_t) − C ẏ_t, cut at zero, gravity on both.
struct TwoMass {
    body: f64,
    tip: f64,
    g: f64,
    l: f64,
    law: hopsim::scene::SpikeSuspension,
    ground: (f64, f64),
}

impl TwoMass {
    fn new(scene: &Scene, tip: f64) -> TwoMass {
        let c = &scene.environment.contact;
        TwoMass {
            body: scene.hopper.mass - tip,
            tip,
            g: scene.environment.gravity,
            l: scene.hopper.spike_length,
            law: scene.hopper.spike_suspension.unwrap(),
            ground: (c.stiffness, c.damping),
        }
    }

    /// N, the ground's force on the tip.
    fn ground_force(&self, y_t: f64, v_t: f64) -> f64 {
        let (k, c) = self.ground;
        if y_t < 0.0 {
            (-k * y_t - c * v_t).max(0.0)
        } else {
            0.0
        }
    }

    /// N, the spike's force pushing the body up and the tip down: the free law, or, held,
    /// the share of the ground's force that keeps the two masses together.
    fn spike_force(&self, spike: Spike, [y, v, y_t, v_t]: [f64; 4]) -> f64 {
        match spike {
            Spike::Free => {
                let s = &self.law;
                let x = self.l - (y - y_t);
                s.preload + s.stiffness * x + s.damping * (v_t - v)
            }
            Spike::Held(_) => self.body * self.ground_force(y_t, v_t) / (self.body + self.tip),
        }
    }

    /// The state's rate.
    fn rate(&self, spike: Spike, s: [f64; 4]) -> [f64; 4] {
        let [_, v, y_t, v_t] = s;
        let f = self.spike_force(spike, s);
        let ground = self.ground_force(y_t, v_t);
        [
            v,
            f / self.body - self.g,
            v_t,
            (ground - f) / self.tip - self.g,
        ]
    }

    /// After a step: a free spike that passed an end is held there (the masses' momentum
    /// shared: the stop's inelastic impact), a held one that its load moves off its end is
    /// freed.
    fn switch(&self, spike: Spike, s: &mut [f64; 4]) -> Spike {
        let law = &self.law;
        match spike {
            Spike::Free => {
                let x = self.l - (s[0] - s[2]);
                if x > 0.0 && x < law.stroke {
                    return Spike::Free;
                }
                let x = x.clamp(0.0, law.stroke);
                let v = (self.body * s[1] + self.tip * s[3]) / (self.body + self.tip);
                s[2] = s[0] - self.l + x;
                s[1] = v;
                s[3] = v;
                Spike::Held(x)
            }
            Spike::Held(x) => {
                let load = self.spike_force(spike, *s);
                let spring = law.preload + law.stiffness * x;
                let off = (x == 0.0 && load > spring) || (x > 0.0 && load < spring);
                if off { Spike::Free } else { spike }
            }
        }
    }

    /// The drop from touchdown (the tip at the ground, the spike at full extension, both
    /// moving at `v0` m/s at `t0` s) to [`READ_AT`], classic RK4 at a step well inside the
    /// tip's time m_t / (C + c) and √(m_t / K).
    fn drop(&self, (t0, v0): (f64, f64)) -> Figures {
        let (k, c) = self.ground;
        let scale = (self.tip / (c + self.law.damping)).min((self.tip / k).sqrt());
        let h = (scale / 20.0).min(1e-6);
        let n = ((READ_AT - t0) / h).ceil() as usize;
        let h = (READ_AT - t0) / n as f64;
        let mut s = [self.l, v0, 0.0, v0];
        let mut spike = Spike::Held(0.0);
        let (mut travel, mut impact, mut force, mut body) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        let add = |s: [f64; 4], d: [f64; 4], a: f64| std::array::from_fn(|i| s[i] + a * d[i]);
        for step in 0..n {
            // The figures at each step's start, once the spike's ends are settled.
            spike = self.switch(spike, &mut s);
            travel = travel.max(self.l - (s[0] - s[2]));
            body = body.max(self.spike_force(spike, s));
            let f = self.ground_force(s[2], s[3]);
            if (step as f64) * h < IMPACT {
                impact = impact.max(f);
            } else {
                force = force.max(f);
            }
            let k1 = self.rate(spike, s);
            let k2 = self.rate(spike, add(s, k1, 0.5 * h));
            let k3 = self.rate(spike, add(s, k2, 0.5 * h));
            let k4 = self.rate(spike, add(s, k3, h));
            s = std::array::from_fn(|i| {
                s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        let m = self.body + self.tip;
        Figures {
            travel,
            impact,
            force,
            body,
            rebound: (self.body * s[1] + self.tip * s[3]) / m,
        }
    }
}

/// The two-mass drop of `scene` with a tip of `tip` kg (the total mass kept), from the
/// touchdown of its free fall.
fn two_mass(scene: &Scene, tip: f64) -> Figures {
    TwoMass::new(scene, tip).drop(touchdown(scene))
}

/// The relative differences (travel, the ground's force on the spring, the body's force,
/// rebound) of `a` from `b`.
fn apart(a: Figures, b: Figures) -> [f64; 4] {
    [
        a.travel / b.travel - 1.0,
        a.force / b.force - 1.0,
        a.body / b.body - 1.0,
        a.rebound / b.rebound - 1.0,
    ]
}

#[test]
fn the_massless_spike_is_the_two_mass_systems_light_tip_limit() {
    let scene = load(DROP, &[]);
    // The engine's own step error (first order) taken out: at dt = 1e-6 s its figures are
    // within some 5e-5 of its limit (dt = 1e-5 s and 1e-4 s are printed for the README).
    let limit = engine(&scene, 1e-6);
    println!("engine, dt = 1e-6 s: {limit:?}");
    for dt in [1e-5, 1e-4] {
        let e = engine(&scene, dt);
        println!("engine, dt = {dt} s: {e:?}, {:?} off", apart(e, limit));
    }
    let names = [
        "travel",
        "force on the spring",
        "force on the body",
        "rebound",
    ];
    let mut last = [f64::INFINITY; 4];
    for tip in [1e-2, 1e-3, 1e-4] {
        let f = two_mass(&scene, tip);
        let off = apart(f, limit).map(f64::abs);
        println!("m_t = {tip} kg: {f:?}, {off:?} off the engine");
        for (i, name) in names.iter().enumerate() {
            assert!(
                off[i] < last[i],
                "m_t = {tip} kg: {name} {} off, {} at the heavier tip",
                off[i],
                last[i]
            );
        }
        last = off;
    }
    // At m_t = 0.1 g, measured: the travel 1.7e-5, the ground's and the body's peak forces
    // 3.8e-5 and 3.7e-5, the rebound 2.3e-6 off the engine's (at 1 g: 2.4e-4, 1.5e-4,
    // 1.6e-4, 5.0e-4; at 10 g: 2.7e-3, 2.0e-3, 2.1e-3, 5.4e-3: about ∝ m_t), with the
    // engine's own step error some 5e-5 left in. Bounds 1e-4, 1e-4, 1e-4 and 1.5e-4 (margins
    // ×5.8, ×2.6, ×2.7; the rebound's ×65 as its 2.3e-6 is partly the two errors cancelling).
    let bounds = [1e-4, 1e-4, 1e-4, 1.5e-4];
    for (i, name) in names.iter().enumerate() {
        assert!(last[i] < bounds[i], "{name}: {} off the engine", last[i]);
    }
    // A real tip's mass, printed, not asserted (README: the massless model's error). What the
    // massless tip cannot show: the ground's force at impact jumps to C v₀ whatever m_t (for
    // m_t / (C + c)); measured within 3.2e-4 of it at each mass, bound 1e-3 (margin ×3).
    let c_v0 = scene.environment.contact.damping * touchdown(&scene).1.abs();
    for tip in [1e-4, 5e-3, 2e-2] {
        let f = two_mass(&scene, tip);
        println!(
            "m_t = {tip} kg: {f:?}, {:?} off the engine",
            apart(f, limit)
        );
        let jump = f.impact / c_v0 - 1.0;
        assert!(
            jump.abs() < 1e-3,
            "m_t = {tip} kg: impact {} N, C v₀ = {c_v0} N",
            f.impact
        );
    }
    println!(
        "the engine's ground force over the impact's window: {} N",
        limit.impact
    );
}
