//! Physics pieces that follow the surface: the solid is cut by a k-d tree of
//! axis-aligned cells, and each cell's piece is the convex hull of the part
//! of the solid inside it. A cell whose hull reaches farther than
//! [`PHYSICS_TOLERANCE`] outside the surface (it bridges a concavity: the
//! inside of a hole, a notch) is split, until every piece is within the
//! tolerance or the cell reaches the smallest size.
//!
//! MuJoCo 2.2 collides convex geoms only. Inner boxes (`inner_boxes`) never
//! leave the surface but stop up to a cell diagonal short of curved faces,
//! which leaves a peg a millimetre of play in its hole; these pieces meet
//! curved faces at their facets: convex regions are exact, concave ones are
//! bridged by chords no deeper than the tolerance.
//!
//! The hull of the solid inside a cell is exact from a finite set of points:
//! the corners of the surface's triangles clipped to the cell, the cell's
//! corners inside the solid, and the points where the cell's edges cross the
//! surface. A cell no triangle crosses is inside (one box piece) or outside.

use super::mesh::TriangleMesh;
use super::piece_quality::hull_distance_outside;
use super::solid::ConvexPiece;
use crate::math::{Point3, Pose, Vec3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{SharedShape, TriMesh};
use std::collections::VecDeque;

/// How far outside the true surface a physics piece may reach, m.
pub const PHYSICS_TOLERANCE: f64 = 5e-5;
/// At most this many pieces per solid: MuJoCo's contact work grows with
/// them. A solid that needs more gets `None` (its caller falls back to inner
/// boxes).
pub const MAX_PIECES: usize = 48;

/// The pieces of the solid bounded by `surface` (`mesh`: the same surface
/// with pseudo-normals), every one within the tolerance; `None` when that
/// takes more than [`MAX_PIECES`] or cells smaller than 1/200 of the largest
/// extent (and 0.2 mm).
pub fn convex_cells(surface: &TriangleMesh, mesh: &TriMesh) -> Option<Vec<ConvexPiece>> {
    let root = surface.aabb();
    let smallest = (root.extents().max() / 200.0).max(2e-4);
    let mut pieces = Vec::new();
    let mut cells = VecDeque::from([root]);
    while let Some(cell) = cells.pop_front() {
        let triangles = crossing_triangles(surface, mesh, &cell);
        if triangles.is_empty() {
            if mesh.contains_local_point(&cell.center()) {
                pieces.push(box_piece(&cell));
            }
            continue;
        }
        let Some(hull) = cell_hull(surface, mesh, &cell, &triangles) else { continue };
        let spacing = cell.extents().max() / 8.0;
        if hull_distance_outside(&hull, mesh, spacing) > PHYSICS_TOLERANCE {
            if pieces.len() + cells.len() + 2 > MAX_PIECES || cell.extents().max() <= 2.0 * smallest {
                return None;
            }
            let (a, b) = split(&cell, surface, &triangles);
            cells.push_back(a);
            cells.push_back(b);
            continue;
        }
        if let Some(piece) = hull_piece(hull) {
            pieces.push(piece);
        }
    }
    Some(pieces)
}

/// The triangles of `surface` that cross the interior of `cell`.
fn crossing_triangles(surface: &TriangleMesh, mesh: &TriMesh, cell: &Aabb) -> Vec<usize> {
    let hair = cell.extents().max() * 1e-9;
    let half = cell.half_extents() - Vec3::repeat(hair);
    let centre = cell.center();
    mesh.bvh()
        .intersect_aabb(cell)
        .map(|t| t as usize)
        .filter(|&t| half.min() > 0.0 && super::inner_boxes::triangle_overlaps_box(&surface.corners(t), &centre, &half))
        .collect()
}

/// The convex hull (a closed mesh) of the solid inside `cell`, given the
/// triangles that cross it; `None` when that part is flat or empty.
fn cell_hull(surface: &TriangleMesh, mesh: &TriMesh, cell: &Aabb, triangles: &[usize]) -> Option<TriangleMesh> {
    let mut points: Vec<Point3> = cell.vertices().into_iter().filter(|c| mesh.contains_local_point(c)).collect();
    for &t in triangles {
        points.extend(clip_to_box(&surface.corners(t), cell));
    }
    for (a, b) in box_edges(cell) {
        for &t in triangles {
            points.extend(segment_triangle(&a, &b, &surface.corners(t)));
        }
    }
    if points.len() < 4 {
        return None;
    }
    let (vertices, triangles) = parry3d_f64::transformation::convex_hull(&points);
    let hull = TriangleMesh { vertices, triangles };
    let volume = super::mass::mass_properties(&hull, 1.0).volume.abs();
    (volume > cell.volume() * 1e-9 && hull.triangles.len() >= 4).then_some(hull)
}

fn hull_piece(hull: TriangleMesh) -> Option<ConvexPiece> {
    let shape = SharedShape::convex_hull(&hull.vertices)?;
    Some(ConvexPiece { shape, local: Pose::identity(), aabb: hull.aabb(), hull })
}

fn box_piece(cell: &Aabb) -> ConvexPiece {
    let h = cell.half_extents();
    let c = cell.center();
    ConvexPiece { shape: SharedShape::cuboid(h.x, h.y, h.z), local: Pose::translation(c.x, c.y, c.z), hull: super::solid::box_mesh(cell), aabb: *cell }
}

/// Splits `cell` in two across the longest axis along which the surface in
/// it is not extruded (a hole along z gains nothing from a cut across z), at
/// an axis-aligned face of the mesh near the middle when there is one (so
/// that flat faces stay exact), else at the middle.
fn split(cell: &Aabb, surface: &TriangleMesh, triangles: &[usize]) -> (Aabb, Aabb) {
    let e = cell.extents();
    let mut axes = [0, 1, 2];
    axes.sort_by(|&a, &b| e[b].total_cmp(&e[a]));
    let curved_across = |axis: usize| {
        triangles.iter().any(|&t| {
            let n = surface.area_normal(t);
            n.norm() > 0.0 && (n[axis] / n.norm()).abs() > 0.05
        })
    };
    let axis = axes.into_iter().find(|&a| curved_across(a) && e[a] > 0.0).unwrap_or(axes_longest(&e));
    let (lo, hi) = (cell.mins[axis], cell.maxs[axis]);
    let middle = 0.5 * (lo + hi);
    let margin = 0.01 * (hi - lo);
    // Faces perpendicular to the axis inside the cell (not on its walls).
    let aligned = triangles
        .iter()
        .filter(|&&t| {
            let n = surface.area_normal(t);
            n.norm() > 0.0 && (n[axis] / n.norm()).abs() > 1.0 - 1e-9
        })
        .map(|&t| surface.vertices[surface.triangles[t][0] as usize][axis])
        .filter(|&x| x > lo + margin && x < hi - margin)
        .min_by(|a, b| (a - middle).abs().total_cmp(&(b - middle).abs()));
    let at = aligned.unwrap_or(middle);
    let (mut a, mut b) = (*cell, *cell);
    a.maxs[axis] = at;
    b.mins[axis] = at;
    (a, b)
}

fn axes_longest(e: &Vec3) -> usize {
    (0..3).max_by(|&a, &b| e[a].total_cmp(&e[b])).unwrap_or(0)
}

/// The twelve edges of a box.
fn box_edges(cell: &Aabb) -> Vec<(Point3, Point3)> {
    let v = cell.vertices();
    // parry's vertex order (1 = max along the axis), x y z:
    // 000 100 110 010 001 101 111 011.
    let pairs = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)];
    pairs.iter().map(|&(a, b)| (v[a], v[b])).collect()
}

/// The corners of a triangle clipped to a box (Sutherland-Hodgman on its six planes).
fn clip_to_box(corners: &[Point3; 3], cell: &Aabb) -> Vec<Point3> {
    let mut polygon: Vec<Point3> = corners.to_vec();
    for axis in 0..3 {
        for (bound, keep_below) in [(cell.maxs[axis], true), (cell.mins[axis], false)] {
            let inside = |p: &Point3| if keep_below { p[axis] <= bound } else { p[axis] >= bound };
            let mut out = Vec::with_capacity(polygon.len() + 2);
            for k in 0..polygon.len() {
                let (p, q) = (polygon[k], polygon[(k + 1) % polygon.len()]);
                if inside(&p) {
                    out.push(p);
                }
                if inside(&p) != inside(&q) {
                    let s = (bound - p[axis]) / (q[axis] - p[axis]);
                    out.push(p + (q - p) * s);
                }
            }
            polygon = out;
            if polygon.is_empty() {
                return polygon;
            }
        }
    }
    polygon
}

/// Where the segment a-b crosses the triangle, if it does (Moller-Trumbore).
fn segment_triangle(a: &Point3, b: &Point3, t: &[Point3; 3]) -> Option<Point3> {
    let d = b - a;
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-18 {
        return None;
    }
    let s = a - t[0];
    let u = s.dot(&p) / det;
    let q = s.cross(&e1);
    let v = d.dot(&q) / det;
    let w = e2.dot(&q) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && (0.0..=1.0).contains(&w)).then(|| a + d * w)
}
