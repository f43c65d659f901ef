//! Contacts: each tip's contact law at the current state, the per-step contact summary the
//! other stages read, and the step's contact impulses, solved linearly implicitly.
//!
//! Over a step of h the tips' impulses P = F h follow from the velocities at the step's end
//! v⁺ = v* + W P (v*: the free motion under gravity; W: the body's mobility at the tips, from
//! m and the platform's inertia, I_r − I_f while the flywheel turns freely, I_r once locked;
//! v* includes gravity and the brake's torque on the platform):
//! normal F_n = K δ − c v_n⁺ cut at zero (the spring at the step's start, the damper at its
//! end: semi-implicit Euler on the spring, backward Euler on the damper, so no bound on c h / m);
//! tangential F_t = −k_t (s + h v_t⁺) − c_t v_t⁺ (the stick anchor's spring and damper both
//! implicit), clamped to μ F_n: a slip, after which the anchor slides to where the spring
//! carries the friction force. All tips at once: the laws are linear in the body's velocity
//! change u, so (M + h Σ d g Jᵀ) u = h Σ g (e − d J v*) (3 × 3) gives it exactly; an active
//! set marks a tip whose normal law would pull as cut and one whose friction leaves the cone
//! as sliding (friction ±μ F_n at the state's normal force), and solves again.

use super::body::{BodyShape, PartContact, spike_contacts};
use super::contact::{ContactModel, ContactSummary, RowForces, SpikeRow, TipContact, TipForce};
use super::hopper::HopperBody;
use super::spike::{Spike, Spikes};
use super::spike_drive::MotorSolve;
use super::stepper::Tolerance;
use super::suspension::{Friction, Laws, Row, Suspension};
use super::terrain::Ground;
use crate::{ContactPart, ContactsByPart};
use glam::{DMat2, DMat3, DVec2, DVec3};
use rapier2d_f64::math::Vector;

/// The hopper's motion at a step's start as the impulse solve reads it.
pub(crate) struct Motion {
    /// m, the centre of mass.
    pub centre: Vector,
    /// m/s and rad/s the tips move with over the step without contact: the state's, gravity's
    /// opening half kick and the brake's torque applied (the closing half kick comes after the
    /// positions have moved).
    pub velocity: Vector,
    pub rate: f64,
    /// kg and kg·m²: the mass and the inertia an external torque turns (the platform's alone
    /// while the flywheel turns freely, I_r once locked).
    pub mass: f64,
    pub inertia: f64,
}

/// A touching tip's state in the step's solve.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Status {
    Stick,
    /// Sliding, the friction impulse ±μ P_n with this sign.
    Slip(f64),
    /// The normal law would pull: no impulse.
    Cut,
}

impl Status {
    /// A point's status at a solve's start: sticking in the ground, else cut.
    fn start(f: &TipForce) -> Status {
        if f.depth > 0.0 {
            Status::Stick
        } else {
            Status::Cut
        }
    }
}

/// The contact points' state (stick anchors, impact damping), their latest forces and the
/// last step's impulses: the tips, stance pair first, then with a body shape the disk and each
/// spike's shaft (what the module notes say of a tip holds for every point).
pub(crate) struct Contacts {
    pub model: ContactModel,
    tips: Vec<TipContact>,
    /// Each point's part and its body-frame position at the latest evaluation (a tip's is
    /// fixed; the disk's and a shaft's is their deepest point then).
    parts: Vec<ContactPart>,
    local: Vec<Vector>,
    /// Whether each point was a tip's on its shaft's stretch at the latest evaluation.
    on_stretch: Vec<bool>,
    /// Each shaft's contact, found with its tip's within an evaluation (`spike_contacts`).
    shaft_contacts: Vec<Option<PartContact>>,
    /// Whether each point was in the ground at the latest evaluation.
    inside: Vec<bool>,
    /// Each point's distance to the ground (m) and world position at the latest evaluation.
    gaps: Vec<(f64, Vector)>,
    body: Option<BodyShape>,
    /// s, the last solved step: a body point's stick spring stretches by its slide over it.
    last_h: f64,
    /// m, each point's lever arm at the last step's start.
    levers: Vec<Vector>,
    forces: Vec<TipForce>,
    impulses: Vec<TipImpulse>,
    /// J, each tip's stick-spring energy at the last step's start, and its change from then
    /// to the latest evaluation.
    stick_before: Vec<f64>,
    stick_change: Vec<f64>,
    /// N·s, the solve's normal and tangential impulses per tip, and each tip's status.
    solved: Vec<(f64, f64)>,
    status: Vec<Status>,
    summary: ContactSummary,
}

impl Contacts {
    /// No point in contact yet; the stance pair's stick anchors at `anchors` (forward, rear;
    /// none for a start in flight); the `spikes`' tips (the first points, each in the index
    /// of its spike) and, with `body`, its parts.
    pub fn new(
        model: ContactModel,
        spikes: &Spikes,
        body: Option<BodyShape>,
        anchors: &[Vector],
    ) -> Contacts {
        let mut parts = vec![ContactPart::Tip; spikes.len()];
        let mut local: Vec<Vector> = spikes.tips().collect();
        if let Some(b) = &body {
            parts.push(ContactPart::Body);
            parts.extend(std::iter::repeat_n(ContactPart::Shaft, b.parts() - 1));
            local.resize(parts.len(), Vector::ZERO);
        }
        let n = parts.len();
        let mut state = vec![TipContact::default(); n];
        for (tip, anchor) in state.iter_mut().zip(anchors) {
            tip.anchor = Some(*anchor);
        }
        Contacts {
            model,
            tips: state,
            parts,
            local,
            on_stretch: vec![false; n],
            shaft_contacts: vec![None; spikes.len()],
            inside: vec![false; n],
            gaps: vec![(f64::INFINITY, Vector::ZERO); n],
            body,
            last_h: 0.0,
            levers: Vec::new(),
            forces: vec![TipForce::default(); n],
            impulses: vec![TipImpulse::default(); n],
            stick_before: vec![0.0; n],
            stick_change: vec![0.0; n],
            solved: Vec::with_capacity(n),
            status: Vec::with_capacity(n),
            summary: ContactSummary {
                lowest: 0.0,
                lowest_free: f64::INFINITY,
                inside: 0,
                entered: false,
                measure: 0.0,
                in_contact: false,
                friction_ratio: 0.0,
                slipping: false,
                lowest_part: ContactPart::Tip,
                entries: ContactsByPart::default(),
            },
        }
    }

    /// Forgets every point's contact (anchors, impact damping).
    pub fn clear(&mut self) {
        for tip in &mut self.tips {
            *tip = TipContact::default();
        }
        self.inside.fill(false);
        self.impulses.fill(TipImpulse::default());
    }

    /// Each tip's law at the hopper's current state, the `spikes`' tips where they are now;
    /// ties new anchors, forgets those out of contact, and slides those of the tips that
    /// slipped over the last step. The dampers read the velocity that moved the tips over that
    /// step, the state's less gravity's closing half kick `kick` (m/s; zero for a state put by
    /// hand): a body at rest on its springs then reads zero, not −½ g h, and its springs alone
    /// carry its weight.
    pub fn evaluate(
        &mut self,
        hopper: &HopperBody,
        spikes: &Spikes,
        ground: &Ground,
        kick: Vector,
    ) -> ContactSummary {
        let mut s = hopper.state();
        s.velocity -= kick;
        let pose = hopper.pose();
        // A suspended spike's shaft ends at its tip, x behind full extension: beyond it there is
        // no spike to touch (a shaft to full extension put contacts there).
        if spikes.suspended() > 0
            && let Some(body) = &mut self.body
        {
            body.set_tips(spikes.tips());
        }
        let (mut lowest, mut lowest_free, mut inside) = (f64::INFINITY, f64::INFINITY, 0);
        let mut lowest_part = ContactPart::Tip;
        let mut entries = ContactsByPart::default();
        for i in 0..self.tips.len() {
            // A tip: the ground's exact query, or the deepest vertex over its shaft's stretch in
            // the ground with it, and its shaft's contact beyond (body.rs); the disk: the
            // ground's closest point to its centre; none within the prediction (a lower bound of
            // the part's distance).
            let part = self.parts[i] != ContactPart::Tip;
            let (contact, on_stretch) = match (self.parts[i], &self.body) {
                (ContactPart::Tip, body) => {
                    let tip = hopper.world_point(spikes.tip(i));
                    let ((c, on), shaft) = spike_contacts(body.as_ref(), i, &pose, ground, tip);
                    self.shaft_contacts[i] = shaft;
                    (Some(c), on)
                }
                (ContactPart::Body, Some(body)) => (body.disk_on_ground(&pose, ground), false),
                (ContactPart::Shaft, Some(body)) => {
                    let spike = i - (self.parts.len() - body.parts()) - 1;
                    (self.shaft_contacts[spike].take(), false)
                }
                (_, None) => (None, false),
            };
            let rolling = part || on_stretch || self.on_stretch[i];
            self.on_stretch[i] = on_stretch;
            let (distance, point, normal, at) = match contact {
                Some(c) => {
                    self.local[i] = if part || on_stretch {
                        pose.inverse_transform_point(c.body_point)
                    } else {
                        spikes.tip(i)
                    };
                    (c.distance, c.ground_point, c.normal, c.body_point)
                }
                None => {
                    let beyond = self.body.as_ref().map_or(f64::INFINITY, |b| b.prediction);
                    (beyond, s.position, Vector::Y, s.position)
                }
            };
            if distance < lowest {
                lowest = distance;
                lowest_part = self.parts[i];
            }
            if distance > 0.0 {
                lowest_free = lowest_free.min(distance);
            } else {
                inside += 1;
                if !self.inside[i] {
                    entries.add(self.parts[i]);
                }
            }
            self.inside[i] = distance <= 0.0;
            self.gaps[i] = (distance, at);
            let mut v = s.velocity + s.rate * (at - s.position).perp();
            if let Some(along) = spikes.get(i).and_then(|s| extending(hopper, s)) {
                v += along;
            }
            let slid = self.impulses[i];
            let tip = &mut self.tips[i];
            if slid.reanchor {
                tip.slide(&self.model, point, normal, slid.tangential);
            } else if rolling && let Some(anchor) = tip.anchor {
                // The disk's and a shaft's contact point moves over the body as it rolls: its
                // stick spring stretches by the body's slide there, not by the point's travel
                // (from the stretch after the last step's solve, which an explicit slip moved);
                // so does a tip's whose contact is on its shaft's stretch, or moves there or back.
                let before = &self.forces[i];
                let was = Vector::new(before.direction.y, -before.direction.x);
                let tangent = Vector::new(normal.y, -normal.x);
                let stretch = (before.point - anchor).dot(was) + self.last_h * v.dot(tangent);
                tip.anchor = Some(point - stretch * tangent);
            }
            self.forces[i] = tip.force(&self.model, -distance, point, normal, v);
            self.forces[i].slipping = slid.slipping && self.forces[i].depth > 0.0;
        }
        for ((change, f), before) in self
            .stick_change
            .iter_mut()
            .zip(&self.forces)
            .zip(&self.stick_before)
        {
            *change = f.stick_energy - before;
        }
        let pushed = || self.forces.iter().filter(|f| f.normal > 0.0);
        self.summary = ContactSummary {
            lowest,
            lowest_free,
            inside,
            entered: inside > self.summary.inside,
            measure: self
                .forces
                .iter()
                .map(|f| f.raw_normal)
                .fold(f64::NEG_INFINITY, f64::max),
            in_contact: pushed().next().is_some(),
            friction_ratio: pushed()
                .map(|f| f.tangential.abs() / f.normal)
                .fold(0.0, f64::max),
            slipping: self.forces.iter().any(|f| f.slipping),
            lowest_part,
            entries,
        };
        self.summary
    }

    /// Solves the step's impulses over `h` s from `motion` (see the module notes; `implicit`:
    /// after the launch, else the explicit law at the step's start) and applies
    /// them as forces at the tips, keeping the tips' lever arms (tip − centre of mass, m,
    /// [`Contacts::levers`]); returns the step's error estimate against the `tolerance` (a m/s,
    /// r): the largest over the tips of ½ h |ΔF| w / (a + r |v⁺|), with ΔF the change of the
    /// tip's force from the step before, w its largest mobility 1/m + r² / I and v⁺ its
    /// velocity at the step's end.
    pub fn solve(
        &mut self,
        h: f64,
        motion: &Motion,
        hopper: &mut HopperBody,
        spikes: &mut Spikes,
        tolerance: Tolerance,
        implicit: bool,
    ) -> f64 {
        let mut levers = std::mem::take(&mut self.levers);
        levers.clear();
        self.last_h = h;
        for (i, f) in self.forces.iter().enumerate() {
            levers.push(hopper.world_point(self.local[i]) - motion.centre);
            self.stick_before[i] = f.stick_energy;
        }
        let m = &self.model;
        let (k, k_t, c_t) = (m.stiffness, m.tangential_stiffness, m.tangential_damping);
        // A suspended tip's spike axis (world) and its series normal law (suspension.rs).
        let row = |s: &Suspension| Row {
            stiffness: k,
            axis: hopper.world_point(s.axis()) - hopper.world_point(Vector::ZERO),
            h,
        };
        let rows: Vec<Row> = spikes
            .iter()
            .filter_map(|s| s.suspension().map(row))
            .collect();
        // Each spike's length motor in the solve (spike_drive.rs).
        let forces = &self.forces;
        let drive = MotorSolve::new(
            spikes.iter().map(Spike::motor),
            forces.len(),
            &|i| forces[i].depth > 0.0,
            &|i| spike_axis(hopper, spikes.tip(i)),
            k,
            h,
        );
        let spikes = spikes.spikes_mut();
        for s in spikes.iter_mut().filter_map(Spike::suspension_mut) {
            s.begin();
        }
        self.status.clear();
        self.status.extend(self.forces.iter().map(Status::start));
        self.solved.clear();
        self.solved.resize(self.forces.len(), (0.0, 0.0));
        let mut solve = Solve {
            h,
            model: &self.model,
            motion,
            free: DVec3::new(motion.velocity.x, motion.velocity.y, motion.rate),
            forces: &self.forces,
            levers: &levers,
            rows,
            spikes,
            drive,
            stick_damping: k_t * h + c_t,
            status: &mut self.status,
            impulse: &mut self.solved,
        };
        let u = if implicit {
            solve.implicit()
        } else {
            solve.explicit(&mut self.tips)
        };
        let ratio = solve.apply(u, implicit, hopper, tolerance, &mut self.impulses);
        self.levers = levers;
        ratio
    }
}

/// One step's impulse solve (the module notes): the step, the law's constants, each point's
/// force and lever arm at the step's start, the suspended spikes' rows and the length
/// motors; the spikes it moves; and the active set it changes, each point's status and
/// impulse.
struct Solve<'a> {
    h: f64,
    model: &'a ContactModel,
    motion: &'a Motion,
    /// The free motion's generalized velocity (v_x, v_y, ω).
    free: DVec3,
    forces: &'a [TipForce],
    levers: &'a [Vector],
    /// Each suspended tip's spike axis (world) and series normal law (suspension.rs).
    rows: Vec<Row>,
    /// The spikes, their tips the first points.
    spikes: &'a mut [Spike],
    drive: MotorSolve,
    /// N·s/m, the stick spring's and damper's implicit coefficient k_t h + c_t.
    stick_damping: f64,
    status: &'a mut Vec<Status>,
    /// N·s, each point's normal and tangential impulse.
    impulse: &'a mut Vec<(f64, f64)>,
}

/// A point's rows (J_n, J_t on (v_x, v_y, ω)) at lever arm `r`.
fn rows(f: &TipForce, r: Vector) -> (DVec3, DVec3) {
    let (n, t) = (f.direction, Vector::new(f.direction.y, -f.direction.x));
    (
        DVec3::new(n.x, n.y, r.perp_dot(n)),
        DVec3::new(t.x, t.y, r.perp_dot(t)),
    )
}

impl Solve<'_> {
    fn suspended(&self) -> usize {
        self.rows.len()
    }

    /// Point `i`'s suspension, if it is a suspended spike's tip.
    fn suspension(&self, i: usize) -> Option<&Suspension> {
        self.spikes.get(i).and_then(Spike::suspension)
    }

    /// The friction a sticking or sliding point's laws take (a cut one reads as sticking).
    fn friction(&self, f: &TipForce, status: Status) -> Friction {
        match status {
            Status::Slip(sign) => Friction::Slide(sign * self.model.friction),
            _ => Friction::Stick(
                -self.model.tangential_stiffness * f.stretch,
                self.stick_damping,
            ),
        }
    }

    /// A tip's laws along (n, t) under `friction`: a suspended one's series rows
    /// (suspension.rs), a rigid one's own, its sliding friction at the state's normal force:
    /// tied to the implicit normal impulse, a turn that presses the tip in (the Painlevé
    /// case) could flip the solve's sign and cut a tip deep in the ground.
    /// An extending tip's rate along its spike, u l̇, moves it against the ground at a given
    /// body velocity: its laws' e take −d (u l̇)·(n, t). A motor at its force limit is the
    /// series block with the constant force in place of the spring, undamped.
    fn laws(&self, i: usize, f: &TipForce, friction: Friction) -> Laws {
        let k = self.model.stiffness;
        let (n, t) = (f.direction, Vector::new(f.direction.y, -f.direction.x));
        let ext = self.drive.running(i);
        let (u_n, u_t) = (ext.dot(n), ext.dot(t));
        let ground = |f_t: f64, d: f64| Laws {
            e: DVec2::new(k * f.depth - f.damping * u_n, f_t - d * u_t),
            d: DMat2::from_diagonal(DVec2::new(f.damping, d)),
        };
        if let Some(l) = self.drive.laws(i, f, friction) {
            return l;
        }
        match (self.suspension(i), friction) {
            (Some(s), _) => s.laws(f, &self.rows[i], friction).moving(ext, (u_n, u_t)),
            (_, Friction::Stick(e_t, d)) => ground(e_t, d),
            (_, Friction::Slide(sm)) => ground(sm * f.normal, 0.0),
            (_, Friction::Given(f_t)) => ground(f_t, 0.0),
        }
    }

    /// The explicit law (the stride): the state's forces, friction sliding the `tips'`
    /// anchors now. The body's velocity change.
    fn explicit(&mut self, tips: &mut [TipContact]) -> DVec3 {
        let (h, model, motion) = (self.h, self.model, self.motion);
        let (forces, levers) = (self.forces, self.levers);
        let mut u = DVec3::ZERO;
        for (i, (tip, f)) in tips.iter_mut().zip(forces).enumerate() {
            let in_ground = f.depth > 0.0;
            if !in_ground {
                continue;
            }
            let (f_t, slip) = tip.explicit_friction(model, f);
            // A rigid tip's law at the state, a suspended one's series row too (read at v*,
            // with the brake's kick, it lagged 7.8° of the Table 1 hop at 1e-4 s).
            let p_n = |solve: &Solve| {
                let l = solve.laws(i, f, Friction::Given(f_t));
                h * (l.e.x - l.d.x_axis.x * f.normal_rate).max(0.0)
            };
            let mut p = h * f.normal;
            if i < self.suspended() {
                p = p_n(self);
                if let Some(s) = self.spikes[i].suspension_mut()
                    && s.update(f, &self.rows[i], DVec2::new(p, h * f_t))
                {
                    p = p_n(self);
                }
            }
            self.impulse[i] = (p, h * f_t);
            self.status[i] = if slip {
                Status::Slip(f_t.signum())
            } else {
                Status::Stick
            };
            let (j_n, j_t) = rows(f, levers[i]);
            let p = self.impulse[i].0 * j_n + self.impulse[i].1 * j_t;
            u += DVec3::new(p.x / motion.mass, p.y / motion.mass, p.z / motion.inertia);
        }
        u
    }

    /// The implicit laws (after the launch, or while a length motor is driven): passes of
    /// (M + h Σ d g Jᵀ) u = h Σ g (e − d J·v*), every row's law at once (g the direction its
    /// impulse acts along: J_n + sμ J_t for a sliding tip's normal), each followed by the
    /// active set's update, until it holds. The body's velocity change.
    fn implicit(&mut self) -> DVec3 {
        let (h, model, motion, free) = (self.h, self.model, self.motion, self.free);
        let (forces, levers) = (self.forces, self.levers);
        let passes = 2 * forces.len() + 2 * self.suspended() + self.drive.passes() + 1;
        let mut u = DVec3::ZERO;
        for _ in 0..passes {
            let mut a = DMat3::from_diagonal(DVec3::new(motion.mass, motion.mass, motion.inertia));
            let mut rhs = DVec3::ZERO;
            let mut add = |g: DVec3, j: DVec3, e: f64, d: f64| {
                a += h * d * DMat3::from_cols(g * j.x, g * j.y, g * j.z);
                rhs += h * (e - d * j.dot(free)) * g;
            };
            for (i, f) in forces.iter().enumerate() {
                if self.status[i] == Status::Cut {
                    continue;
                }
                let (j_n, j_t) = rows(f, levers[i]);
                let l = self.laws(i, f, self.friction(f, self.status[i]));
                add(j_n, j_n, l.e.x, l.d.x_axis.x);
                add(j_t, j_t, l.e.y, l.d.y_axis.y);
                if i < self.suspended() || self.drive.limited(i) {
                    // The spike couples them: its travel moves the tip along both.
                    add(j_n, j_t, 0.0, l.d.y_axis.x);
                    add(j_t, j_n, 0.0, l.d.x_axis.y);
                }
            }
            u = a.inverse() * rhs;
            let v = free + u;
            let mut changed = false;
            for (i, f) in forces.iter().enumerate() {
                let (j_n, j_t) = rows(f, levers[i]);
                let friction = self.friction(f, self.status[i]);
                let l = self.laws(i, f, friction);
                let (v_n, v_t) = (j_n.dot(v), j_t.dot(v));
                let (mut p_n, mut stick) = (
                    h * (l.e.x - l.d.x_axis.x * v_n),
                    h * (l.e.y - l.d.y_axis.y * v_t),
                );
                let limited = self.drive.limited(i);
                let suspended = i < self.suspended();
                let coupled = suspended || limited;
                if coupled {
                    p_n -= h * l.d.y_axis.x * v_t;
                    stick -= h * l.d.x_axis.y * v_n;
                }
                let was = self.status[i];
                let (p_n, p_t) = match self.status[i] {
                    Status::Cut => (0.0, 0.0),
                    // A stick beyond the cone slides first: held by the stick, a tip sliding
                    // fast can turn the body so that its normal law pulls, and cutting it then
                    // would let it sink with no force at all.
                    Status::Stick if stick.abs() > model.friction * p_n.max(0.0) => {
                        self.status[i] = Status::Slip(stick.signum());
                        changed = true;
                        (p_n, stick)
                    }
                    _ if p_n < 0.0 => {
                        self.status[i] = Status::Cut;
                        changed = true;
                        (0.0, 0.0)
                    }
                    Status::Stick => (p_n, stick),
                    // A series tip's friction is tied to its normal impulse (suspension.rs).
                    Status::Slip(_) if coupled => (p_n, stick),
                    Status::Slip(sign) => (p_n, sign * model.friction * f.normal * h),
                };
                self.impulse[i] = (p_n, p_t);
                // A suspension at its motor's limit holds its travel (spike_drive.rs).
                if let Some(s) = self.spikes.get_mut(i).and_then(Spike::suspension_mut)
                    && !limited
                {
                    changed |= s.update(f, &self.rows[i], DVec2::new(p_n, p_t));
                }
                // The motor's active set once the tip's friction holds; a change decides the
                // friction again.
                if self.status[i] == was
                    && self
                        .drive
                        .update(i, f, friction, DVec2::new(p_n, p_t), DVec2::new(v_n, v_t))
                {
                    changed = true;
                    self.status[i] = Status::start(f);
                }
            }
            if !changed {
                break;
            }
        }
        u
    }

    /// The solved impulses applied as forces at the points on `hopper` and kept in
    /// `impulses`, with what follows from them for the spikes (the motors' rates and loads,
    /// the suspensions' travel); the step's error estimate against `tolerance`
    /// ([`Contacts::solve`]).
    fn apply(
        &mut self,
        u: DVec3,
        implicit: bool,
        hopper: &mut HopperBody,
        tolerance: Tolerance,
        impulses: &mut [TipImpulse],
    ) -> f64 {
        let (h, model, motion, free) = (self.h, self.model, self.motion, self.free);
        let (forces, levers) = (self.forces, self.levers);
        let k = model.stiffness;
        let (inv_m, inv_i) = (1.0 / motion.mass, 1.0 / motion.inertia);
        let (dv, dw) = (Vector::new(u.x, u.y), u.z);
        let tip_velocity =
            |r: Vector, dv: Vector, dw: f64| motion.velocity + dv + (motion.rate + dw) * r.perp();
        let mut ratio: f64 = 0.0;
        let v = free + u;
        for (i, f) in forces.iter().enumerate() {
            let (p_n, p_t) = self.impulse[i];
            let (n, t) = (f.direction, Vector::new(f.direction.y, -f.direction.x));
            let (j_n, j_t) = rows(f, levers[i]);
            let limited = self.drive.limited(i);
            let mut rate = 0.0;
            if i < self.spikes.len() {
                let friction = match self.status[i] {
                    Status::Cut => None,
                    status => Some(self.friction(f, status)),
                };
                let v_b = DVec2::new(j_n.dot(v), j_t.dot(v));
                let p = DVec2::new(p_n, p_t);
                let (r, load, state) = self.drive.finish(i, f, friction, p, v_b);
                rate = r;
                self.spikes[i].motor_mut().solved(rate, load, state);
            }
            let driven = self.drive.driven(i, rate);
            let suspended = i < self.suspended();
            let suspension = self.spikes.get_mut(i).and_then(Spike::suspension_mut);
            let (relative, suspension_loss) = match suspension {
                Some(s) if !limited => {
                    let v_b = if rate != 0.0 {
                        j_n.dot(v) + driven.dot(n)
                    } else {
                        j_n.dot(v)
                    };
                    let (moved, loss) = s.finish(f, &self.rows[i], DVec2::new(p_n, p_t), v_b);
                    (if rate != 0.0 { moved + driven } else { moved }, loss)
                }
                _ => (driven, 0.0),
            };
            // A suspended tip's ground spring over the step, K (δ + δ⁺) / 2 with
            // δ⁺ = δ − h v_n (suspension.rs): its energy's change exactly, so that the ledger
            // books backward Euler's loss ½ K (h v_n)² with the damper's.
            let series = (suspended || limited) && p_n > 0.0;
            let depth = if series {
                f.depth - 0.5 * h * (j_n.dot(v) + relative.dot(n))
            } else {
                f.depth
            };
            let applied = TipImpulse {
                force: (p_n * n + p_t * t) / h,
                elastic: k * depth.max(0.0) * n,
                relative,
                suspension_loss,
                suspended: series,
                driven,
                tangential: p_t / h,
                normal: p_n / h,
                slipping: matches!(self.status[i], Status::Slip(_)),
                // A tip the ground no longer pushes holds no friction: its anchor follows it.
                reanchor: implicit
                    && match self.status[i] {
                        Status::Slip(_) => true,
                        Status::Cut => f.depth > 0.0,
                        Status::Stick => false,
                    },
            };
            if applied.force != Vector::ZERO {
                hopper.add_force_at_point(applied.force, levers[i] + motion.centre);
            }
            let r = levers[i];
            let change = (applied.force - impulses[i].force).length();
            let w = inv_m + inv_i * r.length_squared();
            let speed = (tip_velocity(r, dv, dw) + driven).length();
            ratio =
                ratio.max(0.5 * h * change * w / (tolerance.absolute + tolerance.relative * speed));
            impulses[i] = applied;
        }
        ratio
    }
}

/// One tip's share of a step: the force applied over it (N, world axes) and its spring part.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct TipImpulse {
    /// N, the whole force, P / h.
    pub force: Vector,
    /// N, the normal spring's part, K δ n at the step's start.
    pub elastic: Vector,
    /// N, along the tangent.
    pub tangential: f64,
    /// N, along the normal.
    pub normal: f64,
    /// Whether the tangential impulse reached μ P_n.
    pub slipping: bool,
    /// Whether the anchor slides after the step (an implicit slip; the explicit law slides it
    /// before).
    pub reanchor: bool,
    /// m/s, a suspended or extending tip's velocity relative to the body (along its spike)
    /// over the step.
    pub relative: Vector,
    /// J, its suspension's loss over the step.
    pub suspension_loss: f64,
    /// Whether the tip is loaded in series over the step: on a suspension, or its length
    /// motor at its force limit (`spike_drive.rs`).
    pub suspended: bool,
    /// m/s, the tip's velocity along its spike from its length motor, u l̇ (world).
    pub driven: Vector,
}

impl Contacts {
    /// m, each point's lever arm (its point − the centre of mass) at the last step's start.
    pub fn levers(&self) -> &[Vector] {
        &self.levers
    }

    /// The last step's impulses (as forces).
    pub fn impulses(&self) -> &[TipImpulse] {
        &self.impulses
    }

    /// J, each tip's change of stick-spring energy over the last step (from before its solve
    /// to the latest evaluation).
    pub fn stick_change(&self) -> &[f64] {
        &self.stick_change
    }

    /// The latest evaluation's summary.
    pub fn summary(&self) -> ContactSummary {
        self.summary
    }

    /// The latest evaluation's forces.
    pub fn forces(&self) -> &[TipForce] {
        &self.forces
    }

    /// Each point's distance to the ground (m; a body part's is at least the prediction when
    /// beyond it) and its world position (a body part's deepest point), in the order of
    /// [`Contacts::forces`].
    pub fn gaps(&self) -> &[(f64, Vector)] {
        &self.gaps
    }

    /// Each point's part, in the order of [`Contacts::forces`].
    pub fn parts(&self) -> &[ContactPart] {
        &self.parts
    }

    /// The forces a trajectory row shows.
    pub fn row_forces(&self) -> RowForces {
        RowForces {
            normal: self.forces.iter().map(|f| f.normal).sum(),
            tangential: self.forces.iter().map(|f| f.tangential).sum(),
            slipping: self.summary.slipping,
            touching: self.forces.iter().filter(|f| f.normal > 0.0).count(),
        }
    }

    /// Each of the `spikes` as a trajectory row shows it: its tip's distance from the centre
    /// of mass, its suspension's travel, and the force its tip's contact applied over the last
    /// step (what acts through a suspended spike, where the ground law read at the body's
    /// velocity would not).
    pub fn spike_rows(&self, spikes: &Spikes) -> Vec<SpikeRow> {
        spikes
            .iter()
            .zip(&self.impulses)
            .map(|(spike, applied)| SpikeRow {
                length: spike.tip().length(),
                travel: spike.suspension().map_or(0.0, Suspension::travel),
                force: applied.force,
            })
            .collect()
    }

    /// J, the contact springs' energy and the `spikes`' suspension springs'.
    pub fn spring_energy(&self, spikes: &Spikes) -> f64 {
        self.forces.iter().map(|f| f.spring_energy).sum::<f64>() + spikes.energy()
    }

    /// Whether every tip holds (none slides, each below 0.99 μ F_n): the body can stay at
    /// rest under the spin-up motor's reaction.
    pub fn holding(&self) -> bool {
        self.forces.iter().all(|f| !f.slipping)
            && self
                .forces
                .iter()
                .all(|f| f.tangential.abs() <= 0.99 * self.model.friction * f.normal)
    }
}

impl Contacts {
    /// The shafts to the `spikes`' tips (after their lengths changed).
    pub fn place_shafts(&mut self, spikes: &Spikes) {
        if let Some(body) = &mut self.body {
            body.set_tips(spikes.tips());
        }
    }
}

/// A spike's outward unit axis (world) through its tip at `tip` (body frame).
fn spike_axis(hopper: &HopperBody, tip: Vector) -> Vector {
    hopper.world_point(tip.normalize()) - hopper.world_point(Vector::ZERO)
}

/// m/s, the `spike`'s tip's velocity along it (world) from its length motor over the last
/// step (None: the motor did not move it).
fn extending(hopper: &HopperBody, spike: &Spike) -> Option<Vector> {
    let rate = spike.motor().rate();
    (rate != 0.0).then(|| rate * spike_axis(hopper, spike.tip()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::hopper::spike_angles;
    use crate::engine::paper_rover;
    use crate::engine::world::World;
    use crate::scene::Scene;

    /// One step's solve of the rover standing upright with both stance tips `depth` m in flat
    /// ground, anchored where they touch, its centre moving at `velocity` (m/s; the flywheel
    /// locked): each point's applied force (N).
    fn solved(
        scene: &Scene,
        depth: f64,
        velocity: Vector,
        h: f64,
        implicit: bool,
    ) -> Vec<TipImpulse> {
        let (p, ground) = (scene.params(), scene.ground());
        let (l, alpha) = (p.spike_length, p.spike_angle);
        let surface = ground.surface_at(0.0).0.y;
        let centre = Vector::new(0.0, surface + l * alpha.cos() - depth);
        let mut world = World::new(l, Vector::ZERO);
        let mut hopper = HopperBody::spawn(scene, centre, 0.0, &mut world.sets());
        hopper.set_velocities(velocity, 0.0, 0.0);
        let mut spikes = Spikes::new(&spike_angles(scene), l, None, &[]);
        let anchors = [1.0, -1.0].map(|side| Vector::new(side * l * alpha.sin(), surface));
        let model = ContactModel::from_scene(scene);
        let mut contacts = Contacts::new(model, &spikes, None, &anchors);
        contacts.evaluate(&hopper, &spikes, &ground, Vector::ZERO);
        let motion = Motion {
            centre,
            velocity,
            rate: 0.0,
            mass: p.mass,
            inertia: p.inertia,
        };
        let tolerance = Tolerance {
            absolute: 1e-3,
            relative: 1e-3,
        };
        contacts.solve(h, &motion, &mut hopper, &mut spikes, tolerance, implicit);
        contacts.impulses().to_vec()
    }

    #[test]
    fn a_pressed_stance_pair_takes_backward_eulers_damper_implicitly_and_the_states_explicitly() {
        let scene = paper_rover(&[]);
        let (m, k, c) = (scene.hopper.mass, 1e4, 1e3);
        let (depth, v, h) = (2e-6, -0.01, 1e-4);
        // Explicit: each tip's law at the state, K δ − C v.
        let explicit = solved(&scene, depth, Vector::new(0.0, v), h, false);
        let at_state = k * depth - c * v;
        // Implicit: the damper at the step's end, v⁺ = v + u, with m u = 2 h (K δ − C v⁺):
        // u = 2 h (K δ − C v) / (m + 2 h C), each tip's force K δ − C (v + u).
        let implicit = solved(&scene, depth, Vector::new(0.0, v), h, true);
        let u = 2.0 * h * (k * depth - c * v) / (m + 2.0 * h * c);
        let at_end = k * depth - c * (v + u);
        // hC/m = 0.043: the two differ by 4 %; each matches its closed form to rounding
        // (measured 2.3e-15 relative), bounded at 1e-12.
        for (impulses, closed) in [(&explicit, at_state), (&implicit, at_end)] {
            for tip in &impulses[..2] {
                let miss = (tip.force - Vector::new(0.0, closed)).length();
                assert!(
                    miss < 1e-12 * closed,
                    "{:?} N, closed form {closed} N",
                    tip.force
                );
            }
            // The other two spikes point up, out of the ground.
            assert!(impulses[2..].iter().all(|t| t.force == Vector::ZERO));
        }
        assert!(at_end < 0.97 * at_state);
    }

    #[test]
    fn a_tip_leaving_faster_than_its_spring_pushes_is_cut_and_a_sliding_one_takes_coulombs_force() {
        let scene = paper_rover(&[]);
        let (k, mu) = (1e4, 1.0);
        // Rising at 1 cm/s with 1 µm of spring: K δ − C v < 0, no pull in either law.
        for implicit in [false, true] {
            let cut = solved(&scene, 1e-6, Vector::new(0.0, 0.01), 1e-4, implicit);
            assert!(cut.iter().all(|t| t.force == Vector::ZERO), "{cut:?}");
        }
        // Sliding at 1 m/s along the ground, pressed: each tip takes μ F_n against the slide
        // at the state's normal force (K δ, at rest vertically). The implicit law slides; the
        // explicit one clamps its stick damper at the cone, its anchor still held (contact.rs).
        let depth = 2e-6;
        for implicit in [false, true] {
            let slide = solved(&scene, depth, Vector::new(1.0, 0.0), 1e-4, implicit);
            for tip in &slide[..2] {
                assert_eq!(tip.slipping, implicit, "{tip:?}");
                let coulomb = -mu * k * depth;
                // The depth is read off positions of 0.1 m: ε l K of rounding per tip
                // (measured 2e-14 N), bounded at 16 ε l K.
                let rounding = 16.0 * f64::EPSILON * scene.hopper.spike_length * k;
                assert!(
                    (tip.tangential - coulomb).abs() < rounding,
                    "{} N, μ K δ = {coulomb} N (implicit {implicit})",
                    tip.tangential
                );
            }
        }
    }
}
