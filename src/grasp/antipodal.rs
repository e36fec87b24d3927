//! Antipodal grasp axes of a solid in its own frame: area-uniform surface
//! samples, a ray along each sample's inward normal to the opposite surface,
//! the friction-cone test at both contacts, the stroke limit, and merging of
//! near-duplicate axes.

use crate::geometry::Solid;
use crate::math::{angle_between, Point3, Vec3};
use crate::random::Rng;
use parry3d_f64::query::{Ray, RayCast};

/// Axes closer than this (centres, m) ...
pub const MERGE_DISTANCE: f64 = 0.004;
/// ... and more parallel than this (radians) are one axis: 10 degrees.
pub const MERGE_ANGLE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Most surface samples drawn on one solid, whatever its area and the sample
/// density: a huge part must not ask for billions of rays.
pub const MAX_SURFACE_SAMPLES: usize = 200_000;
/// Fewest surface samples drawn on one solid: a small part must not get a
/// handful (the duct's 32 x 23 x 40 mm bolts got 18 at 0.7 per cm^2, and
/// which of the mirror-image bolts kept an accessible grasp came down to
/// where those few fell).
pub const MIN_SURFACE_SAMPLES: usize = 64;

/// A force-closure contact pair.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspAxis {
    /// First contact (the sample) and second contact (where the ray left the solid).
    pub contacts: [Point3; 2],
    /// Outward surface normals at the two contacts.
    pub normals: [Vec3; 2],
    /// Unit axis from contact 0 to contact 1 (the closing axis).
    pub axis: Vec3,
    /// Distance between the contacts, m.
    pub width: f64,
    /// atan(mu) minus the larger angle between a contact force and the axis, radians (>= 0).
    pub friction_margin: f64,
}

impl GraspAxis {
    /// Midpoint between the contacts.
    pub fn center(&self) -> Point3 {
        Point3::from((self.contacts[0].coords + self.contacts[1].coords) / 2.0)
    }
}

/// Counts of what the sampler found and rejected.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AxisStats {
    /// Surface samples drawn.
    pub samples: usize,
    /// Samples whose ray found no opposite surface.
    pub no_opposite: usize,
    /// Pairs outside the friction cone.
    pub outside_friction_cone: usize,
    /// Pairs too wide for the stroke or narrower than the minimum width.
    pub width_out_of_range: usize,
    /// Force-closure pairs merged into an earlier axis.
    pub merged: usize,
    /// Distinct axes kept.
    pub axes: usize,
}

/// Parameters of axis sampling.
#[derive(Debug, Clone, Copy)]
pub struct AxisParams {
    /// Surface samples per cm^2.
    pub density: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Widths allowed, m.
    pub min_width: f64,
    /// Widths allowed, m.
    pub max_width: f64,
    /// Random seed.
    pub seed: u64,
}

/// Area-uniform random points on the surface and their triangle's outward
/// normal: `density_per_cm2` of them per cm^2, at least
/// [`MIN_SURFACE_SAMPLES`] and at most [`MAX_SURFACE_SAMPLES`].
pub fn surface_samples(solid: &Solid, density_per_cm2: f64, rng: &mut Rng) -> Vec<(Point3, Vec3)> {
    let mesh = &solid.surface;
    let areas: Vec<f64> = (0..mesh.triangles.len()).map(|t| mesh.area(t)).collect();
    let total: f64 = areas.iter().sum();
    let cumulative: Vec<f64> = areas.iter().scan(0.0, |acc, a| { *acc += a; Some(*acc) }).collect();
    let count = (total * 1e4 * density_per_cm2).round().clamp(MIN_SURFACE_SAMPLES as f64, MAX_SURFACE_SAMPLES as f64) as usize;
    (0..count)
        .map(|_| {
            let target = rng.uniform() * total;
            let t = cumulative.partition_point(|c| *c < target).min(areas.len() - 1);
            let [a, b, c] = mesh.corners(t);
            let (r1, r2) = (rng.uniform().sqrt(), rng.uniform());
            let p = a + (b - a) * (r1 * (1.0 - r2)) + (c - a) * (r1 * r2);
            (p, mesh.area_normal(t).normalize())
        })
        .collect()
}

/// Force-closure axes of `solid`, merged, best friction margin first.
pub fn grasp_axes(solid: &Solid, params: &AxisParams) -> (Vec<GraspAxis>, AxisStats) {
    let mut rng = Rng::new(params.seed);
    let samples = surface_samples(solid, params.density, &mut rng);
    let mut stats = AxisStats { samples: samples.len(), ..Default::default() };
    let cone = params.friction.atan();
    let diagonal = solid.aabb.extents().norm();
    let mut candidates = Vec::new();
    for (p, n) in samples {
        let start = p - n * (1e-9 * diagonal);
        let ray = Ray::new(start, -n);
        // Every surface the closing line leaves the solid through within the
        // stroke is an opposite contact: across the wall, and across a tube or
        // a shell to its far wall.
        let exits = exits_along(solid, &ray, 2.0 * diagonal);
        if exits.is_empty() {
            stats.no_opposite += 1;
            continue;
        }
        for (toi, nq) in exits {
            let q = ray.point_at(toi);
            let axis = -n;
            let width = (q - p).norm();
            let worst = angle_between(&nq, &axis).max(angle_between(&-n, &axis));
            if worst > cone {
                stats.outside_friction_cone += 1;
                continue;
            }
            if width < params.min_width || width > params.max_width {
                stats.width_out_of_range += 1;
                continue;
            }
            candidates.push(GraspAxis { contacts: [p, q], normals: [n, nq], axis, width, friction_margin: cone - worst });
        }
    }
    // Deterministic merge: best margin first, then by position.
    candidates.sort_by(|a, b| {
        b.friction_margin
            .total_cmp(&a.friction_margin)
            .then_with(|| a.center().x.total_cmp(&b.center().x))
            .then_with(|| a.center().y.total_cmp(&b.center().y))
            .then_with(|| a.center().z.total_cmp(&b.center().z))
    });
    let min_cos = MERGE_ANGLE.cos();
    let mut kept: Vec<GraspAxis> = Vec::new();
    for c in candidates {
        let duplicate = kept.iter().any(|k| (k.center() - c.center()).norm() < MERGE_DISTANCE && k.axis.dot(&c.axis).abs() > min_cos);
        if duplicate {
            stats.merged += 1;
        } else {
            kept.push(c);
        }
    }
    stats.axes = kept.len();
    (kept, stats)
}

/// Where `ray` (unit direction) leaves the solid within `length`: distance and
/// the outward normal there (pointing along the ray), nearest first.
fn exits_along(solid: &Solid, ray: &Ray, length: f64) -> Vec<(f64, Vec3)> {
    let mesh = &solid.query_mesh;
    let mut exits: Vec<(f64, Vec3)> = mesh
        .bvh()
        .leaves(|node| node.cast_ray(ray, length) <= length)
        .filter_map(|t| {
            let hit = mesh.triangle(t).cast_local_ray_and_get_normal(ray, length, false)?;
            let normal = solid.surface.area_normal(t as usize); // the BVH's leaves are the surface's triangles
            (normal.norm() > 0.0 && normal.dot(&ray.dir) > 0.0).then(|| (hit.time_of_impact, normal.normalize()))
        })
        .collect();
    exits.sort_by(|a, b| a.0.total_cmp(&b.0));
    // A ray through an edge or corner hits each triangle there: one exit each.
    exits.dedup_by(|b, a| (b.0 - a.0).abs() <= 1e-9 * (1.0 + a.0.abs()) && a.1.dot(&b.1) > 0.999);
    exits
}
