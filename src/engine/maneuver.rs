//! The program's place in [`Engine::step`]: the view it is handed after the tracker, and its
//! command applied to the flywheel joint.

use super::brake::BrakePhase;
use super::hopper::HopperState;
use super::righting::Points;
use super::run::Engine;
use super::view::{Command, ProgramView};
use crate::SimError;
use rapier2d_f64::math::Vector;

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
            spike_length: self.drive.mean(),
            extended: self.drive.reached(self.program.extension()),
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
