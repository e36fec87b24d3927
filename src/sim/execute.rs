//! Execution of a timed plan on the simulated robot, and verification of
//! every step: the fingers close under a force limit and the part is held by
//! friction only (no weld); insertions are compliant and corrected for the
//! observed poses ([`super::insertion`]); the part's slip in the hand during
//! transfer, its pose error after release, its contacts with what it should
//! rest on ([`super::seated`]), whether it stays put, and whether earlier
//! parts moved.

use super::insertion::{corrected_end, joint_targets, Insertion, InsertionReport, Observation, PlannedLine, Reference, Spans};
use super::mjcf::{actuated_joints, part_body, write_mjcf, ARM_KP, ARM_KV, ASLEEP_MASKS};
use super::robot_contacts::RobotContactWatch;
use super::schedule::{GiverMarks, Marks, Moment, Schedule};
use super::seated::{contact_state, seat_tolerance, MissingContact};
use super::Simulation;
use crate::error::Result;
use crate::math::Pose;
use crate::motion::steps::{MotionPlan, SegmentKind};

use crate::motion::trajectory::Trajectory;
use crate::robot::Robot;
use crate::scene::{ContactGraph, Scene};
use serde::Serialize;

/// Physics steps per control sample (2 ms steps, 100 Hz samples).
const STEPS_PER_SAMPLE: usize = 4;
/// How much further than the part's width each finger is commanded to close, m:
/// enough that the position servo saturates at the finger force limit
/// (FINGER_KP * SQUEEZE = 30 N > 20 N), so the grip force is the limit.
pub const SQUEEZE: f64 = 0.010;
/// How long before its grasp a waiting part wakes, s: time to settle on the
/// table (soft contacts sink it about 0.02 mm in a few steps) and to land
/// from a start pose whose inner boxes are a little above the table.
pub const WAKE_LEAD: f64 = 1.0;
/// A step succeeds when its part ends within these of its goal: m and radians.
pub const POSITION_TOLERANCE: f64 = 0.002;
/// Orientation tolerance, radians (2 degrees).
pub const ORIENTATION_TOLERANCE: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// The verdict on one step (plan.json `simulation.steps[]`).
#[derive(Debug, Clone, Serialize)]
pub struct StepVerdict {
    pub part: String,
    pub position_error_mm: f64,
    pub orientation_error_deg: f64,
    /// The part stayed in the hand during the transfer (slip under 5 mm).
    pub held: bool,
    pub slip_mm: f64,
    pub stable_after_release: bool,
    /// Fixed parts and earlier parts moved more than 2 mm from their goals during this step.
    pub disturbed: Vec<String>,
    /// Bodies other than the holding fingers that the part touched during
    /// its transfer (MuJoCo body names; "world" is the table): empty for a
    /// collision-free transfer. Reported, not part of `success`.
    pub transfer_contacts: Vec<String>,
    /// What the robot touched while this step ran, besides the step's part
    /// in its fingers ([`super::robot_contacts`]): "link touched part" for a
    /// robot link against a part it does not hold, "link touched link" for
    /// the robot against itself (one arm against the other). Empty for a
    /// collision-free execution. Reported, not part of `success`.
    pub robot_contacts: Vec<String>,
    /// The insertion: the corrections observed and applied at its start, and
    /// the contact forces on the part (absent for a step without one).
    pub insertion: Option<InsertionReport>,
    /// Every contact of the assembled pose with the table and the parts
    /// placed before it holds at the final simulated poses (gaps within
    /// `contact_tolerance` + 0.5 mm, exact meshes; see [`super::seated`]).
    pub contacts_ok: bool,
    /// The contacts that do not.
    pub missing_contacts: Vec<MissingContact>,
    /// The largest gap among the part's contacts, mm.
    pub largest_contact_gap_mm: f64,
    /// In a handover step: the giver and the part's slip in its hand over
    /// the pass to the handover pose (`slip_mm` above is the taker's, over
    /// its transfer; `held` needs both under 5 mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub handover: Option<HandoverVerdict>,
    /// Failures of this step found later, before an insertion: the part
    /// found more than 2 mm or 2 degrees off its goal before a part that
    /// mates with it was inserted, or (for this step) the part more than that
    /// off its planned grasp before its own insertion.
    pub correction_failures: Vec<String>,
    pub success: bool,
}

/// plan.json `simulation.steps[].handover`.
#[derive(Debug, Clone, Serialize)]
pub struct HandoverVerdict {
    /// The giver's arm group.
    pub giver: String,
    /// The part's slip in the giver's hand over its pass, mm.
    pub giver_slip_mm: f64,
}

/// plan.json's `simulation` section.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationReport {
    pub engine: String,
    pub grasp_model: &'static str,
    pub steps: Vec<StepVerdict>,
    pub success: bool,
    pub simulated_s: f64,
    pub wall_ms: f64,
    /// Simulated time at which MuJoCo found the state unstable and reset it,
    /// s; the run stops there and fails.
    pub unstable_at_s: Option<f64>,
    /// simulated_s / wall time. Not written to plan.json: outside `_ms`
    /// fields the document is byte-identical for the same inputs and seed.
    #[serde(skip)]
    pub real_time_factor: f64,
    /// What MuJoCo's solver did per step (not written to plan.json either).
    #[serde(skip)]
    pub solver: super::SolverStatistics,
}

fn pose_error(a: &Pose, b: &Pose) -> (f64, f64) {
    ((a.translation.vector - b.translation.vector).norm(), a.rotation.angle_to(&b.rotation))
}

/// When things happen in a step, in trajectory time (s).
#[derive(Debug, Clone)]
pub struct StepTiming {
    /// Part index.
    pub part: usize,
    /// Arm group name.
    pub arm: String,
    /// The transfer (part in hand, OMPL path): start and end.
    pub transfer: (f64, f64),
    /// The insertion (the straight line into the assembly, along -n_o): start and end.
    pub insert: (f64, f64),
    /// From the start of the grasp to the start of the release: the hand
    /// squeezes (its position target is beyond the part's width).
    pub held: (f64, f64),
    /// The retreat after release: start and end (its end is when the
    /// part's pose after release is taken).
    pub retreat: (f64, f64),
    /// End of the step (the arm is back home).
    pub settled: f64,
    /// In a handover step, the giver's phases (`arm` above is the taker,
    /// `held` and `transfer` its own: from its regrasp at the handover pose).
    pub handover: Option<GiverTiming>,
}

/// The giver's phases of a handover step, in trajectory time (s).
#[derive(Debug, Clone)]
pub struct GiverTiming {
    /// The giver's arm group name.
    pub arm: String,
    /// From the start of its grasp at the pick to the start of its handoff
    /// (it opens once the taker has closed): its hand squeezes.
    pub held: (f64, f64),
    /// Its pass, from the lift to the handover pose: its slip is measured.
    pub pass: (f64, f64),
    /// Its retreat after the handoff: start and end (its fingers may touch
    /// the part until then).
    pub retreat: (f64, f64),
    /// When its last segment of the step (the way home) ends: the arm is free.
    pub settled: f64,
}

impl StepTiming {
    /// When the step's part is first grasped: the giver's grasp in a handover.
    pub fn first_hold(&self) -> f64 {
        self.handover.as_ref().map_or(self.held.0, |h| h.held.0.min(self.held.0))
    }
}

/// The timings of a motion plan's steps from its segment spans.
pub fn step_timings(plan: &MotionPlan, spans: &[Vec<(f64, f64)>]) -> Vec<StepTiming> {
    plan.steps
        .iter()
        .zip(spans)
        .map(|(s, sp)| {
            // Segments of `arm` (in a handover the giver's and the taker's are apart).
            let find_of = |arm: &str, kinds: &[SegmentKind], last: bool| {
                let mut it = s.segments.iter().zip(sp).filter(|(seg, _)| kinds.contains(&seg.kind) && s.arm_of(seg) == arm).map(|(_, span)| *span);
                if last { it.last() } else { it.next() }.unwrap_or((0.0, 0.0))
            };
            let find = |kind: SegmentKind, last: bool| find_of(&s.arm, &[kind], last);
            let handover = s.handover.as_ref().map(|h| GiverTiming {
                arm: h.giver.clone(),
                held: (find_of(&h.giver, &[SegmentKind::Grasp], false).0, find_of(&h.giver, &[SegmentKind::Handoff], false).0),
                pass: find_of(&h.giver, &[SegmentKind::Pass], false),
                retreat: find_of(&h.giver, &[SegmentKind::Retreat], false),
                settled: find_of(&h.giver, &[SegmentKind::Transit], true).1,
            });
            StepTiming {
                part: s.part,
                arm: s.arm.clone(),
                transfer: find(SegmentKind::Transfer, false),
                insert: find(SegmentKind::Insert, false),
                held: (find_of(&s.arm, &[SegmentKind::Grasp, SegmentKind::Regrasp], false).0, find(SegmentKind::Release, false).0),
                retreat: find(SegmentKind::Retreat, false),
                settled: find(SegmentKind::Transit, true).1,
                handover,
            }
        })
        .collect()
}

/// How to render an execution: frame size and camera.
#[derive(Debug, Clone, Copy)]
pub struct Rendering {
    /// Frame width and height, pixels.
    pub size: (usize, usize),
    /// The camera.
    pub camera: super::Camera,
    /// Simulated seconds between animation frames.
    pub animation_interval: f64,
}

/// When a frame was rendered.
#[derive(Debug, Clone, PartialEq)]
pub enum FrameMoment {
    /// One of the animation's frames (every `animation_interval`).
    Animation,
    /// The moment step `step` (0-based) ended, its `part` placed.
    StepEnd { step: usize, part: String },
}

/// What an execution tells its observer as it runs.
pub enum Event<'a> {
    /// Trajectory sample `done` of `total` has been simulated.
    Progress { done: usize, total: usize },
    /// A rendered frame: RGB, rows top-down.
    Frame { moment: FrameMoment, width: usize, height: usize, rgb: &'a [u8] },
}

/// Runs `trajectory` (from [`crate::motion::timing::build_trajectory`]) of a
/// plan in MuJoCo and verifies every step.
pub fn execute(scene: &Scene, robot: &Robot, plan: &MotionPlan, trajectory: &Trajectory, spans: &[Vec<(f64, f64)>]) -> Result<SimulationReport> {
    execute_timed(scene, robot, &plan.start, &step_timings(plan, spans), trajectory, None, &mut |_| Ok(()))
}

/// [`execute`] from explicit step timings (e.g. read back from plan.json),
/// rendering frames when asked. `observer` hears of every simulated sample
/// and every frame; an error it returns (a time limit, a file it could not
/// write) stops the simulation and is returned.
pub fn execute_timed(
    scene: &Scene,
    robot: &Robot,
    start: &[f64],
    timings: &[StepTiming],
    trajectory: &Trajectory,
    rendering: Option<&Rendering>,
    observer: &mut dyn FnMut(Event) -> Result<()>,
) -> Result<SimulationReport> {
    let started = std::time::Instant::now();
    let mut run = Execution::start(scene, robot, start, timings, trajectory)?;
    let mut camera = match rendering {
        Some(r) => Some(Camera::new(&run.sim, r, run.dt)?),
        None => None,
    };
    let n = trajectory.samples.len();
    let mut ctrl = vec![0.0; run.arm.len() + run.fingers.len()];
    for i in 0..n {
        // The steps' moments at this sample, from the schedule: the work per
        // sample does not grow with the number of steps.
        let now = run.schedule.at(i);
        run.wake(now.clone())?;
        run.hold(now.clone());
        run.insertion_sample(trajectory, i, now.clone())?;
        run.controls(trajectory, i, &mut ctrl);
        run.sim.step(&ctrl, STEPS_PER_SAMPLE, true)?;
        run.robot_contacts.sample(&run.sim, run.robot, i)?;
        observer(Event::Progress { done: i + 1, total: n })?;
        if run.sim.instabilities() > 0 {
            run.unstable_at_s = Some(run.sim.time());
            break;
        }
        if let Some(c) = camera.as_mut() {
            c.sample(&run, i, now.clone(), observer)?;
        }
        run.watch(i, now)?;
    }
    Ok(run.report(started.elapsed().as_secs_f64()))
}

/// One execution in progress: the simulation, what drives it, and what has
/// been observed of each step so far.
struct Execution<'a> {
    scene: &'a Scene,
    robot: &'a Robot,
    timings: &'a [StepTiming],
    sim: Simulation,
    /// Sample interval, s.
    dt: f64,
    /// Actuated arm joints and finger joints (MJCF actuator order).
    arm: Vec<String>,
    fingers: Vec<String>,
    /// The hand (index into SIDES) of each finger joint.
    finger_sides: Vec<usize>,
    /// Trajectory column of each actuated arm joint.
    columns: Vec<usize>,
    /// Stroke of the left and right hands, m.
    strokes: [f64; 2],
    marks: Vec<Marks>,
    /// The marks in sample order.
    schedule: Schedule,
    /// Per hand (SIDES), how many steps have it squeezing now.
    holding: [usize; 2],
    /// The steps whose transfer is under way (their parts' contacts are recorded).
    in_transfer: Vec<usize>,
    /// The finger bodies of each arm's hand, which hold the part during a transfer.
    finger_bodies: std::collections::HashMap<String, Vec<String>>,
    grip_start: Option<Pose>,
    slips: Vec<f64>,
    /// The giver's grip at the start of a handover's pass, and per step its slip over it, m.
    pass_grip: Option<Pose>,
    giver_slips: Vec<f64>,
    transfer_contacts: Vec<std::collections::BTreeSet<String>>,
    robot_contacts: RobotContactWatch,
    at_release: Vec<Option<Pose>>,
    verdicts: Vec<StepVerdict>,
    /// The step of each verdict (ascending).
    settled_steps: Vec<usize>,
    unstable_at_s: Option<f64>,
    /// The assembled scene's contacts: the mates of an insertion, and what a
    /// placed part must rest on.
    graph: ContactGraph,
    /// The movable joint (model order) of each trajectory column.
    joint_columns: Vec<usize>,
    /// Per robot arm group, the control index of each of its joints.
    arm_ctrl: Vec<Vec<Option<usize>>>,
    /// Per robot arm group, the joints an insertion's correction moves: the
    /// whole group, or in a plan whose steps overlap the arm without the
    /// joints it shares with the other arm (the waist), which is then at
    /// work too.
    correcting: Vec<crate::robot::Arm>,
    /// The insertion under way (steps follow each other: at most one).
    insertion: Option<Insertion>,
    /// This sample's commanded joints of the inserting arm: (arm, group values).
    command: Option<(usize, Vec<f64>)>,
    /// Per step, its insertion once it is over.
    insertions: Vec<Option<InsertionReport>>,
    /// Per step, its failures found before a later insertion.
    late_failures: Vec<Vec<String>>,
}

/// The two hands, left then right: a trajectory's gripper columns.
const SIDES: [&str; 2] = crate::robot::config::ARM_NAMES;

impl<'a> Execution<'a> {
    /// Loads the scene's model with the robot at `start` (arm groups and fingers).
    fn start(scene: &'a Scene, robot: &'a Robot, start: &[f64], timings: &'a [StepTiming], trajectory: &Trajectory) -> Result<Execution<'a>> {
        let n = trajectory.samples.len();
        if n == 0 {
            return Err(crate::Error::Usage("the trajectory is empty".into()));
        }
        if timings.is_empty() {
            return Err(crate::Error::Usage("the plan has no steps to verify".into()));
        }
        let mut sim = Simulation::from_mjcf(&write_mjcf(scene, robot, start))?;
        let (arm, fingers) = actuated_joints(robot);
        let simulated: Vec<(String, f64)> = robot.model.movable.iter().enumerate().map(|(i, &j)| (robot.model.joints[j].name.clone(), start[i])).filter(|(n, _)| arm.contains(n) || fingers.contains(n)).collect();
        let names: Vec<String> = simulated.iter().map(|(n, _)| n.clone()).collect();
        let values: Vec<f64> = simulated.iter().map(|(_, v)| *v).collect();
        sim.set_joint_positions(&names, &values)?;
        sim.compensate(&names)?;
        // Parts wait at their start poses asleep, off the solver, until
        // shortly before their grasps or until something touches them.
        let waiting: Vec<String> = scene.parts.iter().filter(|p| !p.fixed).map(|p| part_body(&p.name)).collect();
        sim.sleep(&waiting, ASLEEP_MASKS.0, ASLEEP_MASKS.1)?;
        let dt = trajectory.times.get(1).copied().unwrap_or(0.01) - trajectory.times.first().copied().unwrap_or(0.0);
        // Sample indices, not times, so that a plan read back from plan.json
        // (times rounded) acts on exactly the same samples.
        let index_of = |t: f64| ((t / dt).round() as usize).min(n - 1);
        let marks: Vec<Marks> = timings
            .iter()
            .map(|t| Marks {
                side: SIDES.iter().position(|side| *side == t.arm),
                wake: index_of((t.first_hold() - WAKE_LEAD).max(0.0)),
                giver: t.handover.as_ref().map(|h| GiverMarks {
                    side: SIDES.iter().position(|side| *side == h.arm),
                    held: (index_of(h.held.0), index_of(h.held.1)),
                    pass: (index_of(h.pass.0), index_of(h.pass.1)),
                    retreat_end: index_of(h.retreat.1),
                }),
                transfer: (index_of(t.transfer.0), index_of(t.transfer.1)),
                insert: (index_of(t.insert.0), index_of(t.insert.1)),
                retreat: (index_of(t.retreat.0), index_of(t.retreat.1)),
                held: (index_of(t.held.0), index_of(t.held.1)),
                settled: index_of(t.settled),
            })
            .collect();
        let joint_names: Vec<String> = crate::motion::timing::trajectory_joints(robot).iter().map(|&i| robot.model.joints[robot.model.movable[i]].name.clone()).collect();
        let columns = arm.iter().map(|a| joint_names.iter().position(|n| n == a).unwrap_or(0)).collect();
        let finger_bodies = robot
            .grippers
            .iter()
            .map(|(side, joints)| (side.clone(), robot.model.joints.iter().filter(|j| joints.contains(&j.name)).map(|j| robot.model.links[j.child].name.clone()).collect()))
            .collect();
        let overlapping = timings.windows(2).any(|w| w[1].first_hold() < w[0].settled);
        let correcting: Vec<crate::robot::Arm> = robot.arms.iter().map(|a| overlapping.then(|| crate::motion::overlap::locked_arm(robot, a)).flatten().unwrap_or_else(|| a.clone())).collect();
        let arm_ctrl = correcting.iter().map(|a| a.joints.iter().map(|&j| arm.iter().position(|n| *n == robot.model.joints[j].name)).collect()).collect();
        let finger_sides = fingers.iter().map(|f| SIDES.iter().position(|side| robot.grippers.get(*side).is_some_and(|js| js.contains(f))).unwrap_or(0)).collect();
        let robot_contacts = RobotContactWatch::new(scene, robot, timings, &marks, &names, start);
        Ok(Execution {
            scene,
            robot,
            timings,
            sim,
            dt,
            arm,
            fingers,
            finger_sides,
            columns,
            strokes: SIDES.map(|side| robot.stroke(side).unwrap_or(0.0)),
            schedule: Schedule::new(&marks),
            marks,
            holding: [0; 2],
            in_transfer: Vec::new(),
            finger_bodies,
            grip_start: None,
            slips: vec![0.0; timings.len()],
            pass_grip: None,
            giver_slips: vec![0.0; timings.len()],
            transfer_contacts: vec![Default::default(); timings.len()],
            robot_contacts,
            at_release: vec![None; timings.len()],
            verdicts: Vec::new(),
            settled_steps: Vec::new(),
            unstable_at_s: None,
            graph: ContactGraph::build(scene),
            joint_columns: crate::motion::timing::trajectory_joints(robot),
            arm_ctrl,
            correcting,
            insertion: None,
            command: None,
            insertions: vec![None; timings.len()],
            late_failures: vec![Vec::new(); timings.len()],
        })
    }

    /// The controls at sample `i`: arm position targets with a velocity feed
    /// forward, finger position targets (a holding hand squeezes).
    fn controls(&self, trajectory: &Trajectory, i: usize, ctrl: &mut [f64]) {
        let n = trajectory.samples.len();
        let q = &trajectory.samples[i];
        let prev = &trajectory.samples[i.saturating_sub(1)];
        let next = &trajectory.samples[(i + 1).min(n - 1)];
        for (k, &c) in self.columns.iter().enumerate() {
            let velocity = (next[c] - prev[c]) / (2.0 * self.dt);
            ctrl[k] = q[c] + ARM_KV / ARM_KP * velocity;
        }
        // An inserting arm goes where its insertion commands (the planned
        // velocity feed forward stays).
        if let Some((arm, targets)) = &self.command {
            for (g, slot) in self.arm_ctrl[*arm].iter().enumerate() {
                if let (Some(k), Some(v)) = (*slot, targets.get(g)) {
                    ctrl[k] += v - q[self.columns[k]];
                }
            }
        }
        let openings = trajectory.grippers[i];
        for k in 0..self.fingers.len() {
            let side = self.finger_sides[k];
            let holding = self.holding[side] > 0;
            let q = (self.strokes[side] - openings[side]) / 2.0;
            ctrl[self.arm.len() + k] = if holding { q + SQUEEZE } else { q };
        }
    }

    /// The full configuration (movable joints, model order) of trajectory
    /// sample `i`; the fingers (not in the trajectory) at 0.
    fn configuration(&self, trajectory: &Trajectory, i: usize) -> Vec<f64> {
        let mut q = vec![0.0; self.robot.model.dof()];
        for (c, &m) in self.joint_columns.iter().enumerate() {
            if let (Some(slot), Some(v)) = (q.get_mut(m), trajectory.samples[i].get(c)) {
                *slot = *v;
            }
        }
        q
    }

    /// The planned TCP pose (world) of robot arm `arm` at sample `i`, and the
    /// sample's full configuration.
    fn planned_tcp(&self, arm: usize, trajectory: &Trajectory, i: usize) -> (Pose, Vec<f64>) {
        let q = self.configuration(trajectory, i);
        let a = &self.robot.arms[arm];
        let g = a.group_values(&self.robot.model, &q);
        (self.scene.robot.base * a.tcp_pose(&self.robot.model, &q, &g), q)
    }

    /// The MuJoCo body of an arm's TCP link.
    fn tcp_body(&self, arm: &str) -> String {
        self.robot.arm(arm).map(|a| self.robot.model.links[a.tcp_link].name.clone()).unwrap_or_default()
    }

    /// The insertions' work at sample `i`, before its controls: one starting
    /// among the moments `now` (observed and corrected), the contact wrench
    /// on the part while it is inserted, and the inserting arm's joints.
    fn insertion_sample(&mut self, trajectory: &Trajectory, i: usize, now: std::ops::Range<usize>) -> Result<()> {
        for k in now {
            let e = self.schedule.event(k);
            if e.moment == Moment::InsertStarts {
                self.begin_insertion(e.step, trajectory)?;
            }
        }
        self.command = None;
        let Some(mut x) = self.insertion.take() else { return Ok(()) };
        let (nominal, q) = self.planned_tcp(x.arm, trajectory, i);
        if x.inserting(i) {
            let t = &self.timings[x.step];
            let body = part_body(&self.scene.parts[t.part].name);
            let fingers = self.finger_bodies.get(&t.arm).map(Vec::as_slice).unwrap_or(&[]);
            let wrench = self.sim.body_wrench(&body, fingers)?;
            let part = self.sim.body_pose(&body)?;
            let tcp = self.sim.body_pose(&self.tcp_body(&t.arm))?.translation.vector;
            x.sense(i, &wrench, &part, &tcp, &nominal.translation.vector, self.dt);
        }
        let target = self.scene.robot.base.inverse() * x.command(i, &nominal);
        self.command = Some((x.arm, joint_targets(&self.correcting[x.arm], &self.robot.model, &q, &target)));
        if x.done(i) {
            self.insertions[x.step] = Some(x.report);
        } else {
            self.insertion = Some(x);
        }
        Ok(())
    }

    /// Step `s`'s insertion starts: the parts it mates with that are placed
    /// and the part in the hand are observed, the insertion's end corrected,
    /// and corrections above the limit charged to the steps that left them.
    fn begin_insertion(&mut self, s: usize, trajectory: &Trajectory) -> Result<()> {
        if let Some(old) = self.insertion.take() {
            self.insertions[old.step] = Some(old.report);
        }
        let t = &self.timings[s];
        let Some(arm) = self.robot.arms.iter().position(|a| a.name == t.arm) else { return Ok(()) };
        let m = self.marks[s];
        if m.insert.1 <= m.insert.0 {
            return Ok(());
        }
        let (start, _) = self.planned_tcp(arm, trajectory, m.insert.0);
        let (end, _) = self.planned_tcp(arm, trajectory, m.insert.1);
        let part = &self.scene.parts[t.part];
        let (mut mates, mut mate_steps) = (Vec::new(), Vec::new());
        for (k, earlier) in self.timings[..s].iter().enumerate() {
            let area: f64 = self.graph.between(t.part, earlier.part).iter().map(|n| n.area).sum();
            if area > 0.0 {
                let other = &self.scene.parts[earlier.part];
                mates.push((other.name.clone(), other.goal, self.sim.body_pose(&part_body(&other.name))?, area));
                mate_steps.push(k);
            }
        }
        let part_now = self.sim.body_pose(&part_body(&part.name))?;
        let tcp_now = self.sim.body_pose(&self.tcp_body(&t.arm))?;
        let (target, grip, corrections) = corrected_end(&Observation { part: part.name.clone(), goal: part.goal, tcp_end: end, part_now, tcp_now, mates });
        for (k, c) in corrections.iter().enumerate().filter(|(_, c)| !c.applied) {
            let off = format!("{:.2} mm and {:.2} deg", c.position_mm, c.orientation_deg);
            let limit = "more than the 2 mm and 2 deg an insertion corrects";
            match c.reference {
                Reference::PlacedPart => self.late_failures[mate_steps[k]].push(format!("{off} off its goal when {} was to be inserted onto it: {limit}", part.name)),
                Reference::Grasp => self.late_failures[s].push(format!("{off} off its planned grasp when its insertion started: {limit}")),
            }
        }
        let spans = Spans { insert: m.insert, retreat: m.retreat };
        let line = PlannedLine { tcp_start: start, tcp_end: end, goal: part.goal, clear: self.scene.planner.starting_offset };
        self.insertion = Some(Insertion::new(s, arm, spans, &line, (&target, &grip), corrections));
        Ok(())
    }

    /// The parts that wake at sample `now`.
    fn wake(&mut self, now: std::ops::Range<usize>) -> Result<()> {
        for k in now {
            let e = self.schedule.event(k);
            if e.moment == Moment::Wakes {
                self.sim.wake(&part_body(&self.scene.parts[self.timings[e.step].part].name))?;
            }
        }
        Ok(())
    }

    /// Which hands squeeze from sample `now` on: the holds starting and ending there.
    fn hold(&mut self, now: std::ops::Range<usize>) {
        for k in now {
            let e = self.schedule.event(k);
            let m = &self.marks[e.step];
            let (side, starts) = match e.moment {
                Moment::HoldStarts => (m.side, true),
                Moment::HoldEnds => (m.side, false),
                Moment::GiverHoldStarts => (m.giver.and_then(|g| g.side), true),
                Moment::GiverHoldEnds => (m.giver.and_then(|g| g.side), false),
                _ => (None, false),
            };
            if let Some(side) = side {
                self.holding[side] = if starts { self.holding[side] + 1 } else { self.holding[side].saturating_sub(1) };
            }
        }
    }

    /// What sample `i` shows: the contacts of the parts being carried, and
    /// the steps' moments at `now` (the grip at a transfer's start, its slip
    /// at the end, the part's pose at release, the verdict when a step ends).
    fn watch(&mut self, i: usize, now: std::ops::Range<usize>) -> Result<()> {
        let marks = &self.marks;
        // Contacts count strictly inside a transfer, not at its first and last samples.
        self.in_transfer.retain(|&s| i < marks[s].transfer.1);
        for k in 0..self.in_transfer.len() {
            self.record_contacts(self.in_transfer[k])?;
        }
        for k in now {
            let e = self.schedule.event(k);
            let s = e.step;
            match e.moment {
                Moment::Wakes | Moment::HoldStarts | Moment::HoldEnds | Moment::GiverHoldStarts | Moment::GiverHoldEnds | Moment::InsertStarts => {}
                Moment::PassStarts => self.pass_grip = Some(self.grip_of(s, true)?),
                Moment::PassEnds => {
                    let relative = self.grip_of(s, true)?;
                    if let Some(start) = self.pass_grip.take() {
                        self.giver_slips[s] = pose_error(&start, &relative).0;
                    }
                }
                Moment::TransferStarts => {
                    self.grip_start = Some(self.grip(s)?);
                    if self.marks[s].transfer.1 > i + 1 {
                        self.in_transfer.push(s);
                    }
                }
                Moment::TransferEnds => {
                    let relative = self.grip(s)?;
                    if let Some(start) = self.grip_start.take() {
                        self.slips[s] = pose_error(&start, &relative).0;
                    }
                }
                Moment::Released => self.at_release[s] = Some(self.sim.body_pose(&part_body(&self.scene.parts[self.timings[s].part].name))?),
                Moment::Settled => {
                    let verdict = self.verdict(s)?;
                    // Overlapping steps may end out of order: verdicts stay in step order.
                    let at = self.settled_steps.partition_point(|&k| k < s);
                    self.settled_steps.insert(at, s);
                    self.verdicts.insert(at, verdict);
                }
            }
        }
        Ok(())
    }

    /// Records what step `s`'s part touches now, besides the fingers holding it.
    fn record_contacts(&mut self, s: usize) -> Result<()> {
        let step = &self.timings[s];
        let fingers = self.finger_bodies.get(&step.arm);
        for (other, _) in self.sim.body_contacts(&part_body(&self.scene.parts[step.part].name))? {
            if !fingers.is_some_and(|f| f.contains(&other)) {
                self.transfer_contacts[s].insert(other);
            }
        }
        Ok(())
    }

    /// Step `s`'s part in its arm's TCP frame.
    fn grip(&self, s: usize) -> Result<Pose> {
        self.grip_of(s, false)
    }

    /// Step `s`'s part in the TCP frame of its arm, or (`giver`) of its handover's giver.
    fn grip_of(&self, s: usize, giver: bool) -> Result<Pose> {
        let step = &self.timings[s];
        let arm = step.handover.as_ref().filter(|_| giver).map_or(&step.arm, |h| &h.arm);
        Ok(self.sim.body_pose(&self.tcp_body(arm))?.inverse() * self.sim.body_pose(&part_body(&self.scene.parts[step.part].name))?)
    }

    /// The verdict on step `s`, now that it has ended.
    fn verdict(&self, s: usize) -> Result<StepVerdict> {
        let part = &self.scene.parts[self.timings[s].part];
        let now = self.sim.body_pose(&part_body(&part.name))?;
        let (dp, dr) = pose_error(&now, &part.goal);
        let moved = self.at_release[s].map(|r| pose_error(&r, &now)).unwrap_or((f64::INFINITY, f64::INFINITY));
        let mut disturbed = Vec::new();
        // The fixed parts, then the parts placed before this step.
        let fixed = self.scene.parts.iter().filter(|p| p.fixed);
        for e in fixed.chain(self.timings[..s].iter().map(|t| &self.scene.parts[t.part])) {
            if pose_error(&self.sim.body_pose(&part_body(&e.name))?, &e.goal).0 > POSITION_TOLERANCE {
                disturbed.push(e.name.clone());
            }
        }
        let held = self.slips[s] < 0.005 && self.giver_slips[s] < 0.005;
        // Staying put, or settling into the seat (a part released a hair
        // short drops onto its floor): nearer the goal at the end than at the
        // release. A part that tips or slides away does neither.
        let at_release_error = self.at_release[s].map(|r| pose_error(&r, &part.goal)).unwrap_or((f64::INFINITY, f64::INFINITY));
        let settled_in = dp < at_release_error.0 && dr <= at_release_error.1 + 0.1f64.to_radians();
        let stable = (moved.0 < 0.0005 && moved.1 < 0.5f64.to_radians()) || settled_in;
        let poses = self.scene.parts.iter().map(|p| self.sim.body_pose(&part_body(&p.name))).collect::<Result<Vec<Pose>>>()?;
        // What the part should rest on: the fixed parts and those placed before it.
        let fixed = (0..self.scene.parts.len()).filter(|&i| self.scene.parts[i].fixed);
        let placed: Vec<usize> = fixed.chain(self.timings[..s].iter().map(|t| t.part)).collect();
        let contacts = contact_state(self.scene, &self.graph, self.timings[s].part, &placed, &poses, seat_tolerance(self.scene));
        let contacts_ok = contacts.missing.is_empty();
        let insertion = self.insertions[s].clone().or_else(|| self.insertion.as_ref().filter(|x| x.step == s).map(|x| x.report.clone()));
        Ok(StepVerdict {
            part: part.name.clone(),
            position_error_mm: crate::math::round9(dp * 1e3),
            orientation_error_deg: crate::math::round9(dr.to_degrees()),
            held,
            slip_mm: crate::math::round9(self.slips[s] * 1e3),
            stable_after_release: stable,
            success: held && stable && contacts_ok && disturbed.is_empty() && dp <= POSITION_TOLERANCE && dr <= ORIENTATION_TOLERANCE,
            disturbed,
            transfer_contacts: self.transfer_contacts[s].iter().cloned().collect(),
            robot_contacts: self.robot_contacts.of_step(s),
            handover: self.timings[s].handover.as_ref().map(|h| HandoverVerdict { giver: h.arm.clone(), giver_slip_mm: crate::math::round9(self.giver_slips[s] * 1e3) }),
            insertion,
            contacts_ok,
            missing_contacts: contacts.missing,
            largest_contact_gap_mm: crate::math::round9(contacts.largest_gap * 1e3),
            // Filled in at the end: a later insertion may find some.
            correction_failures: Vec::new(),
        })
    }

    /// The simulation section, `wall` seconds after the start.
    fn report(mut self, wall: f64) -> SimulationReport {
        let simulated = self.sim.time();
        for (s, failures) in self.late_failures.iter().enumerate().filter(|(_, f)| !f.is_empty()) {
            let name = &self.scene.parts[self.timings[s].part].name;
            if let Some(v) = self.verdicts.iter_mut().find(|v| &v.part == name) {
                v.correction_failures = failures.clone();
                v.success = false;
            }
        }
        SimulationReport {
            engine: format!("mujoco {}", super::mujoco_version()),
            grasp_model: "friction",
            success: self.unstable_at_s.is_none() && self.verdicts.len() == self.timings.len() && self.verdicts.iter().all(|v| v.success),
            steps: self.verdicts,
            simulated_s: simulated,
            wall_ms: wall * 1e3,
            unstable_at_s: self.unstable_at_s,
            real_time_factor: if wall > 0.0 { simulated / wall } else { 0.0 },
            solver: self.sim.statistics(),
        }
    }
}

/// The offscreen renderer of an execution and when it renders.
struct Camera {
    renderer: super::Renderer,
    view: super::Camera,
    /// Samples between animation frames.
    every: usize,
}

impl Camera {
    fn new(sim: &Simulation, rendering: &Rendering, dt: f64) -> Result<Camera> {
        let renderer = super::Renderer::new(sim, rendering.size.0, rendering.size.1)?;
        let every = ((rendering.animation_interval / dt).round() as usize).max(1);
        Ok(Camera { renderer, view: rendering.camera, every })
    }

    /// Renders sample `i` when it is an animation frame or a step's end
    /// (the first step ending among the moments `now`).
    fn sample(&mut self, run: &Execution, i: usize, now: std::ops::Range<usize>, observer: &mut dyn FnMut(Event) -> Result<()>) -> Result<()> {
        let mut moments = Vec::new();
        if i % self.every == 0 {
            moments.push(FrameMoment::Animation);
        }
        if let Some(e) = now.map(|k| run.schedule.event(k)).find(|e| e.moment == Moment::Settled) {
            moments.push(FrameMoment::StepEnd { step: e.step, part: run.scene.parts[run.timings[e.step].part].name.clone() });
        }
        for moment in moments {
            let rgb = self.renderer.render(&run.sim, &self.view)?;
            observer(Event::Frame { moment, width: self.renderer.width, height: self.renderer.height, rgb: &rgb })?;
        }
        Ok(())
    }
}
