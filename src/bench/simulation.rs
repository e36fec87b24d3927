//! The simulation benchmark (issue 18): `kumitate simulate` of the switch
//! against a bare mj_step loop on the same scene.xml for the same simulated
//! time, both measured in this run, alternately, so that the ratio holds on
//! a shared machine; and the switch model's own real-time factor (the bare
//! loop's).

use super::record::{Problem, RunRecord, RunStatus};
use super::{median, Figure, Measured};
use crate::error::{Error, Result};
use crate::pipeline::{self, PipelineOptions, ReplayOptions};
use crate::progress::TimeLimit;
use crate::sim::{self, SolverStatistics};
use std::path::Path;
use std::time::Instant;

/// Replays and bare loops measured, alternately.
const ROUNDS: usize = 3;
/// `kumitate simulate` may take this many times the bare loop's wall time (issue 18).
pub const RATIO_BUDGET: f64 = 1.25;
/// The switch model must simulate this many times faster than real time (issue 18).
pub const REAL_TIME_REQUIRED: f64 = 30.0;

/// Plans the switch into a scratch folder and measures its replay against
/// the bare loop; the figures and runs go into `out`.
pub fn run(scenes: &Path, out: &mut Measured) -> Result<()> {
    let dir = std::env::temp_dir().join(format!("kumitate-bench-simulation-{}", std::process::id()));
    let result = std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e)).and_then(|()| switch_replay(scenes, &dir, out));
    // Removed also when the benchmark failed.
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// One timed `kumitate simulate`.
struct Replay {
    wall_s: f64,
    simulated_s: f64,
    verified: bool,
    solver: SolverStatistics,
}

fn switch_replay(scenes: &Path, dir: &Path, out: &mut Measured) -> Result<()> {
    let options = PipelineOptions {
        seed: 0,
        use_cache: false,
        sequence: Default::default(),
        steps: Default::default(),
        verbose: false,
        render: false,
        time_limit: TimeLimit::none(),
        robot: None,
    };
    pipeline::plan(&scenes.join("switch.toml"), Some(dir), &options)?;
    let plan = dir.join("plan.json");
    let xml = dir.join("scene.xml");
    let mjcf = std::fs::read_to_string(&xml).map_err(|e| Error::io(&xml, e))?;
    let (mut replays, mut loops) = (Vec::new(), Vec::new());
    for _ in 0..ROUNDS {
        let started = Instant::now();
        let replayed = pipeline::simulate(&plan, &ReplayOptions { render: false, time_limit: TimeLimit::none() })?;
        let r = &replayed.report;
        replays.push(Replay { wall_s: started.elapsed().as_secs_f64(), simulated_s: r.simulated_s, verified: r.success, solver: r.solver });
        loops.push(sim::bare_step_loop(&mjcf, r.simulated_s)?);
    }
    let simulate_s = median(replays.iter().map(|r| r.wall_s).collect());
    let bare_s = median(loops.iter().map(|b| b.wall_s).collect());
    let simulated = replays.first().map(|r| r.simulated_s).unwrap_or(0.0);
    let verified = replays.iter().all(|r| r.verified);
    let solver = replays.first().map(|r| r.solver).unwrap_or_default();
    let stepping_s = median(replays.iter().map(|r| r.solver.stepping_s).collect());
    let mut runs = Vec::new();
    for (k, (r, b)) in replays.iter().zip(&loops).enumerate() {
        let (status, detail) = if r.verified { (RunStatus::ExactSolution, None) } else { (RunStatus::Error, Some("a step failed verification".to_string())) };
        runs.push(
            RunRecord::new(SIMULATE, "pipeline::simulate", Problem::in_scene("switch", k), None, status, r.wall_s)
                .detail(detail)
                .with("simulated_s", r.simulated_s)
                .with("real_time_factor", r.simulated_s / r.wall_s)
                .with("solver_iterations_per_step", r.solver.iterations)
                .with("steps_at_the_iteration_limit", r.solver.capped as f64)
                .with("contacts_per_step", r.solver.contacts)
                .with("constraint_rows_per_step", r.solver.rows)
                .with("stepping_s", r.solver.stepping_s),
        );
        runs.push(
            RunRecord::new(BARE, "sim::bare_step_loop", Problem::in_scene("switch", k), None, RunStatus::ExactSolution, b.wall_s)
                .with("simulated_s", b.simulated_s)
                .with("steps", b.steps as f64)
                .with("real_time_factor", b.simulated_s / b.wall_s),
        );
    }
    let (bare_runs, simulate_runs): (Vec<RunRecord>, Vec<RunRecord>) = runs.into_iter().partition(|r| r.benchmark == BARE);
    let note = format!(
        "median of {ROUNDS}: {simulated:.1} s simulated in {simulate_s:.2} s ({:.1}x real time; reading plan.json, the model, writing the verdict included), {stepping_s:.2} s of it stepping; the bare loop in {bare_s:.2} s; verified: {verified}; per step {:.2} solver iterations ({} steps at the limit), {:.1} contacts, {:.0} rows",
        simulated / simulate_s,
        solver.iterations,
        solver.capped,
        solver.contacts,
        solver.rows
    );
    out.push(Figure::new(SIMULATE, simulate_s, "s", bare_s, "a bare mj_step loop on its scene.xml, same simulated time, same run (budget 1.25x, issue 18)", note), simulate_runs);
    let steps = loops.first().map(|b| b.steps).unwrap_or(0);
    let note = format!("median of {ROUNDS}: {steps} steps of 2.5 ms with zero controls in {bare_s:.2} s (the loop alone, not the loading)");
    out.push(Figure::new(BARE, simulated / bare_s, "x real time", REAL_TIME_REQUIRED, "required speed (issue 18)", note), bare_runs);
    Ok(())
}

/// The figures' names.
const SIMULATE: &str = "kumitate simulate of the switch vs a bare mj_step loop";
const BARE: &str = "the switch's MuJoCo model, bare mj_step loop";
