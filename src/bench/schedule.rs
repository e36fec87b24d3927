//! The makespan of the seed scenes with both arms at once (`--schedule
//! parallel`, the default) against one arm at a time (`--schedule
//! sequential`), in the same run: the same grasps and sequence, the motion
//! planned and timed both ways; the parallel plan is executed in MuJoCo so
//! that the figure says whether it verifies.

use super::{Figure, Measured, Problem, RunRecord, RunStatus};
use crate::error::Result;
use crate::grasp::{self, Gripper};
use crate::motion::overlap::ScheduleMode;
use crate::motion::steps::{plan_steps, StepOptions};
use crate::motion::timing::build_trajectory;
use crate::robot::Robot;
use crate::scene::{self, ContactGraph};
use crate::sequence::{self, Search, SequenceOptions};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The scenes measured, and their makespan targets (issue 17), s.
const SCENES: [(&str, f64); 3] = [("soma3", 12.0), ("soma5", 20.0), ("switch", 20.0)];

/// One figure per scene: the parallel plan's duration against the
/// sequential one's.
pub fn makespans(scenes: &Path, out: &mut Measured) -> Result<()> {
    let robot = Arc::new(Robot::load(&Robot::bundled_path())?);
    for (name, target) in SCENES {
        let mut scene = scene::load(&scenes.join(format!("{name}.toml")))?;
        let sets = grasp::plan_scene(&scene, &Gripper::bundled(), 0, false);
        let seq = sequence::plan(&scene, &ContactGraph::build(&scene), &sets, SequenceOptions::default(), Search::Subsets, None)?;
        // The layout `kumitate plan` gives the order (turned for their grasps, on alternate sides).
        crate::pipeline::lay_out_for_the_order(&mut scene, &sets, &seq, &robot, StepOptions::default().pregrasp_distance, 0)?;
        let mut timed = Vec::new();
        for schedule in [ScheduleMode::Parallel, ScheduleMode::Sequential] {
            let started = Instant::now();
            let motion = plan_steps(&scene, robot.clone(), &sets, &seq, StepOptions { schedule, ..StepOptions::default() })?;
            let (trajectory, spans) = build_trajectory(&robot, &motion);
            timed.push((motion, trajectory, spans, started.elapsed().as_secs_f64()));
        }
        let duration = |k: usize| timed[k].1.times.last().copied().unwrap_or(0.0);
        let (parallel, sequential) = (duration(0), duration(1));
        let (motion, trajectory, spans, planning_s) = &timed[0];
        let verdict = crate::sim::execute::execute(&scene, &robot, motion, trajectory, spans)?;
        let figure_name = format!("makespan of the {name} plan, both arms at once (--schedule parallel)");
        let arms: Vec<String> = motion.steps.iter().map(|s| format!("{} {}", scene.parts[s.part].name, s.arm)).collect();
        let note = format!(
            "{}; target {target:.0} s ({}); steps {}",
            if verdict.success { "verified in simulation" } else { "FAILS verification in simulation" },
            if parallel <= target { "met" } else { "not met" },
            arms.join(", ")
        );
        let status = if verdict.success { RunStatus::ExactSolution } else { RunStatus::Error };
        let run = RunRecord::new(&figure_name, "motion::overlap::build_parallel", Problem::in_scene(&scene.name, 0), Some(0), status, *planning_s)
            .with("parallel_s", parallel)
            .with("sequential_s", sequential)
            .with("target_s", target)
            .with("verified", f64::from(u8::from(verdict.success)));
        out.push(Figure::new(&figure_name, parallel, "s", sequential, "--schedule sequential (one arm at a time), same grasps and sequence, same run", note), vec![run]);
    }
    Ok(())
}
