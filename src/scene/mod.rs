//! Scenes: the RON schema (the book's *Scene files*, [`SceneFile`]), loading with located errors, `--set`
//! overrides, validation, and sweep files.
//!
//! Raw input → validated type: serde fills a [`SceneFile`]; the models take a [`Scene`], which
//! only the validating constructors make ([`Scene::load`], [`SceneFile::prepare`],
//! [`Scene::revise`], [`Scene::with_overrides`]). A `Scene` owns what loading produced: the
//! folder relative paths resolve against and the terrain [`Profile`], read and indexed once
//! and shared by every clone (a sweep's cases, a plan's evaluations).

mod error;
mod fields;
mod overrides;
mod params;
mod schema;
mod sweep;
mod terrain;
mod validate;

pub use crate::common::{Params, radps_to_rpm, rpm_to_radps};
pub use error::SceneError;
pub(crate) use error::from_ron;
pub use overrides::Override;
pub use params::{FlightStart, direction_from_up_deg};
pub use schema::*;
pub(crate) use sweep::locate_path;
pub use sweep::{PlotSpec, Range, Sweep, SweepFile, SweepTask, Vary};
pub use validate::{
    ContactDamping, MAX_FLYWHEEL_RPM, MAX_GRAVITY, MAX_PENETRATION_FRACTION, MAX_SPIKES,
    MAX_TERRAIN_FILE_BYTES, MAX_TERRAIN_SAMPLES, MAX_TRAJECTORY_ROWS, MIN_FLYWHEEL_RPM,
    contact_damping, contact_step_limit, stride_penetration,
};

use crate::common::terrain::{Ground, Profile};
use std::path::{Path, PathBuf};

/// A validated scene: its file, the folder it came from and its loaded terrain. Reads like
/// the file (`scene.hopper.mass`, through `Deref`); to change a field, edit a copy of
/// [`Scene::file`] and [`Scene::revise`] it, or use [`Scene::with_overrides`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    file: SceneFile,
    source_dir: PathBuf,
    profile: Profile,
}

impl std::ops::Deref for Scene {
    type Target = SceneFile;
    fn deref(&self) -> &SceneFile {
        &self.file
    }
}

impl SceneFile {
    /// Parses RON text. `origin` names the source in errors (a file path, or `<text>`).
    pub fn from_ron(text: &str, origin: &str) -> Result<SceneFile, SceneError> {
        from_ron(text, origin, &ron::Options::default())
    }

    /// Applies `overrides`, reads the terrain file (relative to the working folder) and
    /// validates: a scene built in Rust. `origin` names the scene in errors.
    ///
    /// ```
    /// use hopsim::scene::SceneFile;
    ///
    /// # fn main() -> Result<(), hopsim::scene::SceneError> {
    /// let text = r#"Scene(
    ///     hopper: (mass: 2.3, inertia: 0.013, flywheel_inertia: 9.5e-4,
    ///              spike_length: 0.168, spike_angle_deg: 45.0),
    ///     environment: (gravity: 1.0e-4,
    ///                   contact: (stiffness: 1.0e4, damping: 1.0e3, friction: 1.0)),
    ///     maneuver: (flywheel_rpm: 800.0, brake: Impulsive),
    /// )"#;
    /// let scene = SceneFile::from_ron(text, "<text>")?.prepare(&[], "<text>")?;
    /// assert_eq!(scene.name, "scene"); // the default
    /// // A field the schema does not have is an error with its line and column.
    /// let typo = text.replace("gravity", "gravitty");
    /// let err = SceneFile::from_ron(&typo, "<text>").unwrap_err().to_string();
    /// assert!(err.starts_with("<text>:4:"), "{err}");
    /// # Ok(())
    /// # }
    /// ```
    pub fn prepare(self, overrides: &[Override], origin: &str) -> Result<Scene, SceneError> {
        self.prepare_in(Path::new("."), overrides, origin)
    }

    /// [`SceneFile::prepare`] with relative terrain paths resolved against `dir`.
    pub fn prepare_in(
        self,
        dir: &Path,
        overrides: &[Override],
        origin: &str,
    ) -> Result<Scene, SceneError> {
        Scene::build(self, overrides, dir.to_path_buf(), None, origin)
    }
}

impl Scene {
    /// Parses RON text into a [`SceneFile`] (not yet validated: call
    /// [`SceneFile::prepare`]). `origin` names the source in errors.
    pub fn from_ron(text: &str, origin: &str) -> Result<SceneFile, SceneError> {
        SceneFile::from_ron(text, origin)
    }

    /// Reads, overrides, resolves (terrain files) and validates a scene file. A relative
    /// terrain file is read from the scene file's folder.
    ///
    /// ```
    /// use hopsim::scene::{Override, Scene};
    /// use std::path::Path;
    ///
    /// # fn main() -> Result<(), hopsim::scene::SceneError> {
    /// let uphill = Override::parse("environment.slope_deg=15")?;
    /// let scene = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[uphill])?;
    /// assert_eq!(scene.environment.slope_deg, 15.0);
    ///
    /// // Out of range: the error names the field, the value and the allowed range.
    /// let bad = Override::parse("hopper.mass=-1")?;
    /// let err = Scene::load(Path::new("scenes/hedgehog_phobos.ron"), &[bad]).unwrap_err();
    /// assert!(err.to_string().contains("hopper.mass = -1 is out of range: > 0"));
    /// # Ok(())
    /// # }
    /// ```
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Scene, SceneError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: origin.clone(),
            source,
        })?;
        let file = SceneFile::from_ron(&text, &origin)?;
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| ".".into());
        Scene::build(file, overrides, dir, None, &origin)
    }

    /// This scene with `overrides` applied and validated again, the terrain shared when the
    /// overrides leave it as it is. `origin` names the result in errors.
    pub fn with_overrides(
        &self,
        overrides: &[Override],
        origin: &str,
    ) -> Result<Scene, SceneError> {
        Scene::build(
            self.file.clone(),
            overrides,
            self.source_dir.clone(),
            Some(self),
            origin,
        )
    }

    /// `file` (an edited copy of [`Scene::file`]) validated as a scene from this one's folder,
    /// sharing this scene's terrain when `file` keeps it.
    pub fn revise(&self, file: SceneFile, origin: &str) -> Result<Scene, SceneError> {
        Scene::build(file, &[], self.source_dir.clone(), Some(self), origin)
    }

    /// [`Scene::with_overrides`], kept for the callers of the former `Scene::prepare`.
    pub fn prepare(self, overrides: &[Override], origin: &str) -> Result<Scene, SceneError> {
        self.with_overrides(overrides, origin)
    }

    /// The scene file as read (and overridden).
    pub fn file(&self) -> &SceneFile {
        &self.file
    }

    /// The folder relative paths of the scene resolve against.
    pub fn source_dir(&self) -> &Path {
        &self.source_dir
    }

    /// The terrain's checked shape before the tilt.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// m, the terrain-frame x of a generated or heightfield terrain's first and last sample
    /// (from 0; flat at the end heights beyond them); None for a plane or polyline, whose
    /// flat ends are the scene's own.
    pub fn field_extent(&self) -> Option<(f64, f64)> {
        let spacing = match self.environment.terrain {
            Terrain::Generated { spacing, .. } | Terrain::Heightfield { spacing, .. } => spacing,
            _ => return None,
        };
        let last = self.profile.vertices().checked_sub(1)?;
        Some((0.0, last as f64 * spacing))
    }

    /// The ground: the terrain profile tilted by β.
    pub fn ground(&self) -> Ground {
        Ground::new(&self.profile, self.params().slope)
    }

    /// The one constructor: overrides on the file, terrain loaded (or shared with `like` when
    /// its terrain is the same), then every range rule.
    fn build(
        file: SceneFile,
        overrides: &[Override],
        source_dir: PathBuf,
        like: Option<&Scene>,
        origin: &str,
    ) -> Result<Scene, SceneError> {
        let mut file = overrides::apply(file, overrides)?;
        unsign_zeros(&mut file);
        let profile = match like {
            Some(s) if s.file.environment.terrain == file.environment.terrain => s.profile.clone(),
            _ => terrain::load_profile(&file.environment.terrain, &source_dir, origin)?,
        };
        let scene = Scene {
            file,
            source_dir,
            profile,
        };
        validate::validate(&scene, origin)?;
        Ok(scene)
    }
}

/// −0.0 becomes +0.0 in every scalar field, so that no sign of zero reaches an angle
/// (`atan2(0, −0)` is 180°) or an output.
fn unsign_zeros(file: &mut SceneFile) {
    let h = &mut file.hopper;
    let e = &mut file.environment;
    let m = &mut file.maneuver;
    let s = &mut file.simulation;
    let fields = [
        &mut h.mass,
        &mut h.inertia,
        &mut h.flywheel_inertia,
        &mut h.spike_length,
        &mut h.spike_angle_deg,
        &mut e.gravity,
        &mut e.slope_deg,
        &mut e.start_x,
        &mut e.start_velocity.0,
        &mut e.start_velocity.1,
        &mut e.start_angle_deg,
        &mut e.start_rate_radps,
        &mut e.contact.stiffness,
        &mut e.contact.damping,
        &mut e.contact.friction,
        &mut m.flywheel_rpm,
        &mut m.hold_s,
        &mut s.dt,
        &mut s.flight_dt,
        &mut s.rtol,
        &mut s.atol,
        &mut s.max_time,
    ];
    for v in fields {
        // Adding +0.0 maps −0.0 to +0.0 and leaves every other value as it is.
        *v += 0.0;
    }
}
