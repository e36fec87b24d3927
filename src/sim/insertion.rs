//! Insertions in the simulation: compliant along and about the insertion
//! axis, stiff elsewhere, and corrected for what is observed just before
//! they start (docs/motion.md, "Insertion in the simulation").
//!
//! The planned trajectory stays the reference. During a step's insertion,
//! release and retreat the executor commands its arm's TCP at
//!
//! ```text
//! T_cmd(i) = compliance(i) * correction(alpha(i)) * T_nominal(i)
//! ```
//!
//! (world frame), and turns that pose into joint targets with the arm's own
//! Jacobian (a few damped least-squares steps from the planned joints).
//!
//! - The correction moves the nominal line so that it ends where the part
//!   should go given what the robot observes at the insertion's start: the
//!   placed parts the inserted part mates with (their poses against their
//!   goals) and the part in the hand (its pose in the TCP frame against the
//!   planned grasp). The corrected line runs along the insertion axis as the
//!   mating parts are observed (turned with them, not with the grasp's
//!   error, which only turns the hand). It is blended in over the first
//!   [`BLEND_SHARE`] of the stretch of the line where the part is clear of
//!   the assembly, kept through the release, and faded out along the
//!   retreat. A component above 2 mm or 2 degrees is not applied: it is the
//!   failure of the step that left it (reported, not hidden).
//! - The compliance is an admittance on the contact wrench MuJoCo reports on
//!   the held part from everything but the holding fingers: while the axial
//!   force exceeds [`FORCE_LIMIT`] the commanded TCP stops advancing and backs
//!   off along the axis; the torque about the axis turns the TCP about it.

use super::execute::{ORIENTATION_TOLERANCE, POSITION_TOLERANCE};
use super::Wrench;
use crate::math::{na, round9, Pose, Rotation, Vec3};
use crate::robot::{Arm, KinematicModel};
use serde::Serialize;

/// Axial contact force above which the commanded TCP stops advancing and
/// backs off, N. Below what the grip holds by friction (two 20 N pads at
/// friction 1: 40 N), above what a zero-clearance square peg's walls take
/// (measured: at 15 N it stays 4.8 mm short of the floor, at 20 N 1.4 mm,
/// at 25 N it seats; docs/motion.md).
pub const FORCE_LIMIT: f64 = 25.0;
/// Back-off speed per newton above the limit (and return speed per newton
/// below it), m/(N s). The arm's stiffness at the TCP is about 25 kN/m (4000
/// N m/rad joint servos, ~0.4 m levers), so one 10 ms sample of this gain
/// closes half the force error: stable, and not slower than it needs to be.
pub const ADMITTANCE: f64 = 0.002;
/// Largest back-off along the axis, m.
pub const MAX_BACKOFF: f64 = 0.02;
/// Turn speed about the axis per N m of torque beyond [`TORQUE_DEADBAND`],
/// rad/(N m s) (a loop gain of about 0.4 against the wrist's ~4000 N m/rad).
pub const TURN_ADMITTANCE: f64 = 0.01;
/// Torque about the axis that does not turn the TCP, N m.
pub const TORQUE_DEADBAND: f64 = 0.01;
/// Largest turn about the axis, rad (3 degrees).
pub const MAX_TURN: f64 = 3.0 * std::f64::consts::PI / 180.0;
/// The share of the insertion's clear stretch (its first `starting_offset`,
/// or all of it when shorter: the planner starts every insertion that far
/// beyond where the part stops touching the assembly) over which the
/// correction is blended in, so that it is complete before the part can
/// touch anything. (A share of the whole line was wrong for a long slide:
/// the slider under its roof entered the slot at 38 % of its 130 mm line,
/// the correction still coming in.)
pub const BLEND_SHARE: f64 = 0.4;
/// Share of the remaining error of the part's pose (across the axis, and in
/// every rotation) that the tracking takes up per sample while the part
/// touches nothing: a time
/// constant of about three samples, 30 ms, twice the joint servos' own lag
/// (60 / 4000 N m s/rad = 15 ms). Faster is unstable with that lag (at 0.5
/// the switch's base lands 0.67 mm off); slower misses the arm's lateral lag
/// in the insertion's final deceleration, the 50 ms before a part lands (at
/// 0.1, a time constant of 0.1 s, the switch's capacitors landed 0.2 mm
/// beside where they were tracked to; docs/motion.md).
pub const TRACKING_GAIN: f64 = 0.3;
/// Contact force on the part above which the tracking stops for good (the
/// part has reached the assembly; from there on the arm is stiff laterally), N.
pub const TRACKING_CONTACT: f64 = 0.5;
/// Largest tracking offset: m and rad (2 mm, 2 degrees).
pub const MAX_TRACKING: (f64, f64) = (0.002, 2.0 * std::f64::consts::PI / 180.0);
/// Damped least-squares iterations from the planned joints to the commanded TCP.
const IK_ITERATIONS: usize = 3;
/// The damping of those steps (m and rad of the 6-vector error).
const IK_DAMPING: f64 = 1e-4;

/// What a correction was observed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// A placed part the inserted part mates with: its pose against its goal.
    PlacedPart,
    /// The part in the hand: its pose in the TCP frame against the planned grasp.
    Grasp,
}

/// One observed offset before an insertion (plan.json
/// `simulation.steps[].insertion.corrections[]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correction {
    /// What was observed.
    pub reference: Reference,
    /// The placed part, or (for the grasp) the part in the hand.
    pub part: String,
    /// The offset of the part frame's origin, mm.
    pub position_mm: f64,
    /// The offset's rotation angle, degrees.
    pub orientation_deg: f64,
    /// Within 2 mm and 2 degrees: applied to the insertion. Above: not
    /// applied, and the step that left it (the placed part's, or this step's
    /// grasp) fails.
    pub applied: bool,
}

/// How an insertion went (plan.json `simulation.steps[].insertion`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InsertionReport {
    /// The offsets observed at its start: one per placed part it mates with,
    /// then the grasp.
    pub corrections: Vec<Correction>,
    /// The TCP's correction at the insertion's end, mm and degrees (zero
    /// when nothing was applied).
    pub tcp_correction_mm: f64,
    /// See `tcp_correction_mm`.
    pub tcp_correction_deg: f64,
    /// Largest net contact force on the part (from everything but the holding
    /// fingers) during the insertion, N.
    pub peak_contact_force_n: f64,
    /// That force at the insertion's end, N.
    pub final_contact_force_n: f64,
    /// Largest component of it along the insertion axis (pushing the part
    /// back out), N.
    pub peak_axial_force_n: f64,
    /// Largest back-off of the commanded TCP along the axis, mm.
    pub largest_backoff_mm: f64,
    /// Largest turn of the commanded TCP about the axis, degrees.
    pub largest_turn_deg: f64,
    /// What the tracking of the part's observed pose added to the TCP
    /// while the part was clear of everything (across the axis, not along
    /// it; every rotation), mm and degrees, when it stopped.
    pub tracking_mm: f64,
    /// See `tracking_mm`.
    pub tracking_deg: f64,
}

/// What is known before an insertion starts (world poses).
pub(super) struct Observation {
    /// The inserted part's name and goal.
    pub part: String,
    pub goal: Pose,
    /// The planned TCP pose at the insertion's end.
    pub tcp_end: Pose,
    /// The part in the hand and the TCP, observed now.
    pub part_now: Pose,
    pub tcp_now: Pose,
    /// The placed parts it mates with: name, goal, observed pose, and the
    /// contact area between them at the goals (the weight of each), m^2.
    pub mates: Vec<(String, Pose, Pose, f64)>,
}

fn pose_error(a: &Pose, b: &Pose) -> (f64, f64) {
    ((a.translation.vector - b.translation.vector).norm(), a.rotation.angle_to(&b.rotation))
}

fn within_limit((dp, dr): (f64, f64)) -> bool {
    dp <= POSITION_TOLERANCE && dr <= ORIENTATION_TOLERANCE
}

fn record(reference: Reference, part: &str, error: (f64, f64)) -> Correction {
    Correction { reference, part: part.to_string(), position_mm: round9(error.0 * 1e3), orientation_deg: round9(error.1.to_degrees()), applied: within_limit(error) }
}

/// The TCP pose at which the insertion should end, and the corrections it
/// applies: the part's target is its goal moved as the mating placed parts
/// are off their goals (their area-weighted mean; the goal itself when the
/// part mates with none, or with none within the limit), and the TCP target
/// is that target times the observed part-in-TCP pose's inverse (the planned
/// grasp when the observed one is off by more than the limit).
/// Also returns the part-in-TCP pose the correction assumes.
pub(super) fn corrected_end(obs: &Observation) -> (Pose, Pose, Vec<Correction>) {
    let mut corrections = Vec::with_capacity(obs.mates.len() + 1);
    let (mut weight, mut shift, mut turn) = (0.0, Vec3::zeros(), Vec3::zeros());
    for (name, goal, observed, area) in &obs.mates {
        let area = *area;
        let c = record(Reference::PlacedPart, name, pose_error(observed, goal));
        if c.applied {
            // The placed part's offset, carried over to the inserted part's goal.
            let target = observed * goal.inverse() * obs.goal;
            shift += area * (target.translation.vector - obs.goal.translation.vector);
            turn += area * (target.rotation * obs.goal.rotation.inverse()).scaled_axis();
            weight += area;
        }
        corrections.push(c);
    }
    let part_target = if weight > 0.0 {
        Pose::from_parts((obs.goal.translation.vector + shift / weight).into(), Rotation::from_scaled_axis(turn / weight) * obs.goal.rotation)
    } else {
        obs.goal
    };
    let planned_grip = obs.tcp_end.inverse() * obs.goal;
    let observed_grip = obs.tcp_now.inverse() * obs.part_now;
    let grasp = record(Reference::Grasp, &obs.part, pose_error(&(obs.tcp_now * observed_grip), &(obs.tcp_now * planned_grip)));
    let grip = if grasp.applied { observed_grip } else { planned_grip };
    corrections.push(grasp);
    (part_target * grip.inverse(), grip, corrections)
}

/// Smooth 0 to 1 over x in [0, 1] (zero slope at both ends).
fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Sample spans of one step's insertion and retreat.
#[derive(Debug, Clone, Copy)]
pub(super) struct Spans {
    pub insert: (usize, usize),
    pub retreat: (usize, usize),
}

/// One insertion under way: its correction and compliance state.
pub(super) struct Insertion {
    /// The step (index into the plan's steps) and its arm (index into the robot's arms).
    pub step: usize,
    pub arm: usize,
    pub spans: Spans,
    /// Unit insertion axis n_o, world: out of the assembly (the insertion moves along -axis).
    axis: Vec3,
    /// Planned TCP position at the insertion's start, world, m.
    start: Vec3,
    /// Planned length of the insertion, m.
    length: f64,
    /// Travel along the line over which the correction is blended in, m.
    blend: f64,
    /// Planned TCP position at the insertion's end: the correction's pivot.
    pivot: Vec3,
    /// The correction: a translation (m) and a rotation vector of the TCP
    /// (rad), world; and the rotation vector that turns the line about the
    /// pivot (the mating parts' observed turn, rad).
    shift: Vec3,
    turn: Vec3,
    line_turn: Vec3,
    /// The compliance: back-off along the axis (m) and turn about it (rad).
    backoff: f64,
    twist: f64,
    /// The planned TCP position at the last sensed sample.
    last_nominal: Option<Vec3>,
    /// The part-in-TCP pose the correction assumes.
    grip: Pose,
    /// The tracking: a translation (m) and a rotation vector (rad) of the TCP, world.
    tracking: (Vec3, Vec3),
    /// The part has touched something: the tracking has stopped.
    touched: bool,
    /// The last commanded TCP pose before the tracking, world.
    last_desired: Option<Pose>,
    pub report: InsertionReport,
}

/// A planned insertion line (world poses).
pub(super) struct PlannedLine {
    /// The TCP at the line's start and end.
    pub tcp_start: Pose,
    pub tcp_end: Pose,
    /// The part's goal.
    pub goal: Pose,
    /// How far from its start the part is sure to be clear of the assembly
    /// (the scene's starting offset), m.
    pub clear: f64,
}

impl Insertion {
    /// An insertion along its planned line, the corrected end and the
    /// corrections behind it. `target` and `grip` are [`corrected_end`]'s.
    pub fn new(step: usize, arm: usize, spans: Spans, planned: &PlannedLine, (target, grip): (&Pose, &Pose), corrections: Vec<Correction>) -> Insertion {
        let (start, end) = (planned.tcp_start.translation.vector, planned.tcp_end.translation.vector);
        let line = start - end;
        let length = line.norm();
        let axis = if length > 1e-9 { line / length } else { Vec3::z() };
        let blend = (BLEND_SHARE * length.min(planned.clear)).max(1e-4);
        let shift = target.translation.vector - end;
        let turn = (target.rotation * planned.tcp_end.rotation.inverse()).scaled_axis();
        // The part's target against its goal: the mates' turn alone (the
        // grasp's error cancels out of target * grip).
        let line_turn = ((target * grip).rotation * planned.goal.rotation.inverse()).scaled_axis();
        let report = InsertionReport {
            corrections,
            tcp_correction_mm: round9(shift.norm() * 1e3),
            tcp_correction_deg: round9(turn.norm().to_degrees()),
            peak_contact_force_n: 0.0,
            final_contact_force_n: 0.0,
            peak_axial_force_n: 0.0,
            largest_backoff_mm: 0.0,
            largest_turn_deg: 0.0,
            tracking_mm: 0.0,
            tracking_deg: 0.0,
        };
        let tracking = (Vec3::zeros(), Vec3::zeros());
        // A grasp off by more than the limit is not corrected, by tracking either.
        let touched = report.corrections.iter().any(|c| c.reference == Reference::Grasp && !c.applied);
        Insertion { step, arm, spans, axis, start, length, blend, pivot: end, shift, turn, line_turn, backoff: 0.0, twist: 0.0, last_nominal: None, grip: *grip, tracking, touched, last_desired: None, report }
    }

    /// Whether sample `i` is the insertion's (its force is sensed).
    pub fn inserting(&self, i: usize) -> bool {
        (self.spans.insert.0..=self.spans.insert.1).contains(&i)
    }

    /// Whether the insertion is over after sample `i` (the retreat has ended).
    pub fn done(&self, i: usize) -> bool {
        i >= self.spans.retreat.1
    }

    /// How much of the correction is applied at sample `i` whose planned
    /// TCP is at `nominal`: blended in by distance along the line, faded out
    /// by time along the retreat.
    fn correction_weight(&self, i: usize, nominal: &Vec3) -> f64 {
        let (s0, s1) = self.spans.insert;
        if i < s0 {
            return 0.0;
        }
        if i <= s1 {
            if self.length <= 1e-4 {
                return smoothstep((i - s0) as f64 / (s1 - s0).max(1) as f64 / BLEND_SHARE);
            }
            return smoothstep((self.start - nominal).dot(&self.axis) / self.blend);
        }
        self.retreat_weight(i)
    }

    /// 1 until the retreat, fading to 0 at its end.
    fn retreat_weight(&self, i: usize) -> f64 {
        let (r0, r1) = self.spans.retreat;
        if i <= r0 {
            return 1.0;
        }
        1.0 - smoothstep((i - r0) as f64 / (r1 - r0).max(1) as f64)
    }

    /// The admittance and the tracking at an insertion sample: `wrench` on
    /// the part, the part at `part`, the TCP at `tcp` and the planned TCP at
    /// `nominal` (world), `dt` s since the last sample.
    pub fn sense(&mut self, i: usize, wrench: &Wrench, part: &Pose, tcp: &Vec3, nominal: &Vec3, dt: f64) {
        self.track(wrench, part, tcp);
        let part_origin = &part.translation.vector;
        let axial = wrench.force.dot(&self.axis);
        let advance = self.last_nominal.map(|last| (last - nominal).dot(&self.axis).max(0.0)).unwrap_or(0.0);
        self.last_nominal = Some(*nominal);
        if axial > FORCE_LIMIT {
            // Stop advancing with the plan, and back off in proportion.
            self.backoff += advance + ADMITTANCE * (axial - FORCE_LIMIT) * dt;
        } else {
            self.backoff -= ADMITTANCE * (FORCE_LIMIT - axial) * dt;
        }
        self.backoff = self.backoff.clamp(0.0, MAX_BACKOFF);
        let torque = (wrench.torque + (part_origin - tcp).cross(&wrench.force)).dot(&self.axis);
        let excess = torque.abs() - TORQUE_DEADBAND;
        if excess > 0.0 {
            self.twist = (self.twist + TURN_ADMITTANCE * excess * torque.signum() * dt).clamp(-MAX_TURN, MAX_TURN);
        }
        let force = wrench.force.norm();
        let r = &mut self.report;
        r.peak_contact_force_n = r.peak_contact_force_n.max(round9(force));
        r.peak_axial_force_n = r.peak_axial_force_n.max(round9(axial));
        r.largest_backoff_mm = r.largest_backoff_mm.max(round9(self.backoff * 1e3));
        r.largest_turn_deg = r.largest_turn_deg.max(round9(self.twist.abs().to_degrees()));
        if i == self.spans.insert.1 {
            r.final_contact_force_n = round9(force);
        }
    }

    /// The tracking of the part's pose while it touches nothing: the error
    /// between where the last command should have put the part and where it
    /// is, taken up a share at a time: every rotation (about the axis too: a
    /// slider's roll decides whether its edges pass a flush slot's), and the
    /// translation across the axis (along it the plan advances) that moves
    /// the part's origin where it should be once the hand has turned about
    /// the TCP (`tcp`, world).
    fn track(&mut self, wrench: &Wrench, part: &Pose, tcp: &Vec3) {
        self.touched = self.touched || wrench.force.norm() > TRACKING_CONTACT;
        let Some(desired) = self.last_desired.filter(|_| !self.touched) else { return };
        let expected = desired * self.grip;
        let dr = (expected.rotation * part.rotation.inverse()).scaled_axis();
        let origin = part.translation.vector;
        // Turning the hand by dr about the TCP moves the part's origin by
        // dr x (origin - tcp): take that out of the translation.
        let dp = expected.translation.vector - origin + dr.cross(&(tcp - origin));
        let dp = dp - self.axis * dp.dot(&self.axis);
        let (t, r) = &mut self.tracking;
        *t += dp * TRACKING_GAIN;
        *r += dr * TRACKING_GAIN;
        *t = t.cap_magnitude(MAX_TRACKING.0);
        *r = r.cap_magnitude(MAX_TRACKING.1);
        self.report.tracking_mm = round9(t.norm() * 1e3);
        self.report.tracking_deg = round9(r.norm().to_degrees());
    }

    /// The commanded TCP pose (world) at sample `i` whose planned TCP pose is `nominal`.
    pub fn command(&mut self, i: usize, nominal: &Pose) -> Pose {
        let p = nominal.translation.vector;
        let a = self.correction_weight(i, &p);
        let b = self.retreat_weight(i);
        let rot = Rotation::from_scaled_axis(self.turn * a);
        let corrected = self.pivot + self.shift * a + Rotation::from_scaled_axis(self.line_turn * a) * (p - self.pivot);
        let twist = Rotation::from_scaled_axis(self.axis * (self.twist * b));
        let desired = Pose::from_parts((corrected + self.axis * (self.backoff * b)).into(), twist * rot * nominal.rotation);
        self.last_desired = Some(desired);
        let (t, r) = self.tracking;
        Pose::from_parts((desired.translation.vector + t * b).into(), Rotation::from_scaled_axis(r * b) * desired.rotation)
    }
}

/// The group joint values that put `arm`'s TCP at `target` (robot base
/// frame), from the group's values in `q_full` (the planned configuration, a
/// few mm and degrees away): damped least-squares steps with the arm's
/// Jacobian, within the joint limits.
pub(super) fn joint_targets(arm: &Arm, model: &KinematicModel, q_full: &[f64], target: &Pose) -> Vec<f64> {
    let mut q = arm.group_values(model, q_full);
    for _ in 0..IK_ITERATIONS {
        let (pose, jac) = arm.jacobian(model, q_full, &q);
        let dp = target.translation.vector - pose.translation.vector;
        let dr = (target.rotation * pose.rotation.inverse()).scaled_axis();
        if dp.norm() < 1e-8 && dr.norm() < 1e-7 {
            break;
        }
        let e = na::Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
        let jjt = &jac * jac.transpose() + na::Matrix6::identity() * (IK_DAMPING * IK_DAMPING);
        let Some(chol) = jjt.cholesky() else { break };
        let dq = jac.transpose() * chol.solve(&e);
        for (k, v) in q.iter_mut().enumerate() {
            *v = (*v + dq[k]).clamp(arm.lower[k], arm.upper[k]);
        }
    }
    q
}
