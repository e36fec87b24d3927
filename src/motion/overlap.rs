//! Both arms at once: the timeline of a parallel plan. Each step is timed
//! as in a sequential plan; then its pick (the leading segments that move
//! no joint the arms share, up to the transfer: preshape, transit to the
//! part, approach, grasp, lift) starts as soon as its arm is free and no
//! earlier segment turns the waist any more, while the other arm is still
//! at work; the rest (the transfer, the insertion, the release, the retreat
//! and the way home) starts once the previous step's hand has retreated
//! from the part it placed, or, when it turns the waist, once every earlier
//! step has ended.
//!
//! Why this is sound: the step planner plans a parallel step with the
//! waist locked where it can (the transfer and the retreat may turn it), and
//! every step with the other arm at rest at its home joints
//! ([`super::steps`]). A block of a step is therefore valid on its own; it
//! only has to miss the other arm, the part that arm holds and the parts
//! still waiting on the table, as they really are meanwhile. Each candidate
//! start is checked at every 10 ms sample with the robot's collision model
//! (both arms, the parts in both hands); where a sample collides the block
//! starts 0.1 s later, at the latest when every earlier step has ended (no
//! overlap: the situation it was planned in). The waist moves only in
//! segments no other segment overlaps. A handover step ([`super::handover`])
//! drives both arms: it overlaps no earlier step, and a later step's pick
//! waits for its own arm's last segment of it (the giver is home before the
//! taker has inserted).

use super::steps::{MotionPlan, PlannedStep};
use super::timing::{side_of, side_of_arm, time_segment, Columns, SAMPLE_RATE};
use super::trajectory::Trajectory;
use crate::math::Pose;
use crate::robot::collision::{Attached, Obstacle};
use crate::robot::{Arm, Robot};
use std::str::FromStr;

/// How the steps are scheduled (`kumitate plan --schedule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScheduleMode {
    /// Both arms at once: the next pick overlaps the previous insertion.
    #[default]
    Parallel,
    /// One arm at a time, each step planned with the whole arm group.
    Sequential,
}

impl ScheduleMode {
    /// The option's name on the command line and in plan.json.
    pub fn name(self) -> &'static str {
        match self {
            ScheduleMode::Parallel => "parallel",
            ScheduleMode::Sequential => "sequential",
        }
    }
}

impl FromStr for ScheduleMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "parallel" => Ok(ScheduleMode::Parallel),
            "sequential" => Ok(ScheduleMode::Sequential),
            other => Err(format!("unknown schedule \"{other}\" (expected parallel or sequential)")),
        }
    }
}

/// The part a step carries, as the overlap check attaches it to the step's
/// TCP link (the fingers holding it may touch it).
#[derive(Clone)]
pub struct Carried(pub Attached);

impl std::fmt::Debug for Carried {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Carried({})", self.0.name)
    }
}

/// `arm` without the joints it shares with another arm group (the
/// NEXTAGE's waist); `None` when it shares none (nothing to lock).
pub fn locked_arm(robot: &Robot, arm: &Arm) -> Option<Arm> {
    let shared = |j: &usize| robot.arms.iter().any(|other| other.name != arm.name && other.joints.contains(j));
    if !arm.joints.iter().any(shared) {
        return None;
    }
    let names: Vec<String> = arm.joints.iter().filter(|j| !shared(j)).map(|&j| robot.model.joints[j].name.clone()).collect();
    Arm::new(&robot.model, &arm.name, &names, &robot.model.links[arm.tcp_link].name).ok()
}

/// Samples between two tries of a pick's start (0.1 s).
const DELAY_SAMPLES: usize = 10;

/// One step timed on its own: its samples (trajectory columns, local index
/// 0 = where it starts), its hand's opening per sample, the local sample at
/// which each segment ends, and how many of its samples the pick holds.
struct TimedStep {
    samples: Vec<Vec<f64>>,
    /// Both hands' openings per sample (only those in `hands` are the step's).
    openings: Vec<[f64; 2]>,
    ends: Vec<usize>,
    pick: usize,
    /// How many segments the pick holds.
    pick_segments: usize,
    /// The hands (left, right) the step drives: its arm's, and in a
    /// handover both.
    hands: [bool; 2],
    /// Per hand, the local sample at which its arm's last segment of the
    /// step ends (a handover's giver is free before the step ends).
    hand_ends: [usize; 2],
    /// The trajectory columns of the step's arm group.
    owned: Vec<usize>,
    /// The local samples from the grasp's start to the release's end.
    held: (usize, usize),
    /// The local sample at which the retreat ends.
    retreated: usize,
    /// Whether the rest (after the pick) moves a shared joint.
    rest_turns: bool,
    /// The part where it waits on the table before the grasp (robot base
    /// frame), an obstacle of the other arm until then.
    waiting: Option<Obstacle>,
}

/// Where a step lies on the global timeline: its pick from global sample
/// `pick_at` (= local 0), the rest from `rest_at` (= local `pick`).
#[derive(Debug, Clone, Copy)]
struct Placement {
    pick_at: usize,
    rest_at: usize,
}

impl Placement {
    /// The global sample of local sample `l` of a step with `pick` pick samples.
    fn global(&self, l: usize, pick: usize) -> usize {
        if l <= pick {
            self.pick_at + l
        } else {
            self.rest_at + (l - pick)
        }
    }
}

/// Times a parallel plan: the trajectory at [`SAMPLE_RATE`] and each
/// segment's start and end, s (see the module's description).
pub fn build_parallel(robot: &Robot, plan: &MotionPlan) -> (Trajectory, Vec<Vec<(f64, f64)>>) {
    let columns = Columns::of(robot);
    let shared = shared_columns(robot, &columns);
    let timed = time_steps(robot, plan, &columns, &shared);
    let checker = OverlapCheck::new(robot, plan, &columns, &timed);
    let mut placements: Vec<Placement> = Vec::new();
    let start = columns.pick(&plan.start);
    for (s, step) in timed.iter().enumerate() {
        let arm_free = placements.iter().zip(&timed).flat_map(|(p, t)| (0..2).filter(|&h| t.hands[h] && step.hands[h]).map(move |h| p.global(t.hand_ends[h], t.pick))).max().unwrap_or(0);
        let all_end = placements.iter().zip(&timed).map(|(p, t)| end_of(p, t)).max().unwrap_or(0);
        // The waist must stay put while the pick runs: after every earlier
        // segment that moves it.
        let shared_end = placements.iter().zip(&timed).map(|(p, t)| last_shared_motion(p, t, &shared)).max().unwrap_or(0);
        let latest = all_end.max(arm_free);
        let earlier = &timed[..s];
        let timeline = compose(&start, earlier, &placements, columns.open);
        let mut pick_at = arm_free.max(shared_end).min(latest);
        while step.pick > 0 && pick_at < latest && !checker.free(&timeline, earlier, &placements, s, (0, step.pick), pick_at) {
            pick_at = (pick_at + DELAY_SAMPLES).min(latest);
        }
        if step.pick == 0 {
            pick_at = latest;
        }
        // The rest: when the waist turns in it, once every earlier step has
        // ended (the other arm at rest, as planned); else once the previous
        // step's hand has retreated from the part it placed, where it misses
        // the other arm.
        let rest = (step.pick, step.samples.len() - 1);
        let rest_latest = all_end.max(pick_at + step.pick);
        let mut rest_at = rest_latest;
        if !step.rest_turns {
            let retreated = placements.last().zip(earlier.last()).map(|(p, t)| p.global(t.retreated, t.pick)).unwrap_or(0);
            rest_at = (pick_at + step.pick).max(retreated).max(shared_end).min(rest_latest);
            while rest_at < rest_latest && !checker.free_rest(&timeline, earlier, &placements, s, rest, (pick_at, rest_at)) {
                rest_at = (rest_at + DELAY_SAMPLES).min(rest_latest);
            }
        }
        placements.push(Placement { pick_at, rest_at });
    }
    let (states, openings) = compose(&start, &timed, &placements, columns.open);
    let dt = 1.0 / SAMPLE_RATE;
    let trajectory = Trajectory { times: (0..states.len()).map(|g| g as f64 * dt).collect(), samples: states, grippers: openings };
    let spans = timed
        .iter()
        .zip(&placements)
        .map(|(t, p)| {
            let mut from = 0;
            t.ends
                .iter()
                .enumerate()
                .map(|(k, &end)| {
                    // The first segment of the rest starts when the rest does.
                    let start = if k == t.pick_segments { p.rest_at } else { p.global(from, t.pick) };
                    let span = (start.min(p.global(end, t.pick)) as f64 * dt, p.global(end, t.pick) as f64 * dt);
                    from = end;
                    span
                })
                .collect()
        })
        .collect();
    (trajectory, spans)
}

/// The global sample at which a placed step ends.
fn end_of(p: &Placement, t: &TimedStep) -> usize {
    p.global(t.samples.len() - 1, t.pick)
}

/// The global sample at which the last of a step's samples that moves a
/// shared column ends (0: none).
fn last_shared_motion(p: &Placement, t: &TimedStep, shared: &[usize]) -> usize {
    (1..t.samples.len()).rev().find(|&l| shared.iter().any(|&c| t.samples[l][c] != t.samples[l - 1][c])).map(|l| p.global(l, t.pick)).unwrap_or(0)
}

/// The trajectory columns of joints in more than one arm group.
fn shared_columns(robot: &Robot, columns: &Columns) -> Vec<usize> {
    let model = &robot.model;
    (0..columns.indices.len())
        .filter(|&c| {
            let joint = model.movable[columns.indices[c]];
            robot.arms.iter().filter(|a| a.joints.contains(&joint)).count() > 1
        })
        .collect()
}

/// Every step timed on its own, from where the plan has it start, its hand
/// at the opening its last step left it.
fn time_steps(robot: &Robot, plan: &MotionPlan, columns: &Columns, shared: &[usize]) -> Vec<TimedStep> {
    let mut openings = columns.open;
    plan.steps
        .iter()
        .map(|step| {
            let hands = hands_of(step);
            let start = step.segments.first().and_then(|s| s.waypoints.first()).cloned().unwrap_or_else(|| plan.start.clone());
            let mut b = columns.builder(&start, openings);
            let mut ends = Vec::with_capacity(step.segments.len());
            let mut sample = 0;
            for seg in &step.segments {
                time_segment(&mut b, robot, columns, step, seg);
                sample = ((b.time() * SAMPLE_RATE).round() as usize).max(sample);
                ends.push(sample);
            }
            let out = b.finish();
            for side in (0..2).filter(|&s| hands[s]) {
                openings[side] = out.grippers.last().map(|g| g[side]).unwrap_or(openings[side]);
            }
            // A handover step drives both arms: it overlaps no earlier step
            // (no pick of its own; its rest waits for every earlier step);
            // a later step's pick waits for its arm to be home (the giver's
            // before the step ends), its rest for the taker's retreat.
            let pick_segments = if step.handover.is_some() { 0 } else { pick_segments(step, &ends, &out.samples, shared) };
            let pick = pick_segments.checked_sub(1).map(|k| ends[k]).unwrap_or(0);
            let held = held_samples(step, &ends);
            // The step's own arm's retreat from the part it placed (a handover's giver retreats earlier).
            let retreated = step.segments.iter().rposition(|g| g.kind == super::steps::SegmentKind::Retreat).map(|k| ends[k]).unwrap_or(0);
            let mut hand_ends = [0; 2];
            for (seg, &end) in step.segments.iter().zip(&ends) {
                hand_ends[side_of_arm(step.arm_of(seg))] = end;
            }
            let rest_turns = step.handover.is_some() || (pick + 1..out.samples.len()).any(|l| shared.iter().any(|&c| out.samples[l][c] != out.samples[l - 1][c]));
            let waiting = waiting_obstacle(robot, step);
            TimedStep { openings: out.grippers, samples: out.samples, ends, pick, pick_segments, hands, hand_ends, owned: owned_columns(robot, columns, step), held, retreated, rest_turns, waiting }
        })
        .collect()
}

/// How many segments the pick holds: those before the transfer, up to the
/// first that moves a shared column.
fn pick_segments(step: &PlannedStep, ends: &[usize], samples: &[Vec<f64>], shared: &[usize]) -> usize {
    let mut from = 0;
    for (k, (seg, &end)) in step.segments.iter().zip(ends).enumerate() {
        let moves_shared = (from + 1..=end).any(|l| shared.iter().any(|&c| samples[l][c] != samples[l - 1][c]));
        if seg.kind == super::steps::SegmentKind::Transfer || moves_shared {
            return k;
        }
        from = end;
    }
    step.segments.len()
}

/// The local samples from the start of the grasp to the end of the release.
fn held_samples(step: &PlannedStep, ends: &[usize]) -> (usize, usize) {
    use super::steps::SegmentKind::{Grasp, Release};
    let start_of = |k: usize| if k == 0 { 0 } else { ends[k - 1] };
    let grasp = step.segments.iter().position(|s| s.kind == Grasp).map(start_of).unwrap_or(0);
    let release = step.segments.iter().position(|s| s.kind == Release).map(|k| ends[k]).unwrap_or(0);
    (grasp, release)
}

/// Where a step's part waits before its grasp, robot base frame: carried by
/// the hand at its grasp configuration.
fn waiting_obstacle(robot: &Robot, step: &PlannedStep) -> Option<Obstacle> {
    let carried = &step.carried.as_ref()?.0;
    let grasp = step.segments.iter().find(|g| g.kind == super::steps::SegmentKind::Grasp)?.waypoints.first()?;
    let poses = robot.link_poses(&Pose::identity(), grasp);
    Some(Obstacle::solid(&carried.name, &carried.solid, &(poses[carried.link] * carried.pose_in_link)))
}

/// The hands (left, right) a step drives: its arm's and its segments' arms'.
fn hands_of(step: &PlannedStep) -> [bool; 2] {
    let mut hands = [false; 2];
    hands[side_of(step)] = true;
    for seg in &step.segments {
        hands[side_of_arm(step.arm_of(seg))] = true;
    }
    hands
}

/// The trajectory columns of a step's arm groups (the shared joints too):
/// its arm's, and in a handover the giver's.
fn owned_columns(robot: &Robot, columns: &Columns, step: &PlannedStep) -> Vec<usize> {
    let model = &robot.model;
    let arms: Vec<&Arm> = robot.arms.iter().filter(|a| a.name == step.arm || step.segments.iter().any(|g| step.arm_of(g) == a.name)).collect();
    (0..columns.indices.len()).filter(|&c| arms.iter().any(|arm| arm.joints.iter().any(|&j| model.joints[j].q_index == Some(columns.indices[c])))).collect()
}

/// The states (trajectory columns) and hand openings of placed steps on the
/// global timeline: each step writes its arm group's columns and its hand
/// while it runs; between its parts every joint holds.
fn compose(start: &[f64], timed: &[TimedStep], placements: &[Placement], open: [f64; 2]) -> (Vec<Vec<f64>>, Vec<[f64; 2]>) {
    let end = timed.iter().zip(placements).map(|(t, p)| end_of(p, t)).max().unwrap_or(0);
    let mut states = vec![start.to_vec(); end + 1];
    let mut openings = vec![open; end + 1];
    // Overlapping blocks write the shared columns (the waist) with the same
    // value: it turns only in blocks nothing overlaps.
    let mut writes: Vec<(usize, usize, usize)> = Vec::new();
    for (s, (t, p)) in timed.iter().zip(placements).enumerate() {
        for l in 1..t.samples.len() {
            writes.push((p.global(l, t.pick), s, l));
        }
    }
    writes.sort_unstable();
    let mut state = start.to_vec();
    let mut hands = open;
    let mut w = 0;
    for g in 1..=end {
        while w < writes.len() && writes[w].0 == g {
            let (_, s, l) = writes[w];
            let t = &timed[s];
            for &c in &t.owned {
                state[c] = t.samples[l][c];
            }
            for side in (0..2).filter(|&s| t.hands[s]) {
                hands[side] = t.openings[l][side];
            }
            w += 1;
        }
        states[g].clone_from(&state);
        openings[g] = hands;
    }
    (states, openings)
}

/// The collision check of an overlap: the robot's self-collision (one arm
/// against the other) and the parts in the hands against the robot and
/// each other, at each sample.
struct OverlapCheck<'a> {
    robot: &'a Robot,
    plan: &'a MotionPlan,
    columns: &'a Columns,
    timed: &'a [TimedStep],
    /// Per hand (left, right), its finger joints (configuration indices) and stroke.
    fingers: [(Vec<usize>, f64); 2],
}

impl<'a> OverlapCheck<'a> {
    fn new(robot: &'a Robot, plan: &'a MotionPlan, columns: &'a Columns, timed: &'a [TimedStep]) -> OverlapCheck<'a> {
        let model = &robot.model;
        let fingers = crate::robot::config::ARM_NAMES.map(|side| {
            let names = robot.grippers.get(side).cloned().unwrap_or_default();
            (names.iter().filter_map(|j| model.joint(j).and_then(|i| model.joints[i].q_index)).collect(), robot.stroke(side).unwrap_or(0.0))
        });
        OverlapCheck { robot, plan, columns, timed, fingers }
    }

    /// Whether the pick of step `s` (local samples `block`, from global
    /// sample `at` = local `block.0`) misses the earlier steps (`timed`, at
    /// `placements`, composed into `timeline`) at every sample.
    fn free(&self, timeline: &Timeline, timed: &[TimedStep], placements: &[Placement], s: usize, block: (usize, usize), at: usize) -> bool {
        (block.0 + 1..=block.1).all(|l| self.free_at(timeline, timed, placements, s, l, at + l - block.0))
    }

    /// [`OverlapCheck::free`] of the rest of step `s`, its pick and rest
    /// starting at `at` = (pick, rest).
    fn free_rest(&self, timeline: &Timeline, timed: &[TimedStep], placements: &[Placement], s: usize, block: (usize, usize), at: (usize, usize)) -> bool {
        // Where the other arm has finished, nothing moves but this step's arm.
        let busy = timed.iter().zip(placements).map(|(t, p)| end_of(p, t)).max().unwrap_or(0);
        (block.0 + 1..=block.1).all(|l| {
            let g = at.1 + l - block.0;
            g > busy || self.free_at(timeline, timed, placements, s, l, g)
        }) && at.0 <= at.1
    }

    /// Whether local sample `l` of step `s`, at global sample `g`, misses the earlier steps.
    fn free_at(&self, timeline: &Timeline, timed: &[TimedStep], placements: &[Placement], s: usize, l: usize, g: usize) -> bool {
        let (states, openings) = timeline;
        let step = &self.timed[s];
        let model = &self.robot.model;
        let Some(state) = states.get(g).or(states.last()) else { return true };
        let mut q = self.plan.start.clone();
        let mut row = state.clone();
        for &c in &step.owned {
            row[c] = step.samples[l][c];
        }
        for (c, &i) in self.columns.indices.iter().enumerate() {
            q[i] = row[c];
        }
        // The hands' fingers as their openings command.
        let mut hands = openings.get(g).or(openings.last()).copied().unwrap_or([self.fingers[0].1, self.fingers[1].1]);
        for side in (0..2).filter(|&s| step.hands[s]) {
            hands[side] = step.openings[l][side];
        }
        for (side, (joints, stroke)) in self.fingers.iter().enumerate() {
            for &j in joints {
                q[j] = (0.5 * (stroke - hands[side])).clamp(0.0, 0.5 * stroke);
            }
        }
        let mut poses = vec![Pose::identity(); model.links.len()];
        model.link_poses(&q, &mut poses);
        let mut held: Vec<Attached> = Vec::new();
        let mut waiting: Vec<Obstacle> = Vec::new();
        for (k, (t, p)) in timed.iter().zip(placements).enumerate() {
            let grasped = p.global(t.held.0, t.pick);
            if (grasped..=p.global(t.held.1, t.pick)).contains(&g) {
                held.extend(self.plan.steps[k].carried.iter().map(|c| c.0.clone()));
            } else if g < grasped {
                // Planned as placed; still on the table.
                waiting.extend(t.waiting.iter().cloned());
            }
        }
        if (step.held.0..=step.held.1).contains(&l) {
            held.extend(self.plan.steps[s].carried.iter().map(|c| c.0.clone()));
        }
        self.robot.collision.first_collision(model, &poses, &waiting, &held).is_none() && !held_parts_touch(&held, &poses)
    }
}

/// Composed states and hand openings per global sample.
type Timeline = (Vec<Vec<f64>>, Vec<[f64; 2]>);

/// Whether two parts in the hands touch each other.
fn held_parts_touch(held: &[Attached], poses: &[Pose]) -> bool {
    let shapes: Vec<crate::robot::collision::Obstacle> = held.iter().map(|h| crate::robot::collision::Obstacle::solid(&h.name, &h.solid, &(poses[h.link] * h.pose_in_link))).collect();
    (0..shapes.len()).any(|a| (a + 1..shapes.len()).any(|b| shapes[a].hits(&shapes[b])))
}
