//! The `kumitate` command line: parse, call the library, print, exit.
//! Exit status: 0 success, 1 no solution (or the time limit ran out), 2 bad
//! input or usage, 3 a native library failed or an internal error.

use clap::{Parser, Subcommand};
use kumitate::report::check::{check_report, check_text};
use kumitate::{scene, Error};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "kumitate", version, about = "Robotic assembly planning: sequence, grasps, motion, simulation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Flags every planning command takes.
#[derive(clap::Args, Clone)]
struct Common {
    /// Random seed: the same inputs and seed give the same results.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print nothing but errors (and, for commands with --json, the document).
    #[arg(long)]
    quiet: bool,
    /// Do not read or write the grasp cache.
    #[arg(long)]
    no_cache: bool,
}

/// How the sequence is searched: `sequence`, `plan` and `demo` take the same flags.
#[derive(clap::Args, Clone, Copy)]
struct SequenceArgs {
    /// auto: subsets up to 20 moved parts, best-first above; subsets: exact
    /// search over every feasible placed set; best-first: exact, guided by an
    /// admissible bound; permutations: the paper's Alg. 1.
    #[arg(long, value_enum, default_value_t = SearchArg::Auto)]
    search: SearchArg,
    /// paper: the paper's values per case; clearance: 1 + clearance angle of n_o in degrees.
    #[arg(long, value_enum, default_value_t = ModeArg::Paper)]
    assemblability: ModeArg,
    /// When the paper's n_o is swept into an obstacle, try other free directions.
    #[arg(long)]
    repair_directions: bool,
    /// Also require the whole sub-assembly to stand on the table.
    #[arg(long)]
    whole_stability: bool,
    /// geometric: the paper's count of collision-free grasps; reachable: only those
    /// with IK solutions for an arm at both pick and place.
    #[arg(long, value_enum, default_value_t = GraspabilityArg::Geometric)]
    graspability: GraspabilityArg,
    /// List at most N optimal orders (the first, lexicographically); their
    /// exact number is always reported. At least 1.
    #[arg(long, value_name = "N", default_value_t = kumitate::sequence::DEFAULT_MAX_ORDERS, value_parser = parse_max_orders)]
    max_orders: usize,
}

/// `--max-orders`: a whole number of at least 1 (clap reports the error, exit 2).
fn parse_max_orders(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("\"{text}\" is not a whole number of at least 1")),
    }
}

impl SequenceArgs {
    fn stage(&self) -> kumitate::pipeline::SequenceStage {
        kumitate::pipeline::SequenceStage {
            options: kumitate::sequence::SequenceOptions {
                assemblability: match self.assemblability {
                    ModeArg::Paper => kumitate::sequence::AssemblabilityMode::Paper,
                    ModeArg::Clearance => kumitate::sequence::AssemblabilityMode::Clearance,
                },
                repair_directions: self.repair_directions,
                whole_stability: self.whole_stability,
                max_orders: self.max_orders,
            },
            search: match self.search {
                SearchArg::Auto => kumitate::sequence::Search::Auto,
                SearchArg::Subsets => kumitate::sequence::Search::Subsets,
                SearchArg::BestFirst => kumitate::sequence::Search::BestFirst,
                SearchArg::Permutations => kumitate::sequence::Search::Permutations,
            },
            reachable_graspability: self.graspability == GraspabilityArg::Reachable,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Checks the native libraries: OMPL, MuJoCo and offscreen (EGL) rendering.
    Doctor {
        /// Print a JSON document instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Validates a scene: parts, mass properties, contacts.
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Print the kumitate.check/1 document instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Plans the force-closure grasps of every part (or one).
    Grasps {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Only this part.
        #[arg(long)]
        part: Option<String>,
        /// Print the kumitate.grasps/1 document instead of text.
        #[arg(long)]
        json: bool,
        /// Write one picture per part, grasps_<part>.svg, into this folder.
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        common: Common,
    },
    /// The assembly sequence planner: qualities of every order, the optimum and ties.
    Sequence {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Print the kumitate.sequence/1 document instead of the table.
        #[arg(long)]
        json: bool,
        /// Also write sequence.svg (the table as a figure) into this folder.
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        #[command(flatten)]
        search: SequenceArgs,
        /// Give up after this many seconds (the permutation search on large scenes).
        #[arg(long)]
        time_limit: Option<f64>,
        #[command(flatten)]
        common: Common,
    },
    /// A robot model: joints, limits, arm groups, TCPs; with --fk, every link's world pose.
    Robot {
        /// A bundled robot's name (nextage, ur5e_cell) or a robot.toml (default: the bundled NEXTAGE).
        model: Option<String>,
        /// A configuration "q1,q2,..." (radians or metres, in the order listed).
        #[arg(long, allow_hyphen_values = true)]
        fk: Option<String>,
        /// Print the kumitate.robot/1 document instead of text.
        #[arg(long)]
        json: bool,
        /// Report what kumitate derived from the model and assumes about it, and
        /// the reach of each arm over its table (reachability.svg in -o DIR).
        #[arg(long)]
        check: bool,
        /// Folder of reachability.svg (default out/robot).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
    },
    /// Grasps, sequence, motion and reports for a scene, written to a folder.
    Plan {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Output folder (default out/<scene name>).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// OMPL planner for transit and transfer.
        #[arg(long, default_value = "RRTConnect")]
        planner: String,
        /// How transit and transfer are timed: blend (blended at the vertices
        /// where the blend is collision-free, time-optimal) or stop (at every vertex).
        #[arg(long, default_value = "blend", value_name = "stop|blend")]
        timing: String,
        /// How the arms share the work: parallel (both at once: the next
        /// pick overlaps the previous insertion, the waist held while both
        /// move) or sequential (one arm at a time).
        #[arg(long, default_value = "parallel", value_name = "parallel|sequential")]
        schedule: String,
        /// Plan for this robot instead of the scene's [robot] model: a bundled
        /// robot's name (nextage, ur5e_cell) or a robot.toml.
        #[arg(long, value_name = "NAME|ROBOT.TOML")]
        robot: Option<String>,
        #[command(flatten)]
        search: SequenceArgs,
        /// Render PNG frames (end of each step) and execution.gif of the simulation.
        #[arg(long)]
        render: bool,
        /// Wall-clock limit of the whole run, seconds: every stage stops when it runs out (exit 1, saying how far it got).
        #[arg(long)]
        time_limit: Option<f64>,
        #[command(flatten)]
        common: Common,
    },
    /// The end-to-end job on the bundled default scene (the switch: mesh parts, pegs in slots, ties), written to out/scenes/ and planned into out/switch/.
    Demo {
        #[command(flatten)]
        search: SequenceArgs,
        /// Run on this robot: a bundled robot's name (nextage, ur5e_cell) or a robot.toml.
        #[arg(long, value_name = "NAME|ROBOT.TOML")]
        robot: Option<String>,
        /// Render PNG frames and execution.gif of the simulation.
        #[arg(long)]
        render: bool,
        /// Wall-clock limit of the whole run, seconds.
        #[arg(long)]
        time_limit: Option<f64>,
        #[command(flatten)]
        common: Common,
    },
    /// Replays DIR/plan.json in MuJoCo and verifies every step.
    Simulate {
        /// The plan.json written by `kumitate plan`.
        plan: PathBuf,
        /// Render PNG frames and execution.gif next to plan.json.
        #[arg(long)]
        render: bool,
        /// Print the simulation section as JSON.
        #[arg(long)]
        json: bool,
        /// Wall-clock limit of the replay, seconds (exit 1 when it runs out; plan.json is left as it was).
        #[arg(long)]
        time_limit: Option<f64>,
    },
    /// Runs the benchmark suite and prints one table (or kumitate.bench/1 with --json);
    /// writes bench.json (every run) and ompl_benchmark.log (for Planner Arena) to a folder.
    Bench {
        /// Print the kumitate.bench/1 document instead of the table.
        #[arg(long)]
        json: bool,
        /// Output folder of bench.json and ompl_benchmark.log (default out/bench).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// The folder of the seed scenes (default: the bundled ones, written to out/scenes/).
        #[arg(long)]
        scenes: Option<PathBuf>,
        /// Run only these sections (comma-separated: grasp, hand, sequence, large,
        /// kinematics, collision, ompl, plan); a development aid.
        #[arg(long, hide = true)]
        only: Option<String>,
    },
}

#[derive(clap::ValueEnum, Clone, Copy)]
enum SearchArg {
    Auto,
    Subsets,
    BestFirst,
    Permutations,
}

#[derive(clap::ValueEnum, Clone, Copy, PartialEq, Eq)]
enum GraspabilityArg {
    Geometric,
    Reachable,
}

#[derive(clap::ValueEnum, Clone, Copy)]
enum ModeArg {
    Paper,
    Clearance,
}

/// Writes to standard output; when the reader has gone (`kumitate ... | head`),
/// stops quietly instead of panicking as `print!` does.
fn emit(text: std::fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(text) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to standard output: {e}");
        std::process::exit(1);
    }
}

/// `print!` through [`emit`].
macro_rules! say {
    ($($arg:tt)*) => { emit(format_args!($($arg)*)) };
}

/// `println!` through [`emit`].
macro_rules! sayln {
    () => { emit(format_args!("\n")) };
    ($($arg:tt)*) => { emit(format_args!("{}\n", format_args!($($arg)*))) };
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_status() as u8)
        }
    }
}

/// More worker threads than this only cost memory (one stack each).
const MAX_THREADS: usize = 256;

fn configure_threads(common: &Common) -> Result<(), Error> {
    if let Some(n) = common.threads {
        if n == 0 || n > MAX_THREADS {
            return Err(Error::Usage(format!("--threads must be between 1 and {MAX_THREADS}, got {n}")));
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().map_err(|e| Error::Usage(format!("--threads {n}: cannot start the worker threads: {e}")))?;
    }
    Ok(())
}

/// What `plan` and `demo` take besides the scene.
struct PlanArgs<'a> {
    out: Option<PathBuf>,
    planner: &'a str,
    timing: &'a str,
    schedule: &'a str,
    robot: Option<&'a str>,
    search: SequenceArgs,
    render: bool,
    time_limit: Option<f64>,
    common: &'a Common,
}

fn run_plan(scene: &std::path::Path, args: PlanArgs) -> Result<ExitCode, Error> {
    let time_limit = kumitate::progress::TimeLimit::from_seconds(args.time_limit)?;
    configure_threads(args.common)?;
    let planner: kumitate::motion::Planner = args.planner.parse().map_err(Error::Usage)?;
    let timing: kumitate::motion::totg::Timing = args.timing.parse().map_err(Error::Usage)?;
    let schedule: kumitate::motion::overlap::ScheduleMode = args.schedule.parse().map_err(Error::Usage)?;
    let options = kumitate::pipeline::PipelineOptions {
        seed: args.common.seed,
        use_cache: !args.common.no_cache,
        sequence: args.search.stage(),
        steps: kumitate::motion::steps::StepOptions { planner, timing, schedule, seed: args.common.seed, ..Default::default() },
        verbose: !args.common.quiet,
        render: args.render,
        time_limit,
        robot: args.robot.map(robot_path).transpose()?,
    };
    let result = kumitate::pipeline::plan(scene, args.out.as_deref(), &options)?;
    if !args.common.quiet {
        say!("{}", result.summary);
    }
    if !result.verified {
        // Also with --quiet: a run that exits 1 says why.
        eprintln!("error: the plan failed verification in simulation ({}/plan.json): {}", result.dir.display(), result.verification_failures.join("; "));
    }
    // A plan that fails physical verification is no solution: exit 1.
    Ok(if result.verified { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// The bundled seed scenes, written out into out/scenes/ (the binary carries
/// them: an installed kumitate needs no source tree).
fn bundled_scenes() -> Result<PathBuf, Error> {
    kumitate::scene::bundled::write_seed_scenes(Path::new("out/scenes"))
}

fn print_json(value: &impl serde::Serialize) {
    sayln!("{}", serde_json::to_string_pretty(value).unwrap_or_default());
}

fn run(cli: Cli) -> Result<ExitCode, Error> {
    match cli.command {
        Command::Doctor { json } => doctor(json),
        Command::Check { scene, json } => check(&scene, json),
        Command::Grasps { scene, part, json, out, common } => grasps(&scene, part.as_deref(), json, out.as_deref(), &common),
        Command::Robot { model, check: true, out, .. } => robot_check(model, out),
        Command::Robot { model, fk, json, .. } => robot(model, fk.as_deref(), json),
        Command::Plan { scene, out, planner, timing, schedule, robot, search, render, time_limit, common } => run_plan(&scene, PlanArgs { out, planner: &planner, timing: &timing, schedule: &schedule, robot: robot.as_deref(), search, render, time_limit, common: &common }),
        Command::Simulate { plan, render, json, time_limit } => simulate(&plan, render, json, time_limit),
        Command::Demo { search, robot, render, time_limit, common } => {
            let scene = bundled_scenes()?.join("switch.toml");
            run_plan(&scene, PlanArgs { out: None, planner: "RRTConnect", timing: "blend", schedule: "parallel", robot: robot.as_deref(), search, render, time_limit, common: &common })
        }
        Command::Bench { json, out, scenes, only } => bench(json, out, scenes, only.as_deref()),
        Command::Sequence { scene, json, out, search, time_limit, common } => sequence(&scene, json, out.as_deref(), search, time_limit, &common),
    }
}

fn doctor(json: bool) -> Result<ExitCode, Error> {
    let ompl = kumitate::motion::ompl_version();
    let mujoco = kumitate::sim::mujoco_version();
    let egl = kumitate::sim::probe_offscreen();
    if json {
        #[derive(serde::Serialize)]
        struct Doctor<'a, E: serde::Serialize> {
            schema: &'static str,
            ompl: &'a str,
            mujoco: &'a str,
            egl_offscreen: &'a E,
        }
        print_json(&Doctor { schema: "kumitate.doctor/1", ompl: &ompl, mujoco: &mujoco, egl_offscreen: &egl });
    } else {
        sayln!("OMPL    {ompl}");
        sayln!("MuJoCo  {mujoco}");
        match &egl.reason {
            None => sayln!("EGL     offscreen context available ({})", egl.vendor),
            Some(r) => sayln!("EGL     offscreen context NOT available: {r}"),
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn check(path: &Path, json: bool) -> Result<ExitCode, Error> {
    let scene = scene::load(path)?;
    let contacts = scene::ContactGraph::build(&scene);
    let report = check_report(&scene, &contacts);
    if json {
        print_json(&report);
    } else {
        say!("{}", check_text(&report));
    }
    Ok(ExitCode::SUCCESS)
}

fn grasps(path: &Path, part: Option<&str>, json: bool, out: Option<&Path>, common: &Common) -> Result<ExitCode, Error> {
    configure_threads(common)?;
    let scene = scene::load(path)?;
    let parts: Vec<usize> = match part {
        Some(name) => vec![scene.part_index(name).ok_or_else(|| Error::Usage(format!("--part: the scene has no part \"{name}\"")))?],
        None => (0..scene.parts.len()).collect(),
    };
    let started = std::time::Instant::now();
    let (gripper, sets) = kumitate::pipeline::stages::grasps(&scene, common.seed, !common.no_cache)?;
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    let report = kumitate::report::grasps::grasps_report(&scene, &gripper, &sets, &parts, common.seed, elapsed_ms);
    if let Some(dir) = out {
        for &i in &parts {
            let svg = kumitate::report::grasps::grasps_svg(&scene.parts[i], &sets[i]);
            let file = dir.join(kumitate::report::file_name(&format!("grasps_{}", scene.parts[i].name), "svg"));
            kumitate::output::write_atomically(&file, svg.as_bytes()).map_err(|e| Error::io(&file, e))?;
        }
    }
    if json {
        print_json(&report);
    } else if !common.quiet {
        for p in &report.parts {
            let s = &p.stats;
            sayln!(
                "{:<10} {:>5} grasps  ({} samples, {} axes; rejected: {} friction cone, {} width, {} no opposite face, {} merged, {} hand hits part)",
                p.part, p.count, s.axes.samples, s.axes.axes, s.axes.outside_friction_cone, s.axes.width_out_of_range, s.axes.no_opposite, s.axes.merged, s.self_collisions
            );
        }
        sayln!("planned in {elapsed_ms:.1} ms");
    }
    Ok(ExitCode::SUCCESS)
}

/// A robot argument: a bundled robot's name or a robot.toml path (an unknown
/// name is a usage error listing the bundled robots; a missing file is
/// reported when it is read).
fn robot_path(text: &str) -> Result<PathBuf, Error> {
    kumitate::robot::bundled::resolve_robot(text, Path::new("")).map_err(|reason| Error::Usage(format!("--robot / MODEL: {reason}")))
}

fn robot(model: Option<String>, fk: Option<&str>, json: bool) -> Result<ExitCode, Error> {
    let path = model.as_deref().map(robot_path).transpose()?.unwrap_or_else(kumitate::robot::Robot::bundled_path);
    let robot = kumitate::robot::Robot::load(&path)?;
    let q = match fk {
        None => None,
        Some(text) => {
            let values: Result<Vec<f64>, _> = text.split(',').map(|v| v.trim().parse::<f64>()).collect();
            let values = values.map_err(|e| Error::Usage(format!("--fk: \"{text}\" is not a comma-separated list of numbers: {e}")))?;
            if values.len() != robot.model.dof() || values.iter().any(|v| !v.is_finite()) {
                return Err(Error::Usage(format!("--fk: the robot has {} movable joints, got {} values (finite numbers, in the order `kumitate robot` lists)", robot.model.dof(), values.len())));
            }
            Some(values)
        }
    };
    let report = kumitate::report::robot::robot_report(&robot, q.as_deref());
    if json {
        print_json(&report);
    } else {
        say!("{}", kumitate::report::robot::robot_text(&report));
    }
    Ok(ExitCode::SUCCESS)
}

fn simulate(plan: &Path, render: bool, json: bool, time_limit: Option<f64>) -> Result<ExitCode, Error> {
    let options = kumitate::pipeline::ReplayOptions { render, time_limit: kumitate::progress::TimeLimit::from_seconds(time_limit)? };
    let kumitate::pipeline::Replayed { report, unchecked } = kumitate::pipeline::simulate(plan, &options)?;
    for note in &unchecked {
        eprintln!("note: {note}");
    }
    if json {
        #[derive(serde::Serialize)]
        struct Replay<'a> {
            schema: &'static str,
            plan: String,
            #[serde(flatten)]
            report: &'a kumitate::sim::execute::SimulationReport,
        }
        print_json(&Replay { schema: "kumitate.simulation/1", plan: plan.display().to_string(), report: &report });
    } else {
        for v in &report.steps {
            sayln!("{:<12} {:>7.2} mm {:>6.2} deg  slip {:>5.2} mm  {}", v.part, v.position_error_mm, v.orientation_error_deg, v.slip_mm, if v.success { "ok" } else { "FAILED" });
        }
        sayln!("{} ({:.1} s simulated, {:.0}x real time)", if report.success { "every step verified" } else { "verification failed" }, report.simulated_s, report.real_time_factor);
    }
    Ok(if report.success { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn sequence(path: &Path, json: bool, out: Option<&Path>, search: SequenceArgs, time_limit: Option<f64>, common: &Common) -> Result<ExitCode, Error> {
    configure_threads(common)?;
    let deadline = kumitate::progress::TimeLimit::from_seconds(time_limit)?.deadline();
    let scene = scene::load(path)?;
    let contacts = scene::ContactGraph::build(&scene);
    let (_, sets) = kumitate::pipeline::stages::grasps(&scene, common.seed, !common.no_cache)?;
    let result = kumitate::pipeline::stages::sequence(&scene, &contacts, &sets, &search.stage(), common.seed, None, deadline)?;
    let report = kumitate::report::sequence::sequence_report(&scene, &result);
    if let Some(dir) = out {
        let file = dir.join("sequence.svg");
        let svg = kumitate::report::sequence::sequence_svg(&report);
        kumitate::output::write_atomically(&file, svg.as_bytes()).map_err(|e| Error::io(&file, e))?;
    }
    if json {
        print_json(&report);
    } else if !common.quiet {
        say!("{}", kumitate::report::sequence::sequence_text(&report));
    }
    Ok(if report.optimal_count == 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn bench(json: bool, out: Option<PathBuf>, scenes: Option<PathBuf>, only: Option<&str>) -> Result<ExitCode, Error> {
    let selection = match only {
        Some(list) => kumitate::bench::Selection::only(list)?,
        None => kumitate::bench::Selection::all(),
    };
    let scenes = match scenes {
        Some(dir) => dir,
        None => bundled_scenes()?,
    };
    let report = kumitate::bench::run(&scenes, &selection)?;
    let written = report.write(&out.unwrap_or_else(|| PathBuf::from("out").join("bench")))?;
    if json {
        print_json(&report);
    } else {
        say!("{}", kumitate::bench::bench_text(&report));
        for path in written {
            sayln!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Grid spacing and height above the table of `robot --check`'s reach map, m.
const REACH_SPACING: f64 = 0.03;
const REACH_HEIGHT: f64 = 0.05;

fn robot_check(model: Option<String>, out: Option<PathBuf>) -> Result<ExitCode, Error> {
    let path = model.as_deref().map(robot_path).transpose()?.unwrap_or_else(kumitate::robot::Robot::bundled_path);
    let robot = kumitate::robot::Robot::load(&path)?;
    let reach = kumitate::robot::reachability::top_down_reach(&robot, REACH_SPACING, REACH_HEIGHT);
    say!("{}", kumitate::report::robot_check::robot_check_text(&robot, &reach));
    let file = out.unwrap_or_else(|| PathBuf::from("out").join("robot")).join("reachability.svg");
    kumitate::output::write_atomically(&file, kumitate::report::robot_check::reach_svg(&robot, &reach).as_bytes()).map_err(|e| Error::io(&file, e))?;
    sayln!("wrote {}", file.display());
    Ok(ExitCode::SUCCESS)
}
