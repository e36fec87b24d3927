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
    if !solid.aabb.contains_local_point(p) || solid.outside.as_ref().is_some_and(|o| o.contains(p)) {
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

/// [`depth_inside`] given an upper bound on `p`'s distance to the surface (m;
/// the nearest surface point of a point nearby plus the distance between
/// them): the mesh's nearest-triangle search prunes what lies beyond it. The
/// answer is the same as without the bound (the search finds the same nearest
/// triangle); when the bound is too small, the search finds nothing within it
/// and runs again without it.
pub fn depth_inside_within(solid: &Solid, p: &Point3, bound: f64) -> f64 {
    if !solid.aabb.contains_local_point(p) || solid.outside.as_ref().is_some_and(|o| o.contains(p)) {
        return 0.0;
    }
    let (projection, _) = match solid.query_mesh.project_local_point_and_get_location_with_max_dist(p, false, bound) {
        Some(found) => found,
        None => solid.query_mesh.project_local_point_and_get_location(p, false),
    };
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

/// How far from `origin` along the unit vector `direction` (solid frame) the
/// segment of `length` first enters the solid through its surface: the
/// nearest crossing of a triangle that faces the ray (outward normal against
/// `direction`); `None` when it enters nowhere on the segment. A point that
/// starts inside enters where it comes back in after leaving.
pub fn first_entry(solid: &Solid, origin: &Point3, direction: &Vec3, length: f64) -> Option<f64> {
    let ray = Ray::new(*origin, *direction);
    let mesh = &solid.query_mesh;
    mesh.bvh()
        .leaves(|node| node.cast_ray(&ray, length) <= length)
        .filter_map(|t| {
            let tri = mesh.triangle(t);
            let outward = (tri.b - tri.a).cross(&(tri.c - tri.a));
            (outward.dot(direction) < 0.0).then(|| tri.cast_local_ray(&ray, length, false)).flatten()
        })
        .min_by(f64::total_cmp)
}

/// Whether the convex `shape` at `shape_pose` overlaps `solid` at `solid_pose`
/// (both world frame): it crosses the surface, lies inside the solid, or holds
/// it. Touching counts as overlapping.
pub fn intersects_convex(solid: &Solid, solid_pose: &Pose, shape: &dyn Shape, shape_pose: &Pose) -> bool {
    let shape_in_solid = solid_pose.inv_mul(shape_pose);
    if !shape.compute_aabb(&shape_in_solid).intersects(&solid.aabb) {
        return false;
    }
    // The triangles the shape's oriented box may reach, not those its
    // (axis-aligned, for a turned finger much larger) box reaches: a
    // fine mesh has thousands of the latter near a hand that misses it.
    let reach = OrientedBox::new(&shape.compute_local_aabb(), &shape_in_solid);
    let mesh = &solid.query_mesh;
    let mut near = mesh.bvh().leaves(|node| reach.may_overlap(&node.aabb()));
    if near.any(|t| query::intersection_test(&Pose::identity(), &mesh.triangle(t), &shape_in_solid, shape).unwrap_or(true)) {
        return true;
    }
    // No triangle crossed: either apart, or one wholly inside the other.
    let centre = shape_in_solid * shape.compute_local_aabb().center();
    solid.contains_local(&centre) || shape.contains_point(&shape_in_solid, &solid.surface.vertices[0])
}

/// A box at a pose, for culling axis-aligned boxes: the separating-axis
/// test on the face normals of both boxes. Conservative: it never says two
/// overlapping boxes are apart (it may miss a separation along an edge axis).
struct OrientedBox {
    center: Point3,
    /// The box's axes as columns (solid frame).
    axes: crate::math::Mat3,
    /// |axes|, element-wise.
    abs_axes: crate::math::Mat3,
    half: Vec3,
}

impl OrientedBox {
    /// `local` (the shape's frame) placed at `pose`.
    fn new(local: &parry3d_f64::bounding_volume::Aabb, pose: &Pose) -> OrientedBox {
        let axes = pose.rotation.to_rotation_matrix().into_inner();
        OrientedBox { center: pose * local.center(), axes, abs_axes: axes.abs(), half: local.half_extents() }
    }

    /// Whether the box may overlap `aabb` (same frame).
    fn may_overlap(&self, aabb: &parry3d_f64::bounding_volume::Aabb) -> bool {
        let d = aabb.center() - self.center;
        let a = aabb.half_extents();
        // The box's extent along the world axes, and the AABB's along the box's axes.
        let along_world = self.abs_axes * self.half;
        let along_box = self.abs_axes.transpose() * a;
        let d_box = self.axes.transpose() * d;
        (0..3).all(|i| d[i].abs() <= a[i] + along_world[i] && d_box[i].abs() <= self.half[i] + along_box[i])
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rotation;
    use parry3d_f64::shape::Cuboid;

    /// The test without the oriented-box culling: every triangle whose
    /// axis-aligned box the shape's reaches (parry's composite test).
    fn unculled(solid: &Solid, shape: &dyn Shape, pose: &Pose) -> bool {
        query::intersection_test(&Pose::identity(), &solid.query_mesh, pose, shape).unwrap_or(true)
            || solid.contains_local(&(pose * shape.compute_local_aabb().center()))
            || shape.contains_point(pose, &solid.surface.vertices[0])
    }

    #[test]
    fn culling_by_the_oriented_box_gives_the_same_answers_near_a_fine_cylinder() {
        let mesh = crate::geometry::TriangleMesh::cylinder(0.020, 0.040, 120, 40);
        let solid = Solid::from_mesh(mesh).expect("solid");
        let mut rng = crate::random::Rng::new(11);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..3000 {
            // Finger-like boxes turned at random, centred within 35 mm of the axis.
            let half = Vec3::new(rng.range(0.002, 0.012), rng.range(0.002, 0.012), rng.range(0.001, 0.02));
            let centre = Point3::new(rng.range(-0.035, 0.035), rng.range(-0.035, 0.035), rng.range(-0.01, 0.05));
            let pose = Pose::from_parts(centre.into(), Rotation::from_scaled_axis(Vec3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0))));
            let cuboid = Cuboid::new(half);
            let culled = intersects_convex(&solid, &Pose::identity(), &cuboid, &pose);
            assert_eq!(culled, unculled(&solid, &cuboid, &pose), "box {half:?} at {pose:?}");
            if culled {
                hits += 1;
            } else {
                misses += 1;
            }
        }
        assert!(hits > 300 && misses > 300, "{hits} overlapping, {misses} apart: the sample must hold both");
    }
}
