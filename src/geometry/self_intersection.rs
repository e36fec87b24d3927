//! Whether a closed mesh intersects itself: an edge of the mesh that passes
//! through the interior of a triangle it does not belong to. Such a mesh
//! bounds no solid (its signed volume counts the overlap twice), although
//! every edge may border exactly two triangles.
//!
//! Candidate pairs come from a uniform grid over the mesh's bounding box;
//! touching (an edge ending on a face, or lying in its plane) is not crossing.

use super::mesh::TriangleMesh;
use crate::math::Point3;
use parry3d_f64::bounding_volume::Aabb;
use std::collections::{BTreeSet, HashMap};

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

/// The first crossing of an edge through a triangle of `mesh` (edges and
/// triangles in index order), or `None` when the mesh does not intersect itself.
pub fn self_intersection(mesh: &TriangleMesh) -> Option<Crossing> {
    let scale = mesh.aabb().extents().max();
    if !(scale > 0.0) {
        return None;
    }
    let grid = Grid::new(mesh);
    for edge in edges(mesh) {
        let (p, q) = (mesh.vertices[edge[0] as usize], mesh.vertices[edge[1] as usize]);
        for t in grid.near(&Aabb::from_points([p, q])) {
            if mesh.triangles[t].iter().any(|v| edge.contains(v)) {
                continue;
            }
            if let Some(point) = segment_crosses_triangle(&p, &q, &mesh.corners(t), scale) {
                return Some(Crossing { edge, triangle: t, point });
            }
        }
    }
    None
}

/// Every edge once, smaller vertex index first, in order.
fn edges(mesh: &TriangleMesh) -> BTreeSet<[u32; 2]> {
    mesh.triangles.iter().flat_map(|t| (0..3).map(move |k| { let (a, b) = (t[k], t[(k + 1) % 3]); [a.min(b), a.max(b)] })).collect()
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

/// Triangles bucketed by the cells of a uniform grid their bounding boxes overlap.
struct Grid {
    origin: Point3,
    cell: f64,
    buckets: HashMap<[i64; 3], Vec<usize>>,
}

impl Grid {
    /// About one triangle per cell along each axis: cbrt(n) cells on the longest side.
    fn new(mesh: &TriangleMesh) -> Grid {
        let bounds = mesh.aabb();
        let per_side = (mesh.triangles.len() as f64).cbrt().clamp(1.0, 64.0);
        let cell = bounds.extents().max() / per_side;
        let mut grid = Grid { origin: bounds.mins, cell, buckets: HashMap::new() };
        for t in 0..mesh.triangles.len() {
            let keys = grid.cells(&Aabb::from_points(mesh.corners(t)));
            for key in keys {
                grid.buckets.entry(key).or_default().push(t);
            }
        }
        grid
    }

    /// The keys of the cells that `aabb` overlaps.
    fn cells(&self, aabb: &Aabb) -> Vec<[i64; 3]> {
        let index = |p: &Point3, a: usize| (((p[a] - self.origin[a]) / self.cell).floor() as i64).clamp(0, 64);
        let (lo, hi) = ([0, 1, 2].map(|a| index(&aabb.mins, a)), [0, 1, 2].map(|a| index(&aabb.maxs, a)));
        let mut keys = Vec::new();
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    keys.push([i, j, k]);
                }
            }
        }
        keys
    }

    /// The triangles whose cells `aabb` overlaps, each once, in index order.
    fn near(&self, aabb: &Aabb) -> BTreeSet<usize> {
        self.cells(aabb).iter().filter_map(|key| self.buckets.get(key)).flatten().copied().collect()
    }
}
