//! The spikes: each spike's own state in one [`Spike`] — its direction and commanded length,
//! its length motor (`spike_drive.rs`), its suspension's travel (`suspension.rs`) and so its
//! tip — and the drive's command over all of them ([`Spikes`]). A tip's contact with the ground
//! (its stick anchor, its force) is the contacts' point of the same index (`contacts.rs`); the
//! tips' colliders are placed where [`Spikes::tips`] says at each step's start (`hopper.rs`).

#[cfg(test)]
use super::spike_drive::ARRIVAL_SLACK;
use super::spike_drive::{Extension, LengthMotor};
use super::suspension::Suspension;
use crate::scene::SpikeSuspension;
use rapier2d_f64::math::Vector;

/// A body-frame vector of length `l` at angle `a` counterclockwise from the down axis.
pub(crate) fn spike_vector(l: f64, a: f64) -> Vector {
    Vector::new(l * a.sin(), -l * a.cos())
}

/// One spike: its direction, its length motor and, on a suspension, its spring's travel.
pub(crate) struct Spike {
    /// rad, its direction from the body's down axis.
    angle: f64,
    /// m, its tip at full extension (body frame): its length along its direction.
    full: Vector,
    motor: LengthMotor,
    suspension: Option<Suspension>,
}

impl Spike {
    /// m, its tip in the body frame now: at full extension less its suspension's travel.
    pub fn tip(&self) -> Vector {
        match &self.suspension {
            Some(s) => self.full - s.travel() * s.axis(),
            None => self.full,
        }
    }

    pub fn motor(&self) -> &LengthMotor {
        &self.motor
    }

    pub fn motor_mut(&mut self) -> &mut LengthMotor {
        &mut self.motor
    }

    pub fn suspension(&self) -> Option<&Suspension> {
        self.suspension.as_ref()
    }

    pub fn suspension_mut(&mut self) -> Option<&mut Suspension> {
        self.suspension.as_mut()
    }
}

/// The spikes, the stance pair first, and the drive's state under its command.
pub(crate) struct Spikes {
    spikes: Vec<Spike>,
    /// N, the axial load the motors stalled against (under the current command).
    stalled: Option<f64>,
}

impl Spikes {
    /// Spikes at `angles` (rad from the body's down axis), each `length` m long, on the
    /// `suspension` if given with the first (the stance pair) compressed by `travel` (m).
    pub fn new(
        angles: &[f64],
        length: f64,
        suspension: Option<SpikeSuspension>,
        travel: &[f64],
    ) -> Spikes {
        let spikes = angles
            .iter()
            .enumerate()
            .map(|(i, &angle)| {
                let full = spike_vector(length, angle);
                let x = travel.get(i).copied().unwrap_or(0.0);
                Spike {
                    angle,
                    full,
                    motor: LengthMotor::new(length),
                    suspension: suspension.map(|law| Suspension::new(law, full, x)),
                }
            })
            .collect();
        Spikes {
            spikes,
            stalled: None,
        }
    }

    pub fn len(&self) -> usize {
        self.spikes.len()
    }

    pub fn iter(&self) -> impl Iterator<Item = &Spike> {
        self.spikes.iter()
    }

    /// Spike `i` (None: a contact point that is no spike's tip).
    pub fn get(&self, i: usize) -> Option<&Spike> {
        self.spikes.get(i)
    }

    /// Each spike, for the contact solve to move its motor and its travel.
    pub fn spikes_mut(&mut self) -> &mut [Spike] {
        &mut self.spikes
    }

    /// m, spike `i`'s tip in the body frame now ([`Spike::tip`]).
    pub fn tip(&self, i: usize) -> Vector {
        self.spikes[i].tip()
    }

    /// How many spikes are on a suspension (all or none).
    pub fn suspended(&self) -> usize {
        self.spikes
            .iter()
            .filter(|s| s.suspension.is_some())
            .count()
    }

    /// m, each tip in the body frame now ([`Spike::tip`]).
    pub fn tips(&self) -> impl Iterator<Item = Vector> + '_ {
        self.spikes.iter().map(Spike::tip)
    }

    /// m, each tip at full extension (body frame).
    pub fn full_extension(&self) -> impl Iterator<Item = Vector> + '_ {
        self.spikes.iter().map(|s| s.full)
    }

    /// m, each suspended spike's travel x from full extension (empty with rigid spikes).
    pub fn travel(&self) -> Vec<f64> {
        self.spikes
            .iter()
            .filter_map(|s| s.suspension.as_ref().map(Suspension::travel))
            .collect()
    }

    /// J, the suspension springs' energy above full extension.
    pub fn energy(&self) -> f64 {
        if self.suspended() == 0 {
            return 0.0;
        }
        self.spikes
            .iter()
            .filter_map(|s| s.suspension.as_ref().map(Suspension::energy))
            .sum()
    }

    /// Before a step of `h` s under `command`: each motor's bound for the step (the speed
    /// limit, or what reaches the length within the step) and its force limit.
    pub fn begin(&mut self, command: Option<Extension>, h: f64) {
        for s in &mut self.spikes {
            s.motor.idle();
        }
        let Some(c) = command else {
            self.stalled = None;
            return;
        };
        if self.stalled.is_some() {
            return;
        }
        for s in &mut self.spikes {
            s.motor.begin(c, h);
        }
    }

    /// Whether a motor is driven over the step being taken.
    pub fn driven(&self) -> bool {
        self.spikes.iter().any(|s| s.motor.step().bound != 0.0)
    }

    /// After the step of `h` s, the lengths at its end from each motor's l̇ over it (the tips
    /// at full extension with them), whether any changed; a stall (no driven spike moved, one
    /// held at its force limit) recorded, the most loaded held spike's length (m) and load
    /// (N) returned.
    pub fn finish(&mut self, command: Option<Extension>, h: f64) -> (bool, Option<(f64, f64)>) {
        let Some(c) = command else {
            return (false, None);
        };
        let mut changed = false;
        let mut held: Option<(f64, f64)> = None;
        for s in &mut self.spikes {
            let Some(moved) = s.motor.finish(c, h) else {
                continue;
            };
            changed |= moved;
            let (length, load) = (s.motor.length(), s.motor.load());
            if s.motor.held() && held.is_none_or(|(_, most)| load > most) {
                held = Some((length, load));
            }
        }
        if changed {
            for s in &mut self.spikes {
                s.full = spike_vector(s.motor.length(), s.angle);
            }
        }
        let stall = held.filter(|_| !changed);
        if let Some((_, load)) = stall {
            self.stalled = Some(load);
        }
        (changed, stall)
    }

    /// Whether the motors stalled under the current command.
    pub fn stalled(&self) -> bool {
        self.stalled.is_some()
    }

    /// Whether every spike is at the commanded length.
    pub fn reached(&self, command: Option<Extension>) -> bool {
        command.is_some_and(|c| self.lengths().all(|l| l == c.length))
    }

    /// m, each spike's commanded length now.
    fn lengths(&self) -> impl Iterator<Item = f64> + '_ {
        self.spikes.iter().map(|s| s.motor.length())
    }

    /// m, the spikes' mean length (what the program's stance geometry takes).
    pub fn mean(&self) -> f64 {
        self.lengths().sum::<f64>() / self.spikes.len() as f64
    }

    /// s, when the first spike still short of the command reaches it at the speed limit
    /// from `time` (a step mark).
    pub fn arrival(&self, time: f64, command: Option<Extension>) -> Option<f64> {
        let c = command.filter(|_| self.stalled.is_none())?;
        self.lengths()
            .filter(|&l| l != c.length)
            .map(|l| time + (c.length - l).abs() / c.speed)
            .reduce(f64::min)
    }

    /// m: the longest the spikes get under `command`, and how far a tip can move along its
    /// spike (the flight step's bounds).
    pub fn reach(&self, command: Option<Extension>) -> (f64, f64) {
        let longest = self.lengths().fold(0.0, f64::max);
        match command {
            Some(c) if self.stalled.is_none() => {
                let travel = self
                    .lengths()
                    .map(|l| (c.length - l).abs())
                    .fold(0.0, f64::max);
                (longest.max(c.length), travel)
            }
            _ => (longest, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives `spikes` under `command` from `time` as `Engine::step` does with nothing on
    /// the spikes: each step `dt` long or ending on the arrival mark, every motor at its bound
    /// (an unloaded motor is a speed source). The time at which every spike is at the command
    /// and the steps taken.
    fn unloaded(spikes: &mut Spikes, command: Extension, time: f64, dt: f64) -> (f64, usize) {
        let mut time = time;
        let mut steps = 0;
        while !spikes.reached(Some(command)) {
            let mark = spikes.arrival(time, Some(command)).expect("not stalled");
            let h = if time + dt > mark { mark - time } else { dt };
            spikes.begin(Some(command), h);
            for s in spikes.spikes_mut() {
                let bound = s.motor().step().bound;
                s.motor_mut().solved(bound, 0.0, None);
            }
            let (changed, stall) = spikes.finish(Some(command), h);
            assert!(changed && stall.is_none());
            time += h;
            steps += 1;
            assert!(steps < 1_000_000, "never arrives");
        }
        (time, steps)
    }

    const ANGLES: [f64; 4] = [0.7, -0.7, 2.4, -2.4];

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
            let mut spikes = Spikes::new(&ANGLES, from, None, &[]);
            let closed = 0.5 + (to - from).abs() / speed;
            assert_eq!(spikes.arrival(0.5, Some(command)), Some(closed));
            let (time, steps) = unloaded(&mut spikes, command, 0.5, dt);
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
            assert!(spikes.lengths().all(|l| l == to));
            // The tips at full extension moved with the lengths along their directions.
            for (tip, a) in spikes.full_extension().zip(ANGLES) {
                assert!((tip.length() - to).abs() < 1e-15, "{} m", tip.length());
                assert!((tip.x.atan2(-tip.y) - a).abs() < 1e-12);
            }
            // Arrived, no mark is left, and the drive rests.
            assert_eq!(spikes.arrival(time, Some(command)), None);
            spikes.begin(Some(command), dt);
            assert!(!spikes.driven());
        }
    }

    #[test]
    fn the_nearest_spike_sets_the_mark_and_a_stalled_drive_has_none() {
        let command = Extension {
            length: 0.2,
            speed: 0.01,
            force: 5.0,
        };
        let mut spikes = Spikes::new(&ANGLES[..3], 0.168, None, &[]);
        for (s, l) in spikes.spikes_mut().iter_mut().zip([0.168, 0.19, 0.25]) {
            *s.motor_mut() = LengthMotor::new(l);
        }
        // 0.01 m to go at 0.19 m, 0.032 m at 0.168 m, 0.05 m back from 0.25 m: 1 s to the first.
        let mark = spikes.arrival(1.0, Some(command)).expect("driven");
        assert!((mark - 2.0).abs() < 1e-12, "{mark}");
        // Held at the force limit with no spike moving: a stall, then no mark.
        spikes.begin(Some(command), 1e-4);
        for (s, load) in spikes.spikes_mut().iter_mut().zip([10.0, 10.0, 0.0]) {
            s.motor_mut().solved(0.0, load, None);
        }
        let (changed, stall) = spikes.finish(Some(command), 1e-4);
        assert!(!changed);
        assert_eq!(stall, Some((0.168, 10.0)));
        assert!(spikes.stalled());
        assert_eq!(spikes.arrival(1.0, Some(command)), None);
        assert_eq!(spikes.arrival(1.0, None), None);
    }
}
