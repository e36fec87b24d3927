//! `kumitate bench`: the benchmark suite. Every figure is measured in the same
//! run as its reference (a budget from the issue, or the other search), so the
//! ratios stay meaningful on a shared, noisy machine. Document: `kumitate.bench/1`,
//! with a record per run ([`record`]); the motion-planning runs are also
//! written as an OMPL benchmark log ([`ompl_log`]) for Planner Arena.

use crate::error::{Error, Result};
use crate::grasp::{self, Gripper, Obstacles};
use crate::math::{Pose, Rotation, Vec3};
use crate::random::Rng;
use crate::scene;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub mod large;
pub mod motion;
pub mod ompl_log;
pub mod record;
pub mod sequence_search;
pub mod simulation;
pub mod trajectory_timing;
pub mod schedule;

pub use ompl_log::OmplExperiment;
pub use record::{Problem, RunRecord, RunStatus};

/// The schema name of the benchmark document.
pub const SCHEMA: &str = "kumitate.bench/1";
/// The document's file name in the output folder.
pub const JSON_FILE: &str = "bench.json";
/// The OMPL benchmark log's file name in the output folder.
pub const LOG_FILE: &str = "ompl_benchmark.log";

/// One measured figure.
#[derive(Debug, Serialize)]
pub struct Figure {
    /// What was measured.
    pub name: String,
    /// The value.
    pub value: f64,
    /// Its unit.
    pub unit: String,
    /// The reference it is compared with (a budget or a baseline), same unit.
    pub reference: f64,
    /// What the reference is.
    pub reference_is: String,
    /// value / reference.
    pub ratio: f64,
    /// Extra facts (counts).
    pub note: String,
}

impl Figure {
    /// A figure; its ratio is value / reference (0 without a reference).
    pub fn new(name: &str, value: f64, unit: &str, reference: f64, reference_is: &str, note: String) -> Figure {
        let ratio = if reference != 0.0 { value / reference } else { 0.0 };
        Figure { name: name.to_string(), value, unit: unit.to_string(), reference, reference_is: reference_is.to_string(), ratio, note }
    }
}

/// Figures and the records of the runs behind them, as the benchmarks add them.
#[derive(Debug, Default)]
pub struct Measured {
    /// The figures, in order.
    pub figures: Vec<Figure>,
    /// Every run, in order.
    pub runs: Vec<RunRecord>,
}

impl Measured {
    /// Adds a figure and its runs.
    pub fn push(&mut self, figure: Figure, runs: Vec<RunRecord>) {
        self.figures.push(figure);
        self.runs.extend(runs);
    }
}

/// `kumitate.bench/1`.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    /// [`SCHEMA`].
    pub schema: &'static str,
    /// kumitate's version.
    pub kumitate: &'static str,
    /// Where the figures were taken.
    pub machine: Machine,
    /// The figures.
    pub figures: Vec<Figure>,
    /// Every run behind them.
    pub runs: Vec<RunRecord>,
    /// The header of the motion-planning benchmark's OMPL log.
    pub ompl_experiment: OmplExperiment,
}

impl BenchReport {
    /// The report of `measured`, whose motion-planning runs form `experiment`.
    pub fn new(measured: Measured, experiment: OmplExperiment) -> BenchReport {
        BenchReport { schema: SCHEMA, kumitate: env!("CARGO_PKG_VERSION"), machine: machine(), figures: measured.figures, runs: measured.runs, ompl_experiment: experiment }
    }

    /// The runs of the motion-planning benchmark (the OMPL queries).
    pub fn ompl_runs(&self) -> Vec<RunRecord> {
        self.runs.iter().filter(|r| self.ompl_experiment.benchmarks.contains(&r.benchmark)).cloned().collect()
    }

    /// The OMPL benchmark log of the motion-planning runs.
    pub fn ompl_log(&self) -> String {
        ompl_log::write_log(&self.ompl_experiment, &self.ompl_runs())
    }

    /// Writes `dir`/bench.json and `dir`/ompl_benchmark.log; returns their paths.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let json = dir.join(JSON_FILE);
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::io(&json, std::io::Error::other(e)))?;
        crate::output::write_atomically(&json, text.as_bytes()).map_err(|e| Error::io(&json, e))?;
        let log = dir.join(LOG_FILE);
        crate::output::write_atomically(&log, self.ompl_log().as_bytes()).map_err(|e| Error::io(&log, e))?;
        Ok(vec![json, log])
    }
}

/// Where the figures were taken.
#[derive(Debug, Serialize)]
pub struct Machine {
    /// The CPU's model name.
    pub cpu: String,
    /// Cores available to the process.
    pub cores: usize,
    /// The operating system.
    pub os: String,
}

/// This machine.
pub fn machine() -> Machine {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string()))
        .unwrap_or_else(|| "unknown".into());
    Machine { cpu, cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1), os: std::env::consts::OS.to_string() }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The `p` quantile (0..1) of `v`, nearest rank; NaN when empty.
fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// The synthetic brick wall: 10 bricks of 60 x 30 x 30 mm in running bond, rows of 4-3-2-1.
pub fn brick_wall_scene() -> String {
    brick_wall(&[4, 3, 2, 1])
}

/// A wall of 60 x 30 x 30 mm bricks in running bond with `rows[k]` bricks in
/// row k (each row shifted by half a brick), named `wall<count>`.
pub fn brick_wall(rows: &[usize]) -> String {
    let count: usize = rows.iter().sum();
    let shape = rows.iter().map(|r| r.to_string()).collect::<Vec<_>>().join("-");
    let mut s = format!("schema = \"kumitate.scene/1\"\nname = \"wall{count}\"\ndescription = \"{count} bricks in running bond, rows {shape}\"\nunits = \"mm\"\n");
    let mut k = 0;
    for (row, count) in rows.iter().enumerate() {
        for b in 0..*count {
            let x = 30.0 * row as f64 + 60.0 * b as f64 - 120.0;
            s += &format!(
                "\n[[part]]\nname = \"b{k}\"\npolycube = {{ cube = 30.0, cells = [[0, 0, 0], [1, 0, 0]] }}\npose = {{ xyz = [{x}, 0.0, {}] }}\ndensity = 700.0\n",
                30.0 * row as f64
            );
            k += 1;
        }
    }
    s
}

/// The benchmark sections, in the order they run (`kumitate bench --only`).
pub const SECTIONS: [&str; 11] = ["grasp", "hand", "sequence", "large", "timing", "schedule", "kinematics", "collision", "ompl", "plan", "simulation"];

/// Which sections run: every one, or those named (a development aid for
/// measuring one part of the suite; the published figures come from a full run).
#[derive(Debug, Clone, Default)]
pub struct Selection {
    only: Option<Vec<String>>,
}

impl Selection {
    /// Every section.
    pub fn all() -> Selection {
        Selection { only: None }
    }

    /// The sections named in `list` (comma-separated names of [`SECTIONS`]).
    pub fn only(list: &str) -> Result<Selection> {
        let names: Vec<String> = list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
        if let Some(bad) = names.iter().find(|n| !SECTIONS.contains(&n.as_str())) {
            return Err(Error::Usage(format!("bench --only: unknown section \"{bad}\": use {}", SECTIONS.join(", "))));
        }
        Ok(Selection { only: Some(names) })
    }

    /// Whether `section` runs.
    pub fn runs(&self, section: &str) -> bool {
        self.only.as_ref().is_none_or(|names| names.iter().any(|n| n == section))
    }
}

/// Runs the selected benchmarks; `scenes` is the folder of the seed scenes.
pub fn run(scenes: &Path, selection: &Selection) -> Result<BenchReport> {
    let mut out = Measured::default();
    if selection.runs("grasp") {
        grasp_planning(scenes, &mut out)?;
    }
    if selection.runs("hand") {
        hand_collisions(scenes, &mut out)?;
    }
    if selection.runs("sequence") {
        sequence_search::subsets_vs_permutations(&mut out)?;
        sequence_search::scaling(&mut out)?;
        sequence_search::pyramid_json(&mut out)?;
    }
    if selection.runs("large") {
        let (figure, run) = large::wall12()?;
        out.push(figure, vec![run]);
        let (figure, run) = large::large_mesh()?;
        out.push(figure, vec![run]);
    }
    if selection.runs("timing") {
        trajectory_timing::durations(scenes, &mut out)?;
    }
    if selection.runs("schedule") {
        schedule::makespans(scenes, &mut out)?;
    }
    let experiment = motion::run(scenes, selection, &mut out)?;
    if selection.runs("simulation") {
        simulation::run(scenes, &mut out)?;
    }
    Ok(BenchReport::new(out, experiment))
}

/// Grasp planning of the soma T block, one thread, no cache: 15 runs.
fn grasp_planning(scenes: &Path, out: &mut Measured) -> Result<()> {
    let name = "grasp planning, soma T block, one core";
    let soma3 = scene::load(&scenes.join("soma3.toml"))?;
    let t = soma3.part_index("T").unwrap_or(0);
    let params = grasp::GraspParams { sample_density: soma3.planner.grasp_sample_density, friction: soma3.planner.friction, rotations: soma3.planner.grasp_rotations, seed: 0 };
    let gripper = Gripper::bundled();
    let (mut times, mut runs) = (Vec::new(), Vec::new());
    let mut count = 0;
    for k in 0..15 {
        let started = Instant::now();
        let set = grasp::plan(&soma3.parts[t].solid, &gripper, &params);
        let seconds = started.elapsed().as_secs_f64();
        times.push(seconds * 1e3);
        count = set.grasps.len();
        let problem = Problem::in_scene(&soma3.name, k).part(&soma3.parts[t].name);
        runs.push(RunRecord::new(name, "grasp::plan", problem, Some(params.seed), RunStatus::ExactSolution, seconds).with("grasps", count as f64));
    }
    out.push(Figure::new(name, median(times), "ms", 50.0, "budget (issue 3)", format!("{count} grasps (at least 300 required)")), runs);
    Ok(())
}

/// Hand collision queries against the five-part soma assembly: one run.
fn hand_collisions(scenes: &Path, out: &mut Measured) -> Result<()> {
    let name = "hand collision queries vs the soma5 assembly, one core";
    let soma5 = scene::load(&scenes.join("soma5.toml"))?;
    let sets = grasp::plan_scene(&soma5, &Gripper::bundled(), 0, false);
    let solids: Vec<(&crate::geometry::Solid, Pose)> = soma5.parts.iter().map(|p| (p.solid.as_ref(), p.goal)).collect();
    let obstacles = Obstacles::new(Some(soma5.table.height), &solids);
    let (Some(set), Some(first)) = (sets.first().filter(|s| !s.grasps.is_empty()), soma5.parts.first()) else {
        return Err(Error::Usage(format!("{}: the benchmark needs a first part with grasps", soma5.path.display())));
    };
    let seed = 1;
    let mut rng = Rng::new(seed);
    let centre = first.goal.translation.vector;
    let poses: Vec<Pose> = (0..2000)
        .map(|_| {
            let offset = Vec3::new(rng.range(-0.08, 0.08), rng.range(-0.08, 0.08), rng.range(0.0, 0.1));
            let axis = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            Pose::from_parts((centre + offset).into(), Rotation::from_scaled_axis(axis))
        })
        .collect();
    let queries = 200_000;
    let started = Instant::now();
    let mut hits = 0usize;
    for q in 0..queries {
        let g = q % set.grasps.len();
        if grasp::grasp_collision(&set.grasps[g], &set.hands[g], &poses[q % poses.len()], &obstacles).is_some() {
            hits += 1;
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let problem = Problem::in_scene(&soma5.name, 0).part(&first.name);
    let run = RunRecord::new(name, "grasp::grasp_collision", problem, Some(seed), RunStatus::ExactSolution, seconds).with("queries", queries as f64).with("collide", hits as f64);
    out.push(Figure::new(name, queries as f64 / seconds, "queries/s", 50_000.0, "required rate (issue 3)", format!("{queries} queries, {hits} collide")), vec![run]);
    Ok(())
}

/// The report as a table.
pub fn bench_text(r: &BenchReport) -> String {
    use std::fmt::Write;
    let mut s = format!("kumitate {} on {} ({} cores)\n", r.kumitate, r.machine.cpu, r.machine.cores);
    let _ = writeln!(s, "{:<58} {:>14} {:<10} {:>8}  reference", "benchmark", "value", "unit", "ratio");
    for f in &r.figures {
        let _ = writeln!(s, "{:<58} {:>14.2} {:<10} {:>8.3}  {} ({:.1}); {}", f.name, f.value, f.unit, f.ratio, f.reference_is, f.reference, f.note);
    }
    s
}
