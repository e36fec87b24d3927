//! Handover: a part no single arm can both pick and insert is passed from
//! one hand to the other in the air. The giver picks it (as a one-arm step
//! would), carries it to a handover pose between the arms, the taker
//! approaches and closes on it with a second grasp while the giver still
//! holds it, the giver opens and retreats to its home joints, and the taker
//! carries the part to the assembly and inserts it (as a one-arm step would).
//!
//! The handover pose and the grasp pair are found by search: poses in front
//! of the robot, midway between the arms' home TCPs across and between the
//! part's start and goal along the robot's x axis, at a few heights above the
//! table, with the part turned in a few ways; grasps the giver's IK reaches
//! at the pick and the taker's at the goal. A pair is kept when the two
//! hands' boxes miss each other on the part, both arms have IK at the pose
//! (the taker with the shared joints, the NEXTAGE's waist, where the giver
//! has them) and the robot with both hands on the part is collision-free
//! (one arm against the other, the part against everything but the fingers
//! of both hands). Every path is then planned and checked as in a one-arm
//! step ([`super::candidate`]).

use super::candidate::{flip, full_of, insertion, locked_retreat, plan_joint, Candidate, Fingers, KeyPoses, Solver, Worlds};
use super::failure::StepFailure;
use super::overlap::{locked_arm, Carried};
use super::steps::{Context, IkStats, KeyConfigurations, PlannedStep, Segment, SegmentKind};
use crate::grasp::collision::hands_collide;
use crate::math::{Pose, Rotation, Vec3};
use crate::robot::collision::{Attached, Obstacle};
use crate::robot::ik::{self, IkOptions};
use crate::robot::Arm;

type Outcome<T> = std::result::Result<T, StepFailure>;

/// A failed candidate: the giver's arm (empty when none was chosen), its
/// grasp when one was, and why.
pub(super) type Tried = (String, Option<usize>, StepFailure);

/// Grasps kept per role (the giver's at the pick, the taker's at the goal)
/// and bucket after their IK screening: a bucket is an approach direction
/// (the nearest of the part frame's six axes) and a third of the part along
/// its longest side, since two hands on one part must hold it from
/// different sides or at different places.
const GRASPS_PER_BUCKET: usize = 3;
/// Grasps screened with IK per role, at most (grasps of full buckets are
/// passed over without IK).
const SCREENED_PER_ROLE: usize = 150;
/// Grasp pairs and poses planned in full (paths included) before giving up.
const MAX_PLANNED_PAIRS: usize = 12;
/// How far the giver backs off along its approach axis after the handoff,
/// at least, m: farther than after a release (0.10 m), since the part in
/// the taker's hand is not quite where it was planned (the exchange shifts
/// it 1-2 mm in the hands) and the giver's way home starts beside it. With
/// 0.10 m a NEXTAGE finger brushed the bar of tests/handover.rs 0.5 s into
/// its way home.
const GIVER_RETREAT: f64 = 0.15;
/// Heights of the handover pose above the table top, m (the first preferred).
const HEIGHTS: [f64; 3] = [0.25, 0.35, 0.18];
/// Offsets of the handover pose along the robot's x axis from its centre, m.
const X_OFFSETS: [f64; 3] = [0.0, -0.08, 0.08];

/// A handover as planned (plan.json `steps[].handover`). Poses in the world
/// frame; configurations are arm group joints (robot.toml order).
#[derive(Debug, Clone)]
pub struct Handover {
    /// The arm group that picks the part and hands it over.
    pub giver: String,
    /// The giver's grasp id (in the part's grasp set).
    pub giver_grasp_id: usize,
    /// Whether the giver's hand is turned 180 degrees about its approach axis.
    pub giver_flipped: bool,
    /// The giver's grasp: its TCP in the part frame.
    pub giver_tcp_in_part: Pose,
    /// The part's pose (world) while both hands hold it.
    pub pose: Pose,
    /// The giver's whole group at the exchange.
    pub giver_configuration: Vec<f64>,
    /// The taker's whole group at the exchange.
    pub taker_configuration: Vec<f64>,
}

/// What a handover step is planned from: the part, its insertion, the scene
/// around it, where the robot is, and the grasps each role may use.
pub(super) struct Request<'a> {
    pub part: usize,
    /// n_o, world.
    pub direction: Vec3,
    /// Where the insertion starts, m from the goal along `direction`.
    pub insertion_distance: f64,
    pub placed: &'a [usize],
    pub waiting: &'a [usize],
    /// The robot's full configuration when the step starts.
    pub q_now: &'a [f64],
    /// Grasp ids whose hand is free at the start pose, best first (the giver's).
    pub pick_grasps: &'a [usize],
    /// Grasp ids accessible at the goal, best first (the taker's).
    pub place_grasps: &'a [usize],
}

impl Request<'_> {
    /// The one-arm candidate of `arm` with `grasp`, for the key poses and worlds it shares.
    fn candidate<'b>(&'b self, arm: &'b Arm, grasp: usize) -> Candidate<'b> {
        Candidate { part: self.part, arm, grasp_id: grasp, direction: self.direction, insertion_distance: self.insertion_distance, placed: self.placed, waiting: self.waiting, q_now: self.q_now, locked: None, home_all: true }
    }
}

/// A grasp as one role uses it: id, turned or not, the TCP in the part frame.
#[derive(Debug, Clone, Copy)]
struct Choice {
    grasp: usize,
    flipped: bool,
    tcp: Pose,
}

/// One arm in a role: its whole group and, on a robot whose arms share
/// joints, the group without them (which moves while the other arm holds
/// the part).
struct Role<'a> {
    arm: &'a Arm,
    lock: Option<Arm>,
}

impl Role<'_> {
    fn moving(&self) -> &Arm {
        self.lock.as_ref().unwrap_or(self.arm)
    }
}

/// Plans the handover step of `req`: the giver on the part's side first.
/// The failures of the candidates tried come back with the giver's name and
/// grasp, for plan.json's fallbacks.
pub(super) fn plan_handover(c: &Context, req: &Request) -> (Option<PlannedStep>, Vec<Tried>) {
    let mut failures = Vec::new();
    if c.robot.arms.len() != 2 {
        failures.push((String::new(), None, StepFailure::NoHandover { reason: "the robot does not have two arms".into() }));
        return (None, failures);
    }
    let start = c.scene.parts[req.part].start.translation.vector;
    let home_tcp = |a: &Arm| (c.base * a.tcp_pose(&c.robot.model, &c.robot.home, &a.group_values(&c.robot.model, &c.robot.home))).translation.vector;
    let mut roles = [(0, 1), (1, 0)];
    roles.sort_by(|a, b| (home_tcp(&c.robot.arms[a.0]) - start).norm().total_cmp(&(home_tcp(&c.robot.arms[b.0]) - start).norm()));
    let mut planned = 0;
    for (g, t) in roles {
        let giver = Role { arm: &c.robot.arms[g], lock: locked_arm(&c.robot, &c.robot.arms[g]) };
        let taker = Role { arm: &c.robot.arms[t], lock: locked_arm(&c.robot, &c.robot.arms[t]) };
        let name = giver.arm.name.clone();
        // The giver's picks are planned once (they do not depend on the handover pose).
        let mut picks = Vec::new();
        for choice in screened(c, req, giver.arm, true) {
            match plan_pick(c, req, giver.arm, &choice) {
                Ok(pick) => picks.push(pick),
                Err(failure) => failures.push((name.clone(), Some(choice.grasp), failure)),
            }
        }
        let places = screened(c, req, taker.arm, false);
        if picks.is_empty() || places.is_empty() {
            let (who, what) = if picks.is_empty() { (&giver.arm.name, format!("none of the {} grasps free at the start pose with a collision-free pick", req.pick_grasps.len())) } else { (&taker.arm.name, format!("none of the {} grasps accessible at the goal", req.place_grasps.len())) };
            failures.push((name, None, StepFailure::NoHandover { reason: format!("the {who} arm reaches {what}") }));
            continue;
        }
        let mut compatible = 0;
        for pose in handover_poses(c, req) {
            for pick in &picks {
                let Some(giver_q) = exchange_ik(c, giver.arm, &(pose * pick.choice.tcp), &c.robot.home) else { continue };
                let q_giver = full_of(c, giver.arm, &c.robot.home, &giver_q);
                for place in &places {
                    if c.options.deadline.is_some_and(|d| std::time::Instant::now() >= d) {
                        failures.push((name, None, StepFailure::NoHandover { reason: "the time limit ran out".into() }));
                        return (None, failures);
                    }
                    if !screen_pair(c, req, &giver, &taker, &pick.choice, place, &pose, &q_giver) {
                        continue;
                    }
                    compatible += 1;
                    planned += 1;
                    match plan_pair(c, req, &giver, &taker, pick, place, &pose) {
                        Ok(step) => return (Some(step), failures),
                        Err(failure) => failures.push((name.clone(), Some(pick.choice.grasp), failure)),
                    }
                    if planned >= MAX_PLANNED_PAIRS {
                        return (None, failures);
                    }
                }
            }
        }
        if compatible == 0 {
            let reason = format!("no pair of the {} grasps the {} arm reaches at the pick and the {} the {} arm reaches at the goal holds the part at once at any handover pose (hands apart, both arms' IK, no collision)", picks.len(), giver.arm.name, places.len(), taker.arm.name);
            failures.push((name, None, StepFailure::NoHandover { reason }));
        }
    }
    (None, failures)
}

/// The IK options of the search's screening (fewer restarts than planning).
fn screening_options(c: &Context) -> IkOptions {
    IkOptions { restarts: 6, seed: c.options.seed, ..IkOptions::default() }
}

/// IK of `arm` (its joints) at `tcp_world`, the rest of the robot at `q_full`,
/// from its values there; no collision check.
fn exchange_ik(c: &Context, arm: &Arm, tcp_world: &Pose, q_full: &[f64]) -> Option<Vec<f64>> {
    let target = c.base.inverse() * tcp_world;
    ik::solve(&c.robot.model, arm, &target, q_full, &arm.group_values(&c.robot.model, q_full), &screening_options(c)).ok().map(|s| s.q)
}

/// The grasps (as found and turned) whose key poses `arm` reaches: at the
/// pick (`pick`: the grasp and the pregrasp) or at the goal (the grasp and
/// the pre-insert pose), best first, at most [`GRASPS_PER_BUCKET`] per
/// bucket ([`bucket`]).
fn screened(c: &Context, req: &Request, arm: &Arm, pick: bool) -> Vec<Choice> {
    let set = &c.grasps[req.part];
    let part = &c.scene.parts[req.part];
    let ids = if pick { req.pick_grasps } else { req.place_grasps };
    let mut out = Vec::new();
    let mut per_bucket = [0usize; 18];
    let mut screened = 0;
    // Grasps nearer the part's ends first (two hands on one part need room
    // side by side), otherwise in the caller's order.
    let mut ids = ids.to_vec();
    ids.sort_by(|a, b| off_centre(&part.solid, set, *b).total_cmp(&off_centre(&part.solid, set, *a)));
    for grasp in ids {
        let Some(g) = set.grasps.get(grasp) else { continue };
        let b = bucket(&part.solid, &g.tcp);
        if per_bucket[b] >= GRASPS_PER_BUCKET {
            continue;
        }
        if screened >= SCREENED_PER_ROLE {
            break;
        }
        screened += 1;
        for (flipped, tcp) in [(false, g.tcp), (true, g.tcp * flip())] {
            let choice = Choice { grasp, flipped, tcp };
            let fingers = Fingers::of(c, arm, g.width);
            let w = worlds(c, req, arm, &choice, &fingers);
            // Collision-checked IK (the nearest branch free, others tried) at
            // the grasp (the part touches the hand: the robot alone) and at
            // the pregrasp (the part on the table) or the pre-insert pose
            // (the part in the hand).
            let (at, off, off_world, held) = if pick {
                let at = part.start * tcp;
                (at, at * Pose::translation(0.0, 0.0, -c.options.pregrasp_distance), &w.with_part, None)
            } else {
                let at = part.goal * tcp;
                (at, Pose::from_parts((at.translation.vector + req.direction * req.insertion_distance).into(), at.rotation), &w.without_part, Some(&w.attached))
            };
            let mut solver = Solver { c, arm, whole: arm, stats: IkStats::default() };
            let home = arm.group_values(&c.robot.model, &c.robot.home);
            let free = |solver: &mut Solver, name: &'static str, target: &Pose, world: &[Obstacle], held: Option<&Attached>| solver.ik(name, target, &c.robot.home, &home, world, held).is_ok();
            if free(&mut solver, "grasp", &at, &w.without_part, None) && free(&mut solver, "key pose", &off, off_world, held) {
                out.push(choice);
                per_bucket[b] += 1;
                break;
            }
        }
    }
    out
}

/// How far grasp `id`'s TCP lies from the middle of the part's bounding box
/// along its longest side, m (0 for an unknown id).
fn off_centre(solid: &crate::geometry::Solid, set: &crate::grasp::GraspSet, id: usize) -> f64 {
    let Some(g) = set.grasps.get(id) else { return 0.0 };
    let (lo, hi) = (solid.aabb.mins, solid.aabb.maxs);
    let long = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap_or(0);
    (g.tcp.translation.vector[long] - 0.5 * (lo[long] + hi[long])).abs()
}

/// A grasp's bucket (0..18): which of the part frame's six axes (+x, -x,
/// +y, -y, +z, -z) its approach axis (the TCP's +z) is nearest to, and in
/// which third of the part's bounding box along its longest side its TCP lies.
fn bucket(solid: &crate::geometry::Solid, tcp_in_part: &Pose) -> usize {
    let z = tcp_in_part.rotation * Vec3::z();
    let axis = (0..3).max_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs())).unwrap_or(2);
    let side = 2 * axis + usize::from(z[axis] < 0.0);
    let (lo, hi) = (solid.aabb.mins, solid.aabb.maxs);
    let long = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap_or(0);
    let along = (tcp_in_part.translation.vector[long] - lo[long]) / (hi[long] - lo[long]).max(1e-9);
    let third = ((along * 3.0).floor().max(0.0) as usize).min(2);
    3 * side + third
}

/// Candidate poses of the part at the exchange (world), most preferred
/// first: in front of the robot, midway between the arms' home TCPs across
/// and midway between the part's start and goal along the robot's x axis
/// (offsets [`X_OFFSETS`]), at [`HEIGHTS`] above the table; the part in its
/// goal and its start orientation, each as it is, turned a quarter or a half
/// about the vertical, and tipped a quarter about the robot's x and y axes.
fn handover_poses(c: &Context, req: &Request) -> Vec<Pose> {
    let model = &c.robot.model;
    let to_base = c.base.inverse();
    let part = &c.scene.parts[req.part];
    let in_base = |p: Vec3| (to_base * crate::math::Point3::from(p)).coords;
    let tcp = |a: &Arm| a.tcp_pose(model, &c.robot.home, &a.group_values(model, &c.robot.home)).translation.vector;
    let across = 0.5 * (tcp(&c.robot.arms[0]).y + tcp(&c.robot.arms[1]).y);
    let along = 0.5 * (in_base(part.start.translation.vector).x + in_base(part.goal.translation.vector).x);
    let table = in_base(Vec3::new(0.0, 0.0, c.scene.table.height)).z;
    let quarter = std::f64::consts::FRAC_PI_2;
    let turns = [
        Rotation::identity(),
        Rotation::from_axis_angle(&Vec3::z_axis(), quarter),
        Rotation::from_axis_angle(&Vec3::z_axis(), -quarter),
        Rotation::from_axis_angle(&Vec3::z_axis(), 2.0 * quarter),
        Rotation::from_axis_angle(&Vec3::x_axis(), quarter),
        Rotation::from_axis_angle(&Vec3::x_axis(), -quarter),
        Rotation::from_axis_angle(&Vec3::y_axis(), quarter),
        Rotation::from_axis_angle(&Vec3::y_axis(), -quarter),
    ];
    let mut orientations: Vec<Rotation> = Vec::new();
    for base_rotation in [to_base.rotation * part.goal.rotation, to_base.rotation * part.start.rotation] {
        for turn in &turns {
            let r = turn * base_rotation;
            if !orientations.iter().any(|o| o.angle_to(&r) < 1e-6) {
                orientations.push(r);
            }
        }
    }
    let mut poses = Vec::new();
    for h in HEIGHTS {
        for dx in X_OFFSETS {
            let at = Vec3::new(along + dx, across, table + h);
            for r in &orientations {
                poses.push(c.base * Pose::from_parts(at.into(), *r));
            }
        }
    }
    poses
}

/// Whether grasps `pick` (the giver's) and `place` (the taker's) can hold
/// the part at `pose` at once: the hands' boxes apart, the taker's IK with
/// the shared joints where the giver (at `q_giver`) has them, and the robot
/// holding it with both hands collision-free.
#[allow(clippy::too_many_arguments)]
fn screen_pair(c: &Context, req: &Request, giver: &Role, taker: &Role, pick: &Choice, place: &Choice, pose: &Pose, q_giver: &[f64]) -> bool {
    let set = &c.grasps[req.part];
    let (Some(hand_g), Some(hand_t)) = (set.hands.get(pick.grasp), set.hands.get(place.grasp)) else { return false };
    if hands_collide(hand_g, &(pose * pick.tcp), hand_t, &(pose * place.tcp)) {
        return false;
    }
    let Some(taker_q) = exchange_ik(c, taker.moving(), &(pose * place.tcp), q_giver) else { return false };
    let fingers_g = Fingers::of(c, giver.arm, set.grasps[pick.grasp].width);
    let fingers_t = Fingers::of(c, taker.arm, set.grasps[place.grasp].width);
    let q = fingers_t.set(&fingers_g.set(&full_of(c, taker.moving(), q_giver, &taker_q), fingers_g.closed), fingers_t.closed);
    let held = both_hold(c, req, giver.arm, pick, &fingers_g, &fingers_t);
    let world = worlds(c, req, giver.arm, pick, &fingers_g).without_part;
    collision(c, &q, &world, &[held]).is_none()
}

/// The part attached to the giver's hand at `pick`, which the fingers of
/// both hands may touch (both hold it).
fn both_hold(c: &Context, req: &Request, giver: &Arm, pick: &Choice, fingers_g: &Fingers, fingers_t: &Fingers) -> Attached {
    let mut held = Worlds::held(c, &req.candidate(giver, pick.grasp), &pick.tcp, fingers_g);
    held.allowed_links.extend(fingers_t.links.iter().copied());
    held
}

/// The obstacles of `arm` with `choice` (the part at its start, without it, at its goal).
fn worlds(c: &Context, req: &Request, arm: &Arm, choice: &Choice, fingers: &Fingers) -> Worlds {
    Worlds::new(c, &req.candidate(arm, choice.grasp), &choice.tcp, fingers)
}

/// The first collision of the robot at `q` (full configuration) with `world` and `held`.
fn collision(c: &Context, q: &[f64], world: &[Obstacle], held: &[Attached]) -> Option<crate::robot::collision::CollisionPair> {
    let poses = c.robot.link_poses(&Pose::identity(), q);
    c.robot.collision.first_collision(&c.robot.model, &poses, world, held)
}

fn last(path: &[Vec<f64>]) -> Vec<f64> {
    path.last().cloned().unwrap_or_default()
}

/// The giver's pick as a one-arm step plans it (its whole group): the hand
/// preshaped and closed at the step's start, the pregrasp, the approach
/// and the lift (checked, full configurations).
#[derive(Clone)]
struct Pick {
    choice: Choice,
    q_open: Vec<f64>,
    q_closed: Vec<f64>,
    /// The giver's group where the step starts, at the pregrasp, the grasp and the lift.
    reference: Vec<f64>,
    q_pregrasp: Vec<f64>,
    q_grasp: Vec<f64>,
    q_lift: Vec<f64>,
    approach: Vec<Vec<f64>>,
    lift: Vec<Vec<f64>>,
    stats: IkStats,
}

/// Plans the giver's pick with `choice`.
fn plan_pick(c: &Context, req: &Request, giver: &Arm, choice: &Choice) -> Outcome<Pick> {
    use SegmentKind::*;
    let fingers = Fingers::of(c, giver, c.grasps[req.part].grasps[choice.grasp].width);
    let poses = KeyPoses::new(c, &req.candidate(giver, choice.grasp), &choice.tcp);
    let worlds = worlds(c, req, giver, choice, &fingers);
    let mut sg = Solver { c, arm: giver, whole: giver, stats: IkStats::default() };
    let q_open = fingers.set(req.q_now, fingers.open);
    let q_closed = fingers.set(&q_open, fingers.closed);
    let reference = giver.group_values(&c.robot.model, req.q_now);
    let q_pregrasp = sg.ik("pregrasp", &poses.pregrasp, &q_open, &reference, &worlds.with_part, None)?;
    let approach = sg.line(Approach, &q_open, &q_pregrasp, &poses.grasp_start)?;
    let q_grasp = last(&approach);
    let lift = sg.line(Lift, &q_closed, &q_grasp, &poses.lift)?;
    let q_lift = last(&lift);
    let approach = sg.check(Approach, &approach, &q_open, &worlds.without_part, None)?;
    let lift = sg.check(Lift, &lift, &q_closed, &worlds.without_part, Some(&worlds.attached))?;
    Ok(Pick { choice: *choice, q_open, q_closed, reference, q_pregrasp, q_grasp, q_lift, approach, lift, stats: sg.stats })
}

/// Plans the whole handover step from the giver's planned `pick` with the
/// taker's `place` grasp, the part at `pose` during the exchange: every IK
/// problem first, then the lines' collision checks, then the joint-space paths.
#[allow(clippy::too_many_arguments)]
fn plan_pair(c: &Context, req: &Request, giver: &Role, taker: &Role, planned_pick: &Pick, place: &Choice, pose: &Pose) -> Outcome<PlannedStep> {
    use SegmentKind::*;
    let model = &c.robot.model;
    let set = &c.grasps[req.part];
    let pick = &planned_pick.choice;
    let fingers_g = Fingers::of(c, giver.arm, set.grasps[pick.grasp].width);
    let fingers_t = Fingers::of(c, taker.arm, set.grasps[place.grasp].width);
    let poses_t = KeyPoses::new(c, &req.candidate(taker.arm, place.grasp), &place.tcp);
    let worlds_g = worlds(c, req, giver.arm, pick, &fingers_g);
    let worlds_t = worlds(c, req, taker.arm, place, &fingers_t);
    let world = &worlds_g.without_part;
    // The part in both hands: attached to either, the other's fingers may touch it.
    let in_giver = both_hold(c, req, giver.arm, pick, &fingers_g, &fingers_t);
    let mut in_taker = worlds_t.attached.clone();
    in_taker.allowed_links.extend(fingers_g.links.iter().copied());

    // The giver has picked the part as a one-arm step does (its whole group).
    let Pick { q_open: q_open_g, q_closed: q_closed_g, reference, q_pregrasp, q_grasp, q_lift, approach: approach_g, lift, stats, .. } = planned_pick.clone();
    let mut sg = Solver { c, arm: giver.arm, whole: giver.arm, stats };
    let exchange_g = *pose * pick.tcp;
    let q_exchange_g = sg.ik("handover", &exchange_g, &q_closed_g, &q_lift, world, Some(&worlds_g.attached))?;
    let q_exchange = full_of(c, giver.arm, &q_closed_g, &q_exchange_g);

    // The taker approaches the part the giver holds, the shared joints kept.
    let mut st = Solver { c, arm: taker.moving(), whole: taker.arm, stats: sg.stats };
    let q_ready = fingers_t.set(&q_exchange, fingers_t.open);
    let taker_from = taker.moving().group_values(model, &q_ready);
    let exchange_t = *pose * place.tcp;
    let pre_t = exchange_t * Pose::translation(0.0, 0.0, -c.options.pregrasp_distance);
    let q_pre_t = st.ik("handover pregrasp", &pre_t, &q_ready, &taker_from, world, Some(&worlds_g.attached))?;
    let approach_t = st.line(Approach, &q_ready, &q_pre_t, &exchange_t)?;
    let q_taken = fingers_t.set(&st.full(&q_ready, &last(&approach_t)), fingers_t.closed);
    // The giver lets go and backs off along its approach axis, the shared joints kept.
    let mut sr = Solver { c, arm: giver.moving(), whole: giver.arm, stats: st.stats };
    let q_handoff = fingers_g.set(&q_taken, fingers_g.open);
    // As after a release: until the open hand has cleared the part (at the
    // handover pose), plus the starting offset, and at least GIVER_RETREAT.
    let part_solid = c.scene.parts[req.part].solid.as_ref();
    let clearing = set.hands.get(pick.grasp).map_or(0.0, |hand| crate::grasp::collision::hand_clearing(hand, &exchange_g, &(exchange_g.rotation * -Vec3::z()), &[(part_solid, *pose)], c.scene.planner.contact_tolerance));
    let back_to = exchange_g * Pose::translation(0.0, 0.0, -GIVER_RETREAT.max(clearing + c.scene.planner.starting_offset));
    let retreat_g = sr.line(Retreat, &q_handoff, &giver.moving().group_values(model, &q_handoff), &back_to)?;
    let giver_home = giver.moving().group_values(model, &c.robot.home);
    let q_given = full_of(c, giver.moving(), &sr.full(&q_handoff, &last(&retreat_g)), &giver_home);

    // The taker carries and inserts it as a one-arm step does (its whole group, the giver at home).
    let mut sp = Solver { c, arm: taker.arm, whole: taker.arm, stats: sr.stats };
    let (q_preinsert, insert, place_closed) = insertion(&mut sp, &poses_t, &worlds_t, &q_given, &taker.arm.group_values(model, &q_given))?;
    let q_insert = last(&insert);
    let place_open = fingers_t.set(&place_closed, fingers_t.open);

    // The lines' collision checks.
    let approach_t = sr.check_of(taker.moving(), Approach, &approach_t, &q_ready, world, Some(&in_giver))?;
    if let Some(pair) = collision(c, &q_taken, world, std::slice::from_ref(&in_giver)) {
        return Err(StepFailure::Collision { segment: Regrasp, waypoint: 0, pair, configuration: q_taken });
    }
    let retreat_g = sr.check_of(giver.moving(), Retreat, &retreat_g, &q_handoff, world, Some(&in_taker))?;
    let insert = sp.check(Insert, &insert, &place_closed, &worlds_t.without_part, None)?;
    let retreat_t = locked_retreat(&mut sp, &place_open, &q_insert, &poses_t.retreat, &worlds_t.without_part)?;

    // The joint-space paths.
    let part = &c.scene.parts[req.part].name;
    let joint = |arm: &Arm, segment: &'static str, base: &[f64], from: &[f64], to: &[f64], world: &std::sync::Arc<Vec<Obstacle>>, held: Option<&Attached>| plan_joint(c, arm, part, segment, base, from, to, world, held);
    let of = |arm: &Arm, q: &[f64]| arm.group_values(model, q);
    let transit_g = joint(giver.arm, "transit", &q_open_g, &reference, &q_pregrasp, &worlds_g.with_part, None)?;
    let pass = joint(giver.arm, "pass", &q_closed_g, &q_lift, &q_exchange_g, world, Some(&worlds_g.attached))?;
    let transit_t = joint(taker.moving(), "handover transit", &q_ready, &taker_from, &q_pre_t, world, Some(&worlds_g.attached))?;
    let retreated_g = last(&retreat_g);
    let home_g = joint(giver.moving(), "giver home", &retreated_g, &of(giver.moving(), &retreated_g), &giver_home, world, Some(&worlds_t.attached))?;
    let preinsert_full = sp.full(&place_closed, &q_preinsert);
    let transfer = joint(taker.arm, "transfer", &q_given, &of(taker.arm, &q_given), &of(taker.arm, &preinsert_full), world, Some(&worlds_t.attached))?;
    let retreated_t = last(&retreat_t);
    let home_t = joint(taker.arm, "transit home", &retreated_t, &of(taker.arm, &retreated_t), &of(taker.arm, &c.robot.home), &worlds_t.after, None)?;

    let by_giver = Some(giver.arm.name.clone());
    let planner = Some(c.options.planner);
    let moving = |kind: SegmentKind, arm: &Option<String>, waypoints: Vec<Vec<f64>>| Segment { kind, planner: None, planning_ms: 0.0, waypoints, gripper_opening: None, blends: Vec::new(), arm: arm.clone() };
    let planned = |kind: SegmentKind, arm: &Option<String>, (waypoints, planning_ms, blends): (Vec<Vec<f64>>, f64, Vec<f64>)| Segment { kind, planner, planning_ms, waypoints, gripper_opening: None, blends, arm: arm.clone() };
    let gripper = |kind: SegmentKind, arm: &Option<String>, fingers: &Fingers, q: Vec<f64>, value: f64| Segment { kind, planner: None, planning_ms: 0.0, waypoints: vec![q], gripper_opening: Some(fingers.stroke - 2.0 * value), blends: Vec::new(), arm: arm.clone() };
    let taker_seg = None;
    let segments = vec![
        gripper(Preshape, &by_giver, &fingers_g, q_open_g.clone(), fingers_g.open),
        planned(Transit, &by_giver, transit_g),
        moving(Approach, &by_giver, approach_g),
        gripper(Grasp, &by_giver, &fingers_g, full_of(c, giver.arm, &q_closed_g, &q_grasp), fingers_g.closed),
        moving(Lift, &by_giver, lift),
        planned(Pass, &by_giver, pass),
        gripper(Preshape, &taker_seg, &fingers_t, q_ready.clone(), fingers_t.open),
        planned(Transit, &taker_seg, transit_t),
        moving(Approach, &taker_seg, approach_t),
        gripper(Regrasp, &taker_seg, &fingers_t, q_taken.clone(), fingers_t.closed),
        gripper(Handoff, &by_giver, &fingers_g, q_handoff.clone(), fingers_g.open),
        moving(Retreat, &by_giver, retreat_g),
        planned(Transit, &by_giver, home_g),
        planned(Transfer, &taker_seg, transfer),
        moving(Insert, &taker_seg, insert),
        gripper(Release, &taker_seg, &fingers_t, full_of(c, taker.arm, &place_open, &q_insert), fingers_t.open),
        moving(Retreat, &taker_seg, retreat_t.clone()),
        planned(Transit, &taker_seg, home_t),
    ];
    let whole_t = |q: &[f64]| of(taker.arm, q);
    let configurations = KeyConfigurations {
        pregrasp: whole_t(&full_of(c, taker.moving(), &q_ready, &q_pre_t)),
        grasp: whole_t(&q_taken),
        lift: whole_t(&q_taken),
        preinsert: whole_t(&preinsert_full),
        insert: whole_t(&full_of(c, taker.arm, &place_closed, &q_insert)),
        retreat: whole_t(&last(&retreat_t)),
    };
    let handover = Handover {
        giver: giver.arm.name.clone(),
        giver_grasp_id: pick.grasp,
        giver_flipped: pick.flipped,
        giver_tcp_in_part: pick.tcp,
        pose: *pose,
        giver_configuration: of(giver.arm, &q_exchange),
        taker_configuration: whole_t(&q_taken),
    };
    Ok(PlannedStep {
        part: req.part,
        arm: taker.arm.name.clone(),
        grasp_id: place.grasp,
        flipped: place.flipped,
        tcp_in_part: place.tcp,
        direction: req.direction,
        configurations,
        segments,
        ik: sp.stats,
        carried: Some(Carried(worlds_t.attached.clone())),
        handover: Some(handover),
    })
}

/// Plans a handover of `part` as the first step of a plan (nothing placed,
/// every other moved part waiting at its start; inserted along +z from
/// `starting_offset` above its goal), whether or not one arm could carry it
/// alone: the handover on its own, for tests and benchmarks. The error
/// lists why each candidate failed.
pub fn plan_first_step_handover(scene: &crate::scene::Scene, robot: std::sync::Arc<crate::robot::Robot>, grasps: &[std::sync::Arc<crate::grasp::GraspSet>], part: usize, options: super::steps::StepOptions) -> std::result::Result<PlannedStep, Vec<String>> {
    use super::joint_planner::Ompl;
    use super::planner::PlanOptions;
    if part >= scene.parts.len() || part >= grasps.len() {
        return Err(vec![format!("no part {part}")]);
    }
    let ompl = Ompl { options: PlanOptions { planner: options.planner, time_limit: options.time_limit, resolution: options.resolution, simplify: true, seed: options.seed + 1, deadline: options.deadline } };
    let c = Context { excluded: &[], scene, robot: robot.clone(), grasps, options, base: scene.robot.base, planner: &ompl };
    let waiting: Vec<usize> = (0..scene.parts.len()).filter(|&i| i != part && !scene.parts[i].fixed).collect();
    let placed: Vec<usize> = (0..scene.parts.len()).filter(|&i| scene.parts[i].fixed).collect();
    let all: Vec<usize> = (0..grasps[part].grasps.len()).collect();
    let request = Request { part, direction: Vec3::z(), insertion_distance: scene.planner.starting_offset, placed: &placed, waiting: &waiting, q_now: &robot.home, pick_grasps: &all, place_grasps: &all };
    match plan_handover(&c, &request) {
        (Some(step), _) => Ok(step),
        (None, failures) => Err(failures.into_iter().map(|(giver, _, f)| format!("{giver} giving: {f}")).collect()),
    }
}
