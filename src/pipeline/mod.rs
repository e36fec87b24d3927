//! The whole job, stage by stage: scene -> grasps -> sequence -> motion ->
//! simulation -> reports. `kumitate plan` and `kumitate demo` call [`plan`];
//! every subcommand uses the same stage functions ([`stages`]).

pub(crate) mod folder;
mod layout;
mod simulation;
pub mod stages;
mod summary;

pub use layout::lay_out_for_the_order;
pub use simulation::{simulate, Replayed, ReplayOptions};
pub use stages::SequenceStage;

use crate::error::{Error, Result};
use crate::grasp::GraspSet;
use crate::motion::steps::{MotionPlan, StepOptions};
use crate::motion::trajectory::Trajectory;
use crate::progress::TimeLimit;
use crate::report::{self, plan::ElapsedReport, sequence::SequenceReport};
use crate::robot::Robot;
use crate::scene::{self, ContactGraph, Scene};
use crate::sequence::SequenceResult;
use crate::sim::execute::SimulationReport;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Options of a full run.
#[derive(Debug, Clone)]
pub struct PipelineOptions {
    /// Random seed.
    pub seed: u64,
    /// Read and write the grasp cache.
    pub use_cache: bool,
    /// How the sequence is searched (every option of `kumitate sequence`).
    pub sequence: SequenceStage,
    /// Step planner options.
    pub steps: StepOptions,
    /// Print progress and the summary.
    pub verbose: bool,
    /// Render frames and an animated GIF of the simulated execution.
    pub render: bool,
    /// Wall-clock budget of the whole run.
    pub time_limit: TimeLimit,
    /// The robot.toml to plan for instead of the scene's `[robot] model`
    /// (`--robot`; a bundled one's pseudo path from
    /// [`crate::robot::bundled::resolve_robot`]); `None`: the scene's own.
    pub robot: Option<PathBuf>,
}

/// The camera of rendered frames: in front of the robot and 30 degrees to
/// one side, looking down at the assembly, the waiting parts and the arms
/// (oblique, so that the hand does not hide an insertion).
pub fn default_camera(scene: &crate::scene::Scene) -> crate::sim::Camera {
    let a = scene.assembly.translation.vector;
    crate::sim::Camera { lookat: [a.x - 0.10, a.y, a.z + 0.12], distance: 0.85, azimuth: 150.0, elevation: -30.0 }
}

/// How many times a plan is re-planned after a step fails in simulation.
pub const SIMULATION_RETRIES: usize = 2;

/// Frame size of rendered output (480 px high).
pub const FRAME_SIZE: (usize, usize) = (640, 480);

/// What a run produced.
pub struct PipelineResult {
    /// The output folder.
    pub dir: PathBuf,
    /// The readable summary.
    pub summary: String,
    /// Whether the simulation verified every step.
    pub verified: bool,
    /// When not: what failed, one entry per failed step (or the instability).
    pub verification_failures: Vec<String>,
}

/// Writes one output file of a run.
///
/// The stage hook of the interruption test: when the environment variable
/// `KUMITATE_ABORT_AFTER_WRITING` names this file, the process aborts right
/// after writing it, as a kill at that moment would stop it.
pub(crate) fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    let path = dir.join(name);
    crate::output::write_atomically(&path, bytes).map_err(|e| Error::io(&path, e))?;
    if std::env::var_os("KUMITATE_ABORT_AFTER_WRITING").is_some_and(|file| file == name) {
        std::process::abort();
    }
    Ok(())
}

/// The output folder of a run: `out` if given, else `out/<scene name>`.
pub fn output_dir(out: Option<&Path>, scene: &scene::Scene) -> PathBuf {
    out.map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("out").join(&scene.name))
}

/// Plans `scene_path` end to end into `out` (default `out/<scene name>`).
pub fn plan(scene_path: &Path, out: Option<&Path>, options: &PipelineOptions) -> Result<PipelineResult> {
    let mut run = Run::start(scene_path, out, options)?;
    let sets = run.grasps()?;
    let (result, sequence_report) = run.sequence(&sets)?;
    let laid_out = layout::lay_out_for_the_order(&mut run.scene, &sets, &result, &run.robot, options.steps.pregrasp_distance, options.seed)?;
    if !laid_out.turned.is_empty() {
        run.say(&format!("layout               {} wait(s) turned so that a grasp the assembly leaves accessible is free on the table", laid_out.turned.join(", ")));
    }
    for warning in &laid_out.warnings {
        run.say(&format!("warning: {warning}"));
    }
    let executed = run.motion_and_simulation(&sets, &result)?;
    run.write_outputs(scene_path, sequence_report, &executed)
}

/// One `plan` run in progress: what it has loaded, how long each stage
/// took, and what it has completed (for the message of a time limit).
struct Run<'a> {
    options: &'a PipelineOptions,
    scene: Scene,
    /// SHA-256 of the scene file as it was read.
    scene_sha256: String,
    dir: PathBuf,
    /// The output folder's lock, held until the run ends.
    _folder: folder::OutputFolder,
    robot_path: PathBuf,
    robot: Arc<Robot>,
    contacts: ContactGraph,
    elapsed: ElapsedReport,
    completed: Vec<String>,
}

/// The motion plan that was simulated last, and its verdict.
struct Executed {
    motion: MotionPlan,
    trajectory: Trajectory,
    spans: Vec<Vec<(f64, f64)>>,
    simulation: SimulationReport,
}

impl<'a> Run<'a> {
    /// Loads the scene and the robot, analyses the contacts, and clears the
    /// output folder's plan.json.
    fn start(scene_path: &Path, out: Option<&Path>, options: &'a PipelineOptions) -> Result<Run<'a>> {
        let limit = options.time_limit;
        let t = Instant::now();
        // The text is kept for its digest: plan.json records which scene it was planned for.
        let scene_text = scene::read_scene_file(scene_path)?;
        let scene_sha256 = crate::output::sha256::sha256_hex(scene_text.as_bytes());
        let scene = scene::load_str_for_robot(&scene_text, scene_path, options.robot.as_deref())?;
        let dir = output_dir(out, &scene);
        // A new run's outputs replace the last run's: none of an earlier run's
        // files survives beside this run's if this one stops early.
        let folder = folder::OutputFolder::claim(&dir)?;
        folder.clear_previous_outputs(&dir)?;
        let mut completed = vec![format!("loading the scene ({:.0} ms)", t.elapsed().as_secs_f64() * 1e3)];
        limit.check("loading the robot", &completed)?;
        let robot_path = scene.robot.model.clone().unwrap_or_else(Robot::bundled_path);
        let robot = Arc::new(crate::motion::hand::robot_for_scene(&scene, &robot_path)?);
        limit.check("the contact analysis", &completed)?;
        let contacts = ContactGraph::build(&scene);
        completed.push("robot and contacts".to_string());
        let run = Run { options, scene, scene_sha256, dir, _folder: folder, robot_path, robot, contacts, elapsed: ElapsedReport::default(), completed };
        for w in &run.scene.warnings {
            run.say(&format!("warning: {w}"));
        }
        Ok(run)
    }

    fn say(&self, line: &str) {
        if self.options.verbose {
            eprintln!("{line}");
        }
    }

    fn check_time(&self, stage: &str) -> Result<()> {
        self.options.time_limit.check(stage, &self.completed)
    }

    fn grasps(&mut self) -> Result<Vec<Arc<GraspSet>>> {
        self.check_time("grasp planning")?;
        let t = Instant::now();
        let (_, sets) = stages::grasps(&self.scene, self.options.seed, self.options.use_cache)?;
        self.elapsed.grasps = t.elapsed().as_secs_f64() * 1e3;
        let counts: Vec<String> = self.scene.parts.iter().zip(&sets).map(|(p, s)| format!("{} {}", p.name, s.grasps.len())).collect();
        self.say(&format!("grasps     {:>8.1} ms  {}", self.elapsed.grasps, counts.join(", ")));
        self.completed.push(format!("grasps ({:.0} ms)", self.elapsed.grasps));
        Ok(sets)
    }

    /// The sequence stage; writes sequence.svg and grasps_*.svg.
    fn sequence(&mut self, sets: &[Arc<GraspSet>]) -> Result<(SequenceResult, SequenceReport)> {
        self.check_time("the sequence search")?;
        let limit = self.options.time_limit;
        let t = Instant::now();
        let result = stages::sequence(&self.scene, &self.contacts, sets, &self.options.sequence, self.options.seed, Some(&self.robot), limit.deadline())
            .map_err(|e| if limit.check("", &[]).is_err() { limit.exceeded("the sequence search", &self.completed) } else { e })?;
        self.elapsed.sequence = t.elapsed().as_secs_f64() * 1e3;
        let sequence_report = report::sequence::sequence_report(&self.scene, &result);
        std::fs::create_dir_all(&self.dir).map_err(|e| Error::io(&self.dir, e))?;
        write(&self.dir, "sequence.svg", report::sequence::sequence_svg(&sequence_report).as_bytes())?;
        for (i, p) in self.scene.parts.iter().enumerate() {
            write(&self.dir, &report::file_name(&format!("grasps_{}", p.name), "svg"), report::grasps::grasps_svg(p, &sets[i]).as_bytes())?;
        }
        if result.optimal_count == 0 {
            let text = report::sequence::sequence_text(&sequence_report);
            return Err(Error::Infeasible(format!("no feasible assembly order:\n{text}")));
        }
        let best: Vec<&str> = result.optimal.first().into_iter().flatten().map(|&i| self.scene.parts[i].name.as_str()).collect();
        self.say(&format!("sequence   {:>8.1} ms  {} optimal order(s), best {}", self.elapsed.sequence, result.optimal_count, best.join(" <- ")));
        self.completed.push(format!("sequence ({:.0} ms, sequence.svg and grasps_*.svg written)", self.elapsed.sequence));
        Ok((result, sequence_report))
    }

    /// Motion and simulation; when a step fails in simulation, its grasp is
    /// excluded and the motion planned again (up to SIMULATION_RETRIES times).
    /// When no plan is left without the excluded grasps, the last attempt,
    /// which failed verification, is the result: its plan.json says why.
    fn motion_and_simulation(&mut self, sets: &[Arc<GraspSet>], result: &SequenceResult) -> Result<Executed> {
        let mut excluded: Vec<(usize, usize)> = Vec::new();
        let mut failed: Option<Executed> = None;
        for attempt in 0..=SIMULATION_RETRIES {
            self.check_time("motion planning")?;
            let t = Instant::now();
            // The run's deadline stops a running OMPL query and the step planner.
            let limit = self.options.time_limit;
            let steps = crate::motion::steps::StepOptions { deadline: limit.deadline(), ..self.options.steps };
            let planned = crate::motion::steps::plan_steps_excluding(&self.scene, self.robot.clone(), sets, result, steps, &excluded)
                .map_err(|e| if limit.check("", &[]).is_err() { limit.exceeded("motion planning", &self.completed) } else { e });
            let motion = match (planned, failed.take()) {
                (Ok(motion), _) => motion,
                (Err(Error::Infeasible(why)), Some(last)) => {
                    self.say(&format!("           no plan without the excluded grasps ({}); keeping the attempt that failed verification", why.lines().next().unwrap_or_default()));
                    return Ok(last);
                }
                (Err(e), _) => return Err(e),
            };
            self.elapsed.motion += t.elapsed().as_secs_f64() * 1e3;
            let (trajectory, spans) = crate::motion::timing::build_trajectory(&self.robot, &motion);
            let duration = trajectory.times.last().copied().unwrap_or(0.0);
            self.say(&format!("motion     {:>8.1} ms  {} steps, {duration:.1} s of motion, {} fallbacks", self.elapsed.motion, motion.steps.len(), motion.fallbacks.len()));
            self.completed.push(format!("motion attempt {} ({:.0} ms)", attempt + 1, self.elapsed.motion));
            let timings = crate::sim::execute::step_timings(&motion, &spans);
            let t = Instant::now();
            // Each attempt renders over the previous one's pictures.
            let how = simulation::SimulationRun { render_into: self.options.render.then_some(self.dir.as_path()), progress: self.options.verbose, limit: self.options.time_limit, completed: &self.completed };
            let simulation = simulation::run(&self.scene, &self.robot, &motion.start, &timings, &trajectory, &how)?;
            self.elapsed.simulation += t.elapsed().as_secs_f64() * 1e3;
            self.say(&summary::simulation_line(self.elapsed.simulation, &simulation));
            match simulation.steps.iter().position(|v| !v.success) {
                Some(k) if attempt < SIMULATION_RETRIES => {
                    let step = &motion.steps[k];
                    self.say(&format!("           step {k} ({}) failed in simulation: excluding grasp {} and planning again", self.scene.parts[step.part].name, step.grasp_id));
                    excluded.push((step.part, step.grasp_id));
                    failed = Some(Executed { motion, trajectory, spans, simulation });
                }
                _ => return Ok(Executed { motion, trajectory, spans, simulation }),
            }
        }
        Err(Error::Internal("the simulation retries ended without a verdict".into()))
    }

    /// trajectory.csv, scene.xml and, last, plan.json: a run interrupted
    /// before it leaves no plan.json beside this run's files.
    fn write_outputs(self, scene_path: &Path, sequence_report: SequenceReport, executed: &Executed) -> Result<PipelineResult> {
        let Executed { motion, trajectory, spans, simulation } = executed;
        let dir = self.dir.as_path();
        let csv = report::plan::trajectory_csv(&self.robot, trajectory);
        write(dir, "trajectory.csv", csv.as_bytes())?;
        write(dir, "scene.xml", crate::sim::mjcf::write_mjcf(&self.scene, &self.robot, &motion.start).as_bytes())?;
        let ros = serde_json::to_string(&report::ros::ros_export(&self.robot, motion, trajectory, spans)).map_err(|e| Error::Internal(format!("joint_trajectory.yaml: {e}")))?;
        write(dir, "joint_trajectory.yaml", ros.as_bytes())?;
        let graspability = if self.options.sequence.reachable_graspability { "reachable" } else { "geometric" };
        let run = report::plan::RunSettings { seed: self.options.seed, graspability };
        let digests = report::plan::Digests { scene_sha256: self.scene_sha256.clone(), trajectory_sha256: crate::output::sha256::sha256_hex(csv.as_bytes()) };
        let mut plan_doc = report::plan::plan_report(&self.scene, &self.robot, sequence_report, motion, trajectory, spans, self.elapsed, run, digests);
        plan_doc.simulation = Some(serde_json::to_value(simulation).map_err(|e| Error::Internal(format!("the simulation section: {e}")))?);
        plan_doc.scene_file = std::fs::canonicalize(scene_path).unwrap_or_else(|_| scene_path.to_path_buf()).display().to_string();
        plan_doc.robot_file = std::fs::canonicalize(&self.robot_path).unwrap_or_else(|_| self.robot_path.clone()).display().to_string();
        let title = format!("{}: the arms' schedule ({:.1} s of motion)", self.scene.name, plan_doc.schedule.duration_s);
        write(dir, "schedule.svg", report::schedule::schedule_svg(&plan_doc.schedule, &title).as_bytes())?;
        let json = serde_json::to_string_pretty(&plan_doc).map_err(|e| Error::Internal(format!("plan.json: {e}")))?;
        write(dir, "plan.json", json.as_bytes())?;
        let mut text = summary::plan_summary(&plan_doc, dir);
        text += &summary::simulation_summary(simulation, &plan_doc.fixed_parts, self.options.render.then_some(dir));
        Ok(PipelineResult { dir: dir.to_path_buf(), summary: text, verified: simulation.success, verification_failures: summary::verification_failures(simulation) })
    }
}
