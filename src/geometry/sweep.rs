//! Swept-volume checks for straight translations.
//!
//! Between two orthogonal solids the check runs on their exact boxes: the
//! signed distance between two convex shapes, one translating along a line, is
//! a convex function of the travelled distance (the signed distance from a
//! moving point to their Minkowski difference), so its minimum over the path is
//! found exactly by golden-section search.
//!
//! Any other pair is checked on the triangle meshes themselves (convex pieces
//! would fill holes): see [`mesh_sweep`]. In both, "touching" is a penetration of
//! at most the tolerance, so a part may slide along a face it rests on.

use super::proximity::{crossings, depth_inside_within};
use super::solid::{ConvexPiece, Decomposition, Solid};
use crate::math::{Point3, Pose, Vec3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::query;

/// What a sweep ran into.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Obstacle {
    /// The table plane.
    Table,
    /// The obstacle at this index in the list given.
    Solid(usize),
}

/// The first (deepest) collision along a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepHit {
    /// What was hit.
    pub obstacle: Obstacle,
    /// Penetration depth at the worst point of the path, m.
    pub depth: f64,
    /// Distance from the path's start (the goal) where the penetration is deepest, m.
    pub at: f64,
}

/// Checks the translation of `part` from `goal` to `goal + length * direction`
/// (direction a unit vector, world frame) against the table plane z =
/// `table_height` (if any) and `obstacles` (solids at world poses). Penetrations
/// up to `tolerance` count as touching. Returns the deepest hit, if any.
pub fn sweep(
    part: &Solid,
    goal: &Pose,
    direction: &Vec3,
    length: f64,
    obstacles: &[(&Solid, Pose)],
    table_height: Option<f64>,
    tolerance: f64,
) -> Option<SweepHit> {
    let table = table_height.and_then(|height| sweep_table(part, goal, direction, length, height, tolerance));
    let solids = obstacles.iter().enumerate().filter_map(|(index, (solid, pose))| {
        sweep_pair(part, goal, direction, length, solid, pose, tolerance).map(|(depth, at)| SweepHit { obstacle: Obstacle::Solid(index), depth, at })
    });
    deepest(table.into_iter().chain(solids))
}

/// The deepest of some hits (the first of equals).
pub fn deepest(hits: impl IntoIterator<Item = SweepHit>) -> Option<SweepHit> {
    hits.into_iter().fold(None, |worst: Option<SweepHit>, hit| if worst.is_none_or(|w| hit.depth > w.depth) { Some(hit) } else { worst })
}

/// The table part of [`sweep`]: the deepest the part goes below the plane z =
/// `height` beyond `tolerance`.
pub fn sweep_table(part: &Solid, goal: &Pose, direction: &Vec3, length: f64, height: f64, tolerance: f64) -> Option<SweepHit> {
    let end = Pose::from_parts((goal.translation.vector + direction * length).into(), goal.rotation);
    // The lowest vertex height is concave along the line: its minimum is at an end.
    let mut worst: Option<SweepHit> = None;
    for (at, pose) in [(0.0, goal), (length, &end)] {
        let lowest = part.surface.vertices.iter().map(|p| (pose * p).z).fold(f64::INFINITY, f64::min);
        if lowest < height - tolerance && worst.is_none_or(|w| height - lowest > w.depth) {
            worst = Some(SweepHit { obstacle: Obstacle::Table, depth: height - lowest, at });
        }
    }
    worst
}

/// One obstacle of [`sweep`]: the deepest penetration beyond `tolerance`
/// (depth, distance from the goal), on exact boxes when both solids are
/// orthogonal solids, on the meshes otherwise.
pub fn sweep_pair(part: &Solid, goal: &Pose, direction: &Vec3, length: f64, solid: &Solid, pose: &Pose, tolerance: f64) -> Option<(f64, f64)> {
    let end = Pose::from_parts((goal.translation.vector + direction * length).into(), goal.rotation);
    let swept_box = part.world_aabb(goal).merged(&part.world_aabb(&end)).loosened(tolerance);
    if !swept_box.intersects(&solid.world_aabb(pose)) {
        return None;
    }
    if part.decomposition != Decomposition::ExactBoxes || solid.decomposition != Decomposition::ExactBoxes {
        return mesh_sweep(part, goal, direction, length, solid, pose, tolerance);
    }
    let mut worst: Option<(f64, f64)> = None;
    for mine in &part.pieces {
        let mine_box = mine.aabb.transform_by(goal).merged(&mine.aabb.transform_by(&end)).loosened(tolerance);
        for theirs in &solid.pieces {
            let theirs_pose = pose * theirs.local;
            if !mine_box.intersects(&theirs.aabb.transform_by(pose)) {
                continue;
            }
            let (at, distance) = minimum_distance_along(mine, goal, direction, length, theirs, &theirs_pose);
            if distance < -tolerance && worst.is_none_or(|w| -distance > w.0) {
                worst = Some((-distance, at));
            }
        }
    }
    worst
}

/// The deepest penetration (depth, distance along the path) beyond `tolerance`
/// of `part` translated from `start` along `direction` for `length` into the
/// fixed `obstacle`, on their meshes.
///
/// Points of each surface ([`triangle_samples`] of every triangle at
/// [`sample_spacing`]) travel along straight lines
/// relative to the other solid: the part's forwards, the obstacle's backwards.
/// Each line is cut where it crosses the other's surface; on every piece that
/// lies inside, the depth (distance to the surface, 1-Lipschitz along the line)
/// is bounded by branch and bound to 5 % of the tolerance. A penetration is
/// found when some point of either surface goes deeper than the tolerance, so
/// an overlap is missed only where both solids' features that cause it are
/// narrower than the sample spacing.
pub fn mesh_sweep(part: &Solid, start: &Pose, direction: &Vec3, length: f64, obstacle: &Solid, obstacle_pose: &Pose, tolerance: f64) -> Option<(f64, f64)> {
    let forwards = points_through(part, start, direction, length, obstacle, obstacle_pose, tolerance);
    let backwards = points_through(obstacle, obstacle_pose, &-direction, length, part, start, tolerance);
    match (forwards, backwards) {
        (Some(a), Some(b)) => Some(if a.0 >= b.0 { a } else { b }),
        (a, b) => a.or(b),
    }
}

/// Sample spacing on a surface for the mesh sweep: the tolerance, but at least
/// 1/400 of the solid's largest extent (bounds the work on large parts).
pub fn sample_spacing(solid: &Solid, tolerance: f64) -> f64 {
    tolerance.max(solid.aabb.extents().max() / 400.0)
}

/// The deepest point of `moving`'s surface (at `start`, translated along
/// `direction` up to `length`) inside `fixed`, when deeper than `tolerance`.
fn points_through(moving: &Solid, start: &Pose, direction: &Vec3, length: f64, fixed: &Solid, fixed_pose: &Pose, tolerance: f64) -> Option<(f64, f64)> {
    // Everything in the fixed solid's frame.
    let to_fixed = fixed_pose.inv_mul(start);
    let d = fixed_pose.rotation.inverse() * direction;
    let reach = fixed.aabb.loosened(tolerance);
    let spacing = sample_spacing(moving, tolerance);
    let resolution = 0.05 * tolerance;
    let shallow = 0.01 * tolerance;
    // Rounding in a crossing's place and in a depth, far above f64's and far
    // below any depth that matters: bounds on distances carry it.
    let slack = 1e-9 * (fixed.aabb.extents().max() + length);
    let mesh = &moving.surface;
    let mut deepest: Option<(f64, f64)> = None;
    let mut floor = tolerance;
    for t in 0..mesh.triangles.len() {
        let corners = mesh.corners(t).map(|p| to_fixed * p);
        let swept = Aabb::from_points(corners.iter().copied().chain(corners.iter().map(|p| p + d * length))).loosened(tolerance);
        if !swept.intersects(&reach) || fixed.query_mesh.bvh().intersect_aabb(&swept).next().is_none() {
            continue;
        }
        for p in triangle_samples(&corners, spacing) {
            // The depth at s along the line, given a bound on the distance to the surface there.
            let depth_at = |s: f64, bound: f64| depth_inside_within(fixed, &(p + d * s), bound);
            let mut cuts = vec![0.0];
            cuts.extend(crossings(fixed, &p, &d, length).into_iter().filter(|&s| s > 0.0 && s < length));
            cuts.push(length);
            let last = cuts.len() - 1;
            // A bound on the distance to the surface at s in window w: the inner
            // cuts are crossings, points on the surface (up to rounding: `slack`).
            let bound_in = |w: usize, s: f64| {
                let before = if w > 0 { s - cuts[w] } else { f64::INFINITY };
                let after = if w + 1 < last { cuts[w + 1] - s } else { f64::INFINITY };
                before.min(after) + slack
            };
            // Depths at the cuts, computed when first needed. A crossing's depth is
            // at most its distance to the triangle crossed (rounding, far below
            // `shallow`), so the test for a window outside needs no query there.
            let mut at_cut: Vec<Option<f64>> = vec![None; cuts.len()];
            for w in 0..last {
                let (a, b) = (cuts[w], cuts[w + 1]);
                // Between two crossings the point is wholly inside or outside.
                if b - a <= 2.0 * floor && a > 0.0 && b < length {
                    continue; // both ends on the surface: no point deeper than half the chord
                }
                // Outside, or sliding along a face: shallow at both ends and in the
                // middle. Between crossings the point cannot go deeper without a
                // crossing of another face, which would have cut the window.
                let mut depth_of = |c: usize| *at_cut[c].get_or_insert_with(|| depth_at(cuts[c], if c == 0 { bound_in(0, 0.0) } else { bound_in(c - 1, cuts[c]) }));
                let shallow_end = |c: usize, depth_of: &mut dyn FnMut(usize) -> f64| (c != 0 && c != last) || depth_of(c) <= shallow;
                let m = 0.5 * (a + b);
                if shallow_end(w, &mut depth_of) && shallow_end(w + 1, &mut depth_of) && depth_at(m, bound_in(w, m)) <= shallow {
                    continue;
                }
                let (fa, fb) = (depth_of(w), depth_of(w + 1));
                if let Some(found) = deepest_on(&depth_at, a, fa, b, fb, floor, resolution, slack) {
                    floor = found.0;
                    deepest = Some(found);
                }
            }
        }
    }
    deepest
}

/// The largest value above `floor` of a 1-Lipschitz function on [a, b], given
/// its ends, by branch and bound (intervals shorter than `resolution` are not
/// split): (value, where). `f` takes a bound on the distance to the surface
/// at its argument, which the ends' values give inside the solid (plus
/// `slack`; see [`depth_inside_within`]: a wrong bound costs time, not the
/// answer).
#[allow(clippy::too_many_arguments)]
fn deepest_on(f: &dyn Fn(f64, f64) -> f64, a: f64, fa: f64, b: f64, fb: f64, floor: f64, resolution: f64, slack: f64) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    let mut level = floor;
    for (v, s) in [(fa, a), (fb, b)] {
        if v > level {
            level = v;
            best = Some((v, s));
        }
    }
    let mut stack = vec![(a, fa, b, fb)];
    while let Some((a, fa, b, fb)) = stack.pop() {
        if 0.5 * (fa + fb + (b - a)) <= level || b - a < resolution {
            continue;
        }
        let m = 0.5 * (a + b);
        let fm = f(m, (fa + (m - a)).min(fb + (b - m)) + slack);
        if fm > level {
            level = fm;
            best = Some((fm, m));
        }
        stack.push((a, fa, m, fm));
        stack.push((m, fm, b, fb));
    }
    best
}

/// Points on a triangle such that every point of it lies within `spacing` of
/// one: its corners and the midpoints made by splitting it at its longest edge
/// until no edge is longer than `spacing`. Slivers get few points, unlike a
/// lattice over the corners. At most about a million points per triangle (a
/// bound on the work for absurd spacings; at the spacings used here a triangle
/// would have to be kilometres long to reach it).
pub fn triangle_samples(corners: &[Point3; 3], spacing: f64) -> Vec<Point3> {
    let mut points = corners.to_vec();
    let mut stack = vec![*corners];
    while let Some([a, b, c]) = stack.pop() {
        let edges = [((b - a).norm(), 0), ((c - b).norm(), 1), ((a - c).norm(), 2)];
        let (longest, k) = edges.into_iter().fold((0.0, 0), |m, e| if e.0 > m.0 { e } else { m });
        if longest <= spacing || points.len() > 1_000_000 {
            continue;
        }
        let [p, q, r] = [[a, b, c], [b, c, a], [c, a, b]][k];
        let m = Point3::from((p.coords + q.coords) * 0.5);
        points.push(m);
        stack.push([p, m, r]);
        stack.push([m, q, r]);
    }
    points
}

/// Golden-section minimum of the signed distance between `piece` (of a part at
/// `start` moved by s * direction, s in [0, length]) and a fixed convex shape.
fn minimum_distance_along(piece: &ConvexPiece, start: &Pose, direction: &Vec3, length: f64, other: &ConvexPiece, other_pose: &Pose) -> (f64, f64) {
    let signed_distance = |s: f64| {
        let pose = Pose::from_parts((start.translation.vector + direction * s).into(), start.rotation) * piece.local;
        signed_distance(&pose, piece, other_pose, other)
    };
    const RESOLUTION: f64 = 1e-5; // m along the path
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (0.0, length);
    let mut x1 = hi - ratio * (hi - lo);
    let mut x2 = lo + ratio * (hi - lo);
    let (mut f1, mut f2) = (signed_distance(x1), signed_distance(x2));
    while hi - lo > RESOLUTION {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - ratio * (hi - lo);
            f1 = signed_distance(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + ratio * (hi - lo);
            f2 = signed_distance(x2);
        }
    }
    let candidates = [(0.0, signed_distance(0.0)), (length, signed_distance(length)), (x1, f1), (x2, f2)];
    candidates.into_iter().fold((0.0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best })
}

/// Signed distance between two convex pieces at world poses: negative is the
/// penetration depth.
pub fn signed_distance(pose_a: &Pose, a: &ConvexPiece, pose_b: &Pose, b: &ConvexPiece) -> f64 {
    match query::contact(pose_a, a.shape.as_ref(), pose_b, b.shape.as_ref(), f64::MAX) {
        Ok(Some(contact)) => contact.dist,
        _ => f64::INFINITY,
    }
}

/// The world-frame bounding box of a piece of a solid at `pose`.
pub fn piece_aabb(piece: &ConvexPiece, pose: &Pose) -> Aabb {
    piece.aabb.transform_by(pose)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::proximity::depth_inside;

    /// [`points_through`] as it was before its shortcuts (every window's ends
    /// and middle projected on the mesh, no outside cells): the reference the
    /// fast version must match exactly.
    fn reference_points_through(moving: &Solid, start: &Pose, direction: &Vec3, length: f64, fixed: &Solid, fixed_pose: &Pose, tolerance: f64) -> Option<(f64, f64)> {
        let mut fixed = fixed.clone();
        fixed.outside = None;
        let fixed = &fixed;
        let to_fixed = fixed_pose.inv_mul(start);
        let d = fixed_pose.rotation.inverse() * direction;
        let reach = fixed.aabb.loosened(tolerance);
        let spacing = sample_spacing(moving, tolerance);
        let (resolution, shallow) = (0.05 * tolerance, 0.01 * tolerance);
        let mut deepest: Option<(f64, f64)> = None;
        let mut floor = tolerance;
        for t in 0..moving.surface.triangles.len() {
            let corners = moving.surface.corners(t).map(|p| to_fixed * p);
            let swept = Aabb::from_points(corners.iter().copied().chain(corners.iter().map(|p| p + d * length))).loosened(tolerance);
            if !swept.intersects(&reach) || fixed.query_mesh.bvh().intersect_aabb(&swept).next().is_none() {
                continue;
            }
            for p in triangle_samples(&corners, spacing) {
                let depth_at = |s: f64| depth_inside(fixed, &(p + d * s));
                let unbounded = |s: f64, _: f64| depth_at(s);
                let mut cuts = vec![0.0];
                cuts.extend(crossings(fixed, &p, &d, length).into_iter().filter(|&s| s > 0.0 && s < length));
                cuts.push(length);
                for w in cuts.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    if b - a <= 2.0 * floor && a > 0.0 && b < length {
                        continue;
                    }
                    let (fa, fb) = (depth_at(a), depth_at(b));
                    if fa <= shallow && fb <= shallow && depth_at(0.5 * (a + b)) <= shallow {
                        continue;
                    }
                    if let Some(found) = deepest_on(&unbounded, a, fa, b, fb, floor, resolution, 0.0) {
                        floor = found.0;
                        deepest = Some(found);
                    }
                }
            }
        }
        deepest
    }

    /// A real assembly's parts (scenes/realcad/<assembly>/<file>.obj, in
    /// centimetres, all at their assembled poses), built as its scene builds
    /// them: cells of the inner boxes within the contact tolerance.
    fn real_parts(assembly: &str, files: &[&str], tolerance: f64) -> Vec<Solid> {
        let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/realcad").join(assembly);
        files
            .iter()
            .map(|f| {
                let mesh = crate::geometry::io::read_mesh(&folder.join(format!("{f}.obj"))).expect("the mesh reads").scaled(0.01);
                Solid::from_mesh_within(mesh, tolerance / 3f64.sqrt()).expect("a solid")
            })
            .collect()
    }

    /// The parts `moving` (indices into `parts`), each swept from the
    /// assembled pose against every other part along the axes and an oblique
    /// direction over its clearing distance and the starting offset: the fast
    /// mesh sweep gives exactly the reference's answers (depth and place),
    /// hits and misses alike.
    fn same_verdicts_as_the_reference(parts: &[Solid], moving: &[usize], tolerance: f64, offset: f64, min_hits: usize) {
        let at = Pose::identity();
        let directions = [Vec3::z(), -Vec3::z(), Vec3::x(), Vec3::y(), Vec3::new(1.0, 1.0, 1.0).normalize()];
        let (mut hits, mut misses) = (0, 0);
        for &j in moving {
            for (i, other) in parts.iter().enumerate().filter(|&(i, _)| i != j) {
                let part = &parts[j];
                for d in &directions {
                    let length = super::super::clearing::clearing_distance(part, &at, d, other, &at, tolerance) + offset;
                    let fast = mesh_sweep(part, &at, d, length, other, &at, tolerance);
                    let forwards = reference_points_through(part, &at, d, length, other, &at, tolerance);
                    let backwards = reference_points_through(other, &at, &-d, length, part, &at, tolerance);
                    let reference = match (forwards, backwards) {
                        (Some(a), Some(b)) => Some(if a.0 >= b.0 { a } else { b }),
                        (a, b) => a.or(b),
                    };
                    assert_eq!(fast, reference, "part {j} along {d:?} against part {i}");
                    if fast.is_some() {
                        hits += 1;
                    } else {
                        misses += 1;
                    }
                }
            }
        }
        assert!(hits >= min_hits && misses > 0, "{hits} hits, {misses} misses: the sample must hold both");
    }

    #[test]
    fn the_fast_mesh_sweep_matches_the_reference_on_the_plumbers_block() {
        // plumbers_block.toml: base 2, bearing 0, cap 3, bolt_left 1, bolt_right
        // 4; contact tolerance 1 mm, starting offset 50 mm. The left bolt moves.
        let parts = real_parts("plumbers_block", &["2", "0", "3", "1", "4"], 0.001);
        same_verdicts_as_the_reference(&parts, &[3], 0.001, 0.05, 5);
    }

    #[test]
    fn the_fast_mesh_sweep_matches_the_reference_on_the_beam() {
        // beam.toml: base 6, post_left 2, post_right 3, bar_left 0, bar_right 1;
        // contact tolerance 1 mm, starting offset 50 mm. The left post moves.
        let parts = real_parts("beam", &["6", "2", "3", "0", "1"], 0.001);
        same_verdicts_as_the_reference(&parts, &[1], 0.001, 0.05, 4);
    }
}
