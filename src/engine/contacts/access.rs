//! The contacts' setters for the spike drive (`spike_drive.rs`).

use super::Contacts;
use crate::engine::hopper::HopperBody;
use crate::engine::spike_drive::MotorStep;
use rapier2d_f64::math::Vector;

impl Contacts {
    /// The spikes at full extension at `tips` (body frame, `spike_drive.rs`): a rigid tip
    /// there, a suspended one's spring base; the shafts to the tips.
    pub fn set_tips(&mut self, tips: &[Vector]) {
        match &mut self.suspension {
            Some(s) => {
                s.set_rest(tips);
                for (i, point) in self.tip_points.iter_mut().enumerate() {
                    *point = s.point(i);
                }
            }
            None => self.tip_points.copy_from_slice(tips),
        }
        if let Some(body) = &mut self.body {
            body.set_tips(&self.tip_points);
        }
    }

    /// The spikes' length motors over the next step.
    pub fn set_drive(&mut self, motors: &[MotorStep]) {
        self.motors.copy_from_slice(motors);
    }

    /// m/s and N, each spike's l̇ over the last step and its axial load (`spike_drive.rs`).
    pub fn drive(&self) -> (&[f64], &[f64]) {
        (&self.rates, &self.loads)
    }

    /// Tip `i`'s spike's outward unit axis (world).
    pub(super) fn spike_axis(&self, hopper: &HopperBody, i: usize) -> Vector {
        hopper.world_point(self.tip_points[i].normalize()) - hopper.world_point(Vector::ZERO)
    }

    /// m/s, tip `i`'s velocity along its spike (world) from its length motor over the last
    /// step.
    pub(super) fn extending(&self, hopper: &HopperBody, i: usize) -> Vector {
        match self.rates.get(i) {
            Some(&rate) if rate != 0.0 => rate * self.spike_axis(hopper, i),
            _ => Vector::ZERO,
        }
    }
}
