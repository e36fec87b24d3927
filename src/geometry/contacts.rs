//! Contacts in the assembled pose, from the meshes themselves, by surface
//! proximity: where two roughly facing triangles (normals antiparallel within
//! [`CONTACT_ANGLE_TOLERANCE`]) overlap and their surfaces are at most the
//! contact tolerance apart, that region (clipped to the band of the
//! tolerance, so a facet tilted against its neighbour counts only where it is
//! close) is a contact patch with its area. Edges and corners that merely meet
//! give no area and so no contact. Curved surfaces give one patch per facet
//! pair, so a round peg in a round hole yields a ring of radial normals,
//! however the two tessellations are turned against each other.

use super::mesh::TriangleMesh;
use crate::math::{any_perpendicular, Point3, Vec3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};

/// Largest angle (radians) between a face normal and the reversed normal of the
/// face it rests on for the two to count as facing: 20 degrees, more than half
/// the facet angle of any curve tessellated with 9 or more sides (CAD exports
/// have 16 to 64); only the region within the tolerance band counts.
pub const CONTACT_ANGLE_TOLERANCE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Patches whose normals lie within this angle (radians) are one distinct
/// contact normal: 2 degrees, finer than any tessellation we expect of a curve.
pub const NORMAL_CLUSTER_ANGLE: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// One planar contact between a face of a part and a face of an obstacle, world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPatch {
    /// Unit normal pointing from the obstacle into the part.
    pub normal: Vec3,
    /// Overlap area, m^2.
    pub area: f64,
    /// The overlap polygon's corners (on the obstacle's face).
    pub polygon: Vec<Point3>,
}

/// All patches that share one direction.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactNormal {
    /// Area-weighted mean unit normal, from the obstacle into the part.
    pub normal: Vec3,
    /// Total area, m^2.
    pub area: f64,
    /// Corners of every patch in the cluster.
    pub points: Vec<Point3>,
}

/// Contact patches of `part` against `obstacle`, both meshes in world coordinates.
/// `tolerance` (m) is the largest gap (and the largest overlap) that still counts as touching.
pub fn mesh_contacts(part: &TriangleMesh, obstacle: &TriangleMesh, tolerance: f64) -> Vec<ContactPatch> {
    let min_cos = CONTACT_ANGLE_TOLERANCE.cos();
    let triangle_box = |m: &TriangleMesh, t: usize| Aabb::from_points(m.corners(t)).loosened(tolerance);
    if !part.aabb().loosened(tolerance).intersects(&obstacle.aabb()) {
        return Vec::new();
    }
    // Broad phase: a BVH over the obstacle's triangles near the part.
    let near_part = part.aabb().loosened(2.0 * tolerance);
    let obstacle_boxes: Vec<(usize, Aabb)> = (0..obstacle.triangles.len()).map(|t| (t, triangle_box(obstacle, t))).filter(|(_, b)| b.intersects(&near_part)).collect();
    if obstacle_boxes.is_empty() {
        return Vec::new();
    }
    let near_obstacle = obstacle_boxes.iter().map(|b| b.1).reduce(|a, b| a.merged(&b)).unwrap_or(near_part);
    // parry's BVH wants leaf ids 0..n: ids here are positions in `obstacle_boxes`.
    let bvh = Bvh::from_iter(BvhBuildStrategy::Binned, obstacle_boxes.iter().map(|b| b.1).enumerate());
    let mut patches = Vec::new();
    for a in 0..part.triangles.len() {
        let na = part.area_normal(a);
        if na.norm() == 0.0 {
            continue;
        }
        let na = na.normalize();
        let box_a = triangle_box(part, a);
        if !box_a.intersects(&near_obstacle) {
            continue;
        }
        let mut candidates: Vec<usize> = bvh.intersect_aabb(&box_a).map(|k| obstacle_boxes[k as usize].0).collect();
        candidates.sort_unstable(); // deterministic patch order
        for b in candidates {
            let nb = obstacle.area_normal(b);
            if nb.norm() == 0.0 {
                continue;
            }
            let nb = nb.normalize();
            if -na.dot(&nb) < min_cos {
                continue;
            }
            if let Some(patch) = facing_overlap(&part.corners(a), &na, &obstacle.corners(b), &nb, tolerance) {
                patches.push(patch);
            }
        }
    }
    patches
}

/// The overlap of part triangle `ta` (normal `na`) and obstacle triangle `tb`
/// (normal `nb`), measured in `tb`'s plane, clipped to where the gap along `nb`
/// between the two planes is within `tolerance` either way.
fn facing_overlap(ta: &[Point3; 3], na: &Vec3, tb: &[Point3; 3], nb: &Vec3, tolerance: f64) -> Option<ContactPatch> {
    let u = any_perpendicular(nb);
    let v = nb.cross(&u);
    let origin = tb[0];
    let to_2d = |p: &Point3| [(p - origin).dot(&u), (p - origin).dot(&v)];
    let clip: Vec<[f64; 2]> = tb.iter().map(to_2d).collect(); // counter-clockwise about nb
    // ta faces the other way: reverse it so both polygons wind counter-clockwise.
    let subject: Vec<[f64; 2]> = ta.iter().rev().map(to_2d).collect();
    let overlap = clip_convex(&subject, &clip);
    if overlap.len() < 3 {
        return None;
    }
    // The gap at a point q of tb's plane, the distance along nb to ta's plane, is
    // affine in q: gap(q) = g0 + gu q_u + gv q_v. Keep -tolerance <= gap <= tolerance.
    let denom = na.dot(nb);
    let gap = |q: [f64; 2]| (ta[0] - (origin + u * q[0] + v * q[1])).dot(na) / denom;
    let g0 = gap([0.0, 0.0]);
    let (gu, gv) = (gap([1.0, 0.0]) - g0, gap([0.0, 1.0]) - g0);
    let below = clip_affine(&overlap, |q| tolerance - (g0 + gu * q[0] + gv * q[1]));
    let band = clip_affine(&below, |q| tolerance + (g0 + gu * q[0] + gv * q[1]));
    if band.len() < 3 {
        return None;
    }
    let area = polygon_area(&band);
    if area <= 1e-6 * tolerance * tolerance {
        return None;
    }
    let polygon = band.iter().map(|q| origin + u * q[0] + v * q[1]).collect();
    Some(ContactPatch { normal: (nb - na).normalize(), area, polygon })
}

/// Clips a convex polygon to the half-plane where the affine `keep` is >= 0.
fn clip_affine(polygon: &[[f64; 2]], keep: impl Fn([f64; 2]) -> f64) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(polygon.len() + 1);
    for j in 0..polygon.len() {
        let (p, q) = (polygon[j], polygon[(j + 1) % polygon.len()]);
        let (sp, sq) = (keep(p), keep(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            let t = sp / (sp - sq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

/// Sutherland-Hodgman clipping of a convex polygon by a convex, counter-clockwise one.
fn clip_convex(subject: &[[f64; 2]], clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut output = subject.to_vec();
    for i in 0..clip.len() {
        if output.is_empty() {
            break;
        }
        let (a, b) = (clip[i], clip[(i + 1) % clip.len()]);
        output = clip_affine(&output, |p| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]));
    }
    output
}

fn polygon_area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    0.5 * (0..n).map(|i| polygon[i][0] * polygon[(i + 1) % n][1] - polygon[(i + 1) % n][0] * polygon[i][1]).sum::<f64>()
}

/// Contact patches of `part` (world mesh) resting on the table plane z = `height`.
pub fn table_contacts(part: &TriangleMesh, height: f64, tolerance: f64) -> Vec<ContactPatch> {
    let min_cos = CONTACT_ANGLE_TOLERANCE.cos();
    (0..part.triangles.len())
        .filter_map(|t| {
            let n = part.area_normal(t);
            let corners = part.corners(t);
            let down = n.norm() > 0.0 && -n.normalize().z >= min_cos;
            let on_table = corners.iter().all(|p| (p.z - height).abs() <= tolerance);
            (down && on_table).then(|| ContactPatch {
                normal: Vec3::z(),
                area: 0.5 * n.z.abs(),
                polygon: corners.iter().map(|p| Point3::new(p.x, p.y, height)).collect(),
            })
        })
        .collect()
}

/// Groups patches into distinct normals: greedily, largest area first, a patch
/// joins the first cluster whose normal lies within [`NORMAL_CLUSTER_ANGLE`].
/// Deterministic: ties in area are broken by the normal's components.
pub fn cluster_normals(patches: &[ContactPatch]) -> Vec<ContactNormal> {
    let mut order: Vec<&ContactPatch> = patches.iter().collect();
    order.sort_by(|a, b| {
        b.area
            .total_cmp(&a.area)
            .then(a.normal.x.total_cmp(&b.normal.x))
            .then(a.normal.y.total_cmp(&b.normal.y))
            .then(a.normal.z.total_cmp(&b.normal.z))
    });
    let min_cos = NORMAL_CLUSTER_ANGLE.cos();
    let mut clusters: Vec<(Vec3, ContactNormal)> = Vec::new();
    for patch in order {
        match clusters.iter_mut().find(|(_, c)| c.normal.dot(&patch.normal) >= min_cos) {
            Some((sum, cluster)) => {
                *sum += patch.normal * patch.area;
                cluster.area += patch.area;
                cluster.points.extend(patch.polygon.iter().copied());
            }
            None => clusters.push((
                patch.normal * patch.area,
                ContactNormal { normal: patch.normal, area: patch.area, points: patch.polygon.clone() },
            )),
        }
    }
    clusters
        .into_iter()
        .map(|(sum, mut cluster)| {
            cluster.normal = sum.normalize();
            cluster
        })
        .collect()
}
