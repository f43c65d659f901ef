//! The spikes' length drive (`maneuver.program`'s `Extend`, issue 9): every spike's length l
//! from the centre of mass, driven toward a commanded length at up to a speed by a motor on
//! each spike whose axial force is limited. The spikes are massless: in flight a change of l
//! is kinematic (the tips move, the body's mass and inertia stay); on the ground the tip's
//! velocity in the contact laws includes l̇ along its spike, and the motor's work, its axial
//! load −F·u (F the ground's force on the tip, u the spike's unit axis) times l̇, is the
//! ledger's `spike_work`. The drive is self-locking: stopped or stalled, a spike holds its
//! length whatever the load.

use super::contacts::Contacts;
use super::hopper::HopperBody;
pub(crate) use crate::common::Extension;
use rapier2d_f64::math::Vector;

/// The share of the commanded length within which a step reaches it.
const ARRIVAL_SLACK: f64 = 1e-9;

/// The spikes' common length and its rate over the step being taken.
pub(crate) struct SpikeDrive {
    /// m, every spike's length now.
    pub length: f64,
    /// m/s, l̇ over the step being taken.
    pub rate: f64,
    /// Whether the step being taken ends at the commanded length.
    arriving: bool,
    /// N, the axial load the motor stalled against (under the current command).
    pub stalled: Option<f64>,
}

impl SpikeDrive {
    /// At rest at `length` (m).
    pub fn new(length: f64) -> SpikeDrive {
        SpikeDrive {
            length,
            rate: 0.0,
            arriving: false,
            stalled: None,
        }
    }

    /// Before a step of `h` s under `command` with `load` (N) the largest spike's axial load
    /// now: l̇ for the step, the speed limit or what reaches the length within the step; the
    /// load (Some) if the motor stalls against it now (load above the force limit).
    pub fn begin(&mut self, command: Option<Extension>, h: f64, load: f64) -> Option<f64> {
        self.rate = 0.0;
        self.arriving = false;
        let Some(c) = command else {
            self.stalled = None;
            return None;
        };
        let gap = c.length - self.length;
        if self.stalled.is_some() || gap == 0.0 {
            return None;
        }
        if load > c.force {
            self.stalled = Some(load);
            return self.stalled;
        }
        // Within round-off of the length at the step's end (a step on the arrival mark).
        self.arriving = c.speed * h + ARRIVAL_SLACK * c.length >= gap.abs();
        self.rate = if self.arriving {
            gap / h
        } else {
            c.speed.copysign(gap)
        };
        None
    }

    /// After the step of `h` s: the length at its end; whether it changed.
    pub fn finish(&mut self, command: Option<Extension>, h: f64) -> bool {
        match command {
            Some(c) if self.arriving => self.length = c.length,
            _ if self.rate != 0.0 => self.length += self.rate * h,
            _ => return false,
        }
        true
    }

    /// s, when the commanded length is reached at the speed limit from `time` (a step mark).
    pub fn arrival(&self, time: f64, command: Option<Extension>) -> Option<f64> {
        command
            .filter(|c| self.stalled.is_none() && c.length != self.length)
            .map(|c| time + (c.length - self.length).abs() / c.speed)
    }

    /// m: the longest the spikes get under `command`, and how far a tip can move along its
    /// spike (the flight step's bounds).
    pub fn reach(&self, command: Option<Extension>) -> (f64, f64) {
        match command {
            Some(c) if self.stalled.is_none() => {
                (self.length.max(c.length), (c.length - self.length).abs())
            }
            _ => (self.length, 0.0),
        }
    }
}

/// N, the largest axial load −F·u on a rigid tip's spike (u its unit axis) from its contact
/// springs at the latest evaluation, F = K δ n − k_t s t: what a spike's length motor must
/// hold (the dampers' part, a rate's, is left out).
pub(crate) fn axial_load(contacts: &Contacts, hopper: &HopperBody) -> f64 {
    let (k, k_t) = (
        contacts.model.stiffness,
        contacts.model.tangential_stiffness,
    );
    let centre = hopper.world_point(Vector::ZERO);
    hopper
        .tips()
        .iter()
        .zip(contacts.forces())
        .map(|(tip, f)| {
            let (n, t) = (f.direction, Vector::new(f.direction.y, -f.direction.x));
            let spring = k * f.depth * n - k_t * f.stretch * t;
            -spring.dot(hopper.world_point(tip.normalize()) - centre)
        })
        .fold(0.0, f64::max)
}
