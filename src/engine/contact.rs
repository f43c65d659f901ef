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

pub use crate::common::restitution::{damping_ratio_for_restitution, unilateral_restitution};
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
    /// touchdown from the tip's approach speed v: C = 3 K (1 − e) / (2 v) (Hunt & Crossley 1975,
    /// accurate for e near 1; with this linear spring e = 0.9 gives 0.91, e = 0.5 gives 0.66).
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
            (None, _) => *self.impact_damping.get_or_insert_with(|| {
                // The approach speed is floored so that a resting touchdown stays finite.
                let v = rate.max(1e-3);
                3.0 * k * (1.0 - model.restitution.unwrap_or(1.0)) / (2.0 * v)
            }),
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
