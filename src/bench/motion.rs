//! Benchmarks of the robot: kinematics, collision checks, OMPL queries (the
//! motion-planning benchmark, also written as an OMPL benchmark log) and the
//! whole soma3 plan with its MuJoCo execution.

use super::ompl_log::{self, OmplExperiment};
use super::record::{keys, path_length, Problem, RunRecord, RunStatus};
use super::{percentile, Figure, Measured, Selection};
use crate::error::{Error, Result};
use crate::grasp::{self, Gripper};
use crate::math::Pose;
use crate::motion::{plan as ompl, PlanOptions, Planner, Status};
use crate::random::Rng;
use crate::robot::collision::Obstacle;
use crate::robot::group_collision::GroupCollision;
use crate::robot::ik::{self, IkFailure, IkOptions};
use crate::robot::{Arm, Robot};
use crate::scene::{self, ContactGraph, Scene};
use crate::sequence::{self, Search, SequenceOptions};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Seed of the random arm configurations (IK targets, collision checks, OMPL goals).
const CONFIGURATION_SEED: u64 = 11;

/// The robot, its first arm and the soma3 scene as obstacles.
pub struct Context {
    /// The bundled robot.
    pub robot: Arc<Robot>,
    /// Its first arm.
    pub arm: Arm,
    /// The soma3 scene.
    pub scene: Scene,
    /// The table and the parts at their goals.
    pub world: Arc<Vec<Obstacle>>,
    /// 1000 random arm configurations within the joint limits.
    pub configurations: Vec<Vec<f64>>,
    /// The arm's joints at home.
    pub home: Vec<f64>,
    /// The collision check of the arm's queries (the rest of the robot at home, `world`).
    pub checker: Arc<GroupCollision>,
}

impl Context {
    /// Loads the bundled robot and `scenes`/soma3.toml.
    pub fn load(scenes: &Path) -> Result<Context> {
        let robot = Arc::new(Robot::load(&Robot::bundled_path())?);
        let arm = robot.arms[0].clone();
        let mut rng = Rng::new(CONFIGURATION_SEED);
        let configurations = (0..1000).map(|_| (0..arm.dof()).map(|k| rng.range(arm.lower[k], arm.upper[k])).collect()).collect();
        let scene = scene::load(&scenes.join("soma3.toml"))?;
        let mut world = vec![Obstacle::table(scene.table.height, scene.table.center, scene.table.size)];
        for p in &scene.parts {
            world.push(Obstacle::solid(&p.name, &p.solid, &p.goal));
        }
        let home = arm.group_values(&robot.model, &robot.home);
        let world = Arc::new(world);
        let checker = Arc::new(prepare(&robot, &arm, &world)?);
        Ok(Context { robot, arm, scene, world, configurations, home, checker })
    }

    /// Whether the arm at `g` (the rest of the robot at home) is collision-free.
    fn free(&self, g: &[f64]) -> bool {
        self.checker.is_free(g)
    }

    fn problem(&self, query: usize) -> Problem {
        Problem::in_scene(&self.scene.name, query).arm(&self.arm.name)
    }
}

/// The prepared collision check of `arm` moving, the rest of `robot` at home, among `world`.
fn prepare(robot: &Robot, arm: &Arm, world: &Arc<Vec<Obstacle>>) -> Result<GroupCollision> {
    GroupCollision::new(&robot.model, &robot.collision, arm, &robot.home, world.clone(), &[]).map_err(|e| Error::Usage(format!("bench: {e}")))
}

/// The selected robot benchmarks, into `out`. Without the OMPL section the
/// log header lists no benchmarks.
pub fn run(scenes: &Path, selection: &Selection, out: &mut Measured) -> Result<OmplExperiment> {
    let ctx = Context::load(scenes)?;
    if selection.runs("kinematics") {
        forward_kinematics(&ctx, out);
        inverse_kinematics(&ctx, out);
    }
    if selection.runs("collision") {
        collision_checks(&ctx, out)?;
    }
    let config = MotionBench::default();
    let experiment = if selection.runs("ompl") { ompl_queries(&ctx, &config, out) } else { experiment(&ctx, &config, 0, ompl_log::now_utc(), 0.0) };
    if selection.runs("plan") {
        soma3_plan(&ctx, out)?;
    }
    Ok(experiment)
}

fn forward_kinematics(ctx: &Context, out: &mut Measured) {
    let name = "forward kinematics, one arm's TCP (7 joints)";
    let started = Instant::now();
    let mut sink = 0.0;
    let rounds = 200;
    for _ in 0..rounds {
        for q in &ctx.configurations {
            sink += ctx.arm.tcp_pose(&ctx.robot.model, &ctx.robot.home, q).translation.vector.x;
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let evaluations = rounds * ctx.configurations.len();
    let fk_us = seconds * 1e6 / evaluations as f64;
    let figure = Figure::new(name, fk_us, "us", 2.0, "budget (issue 5)", format!("{evaluations} evaluations (checksum {sink:.1})"));
    let run = RunRecord::new(name, "Arm::tcp_pose", Problem::robot_only(0).arm(&ctx.arm.name), Some(CONFIGURATION_SEED), RunStatus::ExactSolution, seconds).with("evaluations", evaluations as f64);
    out.push(figure, vec![run]);
}

/// The record status of an IK failure: out of reach is an unreachable goal;
/// the others ran out of attempts.
fn ik_status(failure: &IkFailure) -> RunStatus {
    match failure {
        IkFailure::OutOfReach { .. } => RunStatus::InvalidGoal,
        IkFailure::JointLimits { .. } | IkFailure::NoConvergence { .. } => RunStatus::Timeout,
    }
}

fn inverse_kinematics(ctx: &Context, out: &mut Measured) {
    let name = "inverse kinematics, median, random reachable targets";
    let options = IkOptions::default();
    let (mut times, mut runs) = (Vec::new(), Vec::new());
    for (k, q) in ctx.configurations.iter().take(300).enumerate() {
        let target = ctx.arm.tcp_pose(&ctx.robot.model, &ctx.robot.home, q);
        let started = Instant::now();
        let result = ik::solve(&ctx.robot.model, &ctx.arm, &target, &ctx.robot.home, &ctx.home, &options);
        let seconds = started.elapsed().as_secs_f64();
        times.push(seconds * 1e6);
        let (status, detail) = match &result {
            Ok(_) => (RunStatus::ExactSolution, None),
            Err(e) => (ik_status(e), Some(e.to_string())),
        };
        let mut run = RunRecord::new(name, "ik::solve", Problem::robot_only(k).arm(&ctx.arm.name), Some(options.seed), status, seconds).detail(detail);
        if let Ok(s) = &result {
            run = run.with("position_error_m", s.position_error).with("orientation_error_rad", s.orientation_error);
        }
        runs.push(run);
    }
    let solved = runs.iter().filter(|r| r.status == RunStatus::ExactSolution).count();
    let note = format!("{solved}/{} solved; 90th percentile {:.0} us", runs.len(), percentile(times.clone(), 0.9));
    out.push(Figure::new(name, percentile(times, 0.5), "us", 200.0, "budget (issue 5)", note), runs);
}

/// Full-robot collision checks, as the joint planner runs them (the check
/// prepared for the arm's queries, its preparation timed too), and the exact
/// unprepared check of the full configuration on the same configurations.
fn collision_checks(ctx: &Context, out: &mut Measured) -> Result<()> {
    let name = "full-robot collision checks vs the soma3 scene, one core";
    let checks = 200_000;
    let configurations = &ctx.configurations;
    let started = Instant::now();
    let checker = prepare(&ctx.robot, &ctx.arm, &ctx.world)?;
    let colliding = (0..checks).filter(|k| !checker.is_free(&configurations[k % configurations.len()])).count();
    let prepared = checker.varying_checks();
    let seconds = started.elapsed().as_secs_f64();
    let rate = checks as f64 / seconds;
    let note = format!("{checks} random {}-arm configurations (rest at home), {colliding} collide; prepared for the query: {prepared} pair checks vary, the others decided once", ctx.arm.name);
    let figure = Figure::new(name, rate, "checks/s", 1_000_000.0, "required rate (issue 18)", note);
    let run = RunRecord::new(name, "GroupCollision::is_free", ctx.problem(0), Some(CONFIGURATION_SEED), RunStatus::ExactSolution, seconds).with("checks", checks as f64).with("colliding", colliding as f64);
    out.push(figure, vec![run]);

    let name = "full-robot collision checks, unprepared exact check";
    let full: Vec<Vec<f64>> = configurations
        .iter()
        .map(|g| {
            let mut q = ctx.robot.home.clone();
            ctx.arm.set_group_values(&ctx.robot.model, &mut q, g);
            q
        })
        .collect();
    let checks = 20_000;
    let started = Instant::now();
    let mut exact_colliding = 0;
    for k in 0..checks {
        let poses = ctx.robot.link_poses(&Pose::identity(), &full[k % full.len()]);
        if ctx.robot.collision.first_collision(&ctx.robot.model, &poses, &ctx.world, &[]).is_some() {
            exact_colliding += 1;
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let note = format!("RobotCollision::first_collision on the same configurations: {exact_colliding} of {checks} collide");
    let figure = Figure::new(name, checks as f64 / seconds, "checks/s", rate, "the prepared check, same run", note);
    let run = RunRecord::new(name, "RobotCollision::first_collision", ctx.problem(0), Some(CONFIGURATION_SEED), RunStatus::ExactSolution, seconds).with("checks", checks as f64).with("colliding", exact_colliding as f64);
    out.push(figure, vec![run]);
    Ok(())
}

/// The motion-planning benchmark's configuration: the same queries (home to a
/// random collision-free configuration of the first arm, in the soma3 scene)
/// for each planner.
#[derive(Debug, Clone)]
pub struct MotionBench {
    /// The planners, in order.
    pub planners: Vec<Planner>,
    /// At most this many goals (the first collision-free random configurations).
    pub queries: usize,
    /// Time limit of one query, s.
    pub time_limit: f64,
    /// Seed of the first query; query k uses `seed + k`.
    pub seed: u64,
}

impl Default for MotionBench {
    /// The suite's configuration: four planners, 20 queries, 1 s each.
    fn default() -> Self {
        MotionBench { planners: vec![Planner::RRTConnect, Planner::BiTRRT, Planner::KPIECE1, Planner::PRM], queries: 20, time_limit: 1.0, seed: 1 }
    }
}

/// Resolution of the benchmark's motion checks, rad.
const RESOLUTION: f64 = 0.02;

/// Joint bounds of the queries: the arm's limits clipped to [-pi, pi].
fn bounds(arm: &Arm) -> (Vec<f64>, Vec<f64>) {
    let pi = std::f64::consts::PI;
    (arm.lower.iter().map(|l| l.max(-pi)).collect(), arm.upper.iter().map(|u| u.min(pi)).collect())
}

/// One OMPL query from home to `goal`, as a record.
fn query(ctx: &Context, benchmark: &str, planner: Planner, k: usize, goal: &[f64], config: &MotionBench) -> RunRecord {
    let (lower, upper) = bounds(&ctx.arm);
    let calls = Arc::new(AtomicUsize::new(0));
    let (checker, counter) = (ctx.checker.clone(), calls.clone());
    let valid = move |g: &[f64]| {
        counter.fetch_add(1, Ordering::Relaxed);
        checker.is_free(g)
    };
    let seed = config.seed + k as u64;
    let options = PlanOptions { planner, time_limit: config.time_limit, resolution: RESOLUTION, simplify: true, seed, deadline: None };
    let started = Instant::now();
    let result = ompl(&lower, &upper, &ctx.home, goal, valid, &options);
    let seconds = started.elapsed().as_secs_f64();
    let problem = ctx.problem(k);
    let outcome = match result {
        Ok(outcome) => outcome,
        Err(e) => return RunRecord::new(benchmark, planner.name(), problem, Some(seed), RunStatus::Error, seconds).detail(Some(e.to_string())),
    };
    let (status, detail) = RunStatus::of_query(&outcome.status);
    let total = calls.load(Ordering::Relaxed);
    let mut run = RunRecord::new(benchmark, planner.name(), problem, Some(seed), status, seconds)
        .detail(detail)
        .with(keys::PLANNING_TIME, outcome.planning_ms / 1e3)
        .with(keys::COLLISION_CHECKS, total.saturating_sub(outcome.states_checked) as f64)
        .with(keys::REVALIDATION_CHECKS, outcome.states_checked as f64);
    if matches!(outcome.status, Status::Exact | Status::Approximate) && !outcome.path.is_empty() {
        run = run.with(keys::PATH_LENGTH, path_length(&outcome.path)).with(keys::SEGMENTS, (outcome.path.len() - 1) as f64);
    }
    run
}

/// The name of a planner's figure.
fn query_figure_name(planner: Planner, scene: &str, arm: &str) -> String {
    format!("OMPL {} query, {arm} arm, {scene} scene, median", planner.name())
}

/// The motion-planning benchmark: every planner of `config` on the same
/// queries, a figure per planner and a record per query into `out`. Returns
/// the header of its OMPL benchmark log.
pub fn ompl_queries(ctx: &Context, config: &MotionBench, out: &mut Measured) -> OmplExperiment {
    let date = ompl_log::now_utc();
    let started = Instant::now();
    let goals: Vec<&Vec<f64>> = ctx.configurations.iter().filter(|g| ctx.free(g)).take(config.queries).collect();
    let mut baseline = None;
    let mut names = Vec::new();
    for &planner in &config.planners {
        let name = query_figure_name(planner, &ctx.scene.name, &ctx.arm.name);
        names.push(name.clone());
        let runs: Vec<RunRecord> = goals.iter().enumerate().map(|(k, goal)| query(ctx, &name, planner, k, goal, config)).collect();
        let times: Vec<f64> = runs.iter().map(|r| r.time_s * 1e3).collect();
        let solved = runs.iter().filter(|r| r.status == RunStatus::ExactSolution).count();
        // PRM grows its roadmap in a second thread on wall-clock budgets: the same seed need not give the same path.
        let repeats = if planner == Planner::PRM { "; not deterministic (two threads)" } else { "" };
        let note = format!("success {solved}/{}; 90th percentile {:.1} ms ({} s limit, simplification included){repeats}", runs.len(), percentile(times.clone(), 0.9), config.time_limit);
        let median = percentile(times, 0.5);
        let figure = match baseline {
            None if planner == Planner::RRTConnect => Figure::new(&name, median, "ms", 5.0, "budget (issue 18)", note),
            None => Figure::new(&name, median, "ms", 5.0, "budget of RRTConnect (issue 18)", note),
            Some((ms, ref base)) => Figure::new(&name, median, "ms", ms, &format!("{base}, same queries"), note),
        };
        if baseline.is_none() {
            baseline = Some((median, planner.name().to_string()));
        }
        out.push(figure, runs);
    }
    let mut experiment = experiment(ctx, config, goals.len(), date, started.elapsed().as_secs_f64());
    experiment.benchmarks = names;
    experiment
}

/// The log header of `goals` queries per planner (no benchmarks listed yet).
fn experiment(ctx: &Context, config: &MotionBench, goals: usize, date: String, total_time: f64) -> OmplExperiment {
    let setup = format!(
        "kumitate {} bench: the {} arm of the bundled robot ({} joints, bounds clipped to [-pi, pi]) in the {} scene (the table and its {} parts at their goals are the obstacles).\n\
         Start: home. Goals: the first {goals} collision-free of 1000 random configurations (seed {CONFIGURATION_SEED}).\n\
         Query k is seeded with {} + k. Paths are simplified, then re-validated densely by kumitate; an exact path that fails re-validation is written as Crash.\n\
         time: OMPL's solve time; wall time: setup, solve, simplification and re-validation; collision checks: validity-checker calls by OMPL.\n",
        env!("CARGO_PKG_VERSION"),
        ctx.arm.name,
        ctx.arm.dof(),
        ctx.scene.name,
        ctx.scene.parts.len(),
        config.seed
    );
    let common = vec![
        ("longest valid segment".to_string(), format!("{RESOLUTION} rad")),
        ("simplify".to_string(), "1".to_string()),
        ("scene".to_string(), ctx.scene.name.clone()),
        ("arm".to_string(), ctx.arm.name.clone()),
    ];
    OmplExperiment {
        name: format!("kumitate_{}_{}_arm", ctx.scene.name, ctx.arm.name),
        ompl_version: crate::motion::ompl_version(),
        host: ompl_log::host_name(),
        date,
        setup,
        cpu: super::machine().cpu,
        seed: config.seed,
        time_limit: config.time_limit,
        memory_limit_mb: 0.0,
        run_count: goals,
        total_time,
        simplify: true,
        common,
        benchmarks: Vec::new(),
    }
}

fn soma3_plan(ctx: &Context, out: &mut Measured) -> Result<()> {
    let soma3 = &ctx.scene;
    let started = Instant::now();
    let sets = grasp::plan_scene(soma3, &Gripper::bundled(), 0, false);
    let contacts = ContactGraph::build(soma3);
    let seq = sequence::plan(soma3, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None)?;
    let t_motion = Instant::now();
    let options = crate::motion::steps::StepOptions::default();
    let seed = options.seed;
    let motion = crate::motion::steps::plan_steps(soma3, ctx.robot.clone(), &sets, &seq, options)?;
    let motion_s = t_motion.elapsed().as_secs_f64();
    let total_ms = started.elapsed().as_secs_f64() * 1e3;
    let (trajectory, spans) = crate::motion::timing::build_trajectory(&ctx.robot, &motion);
    let sim = crate::sim::execute::execute(soma3, &ctx.robot, &motion, &trajectory, &spans)?;
    let name = "MuJoCo execution of the soma3 plan, no rendering";
    let note = format!("{:.1} s simulated in {:.1} s; verified: {}", sim.simulated_s, sim.wall_ms / 1e3, sim.success);
    let (status, detail) = if sim.success { (RunStatus::ExactSolution, None) } else { (RunStatus::Error, Some("a step failed verification".to_string())) };
    let run = RunRecord::new(name, "sim::execute", Problem::in_scene(&soma3.name, 0), None, status, sim.wall_ms / 1e3).detail(detail).with("simulated_s", sim.simulated_s).with("steps", sim.steps.len() as f64);
    out.push(Figure::new(name, sim.real_time_factor, "x real time", 20.0, "required speed (issue 7)", note), vec![run]);
    let name = "soma3 motion plan (all steps)";
    let note = format!("{} steps, {} fallbacks; grasps+sequence+motion {total_ms:.0} ms", motion.steps.len(), motion.fallbacks.len());
    let run = RunRecord::new(name, "steps::plan_steps", Problem::in_scene(&soma3.name, 0), Some(seed), RunStatus::ExactSolution, motion_s).with("steps", motion.steps.len() as f64).with("fallbacks", motion.fallbacks.len() as f64);
    out.push(Figure::new(name, motion_s * 1e3, "ms", 2000.0, "budget (issue 6)", note), vec![run]);
    Ok(())
}
