//! What a self-right reads (the book's control chapter): the rest pose from the points near the ground, the
//! contact it rolls over, and the motor torque statics asks for that.
//!
//! The rest poses of spikes of length l at directions a_k with a disk body of radius
//! r < l about the centre of mass, on flat ground: the disk touches only when every tip is at
//! or above the ground, l cos φ_k ≤ r for each spike's angle φ_k from the vertical, which
//! needs a gap between neighbouring spikes wider than 2 arccos(r / l). The Rhombus's gaps are
//! 2α and 180° − 2α: at α = 45° (the Hedgehog) and r = 0.55 l (the paper's disk) there is none
//! (2 arccos 0.55 = 113°), so it rests on pairs only, all hop stances; at α = 30° the 120° gap
//! holds the disk: its wide pair (centre of mass at l cos 60° = 0.5 l < r) is gone, and the
//! rover rests on the disk alone (the gap's middle within 3.4° of straight down: every tip
//! clear) or on the disk and one tip (56.6° from the vertical), which carries nothing in statics (the weight's line passes through the disk's
//! contact) but stops the roll. On a slope the disk rolls down onto a tip; on uneven ground a
//! shaft or the disk can rest on a boulder beside tips.

use crate::{ContactPart, RestPose, SimError};
use rapier2d_f64::math::Vector;
use std::f64::consts::TAU;

/// A point within this many spike lengths of the ground touches it (at rest a point sinks
/// m g / K ≈ 1e-5 l on Phobos).
pub(super) const TOUCH: f64 = 1e-3;

/// The contact points as a self-right reads them: each point's part and its distance to the
/// ground (m) and world position (tips first, in the order of the spikes' directions).
#[derive(Clone, Copy)]
pub(crate) struct Points<'a> {
    pub parts: &'a [ContactPart],
    pub gaps: &'a [(f64, Vector)],
}

impl Points<'_> {
    /// The touching points: part, world position and, for a tip, its spike's index.
    fn touching(&self, l: f64) -> impl Iterator<Item = (ContactPart, Vector, usize)> + '_ {
        self.parts
            .iter()
            .zip(self.gaps)
            .enumerate()
            .filter(move |(_, (_, (d, _)))| *d < TOUCH * l)
            .map(|(i, (part, (_, at)))| (*part, *at, i))
    }

    /// World positions of the touching tips.
    pub fn tips(&self, l: f64) -> impl Iterator<Item = Vector> + '_ {
        self.touching(l)
            .filter(|(part, ..)| *part == ContactPart::Tip)
            .map(|(_, at, _)| at)
    }

    /// Whether a point farther than a tenth of `l` from `pivot` (world, m) touches.
    pub fn beside(&self, pivot: Vector, l: f64) -> bool {
        self.touching(l)
            .any(|(_, at, _)| (at - pivot).length() > 0.1 * l)
    }

    /// The touching disk's lowest point.
    pub fn disk(&self, l: f64) -> Option<Vector> {
        self.touching(l)
            .find(|(part, ..)| *part == ContactPart::Body)
            .map(|(_, at, _)| at)
    }

    /// What the rover rests on, with spikes at `spikes` (rad, body frame), the stance pair
    /// 2`alpha` wide, of length `l` (m); None when nothing touches.
    pub fn rest_pose(&self, spikes: &[f64], alpha: f64, l: f64) -> Option<RestPose> {
        let tips: Vec<f64> = self
            .touching(l)
            .filter(|(part, ..)| *part == ContactPart::Tip)
            .filter_map(|(.., i)| spikes.get(i).copied())
            .collect();
        let body = self.touching(l).any(|(part, ..)| part != ContactPart::Tip);
        match (&tips[..], body) {
            ([], false) => None,
            ([], true) => Some(RestPose::Body),
            (_, true) => Some(RestPose::SpikeBody),
            (&[a, b], false) => {
                let gap = (a - b).rem_euclid(TAU);
                let stance = (gap.min(TAU - gap) - 2.0 * alpha).abs() < 1e-6;
                Some(if stance {
                    RestPose::Stance
                } else {
                    RestPose::Pair
                })
            }
            _ => Some(RestPose::Pair),
        }
    }
}

/// How a self-right leaves a rest pose.
pub(super) enum Way {
    /// Roll the disk forward until a tip touches (the body alone).
    Disk,
    /// Over a touching tip (world, m): a tip and the body.
    Over { tip: Vector, forward: bool },
    /// Tumble forward over the foremost stance tip (tips alone).
    Tumble,
}

impl Points<'_> {
    /// The way off `pose` with the centre of mass at `centre` (m): off a tip and the body over
    /// the foremost tip if it is ahead of the centre of mass, else backward over the rearmost.
    pub fn way(&self, pose: Option<RestPose>, centre: Vector, l: f64) -> Way {
        let over = |forward| {
            self.ahead(centre, forward, l)
                .map(|tip| Way::Over { tip, forward })
        };
        match pose {
            Some(RestPose::Body) => Way::Disk,
            Some(RestPose::SpikeBody) => over(true).or_else(|| over(false)).unwrap_or(Way::Tumble),
            _ => Way::Tumble,
        }
    }

    /// The touching tip farthest ahead of `centre` (m) towards +x (`forward`) or −x.
    pub fn ahead(&self, centre: Vector, forward: bool, l: f64) -> Option<Vector> {
        let key = |t: &Vector| {
            if forward {
                t.x - centre.x
            } else {
                centre.x - t.x
            }
        };
        self.tips(l)
            .filter(|t| key(t) > 0.0)
            .max_by(|a, b| key(a).total_cmp(&key(b)))
    }
}

/// An error unless a motor of `max_torque` (N·m) beats the `needed` (N·m) at `time_s`, off a
/// `resting` tip (one the body rests beside) or a stance tip.
pub(super) fn motor_can_tip(
    max_torque: f64,
    needed: f64,
    resting: bool,
    time_s: f64,
) -> Result<(), SimError> {
    if max_torque > needed {
        return Ok(());
    }
    Err(SimError::Maneuver {
        time_s,
        reason: format!(
            "the motor's {} N·m (maneuver.motor.max_torque) cannot tip the body over its {} \
             tip: that takes more than m g × lever = {needed:.6e} N·m",
            crate::common::short(max_torque),
            if resting { "resting" } else { "stance" }
        ),
    })
}

/// N·m, the motor torque that turns a body of weight `weight` (N) about `pivot` (world, m)
/// against gravity all the way over it from its centre of mass at `centre`: weight × the
/// largest lever on the way up, the horizontal offset (or the whole distance when the centre
/// of mass starts below the pivot and passes level with it). Gravity is vertical whatever
/// the slope, so the lever is along world x.
pub(super) fn tipping_torque(weight: f64, centre: Vector, pivot: Vector) -> f64 {
    let r = centre - pivot;
    let lever = if r.y >= 0.0 { r.x.abs() } else { r.length() };
    weight * lever
}
