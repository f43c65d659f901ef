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
pub(crate) const ARRIVAL_SLACK: f64 = 1e-9;

/// One spike's motor over a step, as the contact solve takes it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct MotorStep {
    /// m/s, l̇ at the speed limit toward the command (or what reaches it within the step).
    pub bound: f64,
    /// N, the force limit, while it pushes outward (none retracting or idle).
    pub force: Option<f64>,
}

/// One spike's length and its motor's state between steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LengthMotor {
    /// m, the spike's length now.
    length: f64,
    /// The motor over the step being taken.
    step: MotorStep,
    /// Whether the step at its bound ends at the commanded length.
    arriving: bool,
    /// Its state at the last step's end (None: not driven), where the next starts.
    state: Option<Drive>,
    /// m/s and N, l̇ over the last step and the spike's axial load.
    rate: f64,
    load: f64,
}

impl LengthMotor {
    /// A spike at rest at `length` (m).
    pub fn new(length: f64) -> LengthMotor {
        LengthMotor {
            length,
            step: MotorStep::default(),
            arriving: false,
            state: None,
            rate: 0.0,
            load: 0.0,
        }
    }

    /// m, the spike's length now.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The motor over the step being taken.
    pub fn step(&self) -> MotorStep {
        self.step
    }

    /// m/s, l̇ over the last step.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// N, the spike's axial load over the last step.
    pub fn load(&self) -> f64 {
        self.load
    }

    /// Not driven over the step being taken.
    pub fn idle(&mut self) {
        self.step = MotorStep::default();
        self.arriving = false;
    }

    /// Before a step of `h` s under the command `c`: the bound for the step (the speed
    /// limit, or what reaches the length within the step) and the force limit.
    pub fn begin(&mut self, c: Extension, h: f64) {
        let gap = c.length - self.length;
        if gap == 0.0 {
            return;
        }
        // Within round-off of the length at the step's end (a step on the arrival mark).
        self.arriving = c.speed * h + ARRIVAL_SLACK * c.length >= gap.abs();
        self.step.bound = if self.arriving {
            gap / h
        } else {
            c.speed.copysign(gap)
        };
        self.step.force = (gap > 0.0).then_some(c.force);
    }

    /// The contact solve's outcome over the step: l̇ (m/s), the axial load (N) and the
    /// state the next step starts from.
    pub fn solved(&mut self, rate: f64, load: f64, state: Option<Drive>) {
        self.rate = rate;
        self.load = load;
        self.state = state;
    }

    /// After the step of `h` s under the command `c`: the length at its end (the command's
    /// exactly on arrival), whether it moved (None: not driven over the step).
    pub fn finish(&mut self, c: Extension, h: f64) -> Option<bool> {
        if self.step.bound == 0.0 {
            return None;
        }
        if self.arriving && self.rate == self.step.bound {
            self.length = c.length;
        } else {
            self.length += self.rate * h;
        }
        Some(self.rate != 0.0)
    }

    /// Whether the motor stood at its force limit over the last step.
    pub fn held(&self) -> bool {
        self.step
            .force
            .is_some_and(|f| self.rate == 0.0 && self.load >= f)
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
pub(crate) struct MotorSolve {
    motors: Vec<MotorStep>,
    state: Vec<Drive>,
    rows: Vec<Row>,
}

impl MotorSolve {
    /// The spikes' `motors` over a step of `h` s on ground springs `k` (N/m) for `points`
    /// contact points, tip i's spike along `axis(i)` (world) and loaded if `loaded(i)`: a motor
    /// starts as it ended the last step (a lock would otherwise be broken by a pass at its
    /// bound, one that slides its tip), a newly loaded one at its limit.
    pub fn new<'m>(
        motors: impl Iterator<Item = &'m LengthMotor>,
        points: usize,
        loaded: &dyn Fn(usize) -> bool,
        axis: &dyn Fn(usize) -> Vector,
        k: f64,
        h: f64,
    ) -> MotorSolve {
        let (motors, last): (Vec<MotorStep>, Vec<Option<Drive>>) =
            motors.map(|m| (m.step, m.state)).unzip();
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
