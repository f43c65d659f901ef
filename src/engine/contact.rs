//! The spike-tip contact law (the book's contact chapter): a unilateral spring-damper along the ground's
//! normal and Coulomb friction with a tangential spring anchor (stick–slip).
//!
//! Normal: F_n = K δ + C δ̇ (Kelvin–Voigt, paper Eq 21) or K δ + C δ δ̇ (Hunt–Crossley), cut at
//! zero so the ground never pulls. Tangential: the tip is tied to an anchor on the ground by a
//! spring and damper; while the spring force stays within μ F_n the tip sticks, beyond it the
//! anchor slides to hold the force at μ F_n (the slip dissipates the spring's excess). The stick
//! spring is a regularisation of Coulomb's ideal stick, not a property of the ground: it is the
//! stiffest the contact step integrates accurately (ω_t dt = √κ with κ = [`STICK_STEP`], against
//! the tip's smallest effective mass), heavily damped, and never softer than K. Before the
//! launch the law is taken explicitly at `simulation.dt`, as it always was (the stride's
//! figures are the explicit engine's); after it implicitly over the adaptive step
//! (`contacts.rs`, [`STICK_DAMPING`]), so a longer step only brings the stick closer to the
//! ideal. Sticking thus tends to the ideal as dt → 0, holds a static
//! pin for any μ (no creep: the anchor only moves in slip) and stays stable for μ from 0.1 to
//! 100 and beyond.

pub use crate::common::restitution::{
    damping_ratio_for_restitution, hunt_crossley_factor, hunt_crossley_restitution,
    unilateral_restitution,
};
use crate::scene::{ContactLaw, Scene};
use crate::{ContactPart, ContactsByPart};
use rapier2d_f64::math::Vector;

/// κ = k_t dt² / m_eff of the stick spring (see the module notes).
pub const STICK_STEP: f64 = 0.05;
/// c_t dt / m_eff of its damper taken implicitly: it takes 39/40 of a sticking tip's
/// tangential velocity in one contact step against the smallest effective mass, as the
/// explicit damper (0.975 m_eff / dt, at half its stability bound) does.
pub const STICK_DAMPING: f64 = 39.0;

/// Normal and tangential laws of one scene, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// The normal law.
    pub law: ContactLaw,
    /// N/m, K.
    pub stiffness: f64,
    /// Kelvin–Voigt: N·s/m; Hunt–Crossley: N·s/m² (None: derived per impact from `restitution`).
    pub damping: Option<f64>,
    /// Coefficient of restitution the damping is derived from, if given.
    pub restitution: Option<f64>,
    /// N/m, the stick spring.
    pub tangential_stiffness: f64,
    /// N·s/m, its damper, taken implicitly (after the launch).
    pub tangential_damping: f64,
    /// N·s/m, its damper taken explicitly (before the launch): critical, but within half the
    /// explicit stability bound when K sets k_t.
    pub explicit_tangential_damping: f64,
    /// Coulomb μ.
    pub friction: f64,
}

impl ContactModel {
    /// The contact of `scene`. With `restitution: Some(e)`, the linear law's damping is
    /// C = 2 ζ √(K m) with the ζ whose rebound *with the cut-off* is e
    /// ([`damping_ratio_for_restitution`]; the two-sided law's e = exp(−π ζ / √(1 − ζ²)) would
    /// overshoot e by up to 20 % at ζ = 0.3), for the rover's mass m on one spring: a landing on
    /// one tip along the line through the centre of mass. Hunt–Crossley's damping is set at each
    /// touchdown from the tip's approach speed v: C = K x(e) / v with x the exact inverse of the
    /// law's rebound ([`hunt_crossley_factor`]), whatever mass the contact carries (Hunt and
    /// Crossley's x = 3 (1 − e) / 2, valid near e = 1 only, gave 0.50 for e = 0.05).
    pub fn from_scene(scene: &Scene) -> ContactModel {
        let c = &scene.environment.contact;
        let m = scene.hopper.mass;
        let m_eff = scene.params().tip_effective_mass();
        let dt = scene.simulation.dt;
        let tangential_stiffness = (STICK_STEP * m_eff / (dt * dt)).max(c.stiffness);
        let tangential_damping = STICK_DAMPING * m_eff / dt;
        let explicit_tangential_damping =
            (2.0 - dt * dt * tangential_stiffness / m_eff).max(0.0) * m_eff / (2.0 * dt);
        let damping = match (c.restitution, c.law) {
            (None, _) => Some(c.damping),
            (Some(e), ContactLaw::KelvinVoigt) => {
                Some(2.0 * damping_ratio_for_restitution(e) * (c.stiffness * m).sqrt())
            }
            (Some(_), ContactLaw::HuntCrossley) => None,
        };
        ContactModel {
            law: c.law,
            stiffness: c.stiffness,
            damping,
            restitution: c.restitution,
            tangential_stiffness,
            tangential_damping,
            explicit_tangential_damping,
            friction: c.friction,
        }
    }
}

impl ContactModel {
    /// Hunt–Crossley with `restitution`: the C (N·s/m²) of an impact at approach speed `rate`
    /// (m/s, floored at 1 mm/s so that a resting touchdown stays finite), C = K x(e) / v.
    pub fn impact_damping(&self, rate: f64) -> f64 {
        let x = hunt_crossley_factor(self.restitution.unwrap_or(1.0));
        self.stiffness * x / rate.max(1e-3)
    }
}

/// One tip against the ground at a state: the law's forces there (what events, rows and the
/// friction ratio read) and what the step's implicit solve needs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TipForce {
    /// N, along the outward normal (≥ 0).
    pub normal: f64,
    /// N, the normal law before its cut at zero (K δ + damping while inside; −K × the distance
    /// outside): its sign tells contact, its zero crossing the instant of liftoff or touchdown.
    pub raw_normal: f64,
    /// N, along the tangent t = (n_y, −n_x) (towards +x on flat ground), the stick spring and
    /// damper within ±μ F_n.
    pub tangential: f64,
    /// Whether the tip slid over the last step (its implicit friction impulse reached μ P_n).
    pub slipping: bool,
    /// N, force vector in world axes.
    pub force: Vector,
    /// J, spring energy stored (normal ½ K δ² and tangential ½ k_t s²).
    pub spring_energy: f64,
    /// J, the tangential (stick) spring's part of it.
    pub stick_energy: f64,
    /// m, penetration δ (> 0 inside; 0 out of contact).
    pub depth: f64,
    /// m, the stick spring's stretch s along the tangent.
    pub stretch: f64,
    /// N·s/m, the normal damping at this state: C (Kelvin–Voigt) or C δ (Hunt–Crossley).
    pub damping: f64,
    /// The ground's outward unit normal at the tip's closest point.
    pub direction: Vector,
    /// m, that closest point (world).
    pub point: Vector,
    /// m/s, the tip's velocity along the tangent.
    pub slide_rate: f64,
    /// m/s, the tip's velocity along the outward normal (what the explicit law's damper reads).
    pub normal_rate: f64,
}

/// Contact state of one spike tip: its anchor on the ground while it touches.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TipContact {
    /// World point where the tangential spring is tied (None: not in contact).
    pub anchor: Option<Vector>,
    /// Hunt–Crossley with restitution: the damping set at this contact's touchdown.
    pub impact_damping: Option<f64>,
}

impl TipContact {
    /// The law at penetration `depth` (m, > 0 inside) with the ground's closest point `point`,
    /// outward `normal` and the tip's world velocity `velocity`. Ties the anchor at the first
    /// touch and forgets it out of contact; only the step's solve slides it
    /// ([`TipContact::slide`]).
    pub fn force(
        &mut self,
        model: &ContactModel,
        depth: f64,
        point: Vector,
        normal: Vector,
        velocity: Vector,
    ) -> TipForce {
        if depth <= 0.0 {
            *self = TipContact::default();
            return TipForce {
                raw_normal: model.stiffness * depth,
                direction: normal,
                point,
                ..TipForce::default()
            };
        }
        let k = model.stiffness;
        let rate = -velocity.dot(normal);
        let tangent = Vector::new(normal.y, -normal.x);
        let coefficient = match (model.damping, model.law) {
            (Some(c), _) => c,
            (None, _) => *self
                .impact_damping
                .get_or_insert_with(|| model.impact_damping(rate)),
        };
        let damping = match model.law {
            ContactLaw::KelvinVoigt => coefficient,
            ContactLaw::HuntCrossley => coefficient * depth,
        };
        let elastic = k * depth;
        let raw = elastic + damping * rate;
        let normal_force = raw.max(0.0);
        let anchor = *self.anchor.get_or_insert(point);
        let stretch = (point - anchor).dot(tangent);
        let k_t = model.tangential_stiffness;
        let limit = model.friction * normal_force;
        let spring_t = -k_t * stretch;
        let tangential =
            (spring_t - model.tangential_damping * velocity.dot(tangent)).clamp(-limit, limit);
        let stick_energy = 0.5 * k_t * stretch * stretch;
        TipForce {
            normal: normal_force,
            raw_normal: raw,
            tangential,
            slipping: false,
            force: normal_force * normal + tangential * tangent,
            spring_energy: 0.5 * k * depth * depth + stick_energy,
            stick_energy,
            depth,
            stretch,
            damping,
            direction: normal,
            point,
            slide_rate: velocity.dot(tangent),
            normal_rate: -rate,
        }
    }

    /// The explicit stick–slip law on the tip's law `f` at a step's start: within μ F_n the
    /// stick spring and its explicit damper (clamped), beyond it the anchor slides to where the
    /// spring holds exactly μ F_n. Returns the tangential force (N) and whether it slides.
    pub fn explicit_friction(&mut self, model: &ContactModel, f: &TipForce) -> (f64, bool) {
        let (k_t, c_t) = (
            model.tangential_stiffness,
            model.explicit_tangential_damping,
        );
        let limit = model.friction * f.normal;
        let spring = -k_t * f.stretch;
        if spring.abs() > limit {
            let held = limit / k_t * f.stretch.signum();
            let tangent = Vector::new(f.direction.y, -f.direction.x);
            self.anchor = Some(f.point - held * tangent);
            return (-k_t * held, true);
        }
        ((spring - c_t * f.slide_rate).clamp(-limit, limit), false)
    }

    /// After a step in which the tip slid with friction force `tangential` (N, along the
    /// tangent of `normal`), ties the anchor where the stick spring carries exactly that force
    /// from the tip's ground point `point`: the slide, not the spring, took the rest.
    pub fn slide(&mut self, model: &ContactModel, point: Vector, normal: Vector, tangential: f64) {
        if self.anchor.is_some() {
            let tangent = Vector::new(normal.y, -normal.x);
            self.anchor = Some(point + tangential / model.tangential_stiffness * tangent);
        }
    }
}

/// What one evaluation found, over all tips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactSummary {
    /// m, the smallest tip distance to the ground (negative inside).
    pub lowest: f64,
    /// N, the largest uncut normal force (> 0 in contact): its zero crossing is the liftoff.
    pub measure: f64,
    /// Whether the ground pushes on any tip (the stride ends when this falls to zero, as in
    /// the reduced model; a tip inside the ground whose force is cut at zero is leaving it).
    pub in_contact: bool,
    /// m, the smallest distance of a tip out of the ground (∞ if every tip is in).
    pub lowest_free: f64,
    /// Tips in the ground, and whether more than at the evaluation before.
    pub inside: usize,
    pub entered: bool,
    /// The largest |F_t| / F_n of the tips the ground pushes (0 if none).
    pub friction_ratio: f64,
    /// Whether any tip slides.
    pub slipping: bool,
    /// The part at `lowest`.
    pub lowest_part: ContactPart,
    /// Points of each part that entered the ground since the evaluation before.
    pub entries: ContactsByPart,
}

/// One spike as a trajectory row shows it: its length now (centre of mass to tip, m), its
/// suspension's travel from full extension (m, 0 when rigid) and the contact force its tip
/// applied over the last step (N, world axes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct SpikeRow {
    pub length: f64,
    pub travel: f64,
    pub force: Vector,
}

/// The summed forces a trajectory row shows.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct RowForces {
    /// N, summed normal force.
    pub normal: f64,
    /// N, summed tangential force.
    pub tangential: f64,
    /// Whether any tip slides.
    pub slipping: bool,
    /// Tips the ground pushes.
    pub touching: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frictionless law (the tests' motion is along the normal alone).
    fn normal_law(law: ContactLaw, stiffness: f64, damping: Option<f64>) -> ContactModel {
        ContactModel {
            law,
            stiffness,
            damping,
            restitution: None,
            tangential_stiffness: stiffness,
            tangential_damping: 0.0,
            explicit_tangential_damping: 0.0,
            friction: 0.0,
        }
    }

    /// A point mass `m` (kg) falling at `speed` (m/s) onto flat ground at y = 0 under `model`,
    /// integrated by semi-implicit Euler at `h` s with no gravity: its speed once it is out
    /// again, and the largest cut (raw normal below zero) seen inside.
    fn rebound(model: &ContactModel, m: f64, speed: f64, h: f64) -> (f64, f64) {
        let mut tip = TipContact::default();
        let (mut y, mut v) = (0.0_f64, -speed);
        let mut cut = 0.0_f64;
        loop {
            let f = tip.force(model, -y, Vector::ZERO, Vector::Y, Vector::new(0.0, v));
            if f.depth > 0.0 {
                cut = cut.min(f.raw_normal);
            }
            v += f.normal / m * h;
            y += v * h;
            if y > 0.0 {
                return (v, cut);
            }
        }
    }

    #[test]
    fn a_kelvin_voigt_spring_rebounds_at_the_unilateral_closed_form() {
        // One mass on one spring: m ẍ + C ẋ + K x = 0, so ζ = C / (2 √(K m)).
        let (m, k, speed): (f64, f64, f64) = (2.3, 1e4, 0.1);
        let omega = (k / m).sqrt();
        // ω h = 6.6e-5: the step's error in the exit speed is O(ω h).
        let h = 1e-6;
        for zeta in [0.0, 0.05, 0.2, 0.5, 1.0, 2.0] {
            let c = 2.0 * zeta * (k * m).sqrt();
            let model = normal_law(ContactLaw::KelvinVoigt, k, Some(c));
            let (exit, cut) = rebound(&model, m, speed, h);
            let closed = unilateral_restitution(zeta);
            // Measured: within 5.7e-6 of e(ζ) (at ζ = 0.2; 5e-10 undamped); 2e-5 is 3.5 times
            // that. The two-sided law's exp(−π ζ / √(1 − ζ²)) is off by 4.3e-3 at ζ = 0.05 and
            // by 0.045 at ζ = 0.2: a law without the cut fails.
            assert!(
                (exit / speed - closed).abs() < 2e-5,
                "ζ = {zeta}: rebound {} against e(ζ) = {closed} at ω h = {}",
                exit / speed,
                omega * h
            );
            // The cut-off acted (the damper would pull before the rest length) iff damped.
            assert_eq!(cut < 0.0, zeta > 0.0, "ζ = {zeta}: least raw force {cut}");
        }
    }

    #[test]
    fn hunt_crossleys_force_is_k_delta_plus_c_delta_delta_rate_cut_at_zero() {
        let (k, c) = (1e4, 300.0);
        let model = normal_law(ContactLaw::HuntCrossley, k, Some(c));
        for depth in [1e-5, 1e-3, 0.02] {
            for rate in [-50.0, -1.0, 0.0, 0.3, 2.0] {
                // The tip moves into the ground (δ̇ > 0) when its velocity points against n.
                let velocity = Vector::new(0.0, -rate);
                let f =
                    TipContact::default().force(&model, depth, Vector::ZERO, Vector::Y, velocity);
                let law = k * depth + c * depth * rate;
                assert!((f.raw_normal - law).abs() <= 1e-12 * law.abs().max(k * depth));
                assert_eq!(f.normal, f.raw_normal.max(0.0));
                assert_eq!(f.damping, c * depth);
                assert_eq!(f.force, Vector::new(0.0, f.normal));
            }
        }
        // Out of the ground: no force, and the raw law is −K × the distance.
        let out = TipContact::default().force(&model, -0.01, Vector::ZERO, Vector::Y, Vector::ZERO);
        assert_eq!((out.normal, out.raw_normal), (0.0, -k * 0.01));
    }

    #[test]
    fn hunt_crossley_rebounds_at_its_first_integral() {
        // m u du/dδ = −δ (K + C u) with u = δ̇ separates: while K + C u > 0,
        // G(u) = u − ln(1 + a u) / a with a = C/K takes equal values at entry and exit.
        let (m, k, speed) = (2.3, 1e4, 0.1);
        let g = |u: f64, a: f64| u - (a * u).ln_1p() / a;
        for a in [0.5, 2.0, 6.0] {
            let model = normal_law(ContactLaw::HuntCrossley, k, Some(a * k));
            let (exit, cut) = rebound(&model, m, speed, 1e-6);
            assert_eq!(cut, 0.0, "a = {a}: the law never pulls on this rebound");
            // The exit speed w > 0 solves G(−w) = G(v₀), by bisection on (0, v₀).
            let target = g(speed, a);
            let (mut lo, mut hi) = (0.0, speed);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                // G(−w) rises as w grows on (0, 1/a).
                if g(-mid, a) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let closed = 0.5 * (lo + hi);
            // Measured: within 5e-10 of v₀ of the first integral; 5e-9 is ten times that. The
            // rebound is 0.97 to 0.71 of v₀ here: a damper that did not scale with δ, or none,
            // fails.
            assert!(
                (exit - closed).abs() < 5e-9 * speed,
                "a = {a}: exit {exit} m/s against {closed} m/s"
            );
        }
    }

    #[test]
    fn hunt_crossleys_damping_from_restitution_is_set_once_at_touchdown() {
        // C = K x(e) / v at the approach speed of the first touch, kept through it.
        let (k, e, v) = (1e4, 0.8, 0.25);
        let model = ContactModel {
            restitution: Some(e),
            ..normal_law(ContactLaw::HuntCrossley, k, None)
        };
        let mut tip = TipContact::default();
        let touch = tip.force(&model, 1e-4, Vector::ZERO, Vector::Y, Vector::new(0.0, -v));
        let c = k * hunt_crossley_factor(e) / v;
        assert!((touch.damping - c * 1e-4).abs() < 1e-12 * c * 1e-4);
        let later = tip.force(&model, 2e-3, Vector::ZERO, Vector::Y, Vector::new(0.0, 0.1));
        assert!((later.damping - c * 2e-3).abs() < 1e-12 * c * 2e-3);
        // Out of contact it forgets: a new touch at another speed sets its own.
        tip.force(&model, -1e-3, Vector::ZERO, Vector::Y, Vector::ZERO);
        let again = tip.force(
            &model,
            1e-4,
            Vector::ZERO,
            Vector::Y,
            Vector::new(0.0, -2.0 * v),
        );
        assert!((again.damping - 0.5 * c * 1e-4).abs() < 1e-12 * c * 1e-4);
    }

    #[test]
    fn each_law_rebounds_at_the_requested_restitution_at_every_speed() {
        // A point mass on the law, integrated by the semi-implicit Euler of `rebound`: the
        // requested e is the measured rebound from 0.05 to 1 m/s, 0.05 to 0.99.
        let (m, k): (f64, f64) = (2.3, 1e4);
        let omega: f64 = (k / m).sqrt();
        for law in [ContactLaw::KelvinVoigt, ContactLaw::HuntCrossley] {
            for e in [0.05, 0.3, 0.83, 0.99] {
                let damping = match law {
                    ContactLaw::KelvinVoigt => {
                        Some(2.0 * damping_ratio_for_restitution(e) * (k * m).sqrt())
                    }
                    ContactLaw::HuntCrossley => None,
                };
                let model = ContactModel {
                    restitution: Some(e),
                    ..normal_law(law, k, damping)
                };
                for speed in [0.05, 0.3, 1.0] {
                    // ω h = 6.6e-5. Measured: Kelvin–Voigt within 5.2e-6 of e (at e = 0.3),
                    // Hunt–Crossley within 4e-10; 2e-5 is 4 times the larger. The old mapping
                    // 3 (1 − e) / 2 missed e = 0.05 by 0.45.
                    let (exit, _) = rebound(&model, m, speed, 1e-6);
                    assert!(
                        (exit / speed - e).abs() < 2e-5,
                        "{law:?}, e = {e} at {speed} m/s: rebound {} at ω h = {}",
                        exit / speed,
                        omega * 1e-6
                    );
                }
            }
        }
    }
}
