//! The spikes' length drive (`maneuver.program`'s `Extend`; the book's landing-gear chapter): each spike's length l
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

use super::contact::TipForce;
use super::suspension::{Friction, Laws, Row, factors, ground_rows, series};
pub(crate) use crate::common::Extension;
use glam::DVec2;
use rapier2d_f64::math::Vector;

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
        rates: &[f64],
        loads: &[f64],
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

/// A spike's motor in a step's contact solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Drive {
    /// At this rate (m/s): its bound, or 0 locked.
    Run(f64),
    /// Pushing with its force limit (N), its rate from the tip's series balance.
    Limit(f64),
}

/// The motors over one contact solve: each point's motor state and its spike's row (the
/// world axis; a body part's and an idle motor's unused).
pub(crate) struct MotorSolve<'a> {
    motors: &'a [MotorStep],
    state: Vec<Drive>,
    rows: Vec<Row>,
}

impl<'a> MotorSolve<'a> {
    /// The `motors` over a step of `h` s on ground springs `k` (N/m) for `points` contact
    /// points, tip i's spike along `axis(i)` (world) and loaded if `loaded(i)`: a motor starts
    /// as it ended the last step (`last`; a lock would otherwise be broken by a pass at its
    /// bound, one that slides its tip), a newly loaded one at its limit.
    pub fn new(
        motors: &'a [MotorStep],
        last: &[Option<Drive>],
        points: usize,
        loaded: &dyn Fn(usize) -> bool,
        axis: &dyn Fn(usize) -> Vector,
        k: f64,
        h: f64,
    ) -> MotorSolve<'a> {
        let state = (0..points)
            .map(|i| match motors.get(i) {
                Some(&MotorStep {
                    bound,
                    force: Some(force),
                }) => match last[i] {
                    Some(Drive::Run(0.0)) => Drive::Run(0.0),
                    Some(Drive::Run(_)) => Drive::Run(bound),
                    Some(Drive::Limit(_)) => Drive::Limit(force),
                    None if loaded(i) => Drive::Limit(force),
                    None => Drive::Run(bound),
                },
                m => Drive::Run(m.map_or(0.0, |m| m.bound)),
            })
            .collect();
        let rows = (0..points)
            .map(|i| Row {
                stiffness: k,
                axis: match motors.get(i) {
                    Some(m) if m.bound != 0.0 => axis(i),
                    _ => Vector::ZERO,
                },
                h,
            })
            .collect();
        MotorSolve {
            motors,
            state,
            rows,
        }
    }

    /// The solve's extra passes the force limits may take.
    pub fn passes(&self) -> usize {
        2 * self.motors.iter().filter(|m| m.force.is_some()).count()
    }

    /// m/s, point `i`'s velocity along its spike (world) while its motor runs.
    pub fn running(&self, i: usize) -> Vector {
        match self.state[i] {
            Drive::Run(r) if r != 0.0 => r * self.rows[i].axis,
            _ => Vector::ZERO,
        }
    }

    /// m/s, point `i`'s velocity along its spike (world) at `rate` (exactly zero at 0).
    pub fn driven(&self, i: usize, rate: f64) -> Vector {
        if rate != 0.0 {
            rate * self.rows[i].axis
        } else {
            Vector::ZERO
        }
    }

    /// Whether point `i`'s motor is at its force limit.
    pub fn limited(&self, i: usize) -> bool {
        matches!(self.state[i], Drive::Limit(_))
    }

    /// At its force limit, tip `i`'s laws under `friction`: the series block with the constant
    /// force in place of the spring, undamped.
    pub fn laws(&self, i: usize, f: &TipForce, friction: Friction) -> Option<Laws> {
        let Drive::Limit(force) = self.state[i] else {
            return None;
        };
        let row = &self.rows[i];
        Some(series(
            ground_rows(f, row, friction),
            factors(f, row),
            force,
            0.0,
        ))
    }

    /// m/s, l̇ = −ẋ at the limit from the tip's balance w·F = force with F = E − G (v_b + w ẋ),
    /// `v_b` the body point's velocity along (n, t) (infinite where the ground gives no axial
    /// load: the motor runs at its bound).
    fn rate_at_limit(&self, i: usize, f: &TipForce, friction: Friction, v_b: DVec2) -> f64 {
        let Drive::Limit(force) = self.state[i] else {
            return 0.0;
        };
        let row = &self.rows[i];
        let ((e, g), w) = (ground_rows(f, row, friction), factors(f, row));
        let d_all = w.dot(g * w);
        if d_all > 0.0 {
            (w.dot(e - g * v_b) - force) / -d_all
        } else {
            f64::INFINITY
        }
    }

    /// N, tip `i`'s axial load under the impulses `p` (N·s, normal and tangential).
    fn load(&self, i: usize, f: &TipForce, p: DVec2) -> f64 {
        factors(f, &self.rows[i]).dot(p) / self.rows[i].h
    }

    /// After a pass (its friction settled) under the impulses `p` and the body point's
    /// velocity `v_b`: tip `i`'s motor at its bound while the axial load is under the force
    /// limit, at the limit while its rate is within [0, bound], else locked at 0. Whether it
    /// changed.
    pub fn update(
        &mut self,
        i: usize,
        f: &TipForce,
        friction: Friction,
        p: DVec2,
        v_b: DVec2,
    ) -> bool {
        let Some((bound, force)) = self.motors.get(i).and_then(|m| Some((m.bound, m.force?)))
        else {
            return false;
        };
        let axial = self.load(i, f, p);
        let next = match self.state[i] {
            _ if p.x <= 0.0 => Drive::Run(bound),
            Drive::Run(r) if (r == bound) == (axial > force) => Drive::Limit(force),
            Drive::Run(r) => Drive::Run(r),
            Drive::Limit(_) => match self.rate_at_limit(i, f, friction, v_b) {
                rate if rate > bound => Drive::Run(bound),
                rate if rate < 0.0 => Drive::Run(0.0),
                _ => Drive::Limit(force),
            },
        };
        let changed = next != self.state[i];
        self.state[i] = next;
        changed
    }

    /// Tip `i`'s motor over the step, `friction` its final law (None: cut) under the impulses
    /// `p` and `v_b`: its rate l̇ (m/s), its axial load (N) and its state to start the next
    /// step from (None: idle).
    pub fn finish(
        &self,
        i: usize,
        f: &TipForce,
        friction: Option<Friction>,
        p: DVec2,
        v_b: DVec2,
    ) -> (f64, f64, Option<Drive>) {
        let m = self.motors[i];
        let rate = match (self.state[i], friction) {
            (Drive::Limit(_), Some(friction)) if p.x > 0.0 => {
                self.rate_at_limit(i, f, friction, v_b).clamp(0.0, m.bound)
            }
            (Drive::Limit(_), _) => m.bound,
            (Drive::Run(r), _) => r,
        };
        if m.bound == 0.0 {
            return (rate, 0.0, None);
        }
        (rate, self.load(i, f, p), Some(self.state[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives `drive` under `command` from `time` as `Engine::step` does with nothing on the
    /// spikes: each step `dt` long or ending on the arrival mark, every motor at its bound
    /// (an unloaded motor is a speed source). The time at which every spike is at the command
    /// and the steps taken.
    fn unloaded(drive: &mut SpikeDrive, command: Extension, time: f64, dt: f64) -> (f64, usize) {
        let mut time = time;
        let mut steps = 0;
        while !drive.reached(Some(command)) {
            let mark = drive.arrival(time, Some(command)).expect("not stalled");
            let h = if time + dt > mark { mark - time } else { dt };
            drive.begin(Some(command), h);
            let rates: Vec<f64> = drive.motors.iter().map(|m| m.bound).collect();
            let loads = vec![0.0; rates.len()];
            let (changed, stall) = drive.finish(Some(command), h, &rates, &loads);
            assert!(changed && stall.is_none());
            time += h;
            steps += 1;
            assert!(steps < 1_000_000, "never arrives");
        }
        (time, steps)
    }

    #[test]
    fn an_unloaded_extension_arrives_after_its_travel_over_its_speed() {
        let dt = 1e-4;
        for (from, to, speed) in [
            (0.168, 0.226, 0.02),
            (0.168, 0.3, 0.5),
            (0.226, 0.168, 0.013),
        ] {
            let command = Extension {
                length: to,
                speed,
                force: 50.0,
            };
            let mut drive = SpikeDrive::new(from, 4);
            let closed = 0.5 + (to - from).abs() / speed;
            assert_eq!(drive.arrival(0.5, Some(command)), Some(closed));
            let (time, steps) = unloaded(&mut drive, command, 0.5, dt);
            // The last step lands on the mark, or arrives early within the drive's slack for
            // round-off in the lengths (ARRIVAL_SLACK of the length, at the speed): measured
            // 3e-11 s early at most, against 6e-10 s to 1.3e-8 s of slack; a step early or
            // late is 1e-4 s.
            let slack = ARRIVAL_SLACK * to / speed + 1e-12;
            assert!(
                (time - closed).abs() < slack,
                "{from} → {to} m at {speed} m/s: at {time} s, closed form {closed} s"
            );
            assert_eq!(steps, ((closed - 0.5) / dt).ceil() as usize);
            assert!(drive.lengths.iter().all(|&l| l == to));
            // Arrived, no mark is left, and the drive rests.
            assert_eq!(drive.arrival(time, Some(command)), None);
            drive.begin(Some(command), dt);
            assert!(!drive.driven());
        }
    }

    #[test]
    fn the_nearest_spike_sets_the_mark_and_a_stalled_drive_has_none() {
        let command = Extension {
            length: 0.2,
            speed: 0.01,
            force: 5.0,
        };
        let mut drive = SpikeDrive::new(0.168, 3);
        drive.lengths = vec![0.168, 0.19, 0.25];
        // 0.01 m to go at 0.19 m, 0.032 m at 0.168 m, 0.05 m back from 0.25 m: 1 s to the first.
        let mark = drive.arrival(1.0, Some(command)).expect("driven");
        assert!((mark - 2.0).abs() < 1e-12, "{mark}");
        // Held at the force limit with no spike moving: a stall, then no mark.
        drive.begin(Some(command), 1e-4);
        let loads = [10.0, 10.0, 0.0];
        let rates = [0.0, 0.0, 0.0];
        let (changed, stall) = drive.finish(Some(command), 1e-4, &rates, &loads);
        assert!(!changed);
        assert!(stall.is_some());
        assert_eq!(drive.arrival(1.0, Some(command)), None);
        assert_eq!(drive.arrival(1.0, None), None);
    }
}
