//! The whole motion plan timed and sampled: every segment of every step in
//! order, at [`SAMPLE_RATE`], with each segment's start and end time (what
//! trajectory.csv holds and the simulation plays).

use super::steps::{MotionPlan, SegmentKind};
use super::trajectory::{Trajectory, TrajectoryBuilder};
use crate::robot::config::ARM_NAMES;
use crate::robot::Robot;

/// Control samples per second in trajectory.csv.
pub const SAMPLE_RATE: f64 = 100.0;
/// Seconds for a gripper to open or close.
pub const GRIPPER_TIME: f64 = 0.5;

/// TCP speed cap of Cartesian lines, m/s: gentle where the part meets the
/// assembly or the hand meets the part (approach, insert), faster when
/// moving away (lift, retreat). Transit and transfer (OMPL paths) are
/// blended at their vertices where the step planner checked the blends
/// (`Segment::blends`), and stop at every vertex otherwise.
fn line_speed(kind: SegmentKind) -> Option<f64> {
    match kind {
        SegmentKind::Approach | SegmentKind::Insert => Some(0.05),
        SegmentKind::Lift | SegmentKind::Retreat => Some(0.10),
        _ => None,
    }
}

/// The joints written to trajectory.csv: every movable joint but the fingers.
pub fn trajectory_joints(robot: &Robot) -> Vec<usize> {
    let fingers: Vec<&String> = robot.grippers.values().flatten().collect();
    (0..robot.model.dof()).filter(|&i| !fingers.contains(&&robot.model.joints[robot.model.movable[i]].name)).collect()
}

/// Times the motion plan; also returns each segment's start and end time.
pub fn build_trajectory(robot: &Robot, plan: &MotionPlan) -> (Trajectory, Vec<Vec<(f64, f64)>>) {
    let columns = trajectory_joints(robot);
    let pick = |q: &[f64]| columns.iter().map(|&i| q[i]).collect::<Vec<f64>>();
    let velocity: Vec<f64> = columns.iter().map(|&i| robot.model.joints[robot.model.movable[i]].velocity).collect();
    let acceleration: Vec<f64> = columns.iter().map(|&i| robot.acceleration[i]).collect();
    // Both hands start fully open.
    let open = ARM_NAMES.map(|side| robot.stroke(side).unwrap_or(0.0));
    let mut b = TrajectoryBuilder::new(SAMPLE_RATE, pick(&plan.start), open, velocity, acceleration);
    let mut times = Vec::new();
    for step in &plan.steps {
        let which = ARM_NAMES.iter().position(|a| *a == step.arm).unwrap_or(0);
        let mut spans = Vec::new();
        for seg in &step.segments {
            let t0 = b.time();
            match seg.gripper_opening {
                Some(opening) => b.gripper(which, opening, GRIPPER_TIME),
                None => {
                    let w: Vec<Vec<f64>> = seg.waypoints.iter().map(|q| pick(q)).collect();
                    match line_speed(seg.kind) {
                        Some(speed) => {
                            let arm = robot.arm(&step.arm);
                            let tcp = |q: &[f64]| arm.map(|a| a.tcp_pose(&robot.model, q, &a.group_values(&robot.model, q)).translation.vector);
                            // The first waypoint is where the previous segment ended.
                            let mut previous = seg.waypoints.first().and_then(|q| tcp(q));
                            let min_times: Vec<f64> = seg.waypoints.iter().map(|q| {
                                let here = tcp(q);
                                let step_time = match (previous, here) { (Some(a), Some(b)) => (b - a).norm() / speed, _ => 0.0 };
                                previous = here;
                                step_time
                            }).collect();
                            b.follow_line(&w, &min_times);
                        }
                        None if !seg.blends.is_empty() => b.follow_blended(&w, &seg.blends),
                        None => b.follow(&w),
                    }
                }
            }
            spans.push((t0, b.time()));
        }
        times.push(spans);
    }
    (b.finish(), times)
}
