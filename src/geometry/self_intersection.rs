//! Whether a closed mesh intersects itself: an edge of the mesh that passes
//! through the interior of a triangle it does not belong to. Such a mesh
//! bounds no solid (its signed volume counts the overlap twice), although
//! every edge may border exactly two triangles.
//!
//! Candidate pairs are the triangles whose bounding boxes overlap (parry's
//! BVH). Of each pair, only the edges that do not end at a corner of the other
//! triangle are tested: an edge from a shared corner meets the other triangle's
//! plane there and nowhere else, unless it lies in that plane. Touching (an
//! edge ending on a face, or lying in its plane) is not crossing.

use super::mesh::TriangleMesh;
use crate::math::Point3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};

/// Relative tolerance (of the mesh's size, and of barycentric coordinates)
/// below which an edge touches a triangle rather than crossing it.
const TOUCH_TOLERANCE: f64 = 1e-9;

/// An edge of a mesh passing through one of its triangles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// The edge's two vertex indices.
    pub edge: [u32; 2],
    /// The triangle it passes through.
    pub triangle: usize,
    /// Where.
    pub point: Point3,
}

/// A crossing of an edge through a triangle of `mesh`, or `None` when the
/// mesh does not intersect itself. Deterministic: the same mesh gives the same crossing.
pub fn self_intersection(mesh: &TriangleMesh) -> Option<Crossing> {
    let scale = mesh.aabb().extents().max();
    if !(scale > 0.0) {
        return None;
    }
    let boxes: Vec<Aabb> = (0..mesh.triangles.len()).map(|t| Aabb::from_points(mesh.corners(t))).collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
    for (i, aabb) in boxes.iter().enumerate() {
        for j in bvh.intersect_aabb(aabb).map(|j| j as usize).filter(|&j| j > i) {
            if let Some(c) = edge_through(mesh, i, j, scale).or_else(|| edge_through(mesh, j, i, scale)) {
                return Some(c);
            }
        }
    }
    None
}

/// The first edge of triangle `from`, not ending at a corner of triangle
/// `other`, that crosses `other`.
fn edge_through(mesh: &TriangleMesh, from: usize, other: usize, scale: f64) -> Option<Crossing> {
    let (corners, shared) = (mesh.triangles[from], mesh.triangles[other]);
    let target = mesh.corners(other);
    (0..3).map(|k| [corners[k], corners[(k + 1) % 3]]).filter(|edge| !edge.iter().any(|v| shared.contains(v))).find_map(|edge| {
        let (p, q) = (mesh.vertices[edge[0] as usize], mesh.vertices[edge[1] as usize]);
        segment_crosses_triangle(&p, &q, &target, scale).map(|point| Crossing { edge, triangle: other, point })
    })
}

/// Where the segment p-q crosses the interior of triangle `corners`: p and q
/// strictly on opposite sides of its plane, the crossing point strictly inside.
fn segment_crosses_triangle(p: &Point3, q: &Point3, corners: &[Point3; 3], scale: f64) -> Option<Point3> {
    let [a, b, c] = corners;
    let n = (b - a).cross(&(c - a));
    let n_norm = n.norm();
    if !(n_norm > 0.0) {
        return None;
    }
    // Signed distances of p and q from the plane.
    let (dp, dq) = (n.dot(&(p - a)) / n_norm, n.dot(&(q - a)) / n_norm);
    let touch = TOUCH_TOLERANCE * scale;
    if dp.abs() <= touch || dq.abs() <= touch || (dp > 0.0) == (dq > 0.0) {
        return None;
    }
    let x = p + (q - p) * (dp / (dp - dq));
    // Barycentric coordinates of x, each the area of a sub-triangle over the whole.
    let inside = [(a, b), (b, c), (c, a)].iter().all(|(u, v)| n.dot(&(*v - *u).cross(&(x - *u))) / (n_norm * n_norm) > TOUCH_TOLERANCE);
    inside.then_some(x)
}
