//! The spikes' length drive (`maneuver.program`'s `Extend`, issue 9): each spike's length l
//! from the centre of mass, driven toward a commanded length by a motor on the spike with a
//! speed limit v and a force limit F along it. The spikes are massless: in flight a change of
//! l is kinematic (the tips move, the body's mass and inertia stay); on the ground the tip's
//! velocity in the contact laws includes l̇ along its spike.
//!
//! The motor: below its force limit it runs at its speed limit (a speed source); at the limit
//! it pushes with F and moves as fast as the load lets it, l̇ within [0, v] toward the command.
//! It is self-locking: the load never drives it backwards (l̇ ≥ 0 extending), and it holds a
//! length wherever it stops. The limit bounds only the push outward: retracting, the load
//! helps, and the drive is a speed source. A massless spike at its limit is in series with
//! its ground contact exactly as a suspended spike's spring is (`suspension.rs`): the tip's
//! axial balance F = a F_n + b F_t with the tip's velocity the body point's plus l̇ u, the same
//! closed-form 2 × 2 block of the contact solve with the spring replaced by the constant F and
//! no damper, l̇ its travel; the speed limit and the lock are an active set (running at v,
//! at the limit, locked at 0), like the cut and the slip. That reuses a block already checked
//! against an independent integration, keeps the 3 × 3 solve and needs no motor state, so it
//! was preferred over a stiff position servo. While a motor is driven the contact step is the
//! implicit one (the active set is a pass of that solve). With a suspension the motor moves
//! the spring's base (the full-extension point): running, the series spring sees the base
//! move at v; at the limit the spring carries F and holds its travel (the tip's axial force is
//! F). The motor's work, the axial load −F·u (F the ground's force on the tip, u the spike's
//! unit axis) times l̇, is the ledger's `spike_work`.

pub(crate) use crate::common::Extension;

/// The share of the commanded length within which a step reaches it.
const ARRIVAL_SLACK: f64 = 1e-9;

/// One spike's motor over a step, as the contact solve takes it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct MotorStep {
    /// m/s, l̇ at the speed limit toward the command (or what reaches it within the step).
    pub bound: f64,
    /// N, the force limit, while it pushes outward (none retracting or idle).
    pub force: Option<f64>,
}

/// The spikes' lengths and their motors' state.
pub(crate) struct SpikeDrive {
    /// m, each spike's length now.
    pub lengths: Vec<f64>,
    /// Each spike's motor over the step being taken.
    pub motors: Vec<MotorStep>,
    /// Whether each spike's step at its bound ends at the commanded length.
    arriving: Vec<bool>,
    /// N, the axial load the motors stalled against (under the current command).
    pub stalled: Option<f64>,
}

impl SpikeDrive {
    /// `spikes` spikes at rest at `length` (m).
    pub fn new(length: f64, spikes: usize) -> SpikeDrive {
        SpikeDrive {
            lengths: vec![length; spikes],
            motors: vec![MotorStep::default(); spikes],
            arriving: vec![false; spikes],
            stalled: None,
        }
    }

    /// Before a step of `h` s under `command`: each motor's bound for the step (the speed
    /// limit, or what reaches the length within the step) and its force limit.
    pub fn begin(&mut self, command: Option<Extension>, h: f64) {
        self.motors.fill(MotorStep::default());
        self.arriving.fill(false);
        let Some(c) = command else {
            self.stalled = None;
            return;
        };
        if self.stalled.is_some() {
            return;
        }
        for ((m, arriving), &l) in self
            .motors
            .iter_mut()
            .zip(&mut self.arriving)
            .zip(&self.lengths)
        {
            let gap = c.length - l;
            if gap == 0.0 {
                continue;
            }
            // Within round-off of the length at the step's end (a step on the arrival mark).
            *arriving = c.speed * h + ARRIVAL_SLACK * c.length >= gap.abs();
            m.bound = if *arriving {
                gap / h
            } else {
                c.speed.copysign(gap)
            };
            m.force = (gap > 0.0).then_some(c.force);
        }
    }

    /// Whether a motor is driven over the step being taken.
    pub fn driven(&self) -> bool {
        self.motors.iter().any(|m| m.bound != 0.0)
    }

    /// After the step of `h` s, each spike's l̇ over it (m/s) and its axial load (N): the
    /// lengths at its end, whether any changed; a stall (no driven spike moved, one held at
    /// its force limit) recorded, the most loaded held spike's length and load returned.
    pub fn finish(
        &mut self,
        command: Option<Extension>,
        h: f64,
        (rates, loads): (&[f64], &[f64]),
    ) -> (bool, Option<(f64, f64)>) {
        let Some(c) = command else {
            return (false, None);
        };
        let mut changed = false;
        let mut held: Option<(f64, f64)> = None;
        for (i, m) in self.motors.iter().enumerate() {
            if m.bound == 0.0 {
                continue;
            }
            let rate = rates[i];
            if self.arriving[i] && rate == m.bound {
                self.lengths[i] = c.length;
            } else {
                self.lengths[i] += rate * h;
            }
            changed |= rate != 0.0;
            if m.force.is_some_and(|f| rate == 0.0 && loads[i] >= f)
                && held.is_none_or(|(_, load)| loads[i] > load)
            {
                held = Some((self.lengths[i], loads[i]));
            }
        }
        let stall = held.filter(|_| !changed);
        if let Some((_, load)) = stall {
            self.stalled = Some(load);
        }
        (changed, stall)
    }

    /// Whether every spike is at the commanded length.
    pub fn reached(&self, command: Option<Extension>) -> bool {
        command.is_some_and(|c| self.lengths.iter().all(|&l| l == c.length))
    }

    /// m, the spikes' mean length (what the program's stance geometry takes).
    pub fn mean(&self) -> f64 {
        self.lengths.iter().sum::<f64>() / self.lengths.len() as f64
    }

    /// s, when the first spike still short of the command reaches it at the speed limit
    /// from `time` (a step mark).
    pub fn arrival(&self, time: f64, command: Option<Extension>) -> Option<f64> {
        let c = command.filter(|_| self.stalled.is_none())?;
        self.lengths
            .iter()
            .filter(|&&l| l != c.length)
            .map(|l| time + (c.length - l).abs() / c.speed)
            .reduce(f64::min)
    }

    /// m: the longest the spikes get under `command`, and how far a tip can move along its
    /// spike (the flight step's bounds).
    pub fn reach(&self, command: Option<Extension>) -> (f64, f64) {
        let longest = self.lengths.iter().copied().fold(0.0, f64::max);
        match command {
            Some(c) if self.stalled.is_none() => {
                let travel = self
                    .lengths
                    .iter()
                    .map(|l| (c.length - l).abs())
                    .fold(0.0, f64::max);
                (longest.max(c.length), travel)
            }
            _ => (longest, 0.0),
        }
    }
}
