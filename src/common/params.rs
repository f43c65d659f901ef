//! The scene's physics in SI units and the quantities derived from it that more than one
//! model (or the validation) needs. Built only by `Scene::params`, the one place where the
//! scene's degrees and rpm become radians and rad/s (the spike layout's directions come from
//! `Scene::spike_directions` beside it).

/// Physical parameters of a scene in SI units, derived once so every model converts alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// kg, total mass m.
    pub mass: f64,
    /// kg·m², I_r: total inertia about the centre of mass, flywheel locked.
    pub inertia: f64,
    /// kg·m², I_f.
    pub flywheel_inertia: f64,
    /// m, l.
    pub spike_length: f64,
    /// rad, α.
    pub spike_angle: f64,
    /// rad, β.
    pub slope: f64,
    /// m/s², g.
    pub gravity: f64,
    /// N/m, K.
    pub stiffness: f64,
    /// N·s/m, C.
    pub damping: f64,
    /// Coulomb μ.
    pub friction: f64,
    /// rad/s, ω_f relative to the body when the brake engages.
    pub flywheel_speed: f64,
    /// None: impulsive brake; Some(τ̄) N·m: constant torque.
    pub brake_torque: Option<f64>,
}

impl Params {
    /// kg·m², I_p = I_r + m l²: the inertia about the stance tip.
    pub fn inertia_about_tip(&self) -> f64 {
        self.inertia + self.mass * self.spike_length * self.spike_length
    }

    /// kg·m², I_r − I_f: the platform alone (the body without its flywheel).
    pub fn platform_inertia(&self) -> f64 {
        self.inertia - self.flywheel_inertia
    }

    /// rad, θ(0) = α + β (Eq 10).
    pub fn initial_stance_angle(&self) -> f64 {
        self.spike_angle + self.slope
    }

    /// N·m, Eq 6: τ_min = m g l sin(α + β), the torque that tips the body over about its
    /// stance tip. A spin-up torque must stay below it ([`Params::spin_up_allowed`]).
    pub fn tau_min(&self) -> f64 {
        self.mass * self.gravity * self.spike_length * self.initial_stance_angle().sin()
    }

    /// Whether a spin-up motor torque τ (N·m) builds the flywheel's speed without tipping the
    /// body: 0 < τ < τ_min (Eq 6, the build-up strategy).
    pub fn spin_up_allowed(&self, torque: f64) -> bool {
        torque > 0.0 && torque < self.tau_min()
    }

    /// kg, the smallest effective mass of a spike tip along a direction through it:
    /// m_eff = 1 / (1/m + l² / (I_r − I_f)), lever arm l on the platform (the flywheel turns
    /// freely on its bearing, so only the platform's inertia resists).
    pub fn tip_effective_mass(&self) -> f64 {
        1.0 / (1.0 / self.mass + self.spike_length * self.spike_length / self.platform_inertia())
    }
}

/// Revolutions per minute to rad/s.
pub fn rpm_to_radps(rpm: f64) -> f64 {
    rpm * std::f64::consts::PI / 30.0
}

/// rad/s to revolutions per minute.
pub fn radps_to_rpm(w: f64) -> f64 {
    w * 30.0 / std::f64::consts::PI
}
