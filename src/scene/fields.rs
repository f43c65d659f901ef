//! The scene's numeric fields by dotted path, set in place: a sweep case or a Monte Carlo
//! sample changes one or two numbers, and taking the whole file through JSON for that cost
//! more than the model on the analytic path. Any other override (an enum, a list, a path
//! through a variant that is not the active one) goes through the JSON route in `overrides`,
//! which gives the same result (a unit test there checks every path listed here).

use super::{Brake, SceneFile, Terrain};

/// A numeric field of a scene, borrowed for writing.
pub(super) enum Slot<'a> {
    /// A plain number.
    Number(&'a mut f64),
    /// A number that may be `None` (a bare number sets `Some(x)`, as the JSON route does).
    Optional(&'a mut Option<f64>),
    /// An exact integer (a terrain seed): only an integer literal sets it.
    Integer(&'a mut u64),
}

/// The numeric field at `path`, if `path` names one in `file` as it is now (a variant's field
/// only when that variant is active).
pub(super) fn slot<'a>(file: &'a mut SceneFile, path: &str) -> Option<Slot<'a>> {
    use Slot::{Number, Optional};
    let (section, rest) = path.split_once('.')?;
    Some(match (section, rest) {
        ("hopper", "mass") => Number(&mut file.hopper.mass),
        ("hopper", "inertia") => Number(&mut file.hopper.inertia),
        ("hopper", "flywheel_inertia") => Number(&mut file.hopper.flywheel_inertia),
        ("hopper", "spike_length") => Number(&mut file.hopper.spike_length),
        ("hopper", "spike_angle_deg") => Number(&mut file.hopper.spike_angle_deg),
        ("hopper", "body_radius") => Optional(&mut file.hopper.body_radius),
        ("environment", "gravity") => Number(&mut file.environment.gravity),
        ("environment", "slope_deg") => Number(&mut file.environment.slope_deg),
        ("environment", "start_x") => Number(&mut file.environment.start_x),
        ("environment", "start_height") => Optional(&mut file.environment.start_height),
        ("environment", "start_velocity.0") => Number(&mut file.environment.start_velocity.0),
        ("environment", "start_velocity.1") => Number(&mut file.environment.start_velocity.1),
        ("environment", "start_angle_deg") => Number(&mut file.environment.start_angle_deg),
        ("environment", "start_rate_radps") => Number(&mut file.environment.start_rate_radps),
        ("environment", "contact.stiffness") => Number(&mut file.environment.contact.stiffness),
        ("environment", "contact.damping") => Number(&mut file.environment.contact.damping),
        ("environment", "contact.friction") => Number(&mut file.environment.contact.friction),
        ("environment", "contact.restitution") => {
            Optional(&mut file.environment.contact.restitution)
        }
        ("environment", terrain) => return terrain_slot(&mut file.environment.terrain, terrain),
        ("maneuver", "flywheel_rpm") => Number(&mut file.maneuver.flywheel_rpm),
        ("maneuver", "spin_up") => Optional(&mut file.maneuver.spin_up),
        ("maneuver", "hold_s") => Number(&mut file.maneuver.hold_s),
        ("maneuver", "motor.max_torque") => Optional(&mut file.maneuver.motor.max_torque),
        ("maneuver", "motor.max_rpm") => Optional(&mut file.maneuver.motor.max_rpm),
        ("maneuver", "motor.max_power") => Optional(&mut file.maneuver.motor.max_power),
        ("maneuver", "brake.torque") => match &mut file.maneuver.brake {
            Brake::Constant { torque } => Number(torque),
            Brake::Impulsive => return None,
        },
        ("simulation", "initial_penetration") => Optional(&mut file.simulation.initial_penetration),
        ("simulation", "dt") => Number(&mut file.simulation.dt),
        ("simulation", "flight_dt") => Number(&mut file.simulation.flight_dt),
        ("simulation", "rtol") => Number(&mut file.simulation.rtol),
        ("simulation", "atol") => Number(&mut file.simulation.atol),
        ("simulation", "output_interval") => Optional(&mut file.simulation.output_interval),
        ("simulation", "max_time") => Number(&mut file.simulation.max_time),
        _ => return None,
    })
}

/// `terrain.…` of a generated terrain (its length, spacing, seed and its parameters); a
/// heightfield's spacing.
fn terrain_slot<'a>(terrain: &'a mut Terrain, path: &str) -> Option<Slot<'a>> {
    use Slot::{Integer, Number};
    let field = path.strip_prefix("terrain.")?;
    Some(match terrain {
        Terrain::Heightfield { spacing, .. } if field == "spacing" => Number(spacing),
        Terrain::Generated {
            length,
            spacing,
            seed,
            roughness,
            boulders,
        } => match field {
            "length" => Number(length),
            "spacing" => Number(spacing),
            "seed" => Integer(seed),
            "roughness.rms" => Number(&mut roughness.as_mut()?.rms),
            "roughness.correlation" => Number(&mut roughness.as_mut()?.correlation),
            "roughness.hurst" => Number(&mut roughness.as_mut()?.hurst),
            "boulders.density" => Number(&mut boulders.as_mut()?.density),
            "boulders.d_min" => Number(&mut boulders.as_mut()?.d_min),
            "boulders.d_max" => Number(&mut boulders.as_mut()?.d_max),
            "boulders.exponent" => Number(&mut boulders.as_mut()?.exponent),
            _ => return None,
        },
        _ => return None,
    })
}
