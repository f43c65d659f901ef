//! The program's place in [`Engine::step`]: the view it is handed after the tracker, and its
//! command applied to the flywheel joint.

use super::Engine;
use crate::engine::brake::BrakePhase;
use crate::engine::control::{Command, ProgramView};
use crate::engine::hopper::HopperState;
use crate::engine::righting::Points;
use crate::engine::spike_drive::Extension;
use crate::engine::stepper::Stepper;
use crate::scene::Params;
use crate::{Event, EventKind, SimError};
use rapier2d_f64::math::Vector;

impl Engine {
    /// The program's turn after a step of `h` s that ended in `s`.
    pub(super) fn program_step(&mut self, s: &HopperState, h: f64) -> Result<(), SimError> {
        if !self.program.is_active() {
            return Ok(());
        }
        let tips: Vec<Vector> = self
            .spikes
            .full_extension()
            .map(|t| self.hopper.world_point(t))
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
            spike_length: self.spikes.mean(),
            extended: self.spikes.reached(self.program.extension()),
            spike_stalled: self.spikes.stalled(),
        };
        match self.program.update(&view, &mut self.events)? {
            Some(Command::Phase(phase)) => self.brake.set(phase, &mut self.hopper),
            Some(Command::Engage(brake)) => {
                let event =
                    self.brake
                        .engage_with(brake, self.time, s, &mut self.hopper, &mut self.ledger);
                self.events.push(event);
            }
            None => {}
        }
        Ok(())
    }

    /// After the contact solve of a step of `h` s under the length `command`: the spikes'
    /// lengths moved by their rates (the tips, the springs' bases, the shafts and the contact
    /// step's cap with them) and a stall's event.
    pub(super) fn finish_drive(&mut self, command: Option<Extension>, h: f64) {
        let (changed, stall) = self.spikes.finish(command, h);
        if changed {
            self.contacts.place_shafts(&self.spikes);
            // The contact step's cap follows the longest spike's tip (its effective mass).
            let p = Params {
                spike_length: self.spikes.reach(None).0,
                ..self.p
            };
            let cap = Stepper::contact_cap(self.contacts.model.stiffness, p.tip_effective_mass());
            self.stepper.set_cap(cap);
        }
        if let Some((length, load)) = stall {
            self.events.push(Event {
                time_s: self.time,
                kind: EventKind::SpikeStalled {
                    length,
                    load,
                    force: command.map_or(0.0, |e| e.force),
                },
            });
        }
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
