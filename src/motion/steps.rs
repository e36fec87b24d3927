//! The step planner: turns the chosen assembly order into IK-checked,
//! collision-free joint trajectories of the dual-arm robot. For each step it
//! picks an arm and an accessible grasp, solves IK at every key pose, makes the
//! approach, lift, insertion and retreat straight Cartesian lines, and plans
//! transit and transfer with OMPL; when something fails it falls back (next
//! grasp, other arm, next order) and records why.

use super::candidate::{plan_step, Candidate};
use super::failure::{explain, Fallback, StepFailure};
use super::joint_planner::{JointPlanner, Ompl};
use super::overlap::ScheduleMode;
use super::planner::{PlanOptions, Planner};
use crate::error::{Error, Result};
use crate::geometry::Solid;
use crate::grasp::{grasp_collision, GraspSet, Obstacles as HandObstacles};
use crate::math::{Pose, Vec3};
use crate::robot::{Arm, Robot};
use crate::scene::Scene;
use crate::sequence::SequenceResult;
use std::sync::Arc;

/// Parameters of the step planner. Lengths in metres.
#[derive(Debug, Clone, Copy)]
pub struct StepOptions {
    /// OMPL planner for transit and transfer.
    pub planner: Planner,
    /// Seconds per OMPL query.
    pub time_limit: f64,
    /// Joint-space collision-check resolution, rad.
    pub resolution: f64,
    /// How far the pregrasp backs off along the approach axis.
    pub pregrasp_distance: f64,
    /// How high the part is lifted off its start pose.
    pub lift_height: f64,
    /// How far the hand retreats along its approach axis after release.
    pub retreat_distance: f64,
    /// Largest Cartesian step between waypoint targets of straight lines (1.8 mm,
    /// so that reached waypoints, each within 0.1 mm of its target, are at most 2 mm apart).
    pub cartesian_step: f64,
    /// Largest joint step between straight-line waypoints, rad.
    pub max_joint_step: f64,
    /// Grasps tried per arm and step before giving up on the arm.
    pub grasps_per_arm: usize,
    /// How transit and transfer are timed: blended at the vertices
    /// (collision-checked) or stopping at each.
    pub timing: super::totg::Timing,
    /// Whether the arms work at once (parallel: the waist locked while
    /// both move, the next pick overlapping the previous insertion) or take
    /// turns (sequential), [`super::overlap`].
    pub schedule: super::overlap::ScheduleMode,
    /// Random seed.
    pub seed: u64,
    /// When the whole run must stop (`--time-limit`): passed to every OMPL
    /// query, which stops when it passes, and no further candidate is tried
    /// after it. `None`: no deadline.
    pub deadline: Option<std::time::Instant>,
}

impl Default for StepOptions {
    fn default() -> Self {
        StepOptions {
            planner: Planner::RRTConnect,
            time_limit: 1.0,
            resolution: 0.02,
            pregrasp_distance: 0.10,
            lift_height: 0.10,
            retreat_distance: 0.10,
            cartesian_step: 0.0018,
            max_joint_step: 0.1,
            grasps_per_arm: 40,
            timing: super::totg::Timing::Blend,
            schedule: super::overlap::ScheduleMode::Parallel,
            seed: 0,
            deadline: None,
        }
    }
}

/// Kinds of segment (SPEC: transit, approach, grasp, lift, transfer, insert,
/// release, retreat; and preshape, which opens or closes the hand, where it is,
/// to the part's width plus a clearance before the transit to it). A handover
/// step ([`super::handover`]) adds three: the giver's pass (it carries the
/// part from the lift to the handover pose), the taker's regrasp (it closes on
/// the part the giver still holds) and the giver's handoff (it opens).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentKind {
    Preshape,
    Transit,
    Approach,
    Grasp,
    Lift,
    Transfer,
    Insert,
    Release,
    Retreat,
    Pass,
    Regrasp,
    Handoff,
}

/// One piece of motion of a step.
#[derive(Debug, Clone)]
pub struct Segment {
    /// What it does.
    pub kind: SegmentKind,
    /// The OMPL planner, for transit and transfer.
    pub planner: Option<Planner>,
    /// OMPL's planning time, ms (0 for Cartesian and gripper segments).
    pub planning_ms: f64,
    /// Full robot configurations (model order), first = where the previous segment ended.
    pub waypoints: Vec<Vec<f64>>,
    /// For grasp and release: the target opening of the arm's gripper, m.
    pub gripper_opening: Option<f64>,
    /// For OMPL paths timed with blends: per waypoint, the largest deviation
    /// (rad) of the blend at that vertex whose arc was collision-checked (0:
    /// stop there). Empty: stop at every vertex.
    pub blends: Vec<f64>,
    /// The arm group that moves in this segment (whose hand acts, for a
    /// gripper segment) when it is not the step's own arm: the giver's
    /// segments of a handover step. `None`: the step's arm.
    pub arm: Option<String>,
}

/// IK statistics of a step.
#[derive(Debug, Clone, Copy, Default)]
pub struct IkStats {
    /// IK problems solved (key poses and straight-line waypoints).
    pub waypoints_checked: usize,
    /// Largest remaining position error, m.
    pub max_position_error: f64,
    /// Largest remaining orientation error, rad.
    pub max_orientation_error: f64,
}

/// Key configurations of a step (the arm group's joints, robot.toml order).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct KeyConfigurations {
    pub pregrasp: Vec<f64>,
    pub grasp: Vec<f64>,
    pub lift: Vec<f64>,
    pub preinsert: Vec<f64>,
    pub insert: Vec<f64>,
    pub retreat: Vec<f64>,
}

/// A planned step.
#[derive(Debug, Clone)]
pub struct PlannedStep {
    /// Part index.
    pub part: usize,
    /// Arm group name.
    pub arm: String,
    /// Grasp id (in the part's grasp set).
    pub grasp_id: usize,
    /// Whether the hand is turned 180 degrees about the approach axis (the same grasp for a parallel-jaw hand).
    pub flipped: bool,
    /// The grasp actually used: the TCP in the part frame.
    pub tcp_in_part: Pose,
    /// n_o, world.
    pub direction: Vec3,
    /// Key configurations.
    pub configurations: KeyConfigurations,
    /// The motion.
    pub segments: Vec<Segment>,
    /// IK statistics.
    pub ik: IkStats,
    /// The part as attached to the hand from the grasp to the release (for
    /// the parallel schedule's check of the arms against each other).
    pub carried: Option<super::overlap::Carried>,
    /// When the part is handed over in the air: the arm that picks it (the
    /// giver), its grasp and where the exchange happens. `arm`, `grasp_id`,
    /// `flipped` and `tcp_in_part` above are then the taker's, the arm that
    /// inserts. `None`: one arm picks and inserts.
    pub handover: Option<super::handover::Handover>,
}

impl PlannedStep {
    /// The arm group that moves in `segment` of this step.
    pub fn arm_of<'a>(&'a self, segment: &'a Segment) -> &'a str {
        segment.arm.as_deref().unwrap_or(&self.arm)
    }
}

/// The motion plan of a whole order.
#[derive(Debug, Clone)]
pub struct MotionPlan {
    /// The order planned (part indices), the fixed parts first.
    pub order: Vec<usize>,
    /// Steps in order, one per moved part (fixed parts have none).
    pub steps: Vec<PlannedStep>,
    /// Everything rejected on the way.
    pub fallbacks: Vec<Fallback>,
    /// The robot's configuration at the start (home).
    pub start: Vec<f64>,
    /// How the steps were planned and are timed: parallel steps (their
    /// waist locked outside the transfer) overlap, the others follow each
    /// other.
    pub schedule: super::overlap::ScheduleMode,
}

/// What planning an order needs: the scene, the robot, the grasps, the
/// options and the joint planner.
pub(super) struct Context<'a> {
    pub excluded: &'a [(usize, usize)],
    pub scene: &'a Scene,
    pub robot: Arc<Robot>,
    pub grasps: &'a [Arc<GraspSet>],
    pub options: StepOptions,
    pub base: Pose,
    pub planner: &'a dyn JointPlanner,
}

/// Plans the motion for the best order of `sequence` that the robot can
/// execute, trying the optimal orders first and then the other feasible ones.
pub fn plan_steps(scene: &Scene, robot: Arc<Robot>, grasps: &[Arc<GraspSet>], sequence: &SequenceResult, options: StepOptions) -> Result<MotionPlan> {
    plan_steps_excluding(scene, robot, grasps, sequence, options, &[])
}

/// [`plan_steps`] without the (part, grasp id) pairs in `excluded` (grasps that
/// failed in simulation, for example).
pub fn plan_steps_excluding(scene: &Scene, robot: Arc<Robot>, grasps: &[Arc<GraspSet>], sequence: &SequenceResult, options: StepOptions, excluded: &[(usize, usize)]) -> Result<MotionPlan> {
    let ompl = Ompl { options: PlanOptions { planner: options.planner, time_limit: options.time_limit, resolution: options.resolution, simplify: true, seed: options.seed + 1, deadline: options.deadline } };
    plan_steps_with(scene, robot, grasps, sequence, options, excluded, &ompl)
}

/// [`plan_steps_excluding`] with any joint planner (OMPL, or a scripted one in tests).
pub fn plan_steps_with(scene: &Scene, robot: Arc<Robot>, grasps: &[Arc<GraspSet>], sequence: &SequenceResult, mut options: StepOptions, excluded: &[(usize, usize)], planner: &dyn JointPlanner) -> Result<MotionPlan> {
    // One moved part has no other step to overlap: it is planned one arm at a
    // time, with the waist free (the plan records the mode it was planned in).
    if scene.parts.iter().filter(|p| !p.fixed).count() < 2 {
        options.schedule = ScheduleMode::Sequential;
    }
    let context = Context { excluded, scene, robot, grasps, options, base: scene.robot.base, planner };
    // Grasps excluded by the caller are reported, not silently dropped.
    let mut fallbacks: Vec<Fallback> = excluded
        .iter()
        .map(|&(part, grasp)| Fallback::new(Vec::new(), None, scene.parts.get(part).map(|p| p.name.clone()), None, Some(grasp), StepFailure::FailedInSimulation))
        .collect();
    let feasible: Vec<&crate::sequence::OrderResult> = sequence.orders.iter().filter(|o| o.score > 0.0).collect();
    if feasible.is_empty() {
        return Err(Error::Infeasible("the sequence planner found no feasible order".into()));
    }
    for order in feasible {
        match plan_order(&context, order, &mut fallbacks) {
            Ok(steps) => return Ok(MotionPlan { order: order.order.clone(), steps, fallbacks, start: context.robot.home.clone(), schedule: options.schedule }),
            Err(failure) => fallbacks.push(Fallback::new(names(scene, &order.order), None, None, None, None, failure)),
        }
    }
    // Co-optimal orders beyond the listed ones were never tried: say so.
    let untried = if sequence.optimal_truncated() {
        format!("\n  ({} more co-optimal orders were not listed and not tried: raise --max-orders)", sequence.optimal_count - sequence.optimal.len() as u128)
    } else {
        String::new()
    };
    Err(Error::Infeasible(format!("no order could be executed by the robot:\n{}{untried}", explain(&fallbacks))))
}

fn names(scene: &Scene, order: &[usize]) -> Vec<String> {
    order.iter().map(|&i| scene.parts[i].name.clone()).collect()
}

fn plan_order(c: &Context, order: &crate::sequence::OrderResult, fallbacks: &mut Vec<Fallback>) -> std::result::Result<Vec<PlannedStep>, StepFailure> {
    let mut q = c.robot.home.clone();
    let mut steps: Vec<PlannedStep> = Vec::new();
    // Parallel: each arm without the waist, for the steps that can do without it.
    let locked: Vec<Arm> = match c.options.schedule {
        ScheduleMode::Parallel => c.robot.arms.iter().filter_map(|a| super::overlap::locked_arm(&c.robot, a)).collect(),
        ScheduleMode::Sequential => Vec::new(),
    };
    let last_moved = order.order.iter().rposition(|&p| !c.scene.parts[p].fixed);
    for (k, &part) in order.order.iter().enumerate() {
        // A fixed part is at its goal from the start: an obstacle of every
        // later step (it is in their `placed`), no step of its own.
        if c.scene.parts[part].fixed {
            continue;
        }
        let eval = &order.steps[k];
        let placed: Vec<usize> = order.order[..k].to_vec();
        let waiting: Vec<usize> = order.order[k + 1..].to_vec();
        let mut planned = None;
        // The hand at the start pose is checked first, for every grasp: it needs no
        // IK, and grasps it rejects must not use up the budget of planned candidates.
        let ranked: Vec<usize> = ranked_grasps(c, part, &eval.accessible).into_iter().filter(|&g| !c.excluded.contains(&(part, g))).collect();
        let (free, blocked): (Vec<usize>, Vec<(usize, String)>) = partition_free_at_start(c, part, &ranked, &placed, &waiting);
        let part_name = || Some(c.scene.parts[part].name.clone());
        if let Some((grasp_id, hit)) = blocked.first() {
            let failure = StepFailure::HandAtStart { hit: hit.clone(), blocked: blocked.len(), accessible: ranked.len() };
            fallbacks.push(Fallback::new(names(c.scene, &order.order), Some(k), part_name(), None, Some(*grasp_id), failure));
        }
        // Parallel: with the waist locked (the arm other than the last step's
        // first, so that the two can overlap), then as a step of its own
        // that may turn the waist; sequential: the latter only.
        let previous_arm = steps.last().map(|s| s.arm.as_str()).filter(|_| c.options.schedule == ScheduleMode::Parallel);
        let tries: Vec<(&Arm, Option<&Arm>)> = if locked.is_empty() {
            arm_preference(c, part, previous_arm).into_iter().map(|a| (a, None)).collect()
        } else {
            let prefer = arm_preference(c, part, previous_arm);
            let with_lock = prefer.iter().filter_map(|&a| locked.iter().find(|l| l.name == a.name).map(|l| (a, Some(l))));
            with_lock.chain(prefer.iter().map(|&a| (a, None))).collect()
        };
        for (arm, lock) in tries {
            let mut tried = 0;
            for &grasp_id in &free {
                if tried >= c.options.grasps_per_arm {
                    break;
                }
                if c.options.deadline.is_some_and(|d| std::time::Instant::now() >= d) {
                    return Err(StepFailure::TimeLimit { step: k, part: c.scene.parts[part].name.clone() });
                }
                tried += 1;
                let home_all = lock.is_none() || Some(k) == last_moved;
                let candidate = Candidate { part, arm, grasp_id, direction: eval.direction, insertion_distance: eval.insertion_distance, placed: &placed, waiting: &waiting, q_now: &q, locked: lock, home_all };
                match plan_step(c, &candidate) {
                    Ok(step) => {
                        planned = Some(step);
                        break;
                    }
                    Err(failure) => fallbacks.push(Fallback::new(names(c.scene, &order.order), Some(k), part_name(), Some(arm.name.clone()), Some(grasp_id), failure)),
                }
            }
            if planned.is_some() {
                break;
            }
        }
        // No arm can both pick and insert the part: one picks it and hands
        // it over in the air to the other, which inserts it.
        if planned.is_none() && c.robot.arms.len() == 2 {
            let all: Vec<usize> = (0..c.grasps[part].grasps.len()).filter(|&g| !c.excluded.contains(&(part, g))).collect();
            let (pick_grasps, _) = partition_free_at_start(c, part, &ranked_grasps(c, part, &all), &placed, &waiting);
            let request = super::handover::Request { part, direction: eval.direction, insertion_distance: eval.insertion_distance, placed: &placed, waiting: &waiting, q_now: &q, pick_grasps: &pick_grasps, place_grasps: &free };
            let (step, failures) = super::handover::plan_handover(c, &request);
            for (giver, grasp, failure) in failures {
                fallbacks.push(Fallback::new(names(c.scene, &order.order), Some(k), part_name(), Some(giver).filter(|g| !g.is_empty()), grasp, failure));
            }
            planned = step;
        }
        let Some(step) = planned else {
            return Err(StepFailure::NoCandidate { step: k, part: c.scene.parts[part].name.clone() });
        };
        q = step.segments.last().and_then(|s| s.waypoints.last().cloned()).unwrap_or(q);
        steps.push(step);
    }
    Ok(steps)
}

/// Splits `grasps` of `part` into those whose hand is free at the part's start
/// pose (table, waiting and placed parts) and those that collide there, with why.
fn partition_free_at_start(c: &Context, part: usize, grasps: &[usize], placed: &[usize], waiting: &[usize]) -> (Vec<usize>, Vec<(usize, String)>) {
    let scene = c.scene;
    let set = &c.grasps[part];
    let others: Vec<usize> = waiting.iter().chain(placed).copied().collect();
    let solids: Vec<(&Solid, Pose)> = others.iter().map(|&i| (scene.parts[i].solid.as_ref(), if placed.contains(&i) { scene.parts[i].goal } else { scene.parts[i].start })).collect();
    let at_start = HandObstacles::new(Some(scene.table.height), &solids);
    let mut free = Vec::new();
    let mut blocked = Vec::new();
    for &g in grasps {
        match grasp_collision(&set.grasps[g], &set.hands[g], &scene.parts[part].start, &at_start) {
            None => free.push(g),
            Some(hit) => {
                let what = match hit.obstacle {
                    crate::grasp::collision::HandHit::Table => "the table".to_string(),
                    crate::grasp::collision::HandHit::Solid(k) => format!("part \"{}\"", others.get(k).map(|&i| scene.parts[i].name.as_str()).unwrap_or("?")),
                };
                blocked.push((g, format!("{} hits {what}", hit.hand_box)));
            }
        }
    }
    (free, blocked)
}

/// The arm on the part's side first (left for +y), then the other; with
/// `previous` (parallel scheduling), the arm that did not do the last step
/// first, so that it can pick while the last step's arm inserts.
fn arm_preference<'a>(c: &'a Context, part: usize, previous: Option<&str>) -> Vec<&'a Arm> {
    let y = (c.base.inverse() * c.scene.parts[part].start).translation.vector.y;
    let mut arms: Vec<&Arm> = c.robot.arms.iter().collect();
    arms.sort_by_key(|a| (previous.is_some_and(|p| p == a.name), if (a.name == crate::robot::config::ARM_NAMES[0]) == (y >= 0.0) { 0 } else { 1 }));
    arms
}

/// Accessible grasps (or any of `part`'s grasp ids), best quality first,
/// preferring hands that approach from above.
fn ranked_grasps(c: &Context, part: usize, accessible: &[usize]) -> Vec<usize> {
    rank_grasps(&c.grasps[part], &c.scene.parts[part].goal, accessible)
}

/// The order in which the step planner tries the grasp ids `accessible` of
/// `set` for a part placed at `goal` (world): best quality first, preferring
/// hands that approach from above, the best of every grasp axis before the
/// rest.
pub fn rank_grasps(set: &GraspSet, goal: &Pose, accessible: &[usize]) -> Vec<usize> {
    let goal = *goal;
    let mut ids: Vec<usize> = accessible.to_vec();
    let score = |id: usize| {
        let g = &set.grasps[id];
        let approach = (goal * g.tcp).rotation * Vec3::z();
        g.quality + (-approach.z).max(0.0)
    };
    ids.sort_by(|a, b| score(*b).total_cmp(&score(*a)).then(a.cmp(b)));
    // Variety first: the best grasp of every axis, then the rest, so that a
    // reach problem shared by one axis's hand poses does not use up the budget.
    let mut seen = std::collections::HashSet::new();
    let (first, rest): (Vec<usize>, Vec<usize>) = ids.iter().partition(|&&id| seen.insert(set.grasps[id].axis));
    first.into_iter().chain(rest).collect()
}

