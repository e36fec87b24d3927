//! Physics pieces for solids that are not orthogonal: disjoint boxes that lie
//! inside the solid, so that no piece ever fills a hole or reaches into a mated
//! part (MuJoCo 2.2 collides convex geoms only, and a convex hull of a
//! concave region fills it).
//!
//! The grid is rectilinear in the part frame: its planes are every
//! axis-aligned face of the mesh (so flat faces aligned with the part's axes
//! are reproduced exactly), refined so that no cell is longer than `cell`.
//! A cell is filled when no triangle crosses its interior and its centre is
//! inside the solid; filled cells are merged into boxes. Where the surface is
//! curved or slanted the boxes stay inside it, at most one cell diagonal from
//! it (measured per part by `piece_quality::distance_inside`).

use super::mesh::TriangleMesh;
use super::orthogonal::OrthogonalSolid;
use super::outside_cells::OutsideCells;
use crate::math::{na, Point3, Vec3};

/// Most grid cells built for one solid; a finer `cell` is coarsened to stay within it.
pub const MAX_CELLS: usize = 3_000_000;

/// The filled cells of the refined face-plane grid of `surface` (closed,
/// outward-wound), `inside` deciding whether a point is in the solid, and the
/// grid's outside cells (for fast point queries, [`OutsideCells`]). `cell` is
/// the longest cell edge wanted, m.
pub fn inner_grid(surface: &TriangleMesh, inside: impl Fn(&Point3) -> bool, cell: f64) -> (OrthogonalSolid, OutsideCells) {
    let aabb = surface.aabb();
    let scale = aabb.extents().max();
    let faces = aligned_face_planes(surface, scale);
    let mut cell = cell.max(scale * 1e-4);
    let mut planes = faces.clone().map(|p| refine(&p, cell));
    while planes.iter().map(|p| p.len() - 1).product::<usize>() > MAX_CELLS {
        cell *= 1.25;
        planes = faces.clone().map(|p| refine(&p, cell));
    }
    let dims = planes.clone().map(|p| p.len() - 1);
    let index = |i: usize, j: usize, k: usize| i + dims[0] * (j + dims[1] * k);
    // A cell is shrunk by a hair so that faces lying on its walls do not count as crossing it.
    let hair = scale * 1e-7;
    let mut crossed = vec![false; dims.iter().product()];
    for t in 0..surface.triangles.len() {
        let corners = surface.corners(t);
        let range = |a: usize| {
            let lo = corners.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min);
            let hi = corners.iter().map(|p| p[a]).fold(f64::NEG_INFINITY, f64::max);
            interval_of(&planes[a], lo)..=interval_of(&planes[a], hi)
        };
        let (ri, rj, rk) = (range(0), range(1), range(2));
        for k in rk.clone() {
            for j in rj.clone() {
                for i in ri.clone() {
                    let idx = index(i, j, k);
                    if crossed[idx] {
                        continue;
                    }
                    let lo = Point3::new(planes[0][i], planes[1][j], planes[2][k]);
                    let hi = Point3::new(planes[0][i + 1], planes[1][j + 1], planes[2][k + 1]);
                    let half = (hi - lo) / 2.0 - Vec3::repeat(hair);
                    // A sliver thinner than two hairs cannot be tested: it counts as crossed.
                    if half.min() <= 0.0 || triangle_overlaps_box(&corners, &na::center(&lo, &hi), &half) {
                        crossed[idx] = true;
                    }
                }
            }
        }
    }
    // Two neighbouring uncrossed cells of a row are both inside or both outside
    // unless a face lies on the plane between them: one point test per run.
    let face_x: Vec<bool> = planes[0].iter().map(|x| faces[0].binary_search_by(|f| f.total_cmp(x)).is_ok()).collect();
    let mut filled = vec![false; crossed.len()];
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            let mut previous: Option<bool> = None;
            for i in 0..dims[0] {
                let idx = index(i, j, k);
                if crossed[idx] {
                    previous = None;
                    continue;
                }
                let state = match previous {
                    Some(s) if !face_x[i] => s,
                    _ => inside(&Point3::new(mid(&planes[0], i), mid(&planes[1], j), mid(&planes[2], k))),
                };
                filled[idx] = state;
                previous = Some(state);
            }
        }
    }
    let outside = OutsideCells::new(planes.clone(), &crossed, &filled, hair);
    (OrthogonalSolid::from_grid(planes, filled), outside)
}

fn mid(planes: &[f64], i: usize) -> f64 {
    0.5 * (planes[i] + planes[i + 1])
}

/// Per axis: the bounds and the coordinate of every face perpendicular to the
/// axis, sorted, with coordinates closer than 1e-6 of the size merged (CAD
/// exports in single precision put one face at slightly different coordinates).
fn aligned_face_planes(surface: &TriangleMesh, scale: f64) -> [Vec<f64>; 3] {
    let aabb = surface.aabb();
    [0, 1, 2].map(|a| {
        let mut v = vec![aabb.mins[a], aabb.maxs[a]];
        for t in 0..surface.triangles.len() {
            let n = surface.area_normal(t);
            let len = n.norm();
            if len > 0.0 && n[a].abs() >= len * (1.0 - 1e-9) {
                v.push(surface.corners(t)[0][a]);
            }
        }
        v.sort_by(f64::total_cmp);
        v.dedup_by(|x, y| (*x - *y).abs() <= 1e-6 * scale);
        v
    })
}

/// The planes with every gap longer than `cell` split into equal parts.
fn refine(planes: &[f64], cell: f64) -> Vec<f64> {
    let mut out = vec![planes[0]];
    for w in planes.windows(2) {
        let parts = ((w[1] - w[0]) / cell).ceil().max(1.0) as usize;
        out.extend((1..=parts).map(|s| if s == parts { w[1] } else { w[0] + (w[1] - w[0]) * s as f64 / parts as f64 }));
    }
    out
}

/// The index of the interval of `planes` holding `x` (clamped to the grid).
fn interval_of(planes: &[f64], x: f64) -> usize {
    planes.partition_point(|&p| p <= x).saturating_sub(1).min(planes.len() - 2)
}

/// Whether a triangle and an axis-aligned box (centre, half extents) overlap,
/// by the separating-axis test (the box's three axes, the triangle's normal and
/// the nine edge cross products; Akenine-Möller's formulation).
pub fn triangle_overlaps_box(corners: &[Point3; 3], centre: &Point3, half: &Vec3) -> bool {
    let v = corners.map(|p| p - centre);
    let edges = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    let separated = |axis: Vec3| {
        let r = half.x * axis.x.abs() + half.y * axis.y.abs() + half.z * axis.z.abs();
        let p = v.map(|c| c.dot(&axis));
        let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        lo > r || hi < -r
    };
    for a in 0..3 {
        let lo = v[0][a].min(v[1][a]).min(v[2][a]);
        let hi = v[0][a].max(v[1][a]).max(v[2][a]);
        if lo > half[a] || hi < -half[a] {
            return false;
        }
    }
    if separated(edges[0].cross(&edges[1])) {
        return false;
    }
    for e in &edges {
        for axis in [Vec3::x(), Vec3::y(), Vec3::z()] {
            let c = e.cross(&axis);
            if c.norm_squared() > 0.0 && separated(c) {
                return false;
            }
        }
    }
    true
}
