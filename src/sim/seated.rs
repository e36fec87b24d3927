//! The final contact state of a placed part: it rests on the surfaces it
//! should rest on. For every contact of the assembled pose (the scene's
//! contact graph: each distinct normal of the part against the table and
//! against the parts placed before it) the two surfaces must be within
//! [`seat_tolerance`] at the simulated poses, measured with the exact meshes.
//!
//! A contact normal's points (the corners of its patches, on both surfaces
//! at the goals) are carried with the part to its simulated pose, and each
//! point's gap is its distance to the nearest face of the other part (at that
//! part's simulated pose) that faces it along the normal (the faces the
//! contact was found on: within the contact angle tolerance), or its height
//! above the table. The contact holds when its nearest point is within the
//! tolerance: a part resting tilted on an edge still touches, its tilt is the
//! orientation criterion's. A part short of its seat by more than the
//! tolerance (jammed at a rim, resting on a burr) misses the contact under it.

use crate::geometry::contacts::{ContactNormal, CONTACT_ANGLE_TOLERANCE};
use crate::math::{round9, Pose, Vec3};
use crate::scene::{ContactGraph, Scene};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Triangle;
use serde::Serialize;

/// What the simulation adds to the scene's contact tolerance, m. Measured on
/// the seed scenes, the largest gap of a contact of a verified part is 0.03
/// mm (soma), 0.46 mm (the switch's capacitors, whose side walls are within
/// 0.5 mm at the goal) and 0.63 mm (the beam): soft contacts sink a resting
/// part by about 0.02 mm, the rest is the part's error within the 2 mm
/// criterion. 0.5 mm more than the tolerance that defined the contacts
/// passes those and fails a part 1.5 mm short of its seat (docs/motion.md).
pub const SEAT_SLACK: f64 = 0.0005;

/// The largest gap of a contact that holds, m: `contact_tolerance` + [`SEAT_SLACK`].
pub fn seat_tolerance(scene: &Scene) -> f64 {
    scene.planner.contact_tolerance + SEAT_SLACK
}

/// A contact of the assembled pose whose surfaces are apart at the simulated
/// poses (plan.json `simulation.steps[].missing_contacts[]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissingContact {
    /// The other side: "table" or a part's name.
    pub with: String,
    /// The contact normal at the goal, from the other side into the part (world).
    pub normal: [f64; 3],
    /// The smallest gap of its points, mm.
    pub gap_mm: f64,
}

/// The contact state of one part.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactState {
    /// Contacts whose gap exceeds the tolerance.
    pub missing: Vec<MissingContact>,
    /// The largest gap of any of its contacts, m (0 when it has none).
    pub largest_gap: f64,
}

/// The contacts of part `i` with the table and with the parts `placed` (part
/// indices), at the simulated poses `poses` (one per part of the scene,
/// world), against `tolerance` (m).
pub fn contact_state(scene: &Scene, graph: &ContactGraph, i: usize, placed: &[usize], poses: &[Pose], tolerance: f64) -> ContactState {
    let part = &scene.parts[i];
    // The part's points move with it: goal -> simulated pose.
    let moved = poses[i] * part.goal.inverse();
    let mut state = ContactState { missing: Vec::new(), largest_gap: 0.0 };
    let mut check = |with: &str, normal: &ContactNormal, gap: f64| {
        state.largest_gap = state.largest_gap.max(gap);
        if gap > tolerance {
            let n = normal.normal;
            state.missing.push(MissingContact { with: with.to_string(), normal: [round9(n.x), round9(n.y), round9(n.z)], gap_mm: round9(gap * 1e3) });
        }
    };
    for normal in graph.with_table(i) {
        check("table", normal, table_gap(normal, &moved, scene.table.height));
    }
    for &k in placed.iter().filter(|&&k| k != i) {
        let other = &scene.parts[k];
        for normal in graph.between(i, k) {
            check(&other.name, normal, part_gap(normal, &moved, other, &poses[k]));
        }
    }
    state
}

/// The smallest height above the table top of the contact's points moved by `moved`, m.
fn table_gap(normal: &ContactNormal, moved: &Pose, height: f64) -> f64 {
    normal.points.iter().map(|p| ((moved * p).z - height).max(0.0)).fold(f64::INFINITY, f64::min)
}

/// The smallest distance of the contact's points, moved by `moved`, to the
/// faces of `other` (at its simulated pose `pose`) that face along the
/// contact's normal, m.
fn part_gap(normal: &ContactNormal, moved: &Pose, other: &crate::scene::Part, pose: &Pose) -> f64 {
    // The normal in the other part's frame: its outward faces there point into the part.
    let n: Vec3 = other.goal.rotation.inverse() * normal.normal;
    let min_cos = CONTACT_ANGLE_TOLERANCE.cos();
    let faces: Vec<Triangle> = other.solid.query_mesh.triangles().filter(|t| t.normal().is_some_and(|m| m.dot(&n) > min_cos)).collect();
    let to_local = pose.inverse() * moved;
    normal
        .points
        .iter()
        .map(|p| {
            let q = to_local * p;
            faces.iter().map(|t| t.distance_to_local_point(&q, true)).fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min)
}
