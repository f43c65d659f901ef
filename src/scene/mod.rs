//! Scenes: the RON schema (DESIGN.md §3), loading with located errors, `--set` overrides,
//! validation, and sweep files.

mod error;
mod overrides;
mod schema;
mod sweep;
mod validate;

pub use error::SceneError;
pub use overrides::{Override, apply_overrides};
pub use schema::*;
pub use sweep::{PlotSpec, Range, Sweep, SweepTask, Vary};

use std::path::Path;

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
    /// rad, θ(0) = α + β (Eq 10).
    pub fn initial_stance_angle(&self) -> f64 {
        self.spike_angle + self.slope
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

impl Scene {
    /// The scene's physics in SI units.
    pub fn params(&self) -> Params {
        let h = &self.hopper;
        let e = &self.environment;
        Params {
            mass: h.mass,
            inertia: h.inertia,
            flywheel_inertia: h.flywheel_inertia,
            spike_length: h.spike_length,
            spike_angle: h.spike_angle_deg.to_radians(),
            slope: e.slope_deg.to_radians(),
            gravity: e.gravity,
            stiffness: e.contact.stiffness,
            damping: e.contact.damping,
            friction: e.contact.friction,
            flywheel_speed: rpm_to_radps(self.maneuver.flywheel_rpm),
            brake_torque: match self.maneuver.brake {
                Brake::Impulsive => None,
                Brake::Constant { torque } => Some(torque),
            },
        }
    }

    /// Parses RON text. `origin` names the source in errors (a file path, or `<text>`).
    pub fn from_ron(text: &str, origin: &str) -> Result<Scene, SceneError> {
        ron::from_str(text).map_err(|e| SceneError::parse(origin, &e))
    }

    /// Reads, overrides, resolves (terrain files) and validates a scene file.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Scene, SceneError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: origin.clone(),
            source,
        })?;
        let mut scene = Scene::from_ron(&text, &origin)?;
        scene.source_dir = Some(
            path.parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| ".".into()),
        );
        scene.prepare(overrides, &origin)
    }

    /// Applies overrides, reads terrain files and validates: what [`Scene::load`] does after
    /// parsing, for scenes built in Rust. `origin` names the scene in errors.
    pub fn prepare(self, overrides: &[Override], origin: &str) -> Result<Scene, SceneError> {
        let mut scene = apply_overrides(&self, overrides)?;
        scene.source_dir = self.source_dir.clone();
        scene.read_terrain_files(origin)?;
        validate::validate(&scene, origin)?;
        Ok(scene)
    }

    fn read_terrain_files(&mut self, origin: &str) -> Result<(), SceneError> {
        match &mut self.environment.terrain {
            Terrain::Heightfield { file, heights, .. } => {
                let dir = self.source_dir.clone().unwrap_or_else(|| ".".into());
                *heights = validate::read_heightfield(&dir.join(file.as_str()))?;
            }
            Terrain::Generated {
                length,
                spacing,
                seed,
                roughness,
                boulders,
                heights,
            } => {
                // Checked before generating: the checks bound the memory and time it takes.
                validate::validate_generated(
                    origin,
                    *length,
                    *spacing,
                    roughness.as_ref(),
                    boulders.as_ref(),
                )?;
                *heights = crate::terrain_gen::generate(
                    *length,
                    *spacing,
                    *seed,
                    roughness.as_ref(),
                    boulders.as_ref(),
                )
                .heights;
            }
            Terrain::Plane | Terrain::Polyline(_) => {}
        }
        Ok(())
    }
}
