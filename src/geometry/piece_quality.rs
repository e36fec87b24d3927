//! How faithful a solid's convex pieces are to its true surface: the volume
//! they add, how far they reach outside it, and how deep into a part that
//! touches it in the assembly. Physics (MuJoCo 2.2 collides convex geoms only)
//! sees the pieces; planning sees the meshes; these figures say how far apart
//! the two are, and `kumitate check` reports them per part.

use super::mass::mass_properties;
use super::sweep::triangle_samples;
use parry3d_f64::query::PointQueryWithLocation;

/// The largest distance outside the surface of points on the pieces' hulls
/// (at most `spacing` apart), m: a one-sided Hausdorff distance from the
/// pieces to the solid. 0 for exact boxes.
pub fn distance_outside(solid: &super::Solid, spacing: f64) -> f64 {
    use rayon::prelude::*;
    // Each piece's samples are independent: one piece per thread at a time.
    solid.pieces.par_iter().map(|piece| hull_distance_outside(&piece.hull, &solid.query_mesh, spacing)).reduce(|| 0.0, f64::max)
}

/// The largest distance outside the solid `mesh` (with pseudo-normals) of the
/// points of `hull` at most `spacing` apart, m.
pub fn hull_distance_outside(hull: &super::TriangleMesh, mesh: &parry3d_f64::shape::TriMesh, spacing: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for t in 0..hull.triangles.len() {
        for p in triangle_samples(&hull.corners(t), spacing) {
            let (projection, _) = mesh.project_local_point_and_get_location(&p, false);
            if !projection.is_inside {
                worst = worst.max((projection.point - p).norm());
            }
        }
    }
    worst
}

/// How deep the convex pieces of `solid` (at `pose`) reach into the true solid
/// `other` (at `other_pose`): the deepest point of their hull surfaces (points
/// at most `spacing` apart) inside `other`, m; 0 when none is inside. For parts
/// that touch in the assembly this is what a physics engine colliding the
/// pieces sees as a penetration that the meshes do not have.
pub fn pieces_overlap(solid: &super::Solid, pose: &crate::math::Pose, other: &super::Solid, other_pose: &crate::math::Pose, spacing: f64) -> f64 {
    use parry3d_f64::bounding_volume::BoundingVolume;
    let to_other = other_pose.inv_mul(pose);
    let mut deepest: f64 = 0.0;
    for piece in &solid.pieces {
        // `hull` and `aabb` are in the solid's frame already (`local` places `shape`).
        let piece_in_other = piece.aabb.transform_by(&to_other);
        if !piece_in_other.intersects(&other.aabb) {
            continue;
        }
        for t in 0..piece.hull.triangles.len() {
            for p in triangle_samples(&piece.hull.corners(t), spacing) {
                deepest = deepest.max(super::proximity::depth_inside(other, &(to_other * p)));
            }
        }
    }
    deepest
}

/// The largest distance from a point of the solid's surface (points at most
/// `spacing` apart) to the nearest piece, m: the one-sided Hausdorff distance
/// from the solid to the pieces, how far inside the surface physics feels it.
/// 0 for exact boxes.
pub fn distance_inside(solid: &super::Solid, spacing: f64) -> f64 {
    use parry3d_f64::bounding_volume::Aabb;
    use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
    let bvh = Bvh::from_iter(BvhBuildStrategy::Binned, solid.pieces.iter().map(|p| p.aabb).enumerate());
    use rayon::prelude::*;
    let reach = solid.aabb.extents().norm();
    // Grow a search box around the point until a piece within its half size is found.
    let nearest_piece = |p: crate::math::Point3| {
        let mut r = spacing;
        loop {
            let near = bvh
                .intersect_aabb(&Aabb::from_half_extents(p, crate::math::Vec3::repeat(r)))
                .map(|k| {
                    let piece = &solid.pieces[k as usize];
                    piece.shape.distance_to_point(&piece.local, &p, true)
                })
                .fold(f64::INFINITY, f64::min);
            if near <= r || r > reach {
                return near;
            }
            r *= 2.0;
        }
    };
    // The surface's triangles are independent: in parallel, the largest kept.
    (0..solid.surface.triangles.len())
        .into_par_iter()
        .map(|t| triangle_samples(&solid.surface.corners(t), spacing).into_iter().map(nearest_piece).fold(0.0, f64::max))
        .reduce(|| 0.0, f64::max)
}

/// The pieces' total hull volume over the solid's volume, minus 1: the volume
/// the pieces add, negative for the volume they miss (0 for exact boxes).
pub fn excess_volume(solid: &super::Solid) -> f64 {
    let pieces: f64 = solid.pieces.iter().map(|p| mass_properties(&p.hull, 1.0).volume).sum();
    pieces / solid.unit_mass.volume - 1.0
}
