//! How far a part must travel along its insertion direction before it stops
//! touching the assembly: where an insertion line can start (its pre-insert
//! pose) without the part resting against anything it is inserted into.
//!
//! A peg drawn out of a 30 mm deep hole touches the hole's walls (its surfaces
//! are within the contact tolerance of them) for 30 mm; a slider drawn out from
//! under a roof touches the roof until its far end passes the roof's edge. A
//! fixed starting offset is right for neither: too short for the slider, where
//! the pre-insert pose would still be touching (and so colliding), and longer
//! than needed elsewhere.
//!
//! The distance is found on the exact meshes by sphere tracing: the surface
//! distance between two solids, one translating along a line, changes by at
//! most the distance travelled (it is 1-Lipschitz in the travel), so a gap `g`
//! above the tolerance at travel `s` proves that nothing touches between
//! `s - (g - tolerance)` and `s + (g - tolerance)`.

use super::solid::Solid;
use crate::math::{Pose, Vec3};
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::query;
use parry3d_f64::shape::Shape;

/// The smallest travel `s` (m) along the unit vector `direction` (world) such
/// that `part`, moved from `goal` by any travel beyond `s`, is farther than
/// `tolerance` from `obstacle` at `obstacle_pose`: where the part has cleared
/// the obstacle. 0 when it does not touch the obstacle anywhere along the way.
///
/// The result is exact to within `max(tolerance, bound / 200)` (`bound`: the
/// travel after which the part lies wholly beyond the obstacle along
/// `direction`), and never smaller than the true distance by more than that.
pub fn clearing_distance(part: &Solid, goal: &Pose, direction: &Vec3, obstacle: &Solid, obstacle_pose: &Pose, tolerance: f64) -> f64 {
    let lowest = part.surface.vertices.iter().map(|p| (goal * p).coords.dot(direction)).fold(f64::INFINITY, f64::min);
    let bound = highest_along(obstacle, obstacle_pose, direction) - lowest + tolerance;
    let at = |s: f64| moved(goal, direction, s);
    if bound <= 0.0 || !part.world_aabb(goal).merged(&part.world_aabb(&at(bound))).loosened(tolerance).intersects(&obstacle.world_aabb(obstacle_pose)) {
        return 0.0;
    }
    trace(bound, tolerance, |s| query::distance(&at(s), &part.query_mesh, obstacle_pose, &obstacle.query_mesh).unwrap_or(0.0))
}

/// [`clearing_distance`] for a convex `shape` at `pose` (world; a box of a
/// hand, for example) instead of a part.
pub fn shape_clearing_distance(shape: &dyn Shape, pose: &Pose, direction: &Vec3, obstacle: &Solid, obstacle_pose: &Pose, tolerance: f64) -> f64 {
    let aabb = shape.compute_aabb(pose);
    let lowest = aabb.vertices().iter().map(|p| p.coords.dot(direction)).fold(f64::INFINITY, f64::min);
    let bound = highest_along(obstacle, obstacle_pose, direction) - lowest + tolerance;
    let at = |s: f64| moved(pose, direction, s);
    if bound <= 0.0 || !aabb.merged(&shape.compute_aabb(&at(bound))).loosened(tolerance).intersects(&obstacle.world_aabb(obstacle_pose)) {
        return 0.0;
    }
    trace(bound, tolerance, |s| query::distance(&at(s), shape, obstacle_pose, &obstacle.query_mesh).unwrap_or(0.0))
}

/// `pose` translated by `s` along `direction`.
fn moved(pose: &Pose, direction: &Vec3, s: f64) -> Pose {
    Pose::from_parts((pose.translation.vector + direction * s).into(), pose.rotation)
}

/// The largest projection of `solid`'s vertices on `direction`.
fn highest_along(solid: &Solid, pose: &Pose, direction: &Vec3) -> f64 {
    solid.surface.vertices.iter().map(|p| (pose * p).coords.dot(direction)).fold(f64::NEG_INFINITY, f64::max)
}

/// Sphere tracing from `bound` (where nothing touches) down to 0 on the
/// 1-Lipschitz `gap` (surface distance at a travel): the largest travel where
/// the gap is within `tolerance`, or 0.
fn trace(bound: f64, tolerance: f64, gap: impl Fn(f64) -> f64) -> f64 {
    // Steps never shorter than this, so that a part sliding past a face just
    // outside the tolerance costs at most about 200 distance queries.
    let min_step = tolerance.max(bound / 200.0);
    let mut s = bound;
    // What to answer when the travel `s` turns out to touch: `s` itself after
    // a step proven clear, the travel before it after a longer step.
    let mut if_touching = bound;
    loop {
        let g = gap(s);
        if g <= tolerance {
            return if_touching;
        }
        let proven = g - tolerance;
        let step = proven.max(min_step);
        if_touching = if proven >= min_step { s - step } else { s };
        s -= step;
        if s <= 0.0 {
            return if proven >= min_step { 0.0 } else { if_touching };
        }
    }
}
