//! Benchmarks of large inputs (issue 9): a 12-part assembly through the exact
//! sequence search, and a part mesh of 200,000 triangles through loading,
//! validation, decomposition, contacts, grasps and the sequence search.

use super::{brick_wall, Figure, Problem, RunRecord, RunStatus};
use crate::error::{Error, Result};
use crate::geometry::{io::write_binary_stl, TriangleMesh};
use crate::grasp::{self, Gripper};
use crate::scene::{self, ContactGraph};
use crate::sequence::{self, Search, SequenceOptions};
use std::path::Path;
use std::time::Instant;

/// The 12-brick wall (rows 5-4-3) solved by `--search subsets`: the figure and its run.
pub fn wall12() -> Result<(Figure, RunRecord)> {
    let wall = scene::load_str(&brick_wall(&[5, 4, 3]), Path::new("wall12.toml"))?;
    let started = Instant::now();
    let contacts = ContactGraph::build(&wall);
    let sets = grasp::plan_scene(&wall, &Gripper::bundled(), 0, false);
    let found = sequence::plan(&wall, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None)?;
    let seconds = started.elapsed().as_secs_f64();
    let name = "12-brick wall (5-4-3): contacts, grasps and --search subsets";
    let note = format!("{} evaluations (bound 12*2^11 = 24576), {} optimal orders of 12! = 479001600", found.evaluations, found.optimal_count);
    let run = RunRecord::new(name, "sequence subsets", Problem::in_scene(&wall.name, 0), None, RunStatus::ExactSolution, seconds)
        .with("evaluations", found.evaluations as f64)
        .with("optimal_orders", found.optimal_count as f64)
        .with("best_score", found.best);
    Ok((Figure::new(name, seconds * 1e3, "ms", 2000.0, "the 10-part budget (issue 4)", note), run))
}

/// A closed cylinder of `segments` x `rings` side quads ([`TriangleMesh::cylinder`]).
pub fn fine_cylinder(r: f64, h: f64, segments: usize, rings: usize) -> TriangleMesh {
    TriangleMesh::cylinder(r, h, segments, rings)
}

/// Peak resident memory of this process so far, MiB (Linux; 0 elsewhere).
pub fn peak_memory_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status.lines().find_map(|l| l.strip_prefix("VmHWM:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok()).map(|kb| kb / 1024.0).unwrap_or(0.0)
}

/// A 40 x 40 mm cylinder of 200,000 triangles standing on a three-cube bar:
/// load (validation, mass, decomposition), contacts, grasps, sequence. The
/// figure and its run.
pub fn large_mesh() -> Result<(Figure, RunRecord)> {
    let dir = std::env::temp_dir().join(format!("kumitate-bench-{}", std::process::id()));
    let result = std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e)).and_then(|()| large_mesh_in(&dir));
    // Removed also when the benchmark failed.
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// [`large_mesh`] with its mesh file written into `dir`.
fn large_mesh_in(dir: &Path) -> Result<(Figure, RunRecord)> {
    let mesh = fine_cylinder(0.020, 0.040, 500, 199);
    let triangles = mesh.triangles.len();
    let stl = dir.join("cylinder.stl");
    let mut bytes = Vec::new();
    write_binary_stl(&mesh.scaled(1e3), &mut bytes).map_err(|e| Error::io(&stl, e))?;
    std::fs::write(&stl, bytes).map_err(|e| Error::io(&stl, e))?;
    let text = "schema = \"kumitate.scene/1\"\nname = \"large_mesh\"\nunits = \"mm\"\n\
        [[part]]\nname = \"bar\"\npolycube = { cube = 30.0, cells = [[0, 0, 0], [1, 0, 0], [2, 0, 0]] }\npose = { xyz = [-45.0, -15.0, 0.0] }\ndensity = 700.0\n\
        [[part]]\nname = \"cylinder\"\nmesh = \"cylinder.stl\"\npose = { xyz = [0.0, 0.0, 30.0] }\ndensity = 700.0\n";
    let started = Instant::now();
    let scene = scene::load_str(text, &dir.join("large_mesh.toml"))?;
    let loaded_ms = started.elapsed().as_secs_f64() * 1e3;
    let contacts = ContactGraph::build(&scene);
    let sets = grasp::plan_scene(&scene, &Gripper::bundled(), 0, false);
    let found = sequence::plan(&scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None)?;
    let seconds = started.elapsed().as_secs_f64();
    let name = format!("{triangles}-triangle part: load, contacts, grasps, sequence");
    let (pieces, grasps, memory) = (scene.parts[1].solid.pieces.len(), sets[1].grasps.len(), peak_memory_mib());
    let note = format!("load {loaded_ms:.0} ms, {pieces} convex pieces, {grasps} grasps, {} optimal order(s); peak memory of the bench so far {memory:.0} MiB (limit 2048)", found.optimal_count);
    let run = RunRecord::new(&name, "load+contacts+grasps+sequence subsets", Problem::in_scene(&scene.name, 0).part("cylinder"), Some(0), RunStatus::ExactSolution, seconds)
        .with("triangles", triangles as f64)
        .with("load_s", loaded_ms / 1e3)
        .with("convex_pieces", pieces as f64)
        .with("grasps", grasps as f64)
        .with("optimal_orders", found.optimal_count as f64)
        .with("peak_memory_mib", memory);
    Ok((Figure::new(&name, seconds * 1e3, "ms", 0.0, "(no budget; memory is the limit)", note), run))
}
