//! The `kumitate.check/1` document: what a scene is made of (docs/outputs.md).

use crate::geometry::contacts::ContactNormal;
use crate::geometry::piece_quality::{distance_inside, distance_outside, excess_volume, pieces_overlap};
use crate::math::{round9, rounded, PoseJson};
use crate::scene::{ContactGraph, PartSource, Scene};
use serde::Serialize;

/// The document's schema string.
pub const CHECK_SCHEMA: &str = "kumitate.check/1";

/// `kumitate.check/1`.
#[derive(Debug, Serialize)]
pub struct CheckReport {
    pub schema: &'static str,
    pub scene: String,
    pub description: String,
    pub units: crate::scene::Units,
    pub table: crate::scene::Table,
    pub assembly_pose: PoseJson,
    pub planner: crate::scene::PlannerParams,
    pub parts: Vec<PartReport>,
    pub contacts: Vec<ContactReport>,
    /// The parts moved from their file poses to their rest (docs/scene.md).
    pub settled: Vec<crate::scene::settle::Settlement>,
    pub warnings: Vec<String>,
}

/// One part in `kumitate.check/1`. Lengths m, masses kg.
#[derive(Debug, Serialize)]
pub struct PartReport {
    pub name: String,
    pub source: PartSource,
    pub triangles: usize,
    pub volume_m3: f64,
    pub density_kg_m3: f64,
    pub mass_kg: f64,
    /// Centre of mass in the part frame.
    pub center_of_mass: [f64; 3],
    /// Centre of mass in world, at the goal pose.
    pub center_of_mass_world: [f64; 3],
    /// Inertia about the centre of mass, part-frame axes, kg m^2 (rows).
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// World bounding box at the goal pose: [min, max].
    pub bounding_box: [[f64; 3]; 2],
    pub decomposition: crate::geometry::Decomposition,
    pub convex_pieces: usize,
    /// Volume the convex pieces add to the solid, as a fraction of its volume
    /// (negative: the volume inner boxes miss).
    pub pieces_excess_volume: f64,
    /// Largest measured distance of a piece's hull outside the surface, m.
    pub pieces_distance_outside_m: f64,
    /// Largest measured distance from the surface to the nearest piece, m
    /// (with `pieces_distance_outside_m`, the Hausdorff distance of the pieces).
    pub pieces_distance_inside_m: f64,
    /// Deepest reach of the pieces into a part this one touches in the assembly
    /// (the parts' true meshes), m, and that part; `null` when it touches none.
    pub pieces_overlap_m: Option<f64>,
    pub pieces_overlap_with: Option<String>,
    pub goal_pose: PoseJson,
    pub start_pose: PoseJson,
    /// "scene", "auto", or "fixed" (held by a fixture: its start is its goal).
    pub start_source: &'static str,
    /// Held by a fixture at its goal (`fixed = true`): never moved.
    pub fixed: bool,
}

/// The distinct contact normals of one part against one obstacle.
#[derive(Debug, Serialize)]
pub struct ContactReport {
    pub part: String,
    /// Another part's name, or "table".
    pub other: String,
    pub area_m2: f64,
    pub normals: Vec<NormalReport>,
}

/// One distinct normal (pointing from `other` into `part`).
#[derive(Debug, Serialize)]
pub struct NormalReport {
    pub normal: [f64; 3],
    pub area_m2: f64,
    pub points: usize,
}

fn normal_report(n: &ContactNormal) -> NormalReport {
    NormalReport { normal: rounded(&n.normal), area_m2: round9(n.area * 1e3) / 1e3, points: n.points.len() }
}

/// Builds the report of a loaded scene and its contacts.
pub fn check_report(scene: &Scene, contacts: &ContactGraph) -> CheckReport {
    let mated: Vec<(usize, usize)> = contacts.pairs().into_iter().filter_map(|c| c.other.map(|o| (c.part, o))).collect();
    let parts = scene
        .parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let spacing = scene.planner.contact_tolerance.max(p.solid.aabb.extents().max() / 100.0);
            let overlap = mated
                .iter()
                .filter_map(|&(a, b)| if a == i { Some(b) } else if b == i { Some(a) } else { None })
                .map(|o| (pieces_overlap(&p.solid, &p.goal, &scene.parts[o].solid, &scene.parts[o].goal, spacing), o))
                .fold(None, |best: Option<(f64, usize)>, x| if best.is_none_or(|b| x.0 > b.0) { Some(x) } else { best });
            let com = p.solid.unit_mass.center_of_mass;
            let inertia = p.solid.unit_mass.inertia * p.density;
            let bb = p.solid.world_aabb(&p.goal);
            PartReport {
                name: p.name.clone(),
                source: p.source.clone(),
                triangles: p.solid.surface.triangles.len(),
                volume_m3: round9(p.solid.unit_mass.volume * 1e3) / 1e3,
                density_kg_m3: round9(p.density),
                mass_kg: round9(p.mass),
                center_of_mass: rounded(&com.coords),
                center_of_mass_world: rounded(&(p.goal * com).coords),
                inertia_kg_m2: [0, 1, 2].map(|r| [0, 1, 2].map(|c| round9(inertia[(r, c)] * 1e6) / 1e6)),
                bounding_box: [rounded(&bb.mins.coords), rounded(&bb.maxs.coords)],
                decomposition: p.solid.decomposition,
                convex_pieces: p.solid.pieces.len(),
                pieces_excess_volume: round9(excess_volume(&p.solid)),
                pieces_distance_outside_m: round9(distance_outside(&p.solid, spacing)),
                pieces_distance_inside_m: round9(distance_inside(&p.solid, spacing)),
                pieces_overlap_m: overlap.map(|o| round9(o.0)),
                pieces_overlap_with: overlap.map(|o| scene.parts[o.1].name.clone()),
                goal_pose: PoseJson::from(&p.goal),
                start_pose: PoseJson::from(&p.start),
                start_source: if p.fixed { "fixed" } else if p.start_is_auto { "auto" } else { "scene" },
                fixed: p.fixed,
            }
        })
        .collect();
    let contacts = contacts
        .pairs()
        .into_iter()
        .map(|c| ContactReport {
            part: scene.parts[c.part].name.clone(),
            other: c.other.map(|o| scene.parts[o].name.clone()).unwrap_or_else(|| "table".into()),
            area_m2: round9(c.normals.iter().map(|n| n.area).sum::<f64>() * 1e3) / 1e3,
            normals: c.normals.iter().map(normal_report).collect(),
        })
        .collect();
    CheckReport {
        schema: CHECK_SCHEMA,
        scene: scene.name.clone(),
        description: scene.description.clone(),
        units: scene.units,
        table: scene.table,
        assembly_pose: PoseJson::from(&scene.assembly),
        planner: scene.planner,
        parts,
        contacts,
        settled: scene.settled.clone(),
        warnings: scene.warnings.clone(),
    }
}

/// The report as text for people.
pub fn check_text(report: &CheckReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "scene {} ({} parts): {}", report.scene, report.parts.len(), report.description);
    let _ = writeln!(s, "{:<10} {:>10} {:>9} {:>26} {:>6}  start", "part", "volume cm3", "mass g", "centre of mass (world) mm", "pieces");
    for p in &report.parts {
        let c = p.center_of_mass_world.map(|v| v * 1e3);
        let _ = writeln!(s, "{:<10} {:>10.2} {:>9.1} {:>8.1} {:>8.1} {:>8.1} {:>6}  {}", p.name, p.volume_m3 * 1e6, p.mass_kg * 1e3, c[0], c[1], c[2], p.convex_pieces, p.start_source);
    }
    let _ = writeln!(s, "convex pieces (physics): volume change, farthest outside the surface, surface farthest from the pieces, deepest into a mated part:");
    for p in &report.parts {
        let overlap = match (p.pieces_overlap_m, &p.pieces_overlap_with) {
            (Some(d), Some(o)) => format!("{:.2} mm into {o}", d * 1e3),
            _ => "touches no part".into(),
        };
        let _ = writeln!(
            s,
            "  {:<10} {:<12} {:>4} pieces  {:+.1} %  {:.2} mm outside  {:.2} mm inside  {overlap}",
            p.name,
            format!("{:?}", p.decomposition),
            p.convex_pieces,
            p.pieces_excess_volume * 100.0,
            p.pieces_distance_outside_m * 1e3,
            p.pieces_distance_inside_m * 1e3
        );
    }
    let _ = writeln!(s, "contacts (normals point from the second into the first):");
    for c in &report.contacts {
        // Curved contacts have one normal per facet pair: show the largest few.
        const SHOWN: usize = 6;
        let mut normals: Vec<String> = c.normals.iter().take(SHOWN).map(|n| format!("({:+.2} {:+.2} {:+.2})", n.normal[0], n.normal[1], n.normal[2])).collect();
        if c.normals.len() > SHOWN {
            normals.push(format!("and {} more", c.normals.len() - SHOWN));
        }
        let _ = writeln!(s, "  {:<10} <- {:<10} {:>8.2} cm2  {}", c.part, c.other, c.area_m2 * 1e4, normals.join(" "));
    }
    for w in &report.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}
