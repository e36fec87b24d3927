//! The trajectory duration of the seed scenes with OMPL paths blended at
//! their vertices (time-optimal, `--timing blend`) against stopping at every
//! vertex (`--timing stop`), in the same run: one motion plan per scene,
//! timed both ways (the plan itself does not depend on the timing; the
//! blends' collision checks only add what the blended timing may use).

use super::{Figure, Measured, Problem, RunRecord, RunStatus};
use crate::error::Result;
use crate::grasp::{self, Gripper};
use crate::motion::joint_planner::Ompl;
use crate::motion::steps::{plan_steps, plan_steps_with, MotionPlan, StepOptions};
use crate::motion::PlanOptions;
use crate::motion::timing::build_trajectory;
use crate::robot::Robot;
use crate::scene::{self, ContactGraph};
use crate::sequence::{self, Search, SequenceOptions};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The scenes measured (targets of issue 17).
const SCENES: [&str; 3] = ["soma3", "soma5", "switch"];

/// Duration of the timed plan, s.
fn duration(robot: &Robot, plan: &MotionPlan) -> f64 {
    build_trajectory(robot, plan).0.times.last().copied().unwrap_or(0.0)
}

/// `plan` with every OMPL path stopping at each vertex.
fn stopping(plan: &MotionPlan) -> MotionPlan {
    let mut out = plan.clone();
    for seg in out.steps.iter_mut().flat_map(|s| s.segments.iter_mut()) {
        seg.blends.clear();
    }
    out
}

/// One figure per scene: blended duration against stop-at-vertices; and
/// soma3 with OMPL's raw RRTConnect paths (no simplifier), whose corners
/// show what blending does where paths have them (the simplified paths of
/// the seed scenes are mostly single straight segments).
pub fn durations(scenes: &Path, out: &mut Measured) -> Result<()> {
    let robot = Arc::new(Robot::load(&Robot::bundled_path())?);
    let raw = Ompl { options: PlanOptions { simplify: false, seed: StepOptions::default().seed + 1, ..PlanOptions::default() } };
    let cases: Vec<(&str, Option<&Ompl>)> = SCENES.iter().map(|s| (*s, None)).chain([("soma3", Some(&raw))]).collect();
    for (name, planner) in cases {
        let scene = scene::load(&scenes.join(format!("{name}.toml")))?;
        let sets = grasp::plan_scene(&scene, &Gripper::bundled(), 0, false);
        let contacts = ContactGraph::build(&scene);
        let seq = sequence::plan(&scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None)?;
        let options = StepOptions::default();
        let started = Instant::now();
        let motion = match planner {
            None => plan_steps(&scene, robot.clone(), &sets, &seq, options)?,
            Some(p) => plan_steps_with(&scene, robot.clone(), &sets, &seq, options, &[], p)?,
        };
        let planning_s = started.elapsed().as_secs_f64();
        let name = if planner.is_some() { format!("{name} (raw RRTConnect paths, no simplifier)") } else { name.to_string() };
        let (trajectory, spans) = build_trajectory(&robot, &motion);
        let blended = trajectory.times.last().copied().unwrap_or(0.0);
        let stopped = duration(&robot, &stopping(&motion));
        // Where the blended plan's time goes: OMPL paths, Cartesian lines, hands.
        let mut shares = [0.0; 3];
        for (step, times) in motion.steps.iter().zip(&spans) {
            for (seg, (t0, t1)) in step.segments.iter().zip(times) {
                let k = if seg.gripper_opening.is_some() { 2 } else if seg.planner.is_some() { 0 } else { 1 };
                shares[k] += t1 - t0;
            }
        }
        let vertices: usize = motion.steps.iter().flat_map(|s| &s.segments).map(|s| s.blends.len().saturating_sub(2)).sum();
        let blends = motion.steps.iter().flat_map(|s| &s.segments).flat_map(|s| &s.blends).filter(|&&d| d > 0.0).count();
        let figure_name = format!("trajectory duration of the {name} plan, --timing blend");
        let note = format!(
            "{blends} of {vertices} interior vertices of the OMPL paths blended (a corner whose blend collides stops); {:.2} s saved; OMPL paths {:.1} s, Cartesian lines {:.1} s, hands {:.1} s",
            stopped - blended,
            shares[0],
            shares[1],
            shares[2]
        );
        let run = RunRecord::new(&figure_name, "timing::build_trajectory", Problem::in_scene(&scene.name, 0), Some(options.seed), RunStatus::ExactSolution, planning_s)
            .with("duration_blend_s", blended)
            .with("duration_stop_s", stopped)
            .with("vertices_blended", blends as f64)
            .with("vertices", vertices as f64)
            .with("ompl_paths_s", shares[0])
            .with("cartesian_lines_s", shares[1])
            .with("hands_s", shares[2]);
        out.push(Figure::new(&figure_name, blended, "s", stopped, "--timing stop, same plan, same run", note), vec![run]);
    }
    Ok(())
}
