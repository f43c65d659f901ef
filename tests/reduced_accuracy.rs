//! The reduced model at its default tolerances against an independent integration of the same
//! equations (paper Eq 27 corrected; the book's conventions chapter): the test's own fixed-step RK4 at h = 1e-5 s, with its own copy of
//! Eq 27 and events located by bisection on true sub-steps.

use crate::util::Edit;
use hopsim::Launch;
use hopsim::prelude::*;
use hopsim::reduced;
use hopsim::scene::Integrator;
use std::path::Path;

/// Eq 27 on a slope, written out again for the reference.
struct Reference {
    m: f64,
    l: f64,
    k: f64,
    c: f64,
    g: f64,
    beta: f64,
    i_p: f64,
    i_f: f64,
    torque: f64,
    coupled: bool,
}

impl Reference {
    fn deriv(&self, y: &[f64; 5], braking: bool) -> [f64; 5] {
        let (m, l) = (self.m, self.l);
        let inertia = if braking && self.coupled {
            self.i_p - self.i_f
        } else {
            self.i_p
        };
        let tau = if braking { self.torque } else { 0.0 };
        let phi = y[1] - self.beta;
        // [m, −m l sin φ; −m l sin φ, I] (ÿ_c, θ̈) = (r1, r2)
        let off = -m * l * phi.sin();
        let r1 = m * l * phi.cos() * y[3] * y[3]
            - self.c * y[2]
            - self.k * y[0]
            - m * self.g * self.beta.cos();
        let r2 = m * self.g * l * y[1].sin() - tau;
        let det = m * inertia - off * off;
        let a = (inertia * r1 - off * r2) / det;
        let b = (m * r2 - off * r1) / det;
        let s_dot = if braking {
            -tau / self.i_f + if self.coupled { b } else { 0.0 }
        } else {
            0.0
        };
        [y[2], y[3], a, b, s_dot]
    }

    fn rk4(&self, y: &[f64; 5], h: f64, braking: bool) -> [f64; 5] {
        let add = |a: &[f64; 5], b: &[f64; 5], s: f64| {
            let mut r = *a;
            for i in 0..5 {
                r[i] += s * b[i];
            }
            r
        };
        let k1 = self.deriv(y, braking);
        let k2 = self.deriv(&add(y, &k1, h / 2.0), braking);
        let k3 = self.deriv(&add(y, &k2, h / 2.0), braking);
        let k4 = self.deriv(&add(y, &k3, h), braking);
        let mut r = *y;
        for i in 0..5 {
            r[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        r
    }

    /// (liftoff time, state at liftoff).
    fn stride(&self, y0: [f64; 5], h: f64) -> (f64, [f64; 5]) {
        let liftoff = |y: &[f64; 5]| -self.k * y[0] - self.c * y[2] <= 0.0;
        let stop = |y: &[f64; 5]| y[4] <= 0.0;
        let (mut t, mut y) = (0.0, y0);
        let mut braking = y0[4] > 0.0;
        loop {
            let y1 = self.rk4(&y, h, braking);
            let hit = |f: &dyn Fn(&[f64; 5]) -> bool| {
                if !f(&y1) {
                    return None;
                }
                let (mut a, mut b) = (0.0, h);
                for _ in 0..60 {
                    let mid = 0.5 * (a + b);
                    if f(&self.rk4(&y, mid, braking)) {
                        b = mid;
                    } else {
                        a = mid;
                    }
                }
                Some(b)
            };
            let lift = hit(&liftoff);
            let halt = if braking { hit(&stop) } else { None };
            match (lift, halt) {
                (Some(dl), Some(ds)) if ds < dl => {
                    y = self.rk4(&y, ds, braking);
                    y[4] = 0.0;
                    t += ds;
                    braking = false;
                }
                (Some(dl), _) => return (t + dl, self.rk4(&y, dl, braking)),
                (None, Some(ds)) => {
                    y = self.rk4(&y, ds, braking);
                    y[4] = 0.0;
                    t += ds;
                    braking = false;
                }
                (None, None) => {
                    y = y1;
                    t += h;
                }
            }
            assert!(t < 100.0, "reference stride did not lift off");
        }
    }
}

fn scene(torque: f64, beta: f64, formulation: Formulation, paper_start: bool) -> Scene {
    let mut s = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[]).expect("scene");
    s = s.edit(|sf| sf.maneuver.brake = Brake::Constant { torque });
    s = s.edit(|sf| sf.environment.slope_deg = beta);
    s = s.edit(|sf| sf.simulation.formulation = formulation);
    s = s.edit(|sf| sf.simulation.initial_penetration = paper_start.then_some(1e-4));
    s.prepare(&[], "test").expect("valid")
}

fn reference(s: &Scene) -> (f64, Launch) {
    let p = s.params();
    let r = Reference {
        m: p.mass,
        l: p.spike_length,
        k: p.stiffness,
        c: p.damping,
        g: p.gravity,
        beta: p.slope,
        i_p: p.inertia + p.mass * p.spike_length * p.spike_length,
        i_f: p.flywheel_inertia,
        torque: p.brake_torque.expect("constant brake"),
        coupled: s.simulation.formulation == Formulation::Coupled,
    };
    let y_c0 = s
        .simulation
        .initial_penetration
        .map(|d| -d)
        .unwrap_or(-p.mass * p.gravity * p.slope.cos() / p.stiffness);
    let y0 = [y_c0, p.spike_angle + p.slope, 0.0, 0.0, p.flywheel_speed];
    let (t, y) = r.stride(y0, 1e-5);
    let (st, ct) = y[1].sin_cos();
    let (sb, cb) = p.slope.sin_cos();
    let vx = -sb * y[2] - p.spike_length * y[3] * ct;
    let vy = cb * y[2] - p.spike_length * y[3] * st;
    (t, Launch::from_velocity(vx, vy, p.gravity, p.slope))
}

#[test]
fn default_tolerances_match_an_independent_rk4_over_the_sweep() {
    let mut worst = [0.0f64; 4];
    for formulation in [Formulation::Paper, Formulation::Coupled] {
        for paper_start in [false, true] {
            for beta in [0.0, 15.0, 30.0] {
                for torque in [0.01, 0.3, 3.0, 5.5, 20.0, 100.0] {
                    let mut s = scene(torque, beta, formulation, paper_start);
                    let (t_ref, l_ref) = reference(&s);
                    for integrator in [Integrator::Rosenbrock, Integrator::DormandPrince] {
                        s = s.edit(|sf| sf.simulation.integrator = integrator);
                        let st = reduced::stride(&s).expect("stride");
                        let l = st.launch;
                        let rel = |a: f64, b: f64| ((a - b) / b).abs();
                        let dev = [
                            rel(st.liftoff_s, t_ref),
                            rel(l.hop_speed_mps, l_ref.hop_speed_mps),
                            rel(l.range_flat_m, l_ref.range_flat_m),
                            (l.hop_angle_deg - l_ref.hop_angle_deg).abs(),
                        ];
                        let case = format!(
                            "{formulation:?} paper_start {paper_start} β {beta} τ {torque} {integrator:?}: {dev:?}"
                        );
                        assert!(dev[0] < 1e-5, "stride duration {case}");
                        assert!(dev[1] < 1e-5, "hop speed {case}");
                        assert!(dev[2] < 1e-5, "range {case}");
                        assert!(dev[3] < 1e-3, "hop angle (°) {case}");
                        // The slope range goes through zero near γ = β: compare on the flat
                        // range's scale.
                        let slope_dev = (l.range_slope_m - l_ref.range_slope_m).abs()
                            / l_ref.range_flat_m.abs();
                        assert!(slope_dev < 1e-5, "slope range {case}");
                        for (w, d) in worst.iter_mut().zip(dev) {
                            *w = w.max(d);
                        }
                    }
                }
            }
        }
    }
    println!("worst deviations (stride, speed, range rel; angle °): {worst:?}");
}
