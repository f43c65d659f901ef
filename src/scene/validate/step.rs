//! The stable-step check: the largest explicit contact step for the damping the engine's
//! stride applies, Hunt–Crossley's at the deepest penetration the stride can reach.

use crate::common::restitution::damping_ratio_for_restitution;
use crate::scene::{Brake, ContactLaw, Scene};

/// The largest stable contact step (s) for explicit stepping of the tip's spring-damper: the
/// engine's stride (brake to launch) takes its contact law explicitly at `simulation.dt`, so
/// `dt` must stay below this. After the launch the engine's dampers are implicit and its
/// adaptive step stays below √(m_eff / K), half the explicit spring's own bound 2 √(m_eff / K)
/// whatever C is, so the landing adds no limit of its own.
///
/// The tip's smallest effective mass along the normal is m_eff
/// ([`crate::common::Params::tip_effective_mass`]). Semi-implicit Euler on m_eff ẍ = −K x − c ẋ
/// is stable for 2 dt c / m_eff + dt² K / m_eff < 4; the bound keeps a factor 2 of margin.
/// The root of 2 dt c + dt² k = 2 is taken in the form 2 / (c + √(c² + 2k)), which has no
/// cancellation for tiny k (it tends to 1/c) and no 0/0 at k = 0. c is the damping the
/// engine applies ([`contact_damping`]). `None` when the figure is not a positive finite
/// number (extreme K, C or m overflow or vanish).
pub fn contact_step_limit(scene: &Scene) -> Option<f64> {
    let p = scene.params();
    let m_eff = p.tip_effective_mass();
    let (k, c) = (p.stiffness / m_eff, contact_damping(scene).damping / m_eff);
    let limit = 2.0 / (c + (c * c + 2.0 * k).sqrt());
    (limit.is_finite() && limit > 0.0).then_some(limit)
}

/// The normal damping the stable-step check reads, in N·s/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDamping {
    /// N·s/m, the damper's coefficient on the tip's normal speed: Kelvin–Voigt's C, or
    /// Hunt–Crossley's C δ at the deepest penetration `depth`.
    pub damping: f64,
    /// m, Hunt–Crossley with a given C only: the deepest penetration the stride can reach,
    /// [`stride_penetration`].
    pub depth: Option<f64>,
}

/// The damping the engine's explicit stride applies at its worst. Kelvin–Voigt: C, or with
/// `restitution` 2 ζ(e) √(K m) (as `engine::contact::ContactModel` derives it).
/// Hunt–Crossley's damper is C δ, C in N·s/m² scaled by the penetration δ: with a given C it
/// is C times the deepest penetration the stride can reach ([`stride_penetration`]); with
/// `restitution` its C is set per impact from the approach speed, and the check reads its
/// spring alone (the stride's explicit steps of it were measured stable at dt = 1e-3 s on
/// landing_flat, ten times the default step).
pub fn contact_damping(scene: &Scene) -> ContactDamping {
    let p = scene.params();
    let contact = &scene.environment.contact;
    match (contact.restitution, contact.law) {
        (None, ContactLaw::KelvinVoigt) => ContactDamping {
            damping: p.damping,
            depth: None,
        },
        (Some(e), ContactLaw::KelvinVoigt) => ContactDamping {
            damping: 2.0 * damping_ratio_for_restitution(e) * (p.stiffness * p.mass).sqrt(),
            depth: None,
        },
        (None, ContactLaw::HuntCrossley) => {
            let depth = stride_penetration(scene);
            ContactDamping {
                damping: p.damping * depth,
                depth: Some(depth),
            }
        }
        (Some(_), ContactLaw::HuntCrossley) => ContactDamping {
            damping: 0.0,
            depth: None,
        },
    }
}

/// m, the deepest penetration a stance tip can reach in the explicit stride (and in a
/// program's phases on the ground): twice the static sinking under the largest normal load,
/// 2 F / K (a load applied at once overshoots its static deflection by up to as much again;
/// damping only lowers it), and no less than `simulation.initial_penetration`.
///
/// F = m (g cos β + l τ / (I_p − I_f)): the rigid pin's normal reaction (Eqs 17–19) is
/// m (g cos β + l θ̈ sin φ − l θ̇² cos φ), at most m (g cos β + l |θ̈|), and the platform turns
/// about the tip at |θ̈| ≤ τ / (I_p − I_f) under the largest torque τ the scene applies on
/// the ground: a constant brake's, the spin-up's or a program's spin-up, brake or attitude
/// torque. An impulsive brake turns the body about the pivot at once and adds no load
/// along the normal; a tumble's or self-right's torque tips a body at rest, within its
/// weight's load.
pub fn stride_penetration(scene: &Scene) -> f64 {
    use crate::common::ProgramPhase;
    let p = scene.params();
    let m = &scene.maneuver;
    let mut torque: f64 = 0.0;
    if let Brake::Constant { torque: t } = m.brake {
        torque = torque.max(t);
    }
    if let Some(t) = m.spin_up {
        torque = torque.max(t);
    }
    for phase in scene.program() {
        let t = match phase {
            ProgramPhase::SpinUp { torque, .. } => torque,
            ProgramPhase::Brake(Some(torque)) => torque,
            ProgramPhase::AttitudeHold { max_torque, .. } => max_torque,
            _ => 0.0,
        };
        if t.is_finite() {
            torque = torque.max(t);
        }
    }
    let i_b = p.inertia_about_tip() - p.flywheel_inertia;
    let load = p.mass * (p.gravity * p.slope.cos() + p.spike_length * torque / i_b);
    let initial = scene.simulation.initial_penetration.unwrap_or(0.0);
    (2.0 * load / p.stiffness).max(initial)
}
