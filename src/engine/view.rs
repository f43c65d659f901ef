//! What the maneuver program (`control.rs`) sees of a step and what it answers: its view,
//! built by `maneuver.rs` after the tracker, and its command on the flywheel joint.

use super::brake::BrakePhase;
use super::hopper::HopperState;
use super::righting::Points;
use super::terrain::Ground;
use crate::scene::Brake;
use rapier2d_f64::math::Vector;

/// What the engine does to the flywheel joint for the program.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Command {
    /// Set the joint's phase (a motor torque, free, locked).
    Phase(BrakePhase),
    /// Engage this brake.
    Engage(Brake),
}

/// One step as the program sees it.
pub(crate) struct ProgramView<'a> {
    /// s, the step's end and its length.
    pub time: f64,
    pub h: f64,
    pub state: &'a HopperState,
    /// Whether a tip is in the ground, and the lowest tip's height above it (m).
    pub in_contact: bool,
    pub lowest: f64,
    pub phase: BrakePhase,
    /// The tips in world axes (stance pair first).
    pub tips: &'a [Vector],
    pub ground: &'a Ground,
    /// Every contact point (tips first), with its distance to the ground.
    pub points: Points<'a>,
    /// J, the motor's work so far.
    pub motor_work: f64,
    /// m, the spikes' mean length now; whether every spike is at an `Extend`'s length, and
    /// whether its drive has stalled.
    pub spike_length: f64,
    pub extended: bool,
    pub spike_stalled: bool,
}
