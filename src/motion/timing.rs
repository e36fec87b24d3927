//! The whole motion plan timed and sampled: every segment of every step in
//! order, at [`SAMPLE_RATE`], with each segment's start and end time (what
//! trajectory.csv holds and the simulation plays).

use super::steps::{MotionPlan, PlannedStep, Segment, SegmentKind};
use super::trajectory::{Trajectory, TrajectoryBuilder};
use crate::robot::config::ARM_NAMES;
use crate::robot::Robot;

/// Control samples per second in trajectory.csv.
pub const SAMPLE_RATE: f64 = 100.0;
/// Seconds for a gripper to open or close.
pub const GRIPPER_TIME: f64 = 0.3;

/// TCP speed cap of Cartesian lines, m/s: gentle where the part meets the
/// assembly or the hand meets the part (approach, insert), faster when
/// moving away (lift, retreat). Transit and transfer (OMPL paths) are
/// blended at their vertices where the step planner checked the blends
/// (`Segment::blends`), and stop at every vertex otherwise.
fn line_speed(kind: SegmentKind) -> Option<f64> {
    match kind {
        SegmentKind::Approach => Some(0.15),
        SegmentKind::Insert => Some(0.05),
        SegmentKind::Lift | SegmentKind::Retreat => Some(0.20),
        _ => None,
    }
}

/// The joints written to trajectory.csv: every movable joint but the fingers.
pub fn trajectory_joints(robot: &Robot) -> Vec<usize> {
    let fingers: Vec<&String> = robot.grippers.values().flatten().collect();
    (0..robot.model.dof()).filter(|&i| !fingers.contains(&&robot.model.joints[robot.model.movable[i]].name)).collect()
}

/// Times the motion plan; also returns each segment's start and end time.
/// A parallel plan's steps overlap ([`super::overlap::build_parallel`]); a
/// sequential plan's follow each other.
pub fn build_trajectory(robot: &Robot, plan: &MotionPlan) -> (Trajectory, Vec<Vec<(f64, f64)>>) {
    match plan.schedule {
        super::overlap::ScheduleMode::Parallel => super::overlap::build_parallel(robot, plan),
        super::overlap::ScheduleMode::Sequential => build_sequential(robot, plan),
    }
}

/// The trajectory's columns of a full configuration, their velocity and
/// acceleration limits, and both hands' openings at the start (fully open).
pub(super) struct Columns {
    pub indices: Vec<usize>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub open: [f64; 2],
}

impl Columns {
    pub fn of(robot: &Robot) -> Columns {
        let indices = trajectory_joints(robot);
        let velocity = indices.iter().map(|&i| robot.model.joints[robot.model.movable[i]].velocity).collect();
        let acceleration = indices.iter().map(|&i| robot.acceleration[i]).collect();
        Columns { indices, velocity, acceleration, open: ARM_NAMES.map(|side| robot.stroke(side).unwrap_or(0.0)) }
    }

    /// The columns of full configuration `q`.
    pub fn pick(&self, q: &[f64]) -> Vec<f64> {
        self.indices.iter().map(|&i| q[i]).collect()
    }

    /// A builder at `start` (full configuration) with the hands at `grippers`.
    pub fn builder(&self, start: &[f64], grippers: [f64; 2]) -> TrajectoryBuilder {
        TrajectoryBuilder::new(SAMPLE_RATE, self.pick(start), grippers, self.velocity.clone(), self.acceleration.clone())
    }
}

/// The hand (0 left, 1 right) of a step's arm.
pub(super) fn side_of(step: &PlannedStep) -> usize {
    side_of_arm(&step.arm)
}

/// The hand (0 left, 1 right) of an arm group.
pub(super) fn side_of_arm(arm: &str) -> usize {
    ARM_NAMES.iter().position(|a| *a == arm).unwrap_or(0)
}

/// Appends one segment of `step` to `b`: a gripper motion, a Cartesian line
/// under its TCP speed cap, or an OMPL path (blended where checked).
pub(super) fn time_segment(b: &mut TrajectoryBuilder, robot: &Robot, columns: &Columns, step: &PlannedStep, seg: &Segment) {
    match seg.gripper_opening {
        Some(opening) => b.gripper(side_of_arm(step.arm_of(seg)), opening, GRIPPER_TIME),
        None => {
            let w: Vec<Vec<f64>> = seg.waypoints.iter().map(|q| columns.pick(q)).collect();
            match line_speed(seg.kind) {
                Some(speed) => {
                    let arm = robot.arm(step.arm_of(seg));
                    let tcp = |q: &[f64]| arm.map(|a| a.tcp_pose(&robot.model, q, &a.group_values(&robot.model, q)).translation.vector);
                    // The first waypoint is where the previous segment ended.
                    let mut previous = seg.waypoints.first().and_then(|q| tcp(q));
                    let min_times: Vec<f64> = seg
                        .waypoints
                        .iter()
                        .map(|q| {
                            let here = tcp(q);
                            let step_time = match (previous, here) {
                                (Some(a), Some(b)) => (b - a).norm() / speed,
                                _ => 0.0,
                            };
                            previous = here;
                            step_time
                        })
                        .collect();
                    b.follow_line(&w, &min_times);
                }
                None if !seg.blends.is_empty() => b.follow_blended(&w, &seg.blends),
                None => b.follow(&w),
            }
        }
    }
}

/// The steps one after the other, each segment where the one before ended.
fn build_sequential(robot: &Robot, plan: &MotionPlan) -> (Trajectory, Vec<Vec<(f64, f64)>>) {
    let columns = Columns::of(robot);
    // Both hands start fully open.
    let mut b = columns.builder(&plan.start, columns.open);
    let mut times = Vec::new();
    for step in &plan.steps {
        let mut spans = Vec::new();
        for seg in &step.segments {
            let t0 = b.time();
            time_segment(&mut b, robot, &columns, step, seg);
            spans.push((t0, b.time()));
        }
        times.push(spans);
    }
    (b.finish(), times)
}
