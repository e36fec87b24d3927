//! Exact queries on a solid's closed triangle mesh (parry's TriMesh with its
//! BVH and pseudo-normals): how deep a point lies inside, where a line crosses
//! the surface, and whether a convex shape or another solid overlaps it.
//!
//! These answer every planning question about parts that are not orthogonal
//! solids: their convex pieces may fill holes, their meshes never do. An
//! overlap is a volume overlap: a shape inside a part collides with it although
//! it crosses no triangle.

use super::solid::Solid;
use crate::math::{Point3, Pose, Vec3};
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::query::{self, PointQueryWithLocation, Ray, RayCast};
use parry3d_f64::shape::Shape;

/// How deep `p` (solid frame) lies inside `solid`: its distance to the surface
/// when inside, 0 when outside or on the surface.
pub fn depth_inside(solid: &Solid, p: &Point3) -> f64 {
    if !solid.aabb.contains_local_point(p) {
        return 0.0;
    }
    // The located projection honours the pseudo-normals in `is_inside`; the
    // plain TriMesh projection does not (see `Solid::contains_local`).
    let (projection, _) = solid.query_mesh.project_local_point_and_get_location(p, false);
    if projection.is_inside {
        (projection.point - p).norm()
    } else {
        0.0
    }
}

/// Where the segment from `origin` along the unit vector `direction` (solid
/// frame) for `length` crosses the surface: the distances along it, sorted.
pub fn crossings(solid: &Solid, origin: &Point3, direction: &Vec3, length: f64) -> Vec<f64> {
    let ray = Ray::new(*origin, *direction);
    let mesh = &solid.query_mesh;
    let mut hits: Vec<f64> = mesh
        .bvh()
        .leaves(|node| node.cast_ray(&ray, length) <= length)
        .filter_map(|t| mesh.triangle(t).cast_local_ray(&ray, length, false))
        .collect();
    hits.sort_by(f64::total_cmp);
    hits
}

/// Whether the convex `shape` at `shape_pose` overlaps `solid` at `solid_pose`
/// (both world frame): it crosses the surface, lies inside the solid, or holds
/// it. Touching counts as overlapping.
pub fn intersects_convex(solid: &Solid, solid_pose: &Pose, shape: &dyn Shape, shape_pose: &Pose) -> bool {
    let shape_in_solid = solid_pose.inv_mul(shape_pose);
    if !shape.compute_aabb(&shape_in_solid).intersects(&solid.aabb) {
        return false;
    }
    if query::intersection_test(&Pose::identity(), &solid.query_mesh, &shape_in_solid, shape).unwrap_or(true) {
        return true;
    }
    // No triangle crossed: either apart, or one wholly inside the other.
    let centre = shape_in_solid * shape.compute_local_aabb().center();
    solid.contains_local(&centre) || shape.contains_point(&shape_in_solid, &solid.surface.vertices[0])
}

/// Whether two solids at world poses overlap: their surfaces meet or one lies
/// inside the other. Touching counts as overlapping.
pub fn solids_intersect(a: &Solid, pose_a: &Pose, b: &Solid, pose_b: &Pose) -> bool {
    if !a.world_aabb(pose_a).intersects(&b.world_aabb(pose_b)) {
        return false;
    }
    let b_in_a = pose_a.inv_mul(pose_b);
    if query::intersection_test(&Pose::identity(), &a.query_mesh, &b_in_a, &b.query_mesh).unwrap_or(true) {
        return true;
    }
    a.contains_local(&(b_in_a * b.surface.vertices[0])) || b.contains_local(&(b_in_a.inverse() * a.surface.vertices[0]))
}
