//! The `kumitate.plan/1` document (DIR/plan.json, SPEC 3) and trajectory.csv.

use crate::math::{round9, rounded, PoseJson};
use crate::motion::failure::Fallback;
use crate::motion::steps::{MotionPlan, SegmentKind};
use crate::motion::timing::trajectory_joints;
use crate::motion::trajectory::Trajectory;
use crate::robot::Robot;
use crate::scene::Scene;
use serde::Serialize;

/// The settings of a run that, with the scene and robot files, reproduce it.
#[derive(Debug, Clone, Copy)]
pub struct RunSettings {
    /// `--seed`.
    pub seed: u64,
    /// "geometric" (the paper's graspability) or "reachable".
    pub graspability: &'static str,
}

/// `kumitate.plan/1`.
#[derive(Debug, Serialize)]
pub struct PlanReport {
    pub schema: &'static str,
    pub scene: String,
    pub robot: String,
    /// The scene file this plan was made from (for `kumitate simulate`).
    pub scene_file: String,
    /// SHA-256 of the scene file's bytes when it was planned: `kumitate
    /// simulate` refuses a scene file that has changed since.
    pub scene_sha256: String,
    /// The robot.toml used.
    pub robot_file: String,
    /// The run's `--seed`, and its graspability mode ("geometric", the
    /// paper's, or "reachable"): with the files above, what reproduces the plan.
    pub seed: u64,
    pub graspability: &'static str,
    pub sequence: super::sequence::SequenceReport,
    /// The order, the fixed parts first.
    pub order: Vec<String>,
    /// The parts held by a fixture at their goals (scene order): no step
    /// moves them; they are obstacles from the start.
    pub fixed_parts: Vec<String>,
    /// The parts the file leaves floating, moved to where they rest and
    /// planned there (`planner.settle_limit`; docs/scene.md).
    pub settled: Vec<crate::scene::settle::Settlement>,
    /// One per moved part, in order.
    pub steps: Vec<StepReport>,
    pub fallbacks: Vec<Fallback>,
    /// SHA-256 of trajectory.csv as written: `kumitate simulate` refuses a
    /// trajectory.csv that has changed since.
    pub trajectory_sha256: String,
    pub trajectory: TrajectoryReport,
    /// Per arm, its segments on the trajectory's clock (schedule.svg draws it).
    pub schedule: super::schedule::Schedule,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulation: Option<serde_json::Value>,
    pub elapsed_ms: ElapsedReport,
}

/// One step.
#[derive(Debug, Serialize)]
pub struct StepReport {
    pub part: String,
    pub arm: String,
    pub grasp_id: usize,
    pub grasp_flipped: bool,
    pub direction: [f64; 3],
    pub start_pose: PoseJson,
    pub goal_pose: PoseJson,
    pub tcp_in_part: PoseJson,
    pub configurations: crate::motion::steps::KeyConfigurations,
    pub segments: Vec<SegmentReport>,
    pub ik: IkReport,
    /// The handover, when the part is passed from one hand to the other in
    /// the air (`arm`, `grasp_id`, `grasp_flipped` and `tcp_in_part` are
    /// then the taker's, the arm that inserts).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub handover: Option<HandoverReport>,
}

/// plan.json `steps[].handover`: which arms, which grasps, where and when.
#[derive(Debug, Serialize)]
pub struct HandoverReport {
    /// The arm that picks the part and hands it over.
    pub giver: String,
    /// The arm that takes it and inserts it (the step's `arm`).
    pub taker: String,
    pub giver_grasp_id: usize,
    pub giver_grasp_flipped: bool,
    /// The giver's TCP in the part frame.
    pub giver_tcp_in_part: PoseJson,
    /// The taker's grasp id (the step's `grasp_id`).
    pub taker_grasp_id: usize,
    /// The part's world pose while both hands hold it.
    pub pose: PoseJson,
    /// Both arm groups' joints at the exchange.
    pub giver_configuration: Vec<f64>,
    pub taker_configuration: Vec<f64>,
    /// From the start of the taker's regrasp to the end of the giver's
    /// handoff: both hands hold the part, s.
    pub start_s: f64,
    pub end_s: f64,
}

/// One segment.
#[derive(Debug, Serialize)]
pub struct SegmentReport {
    pub kind: SegmentKind,
    /// The arm group that moves in it (whose hand acts): the step's arm, or
    /// in a handover step the giver's for its segments.
    pub arm: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planner: Option<&'static str>,
    pub planning_ms: f64,
    pub waypoints: usize,
    pub start_s: f64,
    pub end_s: f64,
}

/// IK statistics.
#[derive(Debug, Serialize)]
pub struct IkReport {
    pub waypoints_checked: usize,
    pub max_position_error_mm: f64,
    pub max_orientation_error_deg: f64,
}

/// The trajectory file.
#[derive(Debug, Serialize)]
pub struct TrajectoryReport {
    pub joint_names: Vec<String>,
    pub file: &'static str,
    pub duration_s: f64,
    pub sample_rate_hz: f64,
}

/// Stage timings.
#[derive(Debug, Clone, Copy, Serialize, Default)]
pub struct ElapsedReport {
    pub grasps: f64,
    pub sequence: f64,
    pub motion: f64,
    pub simulation: f64,
}

/// trajectory.csv: `t,<joint names...>,left_gripper,right_gripper`, one row per sample.
pub fn trajectory_csv(robot: &Robot, trajectory: &Trajectory) -> String {
    use std::fmt::Write;
    let columns = trajectory_joints(robot);
    let mut s = String::from("t");
    for &i in &columns {
        let _ = write!(s, ",{}", robot.model.joints[robot.model.movable[i]].name);
    }
    s.push_str(",left_gripper,right_gripper\n");
    for (k, t) in trajectory.times.iter().enumerate() {
        // Shortest round-trip representation: replaying the file reproduces the
        // planned trajectory exactly, and so the simulation.
        let _ = write!(s, "{t}");
        for v in &trajectory.samples[k] {
            let _ = write!(s, ",{v}");
        }
        let g = trajectory.grippers[k];
        let _ = writeln!(s, ",{},{}", g[0], g[1]);
    }
    s
}

/// The SHA-256 digests plan.json records of the files it goes with
/// ([`crate::output::sha256::sha256_hex`]).
#[derive(Debug, Clone)]
pub struct Digests {
    /// Of the scene file's bytes.
    pub scene_sha256: String,
    /// Of trajectory.csv's bytes ([`trajectory_csv`]).
    pub trajectory_sha256: String,
}

/// Builds plan.json's document.
#[allow(clippy::too_many_arguments)]
pub fn plan_report(scene: &Scene, robot: &Robot, sequence: super::sequence::SequenceReport, plan: &MotionPlan, trajectory: &Trajectory, spans: &[Vec<(f64, f64)>], elapsed: ElapsedReport, run: RunSettings, digests: Digests) -> PlanReport {
    let steps = plan
        .steps
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let p = &scene.parts[s.part];
            StepReport {
                part: p.name.clone(),
                arm: s.arm.clone(),
                grasp_id: s.grasp_id,
                grasp_flipped: s.flipped,
                direction: rounded(&s.direction),
                start_pose: PoseJson::from(&p.start),
                goal_pose: PoseJson::from(&p.goal),
                tcp_in_part: PoseJson::from(&s.tcp_in_part),
                configurations: s.configurations.clone(),
                segments: s
                    .segments
                    .iter()
                    .zip(&spans[k])
                    .map(|(seg, span)| SegmentReport {
                        kind: seg.kind,
                        arm: s.arm_of(seg).to_string(),
                        planner: seg.planner.map(|p| p.name()),
                        planning_ms: seg.planning_ms,
                        waypoints: seg.waypoints.len(),
                        start_s: round9(span.0),
                        end_s: round9(span.1),
                    })
                    .collect(),
                ik: IkReport {
                    waypoints_checked: s.ik.waypoints_checked,
                    max_position_error_mm: round9(s.ik.max_position_error * 1e3),
                    max_orientation_error_deg: round9(s.ik.max_orientation_error.to_degrees()),
                },
                handover: s.handover.as_ref().map(|h| {
                    let span = |kind: SegmentKind| s.segments.iter().zip(&spans[k]).find(|(g, _)| g.kind == kind).map(|(_, span)| *span).unwrap_or_default();
                    HandoverReport {
                        giver: h.giver.clone(),
                        taker: s.arm.clone(),
                        giver_grasp_id: h.giver_grasp_id,
                        giver_grasp_flipped: h.giver_flipped,
                        giver_tcp_in_part: PoseJson::from(&h.giver_tcp_in_part),
                        taker_grasp_id: s.grasp_id,
                        pose: PoseJson::from(&h.pose),
                        giver_configuration: h.giver_configuration.iter().map(|v| round9(*v)).collect(),
                        taker_configuration: h.taker_configuration.iter().map(|v| round9(*v)).collect(),
                        start_s: round9(span(SegmentKind::Regrasp).0),
                        end_s: round9(span(SegmentKind::Handoff).1),
                    }
                }),
            }
        })
        .collect::<Vec<StepReport>>();
    let duration_s = round9(trajectory.times.last().copied().unwrap_or(0.0));
    let arms: Vec<String> = robot.arms.iter().map(|a| a.name.clone()).collect();
    let schedule = super::schedule::schedule(&steps, &arms, duration_s, plan.schedule.name());
    PlanReport {
        schema: "kumitate.plan/1",
        scene: scene.name.clone(),
        robot: robot.name.clone(),
        scene_file: scene.path.display().to_string(),
        scene_sha256: digests.scene_sha256,
        robot_file: robot.path.display().to_string(),
        seed: run.seed,
        graspability: run.graspability,
        sequence,
        order: plan.order.iter().map(|&i| scene.parts[i].name.clone()).collect(),
        fixed_parts: scene.parts.iter().filter(|p| p.fixed).map(|p| p.name.clone()).collect(),
        settled: scene.settled.clone(),
        steps,
        fallbacks: plan.fallbacks.clone(),
        trajectory_sha256: digests.trajectory_sha256,
        schedule,
        trajectory: TrajectoryReport {
            joint_names: trajectory_joints(robot).iter().map(|&i| robot.model.joints[robot.model.movable[i]].name.clone()).collect(),
            file: "trajectory.csv",
            duration_s,
            sample_rate_hz: crate::motion::timing::SAMPLE_RATE,
        },
        simulation: None,
        elapsed_ms: elapsed,
    }
}

/// Reads trajectory.csv back: times, joint columns (named in the header) and gripper openings.
pub fn read_trajectory_csv(path: &std::path::Path) -> crate::Result<(Vec<String>, Trajectory)> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::io(path, e))?;
    parse_trajectory_csv(path, &text, None)
}

/// The most rows (after the header) a trajectory.csv may have, and why: an
/// error at the first row past it.
#[derive(Debug, Clone)]
pub struct RowLimit {
    /// Rows allowed.
    pub rows: usize,
    /// Why, for the error (e.g. where the plan ends).
    pub why: String,
}

/// Parses trajectory.csv's `text` (`path` names it in errors); with a
/// `limit`, stops at the first row past it instead of reading on.
pub fn parse_trajectory_csv(path: &std::path::Path, text: &str, limit: Option<&RowLimit>) -> crate::Result<(Vec<String>, Trajectory)> {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap_or("").split(',').map(|s| s.to_string()).collect();
    if header.len() < 4 || header[0] != "t" || header[header.len() - 2] != "left_gripper" || header[header.len() - 1] != "right_gripper" {
        return Err(crate::Error::input(path, "header", "expected t,<joint names...>,left_gripper,right_gripper"));
    }
    let joints = header[1..header.len() - 2].to_vec();
    let mut t = Trajectory::default();
    for (k, line) in lines.enumerate() {
        if let Some(limit) = limit.filter(|l| k >= l.rows) {
            return Err(crate::Error::input(path, format!("line {}", k + 2), format!("more than {} rows: {}", limit.rows, limit.why)));
        }
        let values: Result<Vec<f64>, _> = line.split(',').map(|v| v.parse::<f64>()).collect();
        let values = values.map_err(|e| crate::Error::input(path, format!("line {}", k + 2), format!("not a number: {e}")))?;
        if values.len() != header.len() || values.iter().any(|v| !v.is_finite()) {
            return Err(crate::Error::input(path, format!("line {}", k + 2), format!("expected {} finite numbers", header.len())));
        }
        t.times.push(values[0]);
        t.samples.push(values[1..values.len() - 2].to_vec());
        t.grippers.push([values[values.len() - 2], values[values.len() - 1]]);
    }
    if t.times.len() < 2 {
        return Err(crate::Error::input(path, "rows", "the trajectory has fewer than two samples"));
    }
    check_sample_times(path, &t.times)?;
    Ok((joints, t))
}

/// The simulation replays samples at a fixed rate: `t` must start at 0 and
/// increase by the same step on every row (within 1e-6 of the step).
fn check_sample_times(path: &std::path::Path, times: &[f64]) -> crate::Result<()> {
    let line = |k: usize| format!("line {}", k + 2);
    if times[0].abs() > 1e-9 {
        return Err(crate::Error::input(path, line(0), format!("t must start at 0, got {}", times[0])));
    }
    let step = times[1] - times[0];
    for k in 1..times.len() {
        let dt = times[k] - times[k - 1];
        if !(dt > 0.0) {
            return Err(crate::Error::input(path, line(k), format!("t = {} must increase (the row before has t = {})", times[k], times[k - 1])));
        }
        if (dt - step).abs() > 1e-6 * step {
            return Err(crate::Error::input(path, line(k), format!("rows must be evenly spaced in t: {dt} s after the row before, {step} s between the first two")));
        }
    }
    Ok(())
}
