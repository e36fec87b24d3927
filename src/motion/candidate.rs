//! One candidate of a step: the step planned with one arm and one grasp. Key
//! poses, IK at each (the nearest collision-free branch), straight Cartesian
//! lines for approach, lift, insertion and retreat (every waypoint IK-solved
//! and collision-checked), and joint-space paths for transit and transfer
//! from the [`JointPlanner`](super::joint_planner::JointPlanner).

use super::failure::StepFailure;
use super::joint_planner::{JointQuery, StateCheck};
use super::totg::{checked_blends, Timing};
use super::steps::{Context, IkStats, KeyConfigurations, PlannedStep, Segment, SegmentKind};
use crate::math::{Pose, Rotation, Vec3};
use crate::robot::collision::{Attached, Obstacle};
use crate::robot::group_collision::GroupCollision;
use crate::robot::ik::{self, IkOptions, IkSolution};
use crate::robot::Arm;
use std::sync::Arc;

type Outcome<T> = std::result::Result<T, StepFailure>;

/// What is tried: part `part` with `arm` and grasp `grasp_id`, inserted along
/// `direction` (n_o, world), with `placed` parts at their goals, `waiting`
/// ones at their starts, the robot at `q_now` (full configuration).
pub(super) struct Candidate<'a> {
    pub part: usize,
    pub arm: &'a Arm,
    pub grasp_id: usize,
    pub direction: Vec3,
    /// Where the insertion starts, m from the goal along `direction`.
    pub insertion_distance: f64,
    pub placed: &'a [usize],
    pub waiting: &'a [usize],
    pub q_now: &'a [f64],
    /// Parallel scheduling ([`super::overlap`]): the arm group without the
    /// joints it shares with the other arm (the waist), which moves in every
    /// IK problem and path of the step but the pre-insert pose and the
    /// transfer; the shared joints stay where `q_now` has them until the
    /// transfer and where the pre-insert pose has them after it, so that the
    /// other arm can move meanwhile. `None`: the whole group everywhere.
    pub locked: Option<&'a Arm>,
    /// Where the step's last transit goes: the robot's home (`true`), or the
    /// arm's home joints with the shared joints kept (`false`, parallel
    /// steps before the last).
    pub home_all: bool,
}

/// The hand of one step: its finger joints (configuration indices) and links,
/// its stroke (m), and the finger joint values (m from fully open) before the
/// grasp (`open`: the part's width plus a clearance) and holding it (`closed`).
pub(super) struct Fingers {
    pub joints: Vec<usize>,
    pub links: Vec<usize>,
    pub stroke: f64,
    pub open: f64,
    pub closed: f64,
}

impl Fingers {
    pub fn of(c: &Context, arm: &Arm, width: f64) -> Fingers {
        let model = &c.robot.model;
        let names = c.robot.grippers.get(&arm.name).cloned().unwrap_or_default();
        let joints = names.iter().filter_map(|j| model.joint(j).and_then(|i| model.joints[i].q_index)).collect();
        let links = names.iter().filter_map(|j| model.joint(j).map(|i| model.joints[i].child)).collect();
        let stroke = c.robot.stroke(&arm.name).unwrap_or(0.0);
        // Finger joint values (0 = fully open): the hand opens only to the part's
        // width plus a clearance before it approaches, and closes to the width.
        let joint_value = |opening: f64| (0.5 * (stroke - opening)).clamp(0.0, 0.5 * stroke);
        Fingers { joints, links, stroke, open: joint_value(crate::grasp::Gripper::approach_opening(width, stroke)), closed: joint_value(width) }
    }

    /// `q` with the fingers at `value`.
    pub fn set(&self, q: &[f64], value: f64) -> Vec<f64> {
        let mut out = q.to_vec();
        for &g in &self.joints {
            out[g] = value;
        }
        out
    }
}

/// The hand turned 180 degrees about its approach axis.
pub(super) fn flip() -> Pose {
    Pose::from_parts(Default::default(), Rotation::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI))
}

/// Plans the candidate with its grasp as found, then turned 180 degrees (the
/// same grasp for a parallel-jaw hand; it avoids wrist-roll limits).
pub(super) fn plan_step(c: &Context, cand: &Candidate) -> Outcome<PlannedStep> {
    let grasp = &c.grasps[cand.part].grasps[cand.grasp_id];
    let hand = Fingers::of(c, cand.arm, grasp.width);
    let upright = match plan_with_tcp(c, cand, &grasp.tcp, &hand) {
        Ok(planned) => return Ok(step(c, cand, &hand, false, grasp.tcp, planned)),
        Err(e) => e,
    };
    let turned_tcp = grasp.tcp * flip();
    match plan_with_tcp(c, cand, &turned_tcp, &hand) {
        Ok(planned) => Ok(step(c, cand, &hand, true, turned_tcp, planned)),
        Err(turned) => Err(StepFailure::BothTurns { upright: Box::new(upright), turned: Box::new(turned) }),
    }
}

fn step(c: &Context, cand: &Candidate, hand: &Fingers, flipped: bool, tcp: Pose, (configurations, segments, ik): (KeyConfigurations, Vec<Segment>, IkStats)) -> PlannedStep {
    let carried = Some(super::overlap::Carried(Worlds::held(c, cand, &tcp, hand)));
    PlannedStep { part: cand.part, arm: cand.arm.name.clone(), grasp_id: cand.grasp_id, flipped, tcp_in_part: tcp, direction: cand.direction, configurations, segments, ik, carried, handover: None }
}

/// The TCP's key poses of a step, world frame.
pub(super) struct KeyPoses {
    pub grasp_start: Pose,
    pub pregrasp: Pose,
    pub lift: Pose,
    pub grasp_goal: Pose,
    pub preinsert: Pose,
    pub retreat: Pose,
}

impl KeyPoses {
    pub fn new(c: &Context, cand: &Candidate, tcp: &Pose) -> KeyPoses {
        let o = c.options;
        let p = &c.scene.parts[cand.part];
        let back = |pose: Pose, d: f64| pose * Pose::translation(0.0, 0.0, -d);
        let up = |pose: Pose, v: Vec3| Pose::from_parts((pose.translation.vector + v).into(), pose.rotation);
        let grasp_start = p.start * tcp;
        let grasp_goal = p.goal * tcp;
        KeyPoses {
            grasp_start,
            pregrasp: back(grasp_start, o.pregrasp_distance),
            lift: up(grasp_start, Vec3::z() * o.lift_height),
            grasp_goal,
            preinsert: up(grasp_goal, cand.direction * cand.insertion_distance),
            retreat: back(grasp_goal, retreat_distance(c, cand, &grasp_goal)),
        }
    }
}

/// How far the hand backs off after the release: the step options' retreat
/// distance, or farther when the open hand (the shape the grasp planner
/// checked) still touches the assembly there: where it has cleared every
/// placed part and this one, plus the starting offset.
fn retreat_distance(c: &Context, cand: &Candidate, tcp_goal: &Pose) -> f64 {
    let scene = c.scene;
    let Some(hand) = c.grasps[cand.part].hands.get(cand.grasp_id) else {
        return c.options.retreat_distance;
    };
    let solids: Vec<(&crate::geometry::Solid, Pose)> = cand.placed.iter().chain([&cand.part]).map(|&i| (scene.parts[i].solid.as_ref(), scene.parts[i].goal)).collect();
    let back = tcp_goal.rotation * -Vec3::z();
    let clearing = crate::grasp::collision::hand_clearing(hand, tcp_goal, &back, &solids, scene.planner.contact_tolerance);
    c.options.retreat_distance.max(clearing + scene.planner.starting_offset)
}

/// The obstacles of a step, robot base frame: before the pick (this part at
/// its start), while carrying (without it; it is `attached` to the hand),
/// and after the release (this part at its goal).
pub(super) struct Worlds {
    pub with_part: Arc<Vec<Obstacle>>,
    pub without_part: Arc<Vec<Obstacle>>,
    pub after: Arc<Vec<Obstacle>>,
    pub attached: Attached,
}

impl Worlds {
    pub fn new(c: &Context, cand: &Candidate, tcp: &Pose, hand: &Fingers) -> Worlds {
        let scene = c.scene;
        let p = &scene.parts[cand.part];
        let mut others: Vec<(usize, Pose)> = cand.placed.iter().map(|&i| (i, scene.parts[i].goal)).collect();
        others.extend(cand.waiting.iter().map(|&i| (i, scene.parts[i].start)));
        let with = |extra: Option<Pose>| {
            let mut list = others.clone();
            list.extend(extra.map(|pose| (cand.part, pose)));
            Arc::new(world_obstacles(c, &list))
        };
        Worlds { with_part: with(Some(p.start)), without_part: with(None), after: with(Some(p.goal)), attached: Worlds::held(c, cand, tcp, hand) }
    }

    /// The part attached to the hand holding it at `tcp` (the TCP in the part frame).
    pub fn held(c: &Context, cand: &Candidate, tcp: &Pose, hand: &Fingers) -> Attached {
        let p = &c.scene.parts[cand.part];
        Attached { name: p.name.clone(), link: cand.arm.tcp_link, pose_in_link: tcp.inverse(), solid: p.solid.clone(), allowed_links: hand.links.clone() }
    }
}

/// The table and `parts` (at world poses), in the robot base frame.
fn world_obstacles(c: &Context, parts: &[(usize, Pose)]) -> Vec<Obstacle> {
    let t = &c.scene.table;
    let to_base = c.base.inverse();
    let mut out = vec![Obstacle::table_in(&to_base, t.height, t.center, t.size)];
    for (i, pose) in parts {
        out.push(Obstacle::solid(&c.scene.parts[*i].name, &c.scene.parts[*i].solid, &(to_base * pose)));
    }
    out
}

/// IK for one arm, with statistics.
pub(super) struct Solver<'a> {
    pub c: &'a Context<'a>,
    /// The joints the key poses and lines move (the candidate's `locked`
    /// arm, or the whole group).
    pub arm: &'a Arm,
    /// The whole arm group (the pre-insert pose, which may turn the waist).
    pub whole: &'a Arm,
    pub stats: IkStats,
}

impl Solver<'_> {
    /// The IK solution nearest to `reference` that is collision-free in
    /// `world` (another branch when the nearest one collides); `at` names the
    /// key pose.
    pub fn ik(&mut self, at: &'static str, target_world: &Pose, q_full: &[f64], reference: &[f64], world: &[Obstacle], held: Option<&Attached>) -> Outcome<Vec<f64>> {
        let (nearest, _) = self.ik_branches(at, target_world, q_full, reference, world, held)?;
        Ok(self.chosen(nearest))
    }

    /// The collision-free IK branches at `target_world` (up to six): the
    /// nearest to `reference`, which [`Solver::ik`] returns, and the others.
    /// None is counted in the statistics until it is [`Solver::chosen`].
    fn ik_branches(&mut self, at: &'static str, target_world: &Pose, q_full: &[f64], reference: &[f64], world: &[Obstacle], held: Option<&Attached>) -> Outcome<(IkSolution, Vec<IkSolution>)> {
        self.ik_branches_of(self.arm, at, target_world, q_full, reference, world, held)
    }

    /// [`Solver::ik_branches`] of the joints of `arm`.
    #[allow(clippy::too_many_arguments)]
    fn ik_branches_of(&mut self, arm: &Arm, at: &'static str, target_world: &Pose, q_full: &[f64], reference: &[f64], world: &[Obstacle], held: Option<&Attached>) -> Outcome<(IkSolution, Vec<IkSolution>)> {
        let target = self.c.base.inverse() * target_world;
        let opt = IkOptions { seed: self.c.options.seed, ..IkOptions::default() };
        let p = target_world.translation.vector;
        let position = [p.x, p.y, p.z];
        let solutions = ik::solve_several(&self.c.robot.model, arm, &target, q_full, reference, &opt, 6).map_err(|failure| StepFailure::Ik { at, target: position, failure })?;
        let held: Vec<Attached> = held.into_iter().cloned().collect();
        let mut first_hit = None;
        let mut free = Vec::new();
        for s in solutions {
            let q = full_of(self.c, arm, q_full, &s.q);
            let poses = self.c.robot.link_poses(&Pose::identity(), &q);
            match self.c.robot.collision.first_collision(&self.c.robot.model, &poses, world, &held) {
                None => free.push(s),
                Some(pair) => {
                    first_hit.get_or_insert((pair, s.q));
                }
            }
        }
        let mut free = free.into_iter();
        if let Some(nearest) = free.next() {
            return Ok((nearest, free.collect()));
        }
        let (pair, configuration) = first_hit.unwrap_or_default();
        Err(StepFailure::IkCollides { at, target: position, pair, configuration })
    }

    /// The IK solution used at a key pose: counted in the statistics.
    fn chosen(&mut self, solution: IkSolution) -> Vec<f64> {
        self.record(solution.position_error, solution.orientation_error);
        solution.q
    }

    fn record(&mut self, position: f64, orientation: f64) {
        self.stats.waypoints_checked += 1;
        self.stats.max_position_error = self.stats.max_position_error.max(position);
        self.stats.max_orientation_error = self.stats.max_orientation_error.max(orientation);
    }

    /// `base` (full configuration) with the solver's joints at `group`.
    pub fn full(&self, base: &[f64], group: &[f64]) -> Vec<f64> {
        full_of(self.c, self.arm, base, group)
    }

    /// The straight line of `segment` from the group at `from` to `to_world`,
    /// every waypoint IK-solved (the group's joints).
    pub fn line(&mut self, segment: SegmentKind, base: &[f64], from: &[f64], to_world: &Pose) -> Outcome<Vec<Vec<f64>>> {
        self.line_of(self.arm, segment, base, from, to_world)
    }

    /// [`Solver::line`] of the joints of `arm`.
    fn line_of(&mut self, arm: &Arm, segment: SegmentKind, base: &[f64], from: &[f64], to_world: &Pose) -> Outcome<Vec<Vec<f64>>> {
        let target = self.c.base.inverse() * to_world;
        let opt = IkOptions { seed: self.c.options.seed, ..IkOptions::default() };
        let path = ik::straight_line(&self.c.robot.model, arm, base, from, &target, self.c.options.cartesian_step, self.c.options.max_joint_step, &opt).map_err(|failure| StepFailure::Line { segment, failure })?;
        for s in &path[1..] {
            self.record(s.position_error, s.orientation_error);
        }
        Ok(path.into_iter().map(|s| s.q).collect())
    }

    /// A solved line as full configurations (the rest of the robot at
    /// `base`), each collision-checked in `world` (with `held` attached,
    /// except where the lifted part still touches its support).
    pub fn check(&self, segment: SegmentKind, path: &[Vec<f64>], base: &[f64], world: &[Obstacle], held: Option<&Attached>) -> Outcome<Vec<Vec<f64>>> {
        self.check_of(self.arm, segment, path, base, world, held)
    }

    /// [`Solver::check`] of a path of the joints of `arm`.
    pub fn check_of(&self, arm: &Arm, segment: SegmentKind, path: &[Vec<f64>], base: &[f64], world: &[Obstacle], held: Option<&Attached>) -> Outcome<Vec<Vec<f64>>> {
        let mut out = Vec::with_capacity(path.len());
        for (k, g) in path.iter().enumerate() {
            let q = full_of(self.c, arm, base, g);
            let poses = self.c.robot.link_poses(&Pose::identity(), &q);
            let near_contact = segment == SegmentKind::Lift && k < 3;
            let held_list: Vec<Attached> = held.filter(|_| !near_contact).into_iter().cloned().collect();
            if let Some(pair) = self.c.robot.collision.first_collision(&self.c.robot.model, &poses, world, &held_list) {
                return Err(StepFailure::Collision { segment, waypoint: k, pair, configuration: q });
            }
            out.push(q);
        }
        Ok(out)
    }
}

/// `base` (full configuration) with `arm`'s joints at `group`.
pub(super) fn full_of(c: &Context, arm: &Arm, base: &[f64], group: &[f64]) -> Vec<f64> {
    let mut q = base.to_vec();
    arm.set_group_values(&c.robot.model, &mut q, group);
    q
}

/// The Cartesian lines of a step (full configurations), the key
/// configurations (the whole arm group's joints), and the robot holding
/// the part at the pre-insert pose (the fingers closed; the shared joints
/// where the insertion has them).
struct Lines {
    approach: Vec<Vec<f64>>,
    lift: Vec<Vec<f64>>,
    insert: Vec<Vec<f64>>,
    retreat: Vec<Vec<f64>>,
    keys: KeyConfigurations,
    place_closed: Vec<f64>,
}

/// IK at the key poses and along the straight lines between them; then
/// (once every IK problem is solved) the lines' collision checks.
fn solve_lines(solver: &mut Solver, poses: &KeyPoses, worlds: &Worlds, hand: &Fingers, q_open: &[f64], q_closed: &[f64], reference: &[f64]) -> Outcome<Lines> {
    let last = |path: &[Vec<f64>]| path.last().cloned().unwrap_or_default();
    let q_pregrasp = solver.ik("pregrasp", &poses.pregrasp, q_open, reference, &worlds.with_part, None)?;
    let approach = solver.line(SegmentKind::Approach, q_open, &q_pregrasp, &poses.grasp_start)?;
    let q_grasp = last(&approach);
    let lift = solver.line(SegmentKind::Lift, q_closed, &q_grasp, &poses.lift)?;
    let q_lift = last(&lift);
    let (q_preinsert, insert, place_closed) = insertion(solver, poses, worlds, q_closed, &q_lift)?;
    let place_open = hand.set(&place_closed, hand.open);
    let q_insert = last(&insert);
    // With the waist locked the retreat is solved last: one the arm cannot
    // make with the waist where it is may turn it.
    let locked = solver.arm.dof() < solver.whole.dof();
    let retreat_line = if locked { None } else { Some(solver.line(SegmentKind::Retreat, &place_open, &q_insert, &poses.retreat)?) };
    let approach = solver.check(SegmentKind::Approach, &approach, q_open, &worlds.without_part, None)?;
    let lift = solver.check(SegmentKind::Lift, &lift, q_closed, &worlds.without_part, Some(&worlds.attached))?;
    // The insertion's swept volume was checked by the sequence planner; the part
    // touches its supports at the end, so only the robot is checked here.
    let insert = solver.check(SegmentKind::Insert, &insert, &place_closed, &worlds.without_part, None)?;
    let retreat = match retreat_line {
        Some(line) => solver.check(SegmentKind::Retreat, &line, &place_open, &worlds.without_part, None)?,
        None => locked_retreat(solver, &place_open, &q_insert, &poses.retreat, &worlds.without_part)?,
    };
    let q_retreat = last(&retreat);
    let whole = |base: &[f64], g: &[f64]| solver.whole.group_values(&solver.c.robot.model, &solver.full(base, g));
    let keys = KeyConfigurations {
        pregrasp: whole(q_open, &q_pregrasp),
        grasp: whole(q_closed, &q_grasp),
        lift: whole(q_closed, &q_lift),
        preinsert: whole(&place_closed, &q_preinsert),
        insert: whole(&place_closed, &q_insert),
        retreat: solver.whole.group_values(&solver.c.robot.model, &q_retreat),
    };
    Ok(Lines { approach, lift, insert, retreat, keys, place_closed })
}

/// The straight retreat from `q_from` (the solver's joints, the rest of the
/// robot at `base`) to `to_world`, checked in `world`: with the solver's
/// (locked) joints first, then, when they cannot make it, with the whole
/// group (which may turn the waist). The first failure is the one reported.
pub(super) fn locked_retreat(solver: &mut Solver, base: &[f64], q_from: &[f64], to_world: &Pose, world: &[Obstacle]) -> Outcome<Vec<Vec<f64>>> {
    let retreat_with = |solver: &mut Solver, arm: &Arm| -> Outcome<Vec<Vec<f64>>> {
        let from = arm.group_values(&solver.c.robot.model, &solver.full(base, q_from));
        let line = solver.line_of(arm, SegmentKind::Retreat, base, &from, to_world)?;
        solver.check_of(arm, SegmentKind::Retreat, &line, base, world, None)
    };
    let (line_arm, whole_arm) = (solver.arm, solver.whole);
    match retreat_with(solver, line_arm) {
        Ok(found) => Ok(found),
        Err(failure) => retreat_with(solver, whole_arm).map_err(|_| failure),
    }
}

/// The pre-insert configuration and the straight insertion from it. First
/// from the IK branch nearest the lift; when that line fails (a long
/// insertion line can cross a wrist singularity from one branch and not from
/// another), the line solved outward from the branch that places the part
/// (nearest the lift at the goal), then the other pre-insert branches. The
/// first failure is the one reported.
///
/// With the waist locked (parallel scheduling) the pre-insert pose is tried
/// with the waist where it is first, then with the whole group, which may
/// turn it (and the transfer then turns it). Also returns the robot at the
/// pre-insert pose (fingers closed).
pub(super) fn insertion(solver: &mut Solver, poses: &KeyPoses, worlds: &Worlds, q_closed: &[f64], q_lift: &[f64]) -> Outcome<(Vec<f64>, Vec<Vec<f64>>, Vec<f64>)> {
    if solver.arm.dof() < solver.whole.dof() {
        if let Ok(found) = insertion_with(solver, solver.arm, poses, worlds, q_closed, q_lift) {
            return Ok(found);
        }
    }
    insertion_with(solver, solver.whole, poses, worlds, q_closed, q_lift)
}

/// [`insertion`] with the pre-insert pose solved for the joints of `reach`.
fn insertion_with(solver: &mut Solver, reach: &Arm, poses: &KeyPoses, worlds: &Worlds, q_closed: &[f64], q_lift: &[f64]) -> Outcome<(Vec<f64>, Vec<Vec<f64>>, Vec<f64>)> {
    let (whole, c) = (reach, solver.c);
    let model = &c.robot.model;
    let reference = whole.group_values(model, &solver.full(q_closed, q_lift));
    let (nearest, others) = solver.ik_branches_of(whole, "preinsert", &poses.preinsert, q_closed, &reference, &worlds.without_part, Some(&worlds.attached))?;
    // The line from a branch: the rest of the robot (the shared joints) where the branch has it.
    let from_branch = |solver: &mut Solver, branch: &IkSolution| -> Outcome<(Vec<f64>, Vec<Vec<f64>>, Vec<f64>)> {
        let base = full_of(solver.c, whole, q_closed, &branch.q);
        let from = solver.arm.group_values(model, &base);
        let line = solver.line(SegmentKind::Insert, &base, &from, &poses.grasp_goal)?;
        Ok((from, line, base))
    };
    let failure = match from_branch(solver, &nearest) {
        Ok(found) => {
            solver.chosen(nearest);
            return Ok(found);
        }
        Err(failure) => failure,
    };
    if let Some((q_preinsert, line)) = outward_insertion(solver, poses, worlds, q_closed, q_lift) {
        return Ok((q_preinsert, line, q_closed.to_vec()));
    }
    for branch in others {
        if let Ok(found) = from_branch(solver, &branch) {
            solver.chosen(branch);
            return Ok(found);
        }
    }
    Err(failure)
}

/// The insertion solved from the goal out to the pre-insert pose and
/// reversed, when its start is collision-free with the part in the hand.
fn outward_insertion(solver: &mut Solver, poses: &KeyPoses, worlds: &Worlds, q_closed: &[f64], q_lift: &[f64]) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
    // At the goal the part touches the assembly: the robot alone is checked.
    let q_goal = solver.ik("insert", &poses.grasp_goal, q_closed, q_lift, &worlds.without_part, None).ok()?;
    let mut line = solver.line(SegmentKind::Insert, q_closed, &q_goal, &poses.preinsert).ok()?;
    line.reverse();
    let q_preinsert = line.first()?.clone();
    let q = solver.full(q_closed, &q_preinsert);
    let poses_now = solver.c.robot.link_poses(&Pose::identity(), &q);
    let held = [worlds.attached.clone()];
    solver.c.robot.collision.first_collision(&solver.c.robot.model, &poses_now, &worlds.without_part, &held).is_none().then_some((q_preinsert, line))
}

fn plan_with_tcp(c: &Context, cand: &Candidate, tcp: &Pose, hand: &Fingers) -> Outcome<(KeyConfigurations, Vec<Segment>, IkStats)> {
    let whole = cand.arm;
    // Where the waist is locked, the lines and the transits move the arm alone.
    let arm = cand.locked.unwrap_or(whole);
    let model = &c.robot.model;
    let poses = KeyPoses::new(c, cand, tcp);
    let worlds = Worlds::new(c, cand, tcp, hand);
    let mut solver = Solver { c, arm, whole, stats: IkStats::default() };
    let reference = arm.group_values(model, cand.q_now);
    let q_open = hand.set(cand.q_now, hand.open);
    let q_closed = hand.set(&q_open, hand.closed);
    let lines = solve_lines(&mut solver, &poses, &worlds, hand, &q_open, &q_closed, &reference)?;
    let k = &lines.keys;
    let place_open = hand.set(&lines.place_closed, hand.open);
    let last = |path: &[Vec<f64>]| path.last().cloned().unwrap_or_default();
    let part = &c.scene.parts[cand.part].name;
    let joint = |arm: &Arm, segment: &'static str, base: &[f64], from: &[f64], to: &[f64], world: &Arc<Vec<Obstacle>>, held: Option<&Attached>| plan_joint(c, arm, part, segment, base, from, to, world, held);
    let pregrasp = arm.group_values(model, &full_of(c, whole, &q_open, &k.pregrasp));
    let transit = joint(arm, "transit", &q_open, &reference, &pregrasp, &worlds.with_part, None)?;
    // The transfer turns the waist only when the pre-insert pose needs it.
    let turns = whole.joints.iter().any(|j| !arm.joints.contains(j) && model.joints[*j].q_index.is_some_and(|i| lines.place_closed[i] != q_closed[i]));
    let transfer = if turns || arm.dof() == whole.dof() {
        joint(whole, "transfer", &q_closed, &k.lift, &k.preinsert, &worlds.without_part, Some(&worlds.attached))?
    } else {
        let of = |q: &[f64]| arm.group_values(model, q);
        joint(arm, "transfer", &q_closed, &of(&last(&lines.lift)), &of(&lines.insert.first().cloned().unwrap_or_default()), &worlds.without_part, Some(&worlds.attached))?
    };
    // From where the retreat ended (it may have turned the waist).
    let retreated = last(&lines.retreat);
    let back_home = if cand.home_all {
        joint(whole, "transit home", &retreated, &k.retreat, &whole.group_values(model, &c.robot.home), &worlds.after, None)?
    } else {
        joint(arm, "transit home", &retreated, &arm.group_values(model, &retreated), &arm.group_values(model, &c.robot.home), &worlds.after, None)?
    };

    let opening = |value: f64| Some(hand.stroke - 2.0 * value);
    let planner = Some(c.options.planner);
    let moving = |kind: SegmentKind, waypoints: Vec<Vec<f64>>| Segment { kind, planner: None, planning_ms: 0.0, waypoints, gripper_opening: None, blends: Vec::new(), arm: None };
    let planned = |(waypoints, planning_ms, blends): (Vec<Vec<f64>>, f64, Vec<f64>)| Segment { kind: SegmentKind::Transit, planner, planning_ms, waypoints, gripper_opening: None, blends, arm: None };
    let gripper = |kind: SegmentKind, q: Vec<f64>, value: f64| Segment { kind, planner: None, planning_ms: 0.0, waypoints: vec![q], gripper_opening: opening(value), blends: Vec::new(), arm: None };
    let segments = vec![
        gripper(SegmentKind::Preshape, q_open.clone(), hand.open),
        planned(transit),
        moving(SegmentKind::Approach, lines.approach.clone()),
        gripper(SegmentKind::Grasp, full_of(c, whole, &q_closed, &k.grasp), hand.closed),
        moving(SegmentKind::Lift, lines.lift.clone()),
        Segment { kind: SegmentKind::Transfer, ..planned(transfer) },
        moving(SegmentKind::Insert, lines.insert.clone()),
        gripper(SegmentKind::Release, full_of(c, whole, &place_open, &k.insert), hand.open),
        moving(SegmentKind::Retreat, lines.retreat.clone()),
        planned(back_home),
    ];
    Ok((lines.keys, segments, solver.stats))
}

/// A joint-space path of the arm group with the rest of the robot at `base`
/// (full configurations), its planning time, ms, and its checked blend
/// deviations (empty when the step options stop at every vertex).
#[allow(clippy::too_many_arguments)]
pub(super) fn plan_joint(c: &Context, arm: &Arm, part: &str, segment: &'static str, base: &[f64], from: &[f64], to: &[f64], world: &Arc<Vec<Obstacle>>, held: Option<&Attached>) -> Outcome<(Vec<Vec<f64>>, f64, Vec<f64>)> {
    let held_list: Vec<Attached> = held.into_iter().cloned().collect();
    // Prepared once per query: the same verdict as the full-configuration check, faster.
    let checker = GroupCollision::new(&c.robot.model, &c.robot.collision, arm, base, world.clone(), &held_list).map_err(|e| StepFailure::JointPath { segment, status: None, error: Some(e) })?;
    let checker = Arc::new(checker);
    let for_query = checker.clone();
    let valid: StateCheck = Box::new(move |g: &[f64]| for_query.is_free(g));
    let (lower, upper) = planning_bounds(&arm.lower, &arm.upper, from, to);
    let query = JointQuery { arm: &arm.name, part, segment, lower: &lower, upper: &upper, start: from, goal: to, valid };
    let path = c.planner.plan(query)?;
    // The blends leave the planned segments: their arcs are checked with the
    // same checker at the same resolution as the path.
    let blends = match c.options.timing {
        Timing::Stop => Vec::new(),
        Timing::Blend => checked_blends(&path.waypoints, c.options.resolution, &|g: &[f64]| checker.is_free(g)),
    };
    let model = &c.robot.model;
    let waypoints = path
        .waypoints
        .iter()
        .map(|g| {
            let mut q = base.to_vec();
            arm.set_group_values(model, &mut q, g);
            q
        })
        .collect();
    Ok((waypoints, path.planning_ms, blends))
}

/// The joint planner's bounds for one query: the joints' limits within one
/// turn (-pi to pi: a joint with a wider range, such as a UR5e's +-2 pi, is
/// searched over one turn), widened to hold the query's start and goal (an
/// IK solution may lie beyond pi within the joint's real limits).
fn planning_bounds(lower: &[f64], upper: &[f64], from: &[f64], to: &[f64]) -> (Vec<f64>, Vec<f64>) {
    use std::f64::consts::PI;
    let at = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
    let low = lower.iter().enumerate().map(|(k, l)| l.max(-PI).min(at(from, k)).min(at(to, k))).collect();
    let high = upper.iter().enumerate().map(|(k, u)| u.min(PI).max(at(from, k)).max(at(to, k))).collect();
    (low, high)
}

#[cfg(test)]
mod tests {
    use super::planning_bounds;
    use std::f64::consts::PI;

    #[test]
    fn the_planner_searches_one_turn_but_always_holds_the_start_and_the_goal() {
        let (two_pi, nextage) = ([-2.0 * PI, 2.0 * PI], [-2.84489, 2.84489]);
        // A UR5e-like joint: one turn, widened to a goal at 4 rad.
        assert_eq!(planning_bounds(&[two_pi[0]], &[two_pi[1]], &[0.0], &[4.0]), (vec![-PI], vec![4.0]));
        assert_eq!(planning_bounds(&[two_pi[0]], &[two_pi[1]], &[-3.5], &[1.0]), (vec![-3.5], vec![PI]));
        // A NEXTAGE joint: its own limits, inside one turn.
        assert_eq!(planning_bounds(&[nextage[0]], &[nextage[1]], &[0.5], &[-1.0]), (vec![nextage[0]], vec![nextage[1]]));
    }
}
