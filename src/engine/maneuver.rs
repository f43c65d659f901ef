//! The program's place in [`Engine::step`]: the view it is handed after the tracker, and its
//! command applied to the flywheel joint.

use super::brake::BrakePhase;
use super::hopper::HopperState;
use super::righting::Points;
use super::run::Engine;
use super::terrain::Ground;
use crate::SimError;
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
    /// m, every spike's length now, and whether its drive has stalled.
    pub spike_length: f64,
    pub spike_stalled: bool,
}

impl Engine {
    /// The program's turn after a step of `h` s that ended in `s`.
    pub(super) fn program_step(&mut self, s: &HopperState, h: f64) -> Result<(), SimError> {
        if !self.program.is_active() {
            return Ok(());
        }
        let tips: Vec<Vector> = self
            .hopper
            .tips()
            .iter()
            .map(|&t| self.hopper.world_point(t))
            .collect();
        let contact = self.contacts.summary();
        let view = ProgramView {
            time: self.time,
            h,
            state: s,
            in_contact: contact.in_contact,
            lowest: contact.lowest,
            phase: self.brake.phase,
            tips: &tips,
            ground: &self.ground,
            points: Points {
                parts: self.contacts.parts(),
                gaps: self.contacts.gaps(),
            },
            motor_work: self.ledger.motor_work,
            spike_length: self.drive.length,
            spike_stalled: self.drive.stalled.is_some(),
        };
        match self.program.update(&view, &mut self.events)? {
            Some(Command::Phase(phase)) => self.brake.set(phase, &mut self.hopper),
            Some(Command::Engage(brake)) => {
                let event = self.brake.engage_with(
                    brake,
                    self.time,
                    (s, &mut self.hopper),
                    &mut self.ledger,
                );
                self.events.push(event);
            }
            None => {}
        }
        Ok(())
    }

    /// Whether the program's attitude controller acts: flight steps then at most its period.
    pub(super) fn controlled_flight(&self) -> bool {
        self.program.controlling()
            && matches!(
                self.brake.phase,
                BrakePhase::Motor(_) | BrakePhase::Locked | BrakePhase::Free
            )
    }
}
