//! Parts the CAD leaves floating. A real assembly's file often has a part a
//! little above where it would come to rest: a bolt whose head stands 2.5 mm
//! above the flange it clamps, held only by the walls of its hole. Planned at
//! that pose, the part has no support (the sequence planner finds it
//! unstable) and in the simulation it drops onto its seat, off its goal.
//!
//! The loader settles such a part: when it is not stable in the finished
//! assembly (every other part present; the paper's stability test, support
//! from below or a wedge), it is moved along the most downhill direction its
//! contacts leave free until it touches something, at most
//! `planner.settle_limit`, and the move is kept when the part is stable
//! there. Its goal becomes the settled pose, and the scene says so (a
//! warning, `check`, plan.json `settled`). Fixed parts never move.

use super::{ContactGraph, Scene};
use crate::geometry::contacts::{cluster_normals, mesh_contacts, table_contacts, ContactNormal};
use crate::geometry::interference::surface_samples;
use crate::geometry::proximity::first_entry;
use crate::geometry::stability::stability;
use crate::math::{Point3, Pose, Vec3};
use parry3d_f64::bounding_volume::BoundingVolume;

/// The default `planner.settle_limit`, m: the farthest a part is moved to
/// its rest.
pub const DEFAULT_SETTLE_LIMIT: f64 = 0.005;
/// The least downhill slope (the -z component of the unit direction) along
/// which a part is settled: flatter, it would not slide by itself.
pub const MIN_DOWNHILL: f64 = 0.1;
/// Contacts this much farther than the nearest also count as what the part
/// comes to rest on, m.
const RESOLUTION: f64 = 1e-4;
/// Settling moves per part: a part may slide off one rest onto another.
const MOVES: usize = 3;

/// One part moved to its rest (plan.json `settled[]`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Settlement {
    /// The part.
    pub part: String,
    /// The unit direction it moved along, world frame.
    pub direction: [f64; 3],
    /// How far, m.
    #[serde(rename = "distance_m")]
    pub distance: f64,
    /// What it rests on now that it did not touch before: part names, or "table".
    pub onto: Vec<String>,
}

/// Settles every part the CAD leaves floating (see the module's
/// description), lowest first, given the contacts at the CAD poses; a
/// `limit` of 0 settles nothing.
pub fn settle(scene: &mut Scene, graph: &ContactGraph, limit: f64) -> Vec<Settlement> {
    let mut settled = Vec::new();
    if limit <= 0.0 {
        return settled;
    }
    let lowest = |scene: &Scene, i: usize| scene.parts[i].solid.surface.vertices.iter().map(|v| (scene.parts[i].goal * v).z).fold(f64::INFINITY, f64::min);
    let mut order: Vec<usize> = (0..scene.parts.len()).filter(|&i| !scene.parts[i].fixed).collect();
    order.sort_by(|&a, &b| lowest(scene, a).total_cmp(&lowest(scene, b)).then(a.cmp(&b)));
    for i in order {
        let mut supports: Vec<ContactNormal> = graph.with_table(i).to_vec();
        for j in (0..scene.parts.len()).filter(|&j| j != i) {
            supports.extend(graph.between(i, j).iter().cloned());
        }
        if stable(scene, i, &supports) {
            continue;
        }
        if let Some(s) = settle_part(scene, i, supports, limit) {
            settled.push(s);
        }
    }
    settled
}

/// Whether part `i` at its goal stands on `supports` (normals into it).
fn stable(scene: &Scene, i: usize, supports: &[ContactNormal]) -> bool {
    let p = &scene.parts[i];
    stability(supports, &(p.goal * p.solid.unit_mass.center_of_mass), scene.planner.support_angle).failure.is_none()
}

/// Moves part `i` (unstable on `supports`) to its rest, when it finds one
/// within `limit` where it is stable; leaves it where it was otherwise.
fn settle_part(scene: &mut Scene, i: usize, mut supports: Vec<ContactNormal>, limit: f64) -> Option<Settlement> {
    let cad = scene.parts[i].goal;
    let mut moved = 0.0;
    let mut onto = Vec::new();
    for _ in 0..MOVES {
        let normals: Vec<Vec3> = supports.iter().map(|n| n.normal).collect();
        let direction = downhill(&normals)?;
        let (distance, touched) = distance_to_rest(scene, i, &direction, limit - moved)?;
        let goal = Pose::translation(direction.x * distance, direction.y * distance, direction.z * distance) * scene.parts[i].goal;
        scene.parts[i].goal = goal;
        moved += distance;
        for t in touched {
            if !onto.contains(&t) {
                onto.push(t);
            }
        }
        supports = contacts_of(scene, i);
        if stable(scene, i, &supports) {
            let shift = goal.translation.vector - cad.translation.vector;
            let d = shift.normalize();
            return Some(Settlement { part: scene.parts[i].name.clone(), direction: [d.x, d.y, d.z], distance: shift.norm(), onto });
        }
    }
    scene.parts[i].goal = cad;
    None
}

/// The most downhill unit direction that moves into none of `normals`
/// (normals into the part: d . n >= 0 for every one), when it descends at
/// least [`MIN_DOWNHILL`]. Candidates: straight down, down along each
/// contact's plane, and along each pair of contacts' common edge.
pub fn downhill(normals: &[Vec3]) -> Option<Vec3> {
    let down = -Vec3::z();
    let mut candidates = vec![down];
    for n in normals {
        candidates.push(down - n * down.dot(n));
    }
    for (k, a) in normals.iter().enumerate() {
        for b in &normals[k + 1..] {
            let edge = a.cross(b);
            candidates.push(edge);
            candidates.push(-edge);
        }
    }
    candidates
        .into_iter()
        .filter_map(|c| c.try_normalize(1e-9))
        .filter(|d| d.z <= -MIN_DOWNHILL && normals.iter().all(|n| n.dot(d) >= -1e-6))
        .min_by(|a, b| a.z.total_cmp(&b.z))
}

/// How far part `i` moves from its goal along `direction` until it touches
/// the table or another part, and what it touches there; `None` when it
/// touches nothing within `limit` (it would fall farther: not a rest).
/// Points of both surfaces (spaced by the contact tolerance, 0.2 to 1 mm)
/// travel along straight lines relative to the other solid, the part's
/// forwards and the other's backwards, to where they first enter it: exact
/// for flat faces meeting, within the spacing's sagitta for curved ones.
/// Overlaps at the CAD pose (within the contact tolerance) do not count.
fn distance_to_rest(scene: &Scene, i: usize, direction: &Vec3, limit: f64) -> Option<(f64, Vec<String>)> {
    let part = &scene.parts[i];
    let spacing = scene.planner.contact_tolerance.clamp(2e-4, 1e-3);
    let moved = Pose::translation(direction.x * limit, direction.y * limit, direction.z * limit) * part.goal;
    let reach = part.solid.world_aabb(&part.goal).merged(&part.solid.world_aabb(&moved)).loosened(spacing);
    let own: Vec<Point3> = surface_samples(&part.solid, spacing).into_iter().map(|p| part.goal * p).collect();
    let mut entries: Vec<(f64, String)> = Vec::new();
    // The table: the lowest point's way down to it.
    if direction.z < 0.0 {
        let lowest = own.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        let s = (lowest - scene.table.height) / -direction.z;
        if s > 0.0 && s <= limit {
            entries.push((s, "table".to_string()));
        }
    }
    let into_part = part.goal.inverse();
    let back = into_part.rotation * -direction;
    for (_, other) in scene.parts.iter().enumerate().filter(|(j, _)| *j != i) {
        if !other.solid.world_aabb(&other.goal).intersects(&reach) {
            continue;
        }
        let into_other = other.goal.inverse();
        let forth = into_other.rotation * direction;
        let mine = own.iter().filter_map(|p| first_entry(&other.solid, &(into_other * p), &forth, limit));
        let near: Vec<Point3> = surface_samples(&other.solid, spacing).into_iter().map(|q| other.goal * q).filter(|q| reach.contains_local_point(q)).collect();
        let theirs = near.iter().filter_map(|q| first_entry(&part.solid, &(into_part * q), &back, limit));
        if let Some(s) = mine.chain(theirs).min_by(f64::total_cmp) {
            entries.push((s, other.name.clone()));
        }
    }
    let rest = entries.iter().map(|(s, _)| *s).min_by(f64::total_cmp)?;
    let onto = entries.into_iter().filter(|(s, _)| *s <= rest + RESOLUTION).map(|(_, name)| name).collect();
    (rest > 0.0).then_some((rest, onto))
}

/// Part `i`'s contact normals at its goal: with the table and every other part.
fn contacts_of(scene: &Scene, i: usize) -> Vec<ContactNormal> {
    let tolerance = scene.planner.contact_tolerance;
    let mesh = scene.parts[i].solid.surface.transformed(&scene.parts[i].goal);
    let mut normals = cluster_normals(&table_contacts(&mesh, scene.table.height, tolerance));
    let reach = scene.parts[i].solid.world_aabb(&scene.parts[i].goal).loosened(tolerance);
    for (_, other) in scene.parts.iter().enumerate().filter(|(j, _)| *j != i) {
        if other.solid.world_aabb(&other.goal).intersects(&reach) {
            normals.extend(cluster_normals(&mesh_contacts(&mesh, &other.solid.surface.transformed(&other.goal), tolerance)));
        }
    }
    normals
}
