//! Stability of the part placed at a step: its support region (contacts with
//! the table and with placed parts whose normal points upwards) projected on the
//! horizontal plane, against its true centre of mass.

use crate::geometry::contacts::ContactNormal;
use crate::geometry::planar::{convex_hull_2d, nearest_boundary_point, signed_distance_inside};
use crate::math::{Point3, Vec3};

/// A centre of mass closer than this to the support boundary (m) is on it:
/// unstable. Keeps numerical noise from passing a balanced edge as stable.
pub const BOUNDARY_EPSILON: f64 = 1e-6;

/// The stability quality and, when 0, why.
#[derive(Debug, Clone, PartialEq)]
pub struct Stability {
    /// Tipping angle in radians: the angle between the vertical and the vector
    /// from the nearest support-boundary point p_b to the centre of mass. 0 when unstable.
    pub angle: f64,
    /// Why the part is unstable.
    pub failure: Option<String>,
}

/// Evaluates stability from the supporting contact normals (from the obstacle
/// into the part, world frame). A normal supports when it is within
/// `support_angle` (radians) of +z. `com` is the world centre of mass.
///
/// When those supports do not hold it, contacts that face upwards more
/// steeply (the faces of a wedge, a conical seat, the V of a snap fit's
/// catch) may: the part counts as wedged, and stable, when non-negative
/// normal forces at their points balance its weight, force and torque,
/// without friction ([`wedged_support`]); its tipping angle is then measured
/// on the points that carry the load.
pub fn stability<'a>(supports: impl IntoIterator<Item = &'a ContactNormal>, com: &Point3, support_angle: f64) -> Stability {
    let supports: Vec<&ContactNormal> = supports.into_iter().collect();
    let min_cos = support_angle.cos();
    let points: Vec<Point3> = supports.iter().filter(|n| n.normal.dot(&Vec3::z()) >= min_cos).flat_map(|n| n.points.iter().copied()).collect();
    let from_below = if points.is_empty() {
        Stability { angle: 0.0, failure: Some("unstable: nothing supports it from below".into()) }
    } else {
        tipping(&points, com)
    };
    if from_below.failure.is_none() {
        return from_below;
    }
    // Wedged, and standing on the points that carry it; else the paper's reason.
    match wedged_support(&supports, com).map(|load| tipping(&load, com)) {
        Some(wedged) if wedged.failure.is_none() => wedged,
        _ => from_below,
    }
}

/// The points of the upward-facing contacts (normal above horizontal by more
/// than 3 degrees) that carry the part's weight without friction, when
/// non-negative normal forces there balance it (residual below 1e-6 of the
/// weight, force and torque about the centre of mass); `None` when they
/// cannot.
pub fn wedged_support(supports: &[&ContactNormal], com: &Point3) -> Option<Vec<Point3>> {
    let upward = 3f64.to_radians().sin();
    let contacts: Vec<(Point3, Vec3)> = supports.iter().filter(|n| n.normal.z > upward).flat_map(|n| n.points.iter().map(move |p| (*p, n.normal))).collect();
    if contacts.is_empty() {
        return None;
    }
    // Lever arms in units of the contacts' extent, so that torque rows weigh like force rows.
    let scale = contacts.iter().map(|(p, _)| (p - com).norm()).fold(1e-9, f64::max);
    let columns: Vec<[f64; 6]> = contacts
        .iter()
        .map(|(p, n)| {
            let t = ((p - com) / scale).cross(n);
            [n.x, n.y, n.z, t.x, t.y, t.z]
        })
        .collect();
    let (forces, residual) = crate::math::nnls::nnls(&columns, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    if residual > 1e-6 {
        return None;
    }
    Some(contacts.iter().zip(&forces).filter(|(_, &f)| f > 1e-9).map(|((p, _), _)| *p).collect())
}

/// The paper's tipping angle of a part on support `points` (world), or why it tips.
fn tipping(points: &[Point3], com: &Point3) -> Stability {
    let planar: Vec<[f64; 2]> = points.iter().map(|p| [p.x, p.y]).collect();
    let hull = convex_hull_2d(&planar);
    let q = [com.x, com.y];
    let inside = signed_distance_inside(&hull, &q);
    if inside <= BOUNDARY_EPSILON {
        let reason = if hull.len() < 3 {
            format!("unstable: the support is a {} (no area); the centre of mass is {:.1} mm from it", if hull.len() == 1 { "point" } else { "line" }, -inside * 1e3)
        } else if inside >= -BOUNDARY_EPSILON {
            "unstable: the centre of mass is on the edge of the support polygon".to_string()
        } else {
            format!("unstable: centre of mass outside the support polygon by {:.1} mm", -inside * 1e3)
        };
        return Stability { angle: 0.0, failure: Some(reason) };
    }
    let (pb, _) = nearest_boundary_point(&hull, &q);
    let height = boundary_height(&hull, points, &pb);
    let horizontal = inside;
    let vertical = com.z - height;
    let angle = horizontal.atan2(vertical.max(0.0));
    Stability { angle, failure: None }
}

/// The height of boundary point `pb`: interpolated along its hull edge between
/// the highest support points above the edge's two corners (the paper's 3-D boundary).
fn boundary_height(hull: &[[f64; 2]], points: &[Point3], pb: &[f64; 2]) -> f64 {
    let corner_height = |c: &[f64; 2]| {
        points
            .iter()
            .filter(|p| (p.x - c[0]).abs() < 1e-9 && (p.y - c[1]).abs() < 1e-9)
            .map(|p| p.z)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 { (((pb[0] - a[0]) * dx + (pb[1] - a[1]) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let d = (a[0] + t * dx - pb[0]).hypot(a[1] + t * dy - pb[1]);
        if d < best.0 {
            let (ha, hb) = (corner_height(&a), corner_height(&b));
            best = (d, ha + t * (hb - ha));
        }
    }
    best.1
}
