//! Automatic start poses: each part without a `start` waits on the table in a
//! stable resting orientation (its assembled one when it stands on a face
//! there, else the one closest to it),
//! clear of the assembly and of the other waiting parts.

use super::Scene;
use crate::geometry::planar::{convex_hull_2d, signed_distance_inside};
use crate::math::{Point3, Pose, Rotation, Vec3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};

/// Free space kept around every waiting part and around the assembly, m: room
/// for the open fingers of a parallel-jaw hand.
pub const LAYOUT_CLEARANCE: f64 = 0.05;

/// Smallest tipping angle (radians) of an acceptable resting orientation: 10 degrees.
pub const MIN_RESTING_TIPPING_ANGLE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Smallest tipping angle of the assembled orientation itself: 5 degrees. A part
/// that waits as it will sit in the assembly keeps every grasp the assembly
/// leaves accessible pointing the same way (a post standing, not lying), so that
/// orientation is taken while it is this stable.
pub const MIN_ASSEMBLED_TIPPING_ANGLE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Grid step of candidate positions on the table, m.
const GRID_STEP: f64 = 0.01;

/// Most candidate positions the layout considers (a 10 m x 10 m square of
/// the grid): beyond that the table is not a workcell's.
const MAX_CANDIDATES: f64 = 1e6;

/// A way a part can rest on a plane.
#[derive(Debug, Clone, Copy)]
pub struct RestingOrientation {
    /// World rotation of the part frame.
    pub rotation: Rotation,
    /// Angle between the centre of mass and the nearest edge of the contact face,
    /// seen from the face's plane (radians): how far it can tip before falling.
    pub tipping_angle: f64,
}

/// Resting orientations of a part from the faces of its convex hull, each
/// reached from `reference` by the smallest rotation that turns the face down.
/// Sorted: smallest rotation from `reference` first.
pub fn resting_orientations(points: &[Point3], center_of_mass: &Point3, reference: &Rotation) -> Vec<RestingOrientation> {
    let (hull_points, hull_triangles) = parry3d_f64::transformation::convex_hull(points);
    let scale = Aabb::from_points(points.iter().copied()).extents().max();
    let mut faces: Vec<Vec3> = Vec::new();
    for t in &hull_triangles {
        let [a, b, c] = t.map(|i| hull_points[i as usize]);
        let n = (b - a).cross(&(c - a));
        if n.norm() < 1e-12 * scale * scale {
            continue;
        }
        let n = n.normalize();
        if !faces.iter().any(|f| f.dot(&n) > 1.0 - 1e-9) {
            faces.push(n);
        }
    }
    let mut out = Vec::new();
    for n in faces {
        // The face's support plane and its points, in the part frame.
        let offset = hull_points.iter().map(|p| p.coords.dot(&n)).fold(f64::NEG_INFINITY, f64::max);
        // 1e-6 of the size: CAD exports in single precision leave a flat face's
        // vertices that far off its plane (1e-9 dropped a prism's side faces).
        let on_face: Vec<Point3> = hull_points.iter().filter(|p| (p.coords.dot(&n) - offset).abs() <= 1e-6 * scale).copied().collect();
        let height = offset - center_of_mass.coords.dot(&n);
        let u = crate::math::any_perpendicular(&n);
        let v = n.cross(&u);
        let project = |p: &Point3| [p.coords.dot(&u), p.coords.dot(&v)];
        let polygon: Vec<[f64; 2]> = on_face.iter().map(project).collect();
        let inside = signed_distance_inside(&convex_hull_2d(&polygon), &project(center_of_mass));
        if inside <= 0.0 || height <= 0.0 {
            continue;
        }
        let tipping_angle = (inside / height).atan();
        let down_world = reference * n;
        let align = Rotation::rotation_between(&down_world, &-Vec3::z()).unwrap_or_else(|| Rotation::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI));
        out.push(RestingOrientation { rotation: align * reference, tipping_angle });
    }
    out.sort_by(|a, b| {
        let ra = a.rotation.angle_to(reference);
        let rb = b.rotation.angle_to(reference);
        ra.total_cmp(&rb).then(b.tipping_angle.total_cmp(&a.tipping_angle))
    });
    out
}

/// Fills the start pose of every part whose `start` was not given. Returns warnings.
pub fn assign_start_poses(scene: &mut Scene) -> Result<Vec<String>, String> {
    assign_start_poses_preferring(scene, |_, _| None)
}

/// [`assign_start_poses`], where `prefer(part index, resting orientations)` may
/// pick another of the part's resting orientations (an index into the slice)
/// than the default one.
pub fn assign_start_poses_preferring(scene: &mut Scene, prefer: impl Fn(usize, &[RestingOrientation]) -> Option<usize>) -> Result<Vec<String>, String> {
    assign_start_poses_on_sides(scene, prefer, |_| None)
}

/// [`assign_start_poses_preferring`], where `side(part index)` may ask for the
/// robot's left (`Side::Left`: +y in the robot base frame) or right side of
/// the table: the nearest free place on that side, or anywhere when that side
/// has none.
pub fn assign_start_poses_on_sides(scene: &mut Scene, prefer: impl Fn(usize, &[RestingOrientation]) -> Option<usize>, side: impl Fn(usize) -> Option<Side>) -> Result<Vec<String>, String> {
    assign_start_poses_where(scene, &[], prefer, side, |_, _| Some(Vec::new()))
}

/// [`assign_start_poses_on_sides`], laying the parts out in `order` (part
/// indices; the others follow in scene order), where
/// `pick(part index, start pose)` says whether the robot can pick the part
/// waiting there, and if so which world boxes (the hand coming for it) the
/// parts laid out after it must keep clear of: the nearest free place it can
/// is taken (on the wanted side first), and only when there is none the
/// nearest free place, with a warning. With `order` the order of insertion,
/// the parts laid out after a part wait on the table when it is picked.
pub fn assign_start_poses_where(
    scene: &mut Scene,
    order: &[usize],
    prefer: impl Fn(usize, &[RestingOrientation]) -> Option<usize>,
    side: impl Fn(usize) -> Option<Side>,
    pick: impl Fn(usize, &Pose) -> Option<Vec<Aabb>>,
) -> Result<Vec<String>, String> {
    let mut warnings = Vec::new();
    let footprint = |aabb: &Aabb| [aabb.mins.x, aabb.mins.y, aabb.maxs.x, aabb.maxs.y];
    let mut occupied: Vec<[f64; 4]> = Vec::new();
    // Where the hands come for the parts laid out so far.
    let mut reserved: Vec<[f64; 4]> = Vec::new();
    let assembly_box = scene.parts.iter().map(|p| p.solid.world_aabb(&p.goal)).reduce(|a, b| a.merged(&b));
    if let Some(b) = assembly_box {
        occupied.push(footprint(&b));
    }
    for p in scene.parts.iter().filter(|p| !p.start_is_auto) {
        occupied.push(footprint(&p.solid.world_aabb(&p.start)));
    }
    let centre = assembly_box.map(|b| b.center()).unwrap_or_else(|| Point3::new(scene.table.center[0], scene.table.center[1], 0.0));
    // Keep waiting parts where the robot reaches the assembly: beside it, at
    // about its distance from the robot base (horizontal plane, from 10 cm nearer
    // to 2 cm farther), not tucked against the robot's body or beyond its reach.
    // When that band is full (products of many or large parts), a wider one
    // (25 cm nearer to 10 cm farther) takes the rest.
    let base = scene.robot.base.translation.vector;
    let reach = (centre.x - base.x).hypot(centre.y - base.y);
    let mut candidates: Vec<[f64; 2]> = Vec::new();
    let bands = [(reach - 0.10)..=(reach + 0.02), (reach - 0.25)..=(reach + 0.10)];
    for (k, band) in bands.iter().enumerate() {
        let near = [base.x - band.end(), base.y - band.end(), base.x + band.end(), base.y + band.end()];
        // A place in an earlier band is a candidate already.
        let new = |c: &[f64; 2]| {
            let r = (c[0] - base.x).hypot(c[1] - base.y);
            band.contains(&r) && !bands[..k].iter().any(|b| b.contains(&r))
        };
        candidates.extend(table_grid(scene, &centre, near)?.into_iter().filter(new));
    }
    let mut sequence: Vec<usize> = order.iter().copied().filter(|&i| i < scene.parts.len()).collect();
    sequence.extend((0..scene.parts.len()).filter(|i| !order.contains(i)));
    for index in sequence {
        let part = &mut scene.parts[index];
        if !part.start_is_auto {
            continue;
        }
        let com = part.solid.unit_mass.center_of_mass;
        let orientations = resting_orientations(&part.solid.surface.vertices, &com, &part.goal.rotation);
        let assembled = orientations.first().filter(|o| o.rotation.angle_to(&part.goal.rotation) < 1e-6 && o.tipping_angle >= MIN_ASSEMBLED_TIPPING_ANGLE);
        let default = assembled.or_else(|| orientations.iter().find(|o| o.tipping_angle >= MIN_RESTING_TIPPING_ANGLE)).or(orientations.first());
        let Some(rest) = prefer(index, &orientations).and_then(|k| orientations.get(k)).or(default) else {
            return Err(format!("part \"{}\" has no stable resting orientation on the table", part.name));
        };
        let oriented = Pose::from_parts(Default::default(), rest.rotation);
        // The box of the turned vertices: the turned bounding box (`world_aabb`) is
        // looser when the rotation is not axis-aligned, and the part would hover.
        let local_box = Aabb::from_points(part.solid.surface.vertices.iter().map(|p| oriented * p));
        let half = [0.5 * (local_box.maxs.x - local_box.mins.x), 0.5 * (local_box.maxs.y - local_box.mins.y)];
        let footprint_at = |c: &[f64; 2]| [c[0] - half[0], c[1] - half[1], c[0] + half[0], c[1] + half[1]];
        let fits_table = |c: &&[f64; 2]| {
            let fp = footprint_at(c);
            scene.table.contains_xy(fp[0], fp[1], 0.0) && scene.table.contains_xy(fp[2], fp[3], 0.0) && occupied.iter().all(|o| separated(&fp, o, LAYOUT_CLEARANCE))
        };
        // Clear of the hands that pick the parts laid out before (their boxes, no margin).
        let fits = |c: &&[f64; 2]| fits_table(c) && reserved.iter().all(|o| separated(&footprint_at(c), o, 0.0));
        let wanted = side(index);
        let on_side = |c: &&[f64; 2]| wanted.is_none_or(|w| Side::of(&scene.robot.base, c) == w);
        let box_centre = local_box.center();
        let pose_at = |c: &[f64; 2]| Pose::from_parts(Vec3::new(c[0] - box_centre.x, c[1] - box_centre.y, scene.table.height - local_box.mins.z).into(), rest.rotation);
        let picked = |c: &[f64; 2]| if fits(&c) { pick(index, &pose_at(c)).map(|hand| (*c, hand)) } else { None };
        let placed = candidates.iter().filter(on_side).find_map(picked).or_else(|| candidates.iter().filter(|c| !on_side(c)).find_map(picked));
        let placed = match placed {
            Some(c) => Some(c),
            None => {
                let nearest = candidates.iter().filter(on_side).find(fits).or_else(|| candidates.iter().find(fits)).or_else(|| candidates.iter().find(fits_table));
                if nearest.is_some() {
                    warnings.push(format!("part \"{}\": no free place on the table where the robot can pick it and it leaves the earlier picks clear; it waits at the nearest free place", part.name));
                }
                nearest.map(|c| (*c, Vec::new()))
            }
        };
        let Some((c, hand)) = placed else {
            return Err(format!("no free place on the table for part \"{}\": give it a start pose", part.name));
        };
        part.start = pose_at(&c);
        occupied.push(footprint(&part.solid.world_aabb(&part.start)));
        reserved.extend(hand.iter().map(footprint));
    }
    Ok(warnings)
}

/// A side of the table as the robot sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// +y in the robot base frame (the left arm's).
    Left,
    /// -y in the robot base frame.
    Right,
}

impl Side {
    /// The side of the table point `xy` (world, m) from the robot at `base`
    /// (y = 0 counts as left).
    pub fn of(base: &Pose, xy: &[f64; 2]) -> Side {
        let local = base.inverse() * Point3::new(xy[0], xy[1], base.translation.vector.z);
        if local.y >= 0.0 {
            Side::Left
        } else {
            Side::Right
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// Candidate centres on the table grid within the box `near` ([x0, y0, x1,
/// y1], world), nearest to `centre` first (ties by y, then x). An error when
/// there would be more than [`MAX_CANDIDATES`].
fn table_grid(scene: &Scene, centre: &Point3, near: [f64; 4]) -> Result<Vec<[f64; 2]>, String> {
    let t = &scene.table;
    let x0 = t.center[0] - 0.5 * t.size[0];
    let y0 = t.center[1] - 0.5 * t.size[1];
    let (Some(xs), Some(ys)) = (grid_span(x0, t.size[0], near[0], near[2]), grid_span(y0, t.size[1], near[1], near[3])) else {
        return Ok(Vec::new());
    };
    let count = (xs.1 - xs.0 + 1.0) * (ys.1 - ys.0 + 1.0);
    if count > MAX_CANDIDATES {
        return Err(format!("the table is too large to lay the parts out automatically ({count:.0} places to try): give every part a start pose"));
    }
    let (xs, ys) = ((xs.0 as i64, xs.1 as i64), (ys.0 as i64, ys.1 as i64));
    let mut cells: Vec<[f64; 2]> = (xs.0..=xs.1).flat_map(|i| (ys.0..=ys.1).map(move |j| [x0 + i as f64 * GRID_STEP, y0 + j as f64 * GRID_STEP])).collect();
    let d = |c: &[f64; 2]| (c[0] - centre.x).hypot(c[1] - centre.y);
    cells.sort_by(|a, b| d(a).total_cmp(&d(b)).then(a[1].total_cmp(&b[1])).then(a[0].total_cmp(&b[0])));
    Ok(cells)
}

/// The grid indices (as floats, first and last) of a table side starting at
/// `origin`, `length` long, that lie between `lo` and `hi` (one step of slack
/// each side); `None` when none do.
fn grid_span(origin: f64, length: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    let last_on_table = (length / GRID_STEP).floor();
    let first = (((lo - origin) / GRID_STEP).floor() - 1.0).max(0.0);
    let last = (((hi - origin) / GRID_STEP).ceil() + 1.0).min(last_on_table);
    (first <= last).then_some((first, last))
}

fn separated(a: &[f64; 4], b: &[f64; 4], clearance: f64) -> bool {
    a[2] + clearance <= b[0] || b[2] + clearance <= a[0] || a[3] + clearance <= b[1] || b[3] + clearance <= a[1]
}
