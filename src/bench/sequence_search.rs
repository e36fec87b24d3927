//! Benchmarks of the sequence search on brick walls: the subset search
//! against the paper's Alg. 1 on 10 bricks, the best-first search against
//! the subset search on 10 to 30, each in the same run, and the 15-brick
//! pyramid through the whole `sequence --json` output.

use super::{brick_wall, Figure, Measured, Problem, RunRecord, RunStatus};
use crate::error::Result;
use crate::grasp::{self, Gripper, GraspSet};
use crate::scene::{self, ContactGraph, Scene};
use crate::sequence::{self, Search, SequenceOptions, SequenceResult};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The walls' rows; the first is the 10-brick wall of [`super::brick_wall_scene`].
const WALLS: [&[usize]; 4] = [&[4, 3, 2, 1], &[5, 4, 3, 2, 1], &[6, 5, 4, 3, 2], &[8, 7, 6, 5, 4]];

/// A wall's scene with its contacts and grasps (seed 0).
struct Wall {
    scene: Scene,
    contacts: ContactGraph,
    grasps: Vec<Arc<GraspSet>>,
}

impl Wall {
    fn new(rows: &[usize]) -> Result<Wall> {
        let scene = scene::load_str(&brick_wall(rows), Path::new("wall.toml"))?;
        let contacts = ContactGraph::build(&scene);
        let grasps = grasp::plan_scene(&scene, &Gripper::bundled(), 0, false);
        Ok(Wall { scene, contacts, grasps })
    }

    /// One search, timed (s).
    fn search(&self, search: Search) -> Result<(SequenceResult, f64)> {
        let started = Instant::now();
        let found = sequence::plan(&self.scene, &self.contacts, &self.grasps, SequenceOptions::default(), search, None)?;
        Ok((found, started.elapsed().as_secs_f64()))
    }
}

/// Sequence search on the 10-brick wall: subsets (exact) vs permutations (the
/// paper's Alg. 1, time-limited).
pub fn subsets_vs_permutations(out: &mut Measured) -> Result<()> {
    let wall = Wall::new(WALLS[0])?;
    let scene = &wall.scene.name;
    let name = "sequence search, 10-brick wall, --search subsets";
    let (subsets, subsets_s) = wall.search(Search::Subsets)?;
    let note = format!("{} evaluations (bound n*2^(n-1) = 5120), {} optimal orders, best score {:.2}", subsets.evaluations, subsets.optimal_count, subsets.best);
    out.push(Figure::new(name, subsets_s * 1e3, "ms", 2000.0, "budget (issue 4)", note), vec![sequence_run(name, "sequence subsets", scene, subsets_s, &subsets)]);
    let name = "sequence search, 10-brick wall, --search permutations";
    let limit = 60.0;
    let started = Instant::now();
    let perm = sequence::plan(&wall.scene, &wall.contacts, &wall.grasps, SequenceOptions::default(), Search::Permutations, Some(started + std::time::Duration::from_secs_f64(limit)));
    let perm_s = started.elapsed().as_secs_f64();
    let (note, run) = match perm {
        Ok(p) => {
            let agrees = p.optimal == subsets.optimal && p.optimal_count == subsets.optimal_count;
            let note = format!("{} evaluations, {} optimal orders, agrees with subsets: {agrees}", p.evaluations, p.optimal_count);
            (note, sequence_run(name, "sequence permutations", scene, perm_s, &p).with("agrees_with_subsets", f64::from(u8::from(agrees))))
        }
        Err(e) => {
            let status = if e.to_string().contains("time limit") { RunStatus::Timeout } else { RunStatus::Error };
            let run = RunRecord::new(name, "sequence permutations", Problem::in_scene(scene, 0), None, status, perm_s).detail(Some(e.to_string()));
            (format!("did not finish within {limit} s: {e}"), run)
        }
    };
    out.push(Figure::new(name, perm_s * 1e3, "ms", subsets_s * 1e3, "the subsets search, same run", note), vec![run]);
    Ok(())
}

/// The record of a sequence search that returned `found`.
pub fn sequence_run(name: &str, search: &str, scene: &str, seconds: f64, found: &SequenceResult) -> RunRecord {
    RunRecord::new(name, search, Problem::in_scene(scene, 0), None, RunStatus::ExactSolution, seconds)
        .with("evaluations", found.evaluations as f64)
        .with("sets_expanded", found.sets_expanded as f64)
        .with("optimal_orders", found.optimal_count as f64)
        .with("best_score", found.best)
}

/// Best-first vs subsets on each wall: evaluations, sets and time, and
/// whether both find the same optimum and ties.
pub fn scaling(out: &mut Measured) -> Result<()> {
    for rows in WALLS {
        let wall = Wall::new(rows)?;
        let n = wall.scene.parts.len();
        let shape = rows.iter().map(|r| r.to_string()).collect::<Vec<_>>().join("-");
        let (subsets, subsets_s) = wall.search(Search::Subsets)?;
        let (best_first, best_first_s) = wall.search(Search::BestFirst)?;
        let agrees = best_first.best == subsets.best && best_first.optimal == subsets.optimal && best_first.optimal_count == subsets.optimal_count;
        let name = format!("sequence, {n}-brick wall ({shape}), --search best-first");
        let note = format!(
            "{} evaluations over {} sets (subsets: {} over {}, ratio {:.2}); {} optimal orders; agrees with subsets: {agrees}",
            best_first.evaluations,
            best_first.sets_expanded,
            subsets.evaluations,
            subsets.sets_expanded,
            best_first.evaluations as f64 / subsets.evaluations.max(1) as f64,
            best_first.optimal_count
        );
        let runs = vec![
            sequence_run(&name, "sequence best-first", &wall.scene.name, best_first_s, &best_first).with("agrees_with_subsets", f64::from(u8::from(agrees))),
            sequence_run(&name, "sequence subsets", &wall.scene.name, subsets_s, &subsets),
        ];
        out.push(Figure::new(&name, best_first_s * 1e3, "ms", subsets_s * 1e3, "the subsets search, same run", note), runs);
    }
    Ok(())
}

/// The 15-brick pyramid from scene text to the `kumitate.sequence/1`
/// document (contacts, grasps, search, report, JSON), against the budget.
pub fn pyramid_json(out: &mut Measured) -> Result<()> {
    let name = "sequence --json, 15-brick pyramid (5-4-3-2-1), scene to document";
    let started = Instant::now();
    let wall = Wall::new(&[5, 4, 3, 2, 1])?;
    let (found, _) = wall.search(Search::Auto)?;
    let report = crate::report::sequence::sequence_report(&wall.scene, &found);
    let bytes = serde_json::to_vec_pretty(&report).map(|v| v.len()).unwrap_or(0);
    let seconds = started.elapsed().as_secs_f64();
    let note = format!("{} evaluations, {} optimal orders ({} listed), {:.1} MB of JSON", found.evaluations, found.optimal_count, found.optimal.len(), bytes as f64 / 1e6);
    let run = sequence_run(name, "sequence auto + json", &wall.scene.name, seconds, &found).with("json_bytes", bytes as f64);
    out.push(Figure::new(name, seconds * 1e3, "ms", 500.0, "budget (issue 18)", note), vec![run]);
    Ok(())
}
