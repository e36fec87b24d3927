//! The collision check of one joint-space query, prepared once: an arm group
//! moves, the rest of the robot stays at a base configuration, and the
//! obstacles and attached objects are fixed. It gives the verdict (and the
//! first pair) of [`RobotCollision::first_collision`] on the full
//! configuration, faster, because most of that work does not change while
//! only the group moves:
//!
//! - Links are grouped into bodies: the links that move rigidly together
//!   when only the group's joints move (body 0 is fixed to the robot base;
//!   body k + 1 is carried by the group's k-th joint in model order).
//!   Forward kinematics composes only the group's joints.
//! - A check whose two sides are on the same body (a link pair, a link and a
//!   fixed obstacle on body 0, the held part and a link of its body) cannot
//!   change during the query: it is decided once, here, by the exact check.
//! - Bounding spheres (per link and per shape, in their body's frame) reject
//!   a pair before parry's exact narrow phase, which is the same as
//!   [`RobotCollision::first_collision`]'s. A sphere contains its shape, so
//!   a rejected pair is disjoint: nothing the exact check finds is missed.
//!
//! Frames: everything is in the robot base frame (the frame of
//! [`KinematicModel::link_poses`] and of the obstacles).

use super::arm::Arm;
use super::collision::{Attached, CollisionPair, Obstacle, RobotCollision};
use super::model::{JointKind, KinematicModel};
use crate::geometry::Solid;
use crate::math::{na, Point3, Pose, Rotation, Vec3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;
use std::cell::RefCell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// Bounding spheres are grown by this much (m) so that rounding in their
/// centres' transforms can never reject a pair that touches.
const SPHERE_MARGIN: f64 = 1e-9;

/// A sphere in a body's frame (centre, m) and its radius (m).
#[derive(Debug, Clone, Copy)]
struct Sphere {
    center: Point3,
    radius: f64,
}

impl Sphere {
    fn of_aabb(aabb: &Aabb) -> Sphere {
        Sphere { center: aabb.center(), radius: aabb.half_extents().norm() + SPHERE_MARGIN }
    }
}

/// One of the group's joints: the body it is mounted on, its frame in that
/// body at zero joint value (the fixed joints and other joints between
/// folded in), its motion.
struct MovingJoint {
    parent_body: usize,
    mount: Pose,
    axis: na::Unit<Vec3>,
    kind: JointKind,
    /// Index into the group's values.
    slot: usize,
}

/// A collision shape of a link: its pose in the body frame, its bounding
/// sphere (body frame) and its bounding box in its own frame.
struct BodyShape {
    pose: Pose,
    shape: SharedShape,
    sphere: Sphere,
    local_box: Aabb,
}

/// A link with shapes: its body, its bounding sphere and its shapes.
struct BodyLink {
    body: usize,
    sphere: Sphere,
    shapes: Vec<BodyShape>,
}

/// An attached object: its body, its pose in the body frame, its bounding sphere.
struct Held {
    body: usize,
    pose: Pose,
    solid: Arc<Solid>,
    sphere: Sphere,
}

/// One check of [`RobotCollision::first_collision`]'s list (indices into
/// the prepared links, obstacles and held objects).
#[derive(Debug, Clone, Copy)]
enum Test {
    Links(usize, usize),
    LinkObstacle(usize, usize),
    HeldObstacle(usize, usize),
    HeldLink(usize, usize),
}

/// A check in the exact check's order; `always`: decided once to collide.
#[derive(Debug, Clone, Copy)]
struct Check {
    test: Test,
    always: bool,
}

/// A check's bounding-volume test, flat for a tight loop: sphere `a` (an
/// index into the per-call centres: links, then held objects) against sphere
/// `b` (radii summed in `radius`) or, when `boxed`, against obstacle box `b`.
#[derive(Debug, Clone, Copy)]
struct Broad {
    a: u32,
    b: u32,
    radius: f64,
    boxed: bool,
}

/// Per-call buffers (one set per thread: OMPL may call from two).
#[derive(Default)]
struct Scratch {
    bodies: Vec<Pose>,
    centers: Vec<Point3>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// The prepared check of one arm group in a fixed environment. Immutable and
/// thread-safe.
pub struct GroupCollision {
    dof: usize,
    joints: Vec<MovingJoint>,
    links: Vec<BodyLink>,
    /// Link names (reports), parallel to `links`.
    link_names: Vec<String>,
    obstacles: Arc<Vec<Obstacle>>,
    held: Vec<Held>,
    held_names: Vec<String>,
    /// Every check whose outcome can change, and those decided to collide, in the exact check's order.
    checks: Vec<Check>,
    /// The checks that can change, and their bounding-volume tests (parallel).
    varying: Vec<Test>,
    broad: Vec<Broad>,
    /// The obstacles' boxes (robot base frame), parallel to `obstacles`.
    boxes: Vec<Aabb>,
    /// Whether a check was decided to collide (then nothing is free).
    always_collides: bool,
    /// The check that found the last collision, tried first: neighbouring
    /// states (along a motion, a tree's extension) tend to hit the same pair.
    last_hit: AtomicUsize,
}

impl GroupCollision {
    /// Prepares the checks of `arm` moving with the rest of the robot at
    /// `q_base` (a full configuration, model order), among `obstacles`
    /// (robot base frame) with `attached` objects. `collision` is the
    /// robot's pair list; `q_base` must have `model.dof()` values.
    pub fn new(model: &KinematicModel, collision: &RobotCollision, arm: &Arm, q_base: &[f64], obstacles: Arc<Vec<Obstacle>>, attached: &[Attached]) -> Result<GroupCollision, String> {
        if q_base.len() != model.dof() {
            return Err(format!("the base configuration has {} values, the robot {}", q_base.len(), model.dof()));
        }
        let mut base_poses = vec![Pose::identity(); model.links.len()];
        model.link_poses(q_base, &mut base_poses);
        // The group's joints in model (topological) order; body k + 1 is the child side of joint k.
        let mut order: Vec<(usize, usize)> = arm.joints.iter().enumerate().map(|(slot, &j)| (j, slot)).collect();
        order.sort_unstable();
        // Each link's body and pose in it: the nearest group joint above it.
        let body_of = |link: usize| -> usize {
            let mut l = link;
            while let Some(j) = model.links[l].parent_joint {
                if let Some(k) = order.iter().position(|&(g, _)| g == j) {
                    return k + 1;
                }
                l = model.joints[j].parent;
            }
            0
        };
        let body_frame = |body: usize| if body == 0 { Pose::identity() } else { base_poses[model.joints[order[body - 1].0].child] };
        let in_body = |link: usize| {
            let body = body_of(link);
            (body, body_frame(body).inv_mul(&base_poses[link]))
        };
        let joints = order
            .iter()
            .map(|&(j, slot)| {
                let joint = &model.joints[j];
                let (parent_body, parent_in_body) = in_body(joint.parent);
                MovingJoint { parent_body, mount: parent_in_body * joint.origin, axis: na::Unit::new_unchecked(joint.axis), kind: joint.kind, slot }
            })
            .collect();
        let link_ids = collision.links_with_shapes();
        let index_of = |link: usize| link_ids.iter().position(|&l| l == link);
        let links: Vec<BodyLink> = link_ids
            .iter()
            .map(|&l| {
                let (body, offset) = in_body(l);
                let shapes: Vec<BodyShape> = model.links[l]
                    .shapes
                    .iter()
                    .map(|(local, shape)| {
                        let pose = offset * local;
                        let b = shape.compute_bounding_sphere(&pose);
                        let local_box = shape.compute_local_aabb().loosened(SPHERE_MARGIN);
                        BodyShape { pose, shape: shape.clone(), sphere: Sphere { center: *b.center(), radius: b.radius() + SPHERE_MARGIN }, local_box }
                    })
                    .collect();
                let sphere = bounding_sphere_of(shapes.iter().map(|s| s.sphere));
                BodyLink { body, sphere, shapes }
            })
            .collect();
        let link_names = link_ids.iter().map(|&l| model.links[l].name.clone()).collect();
        let held: Vec<Held> = attached
            .iter()
            .map(|a| {
                let (body, offset) = in_body(a.link);
                let pose = offset * a.pose_in_link;
                let sphere = Sphere::of_aabb(&a.solid.aabb);
                Held { body, pose, solid: a.solid.clone(), sphere: Sphere { center: pose * sphere.center, radius: sphere.radius } }
            })
            .collect();
        let held_names = attached.iter().map(|a| a.name.clone()).collect();
        // The exact check's order: self pairs, links against each obstacle, then each held object.
        let mut tests = Vec::new();
        for &(a, b) in &collision.self_pairs {
            if let (Some(x), Some(y)) = (index_of(a), index_of(b)) {
                tests.push(Test::Links(x, y));
            }
        }
        for o in 0..obstacles.len() {
            tests.extend((0..links.len()).map(|l| Test::LinkObstacle(l, o)));
        }
        for (h, a) in attached.iter().enumerate() {
            tests.extend((0..obstacles.len()).map(|o| Test::HeldObstacle(h, o)));
            tests.extend(link_ids.iter().enumerate().filter(|(_, &l)| !a.allowed_links.contains(&l) && l != a.link).map(|(x, _)| Test::HeldLink(h, x)));
        }
        let mut prepared = GroupCollision { dof: arm.dof(), joints, links, link_names, obstacles, held, held_names, checks: Vec::new(), varying: Vec::new(), broad: Vec::new(), boxes: Vec::new(), always_collides: false, last_hit: AtomicUsize::new(0) };
        prepared.boxes = prepared.obstacles.iter().map(|o| *o.bounds()).collect();
        // Checks within one body are decided at the base configuration (any group values give the same answer).
        let group_base = arm.group_values(model, q_base);
        let mut checks = Vec::new();
        prepared.with_poses(&group_base, |bodies, centers| {
            for test in tests {
                if !prepared.is_constant(test) {
                    if !prepared.never_meets(test) {
                        checks.push(Check { test, always: false });
                    }
                } else if prepared.collides(test, bodies, centers) {
                    checks.push(Check { test, always: true });
                }
            }
        });
        prepared.always_collides = checks.iter().any(|c| c.always);
        // Sphere-sphere tests first, then sphere-box ones: each kind is one tight loop.
        let mut varying: Vec<Test> = checks.iter().filter(|c| !c.always).map(|c| c.test).collect();
        varying.sort_by_key(|&t| prepared.broad_test(t).boxed);
        prepared.broad = varying.iter().map(|&t| prepared.broad_test(t)).collect();
        prepared.varying = varying;
        prepared.checks = checks;
        Ok(prepared)
    }

    /// Number of checks left to run per configuration (the others were decided once).
    pub fn varying_checks(&self) -> usize {
        self.varying.len()
    }

    fn broad_test(&self, test: Test) -> Broad {
        let held = |h: usize| (self.links.len() + h) as u32;
        match test {
            Test::Links(x, y) => Broad { a: x as u32, b: y as u32, radius: self.links[x].sphere.radius + self.links[y].sphere.radius, boxed: false },
            Test::LinkObstacle(l, o) => Broad { a: l as u32, b: o as u32, radius: self.links[l].sphere.radius, boxed: true },
            Test::HeldObstacle(h, o) => Broad { a: held(h), b: o as u32, radius: self.held[h].sphere.radius, boxed: true },
            Test::HeldLink(h, l) => Broad { a: held(h), b: l as u32, radius: self.held[h].sphere.radius + self.links[l].sphere.radius, boxed: false },
        }
    }

    /// Whether the bounding volumes of a check meet (`centers` from [`Self::with_poses`]).
    #[inline(always)]
    fn broad_meets(&self, b: &Broad, centers: &[Point3]) -> bool {
        let a = &centers[b.a as usize];
        if b.boxed {
            let aabb = &self.boxes[b.b as usize];
            let excess = (aabb.mins - a).sup(&Vec3::zeros()).sup(&(a - aabb.maxs));
            excess.norm_squared() <= b.radius * b.radius
        } else {
            (a - centers[b.b as usize]).norm_squared() <= b.radius * b.radius
        }
    }

    /// Whether the robot with the group at `group` (radians, group order) is
    /// collision-free. A configuration of the wrong length is not.
    pub fn is_free(&self, group: &[f64]) -> bool {
        if group.len() != self.dof || self.always_collides {
            return false;
        }
        self.with_poses(group, |bodies, centers| {
            // The order does not change the verdict, only how soon a collision is found.
            let last = self.last_hit.load(Ordering::Relaxed);
            if last < self.varying.len() && self.broad_meets(&self.broad[last], centers) && self.narrow(self.varying[last], bodies, centers) {
                return false;
            }
            // Bounding volumes 64 at a time into a bit mask (no branches), then the exact checks of those that meet.
            for (chunk, tests) in self.broad.chunks(64).enumerate() {
                let mut mask = 0u64;
                for (i, b) in tests.iter().enumerate() {
                    mask |= (self.broad_meets(b, centers) as u64) << i;
                }
                while mask != 0 {
                    let k = chunk * 64 + mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    if k != last && self.narrow(self.varying[k], bodies, centers) {
                        self.last_hit.store(k, Ordering::Relaxed);
                        return false;
                    }
                }
            }
            true
        })
    }

    /// The first collision with the group at `group`, the pair the exact
    /// check would name; `None` when free. A configuration of the wrong
    /// length is reported as colliding with itself.
    pub fn first_collision(&self, group: &[f64]) -> Option<CollisionPair> {
        if group.len() != self.dof {
            return Some(CollisionPair { a: "configuration".into(), b: format!("{} values for {} joints", group.len(), self.dof) });
        }
        let first = self.with_poses(group, |bodies, centers| self.checks.iter().find(|c| c.always || self.collides(c.test, bodies, centers)).map(|c| c.test));
        first.map(|test| self.pair(test))
    }

    fn pair(&self, test: Test) -> CollisionPair {
        let (a, b) = match test {
            Test::Links(x, y) => (&self.link_names[x], &self.link_names[y]),
            Test::LinkObstacle(l, o) => (&self.link_names[l], &self.obstacles[o].name),
            Test::HeldObstacle(h, o) => (&self.held_names[h], &self.obstacles[o].name),
            Test::HeldLink(h, l) => (&self.held_names[h], &self.link_names[l]),
        };
        CollisionPair { a: a.clone(), b: b.clone() }
    }

    /// Whether the two sides of `test` can never meet: one is carried by a
    /// single revolute joint about the other's body, and the volume its
    /// bounding sphere sweeps in a full turn (a ring: axial and radial
    /// distance from the joint's axis within its radius of the centre's)
    /// is apart from the other side's bounds, along the axis or radially.
    fn never_meets(&self, test: Test) -> bool {
        let (near, far) = match test {
            Test::Links(x, y) => (Side::Sphere(self.links[x].body, self.links[x].sphere), Side::Sphere(self.links[y].body, self.links[y].sphere)),
            Test::LinkObstacle(l, o) => (Side::Sphere(self.links[l].body, self.links[l].sphere), Side::Box(*self.obstacles[o].bounds())),
            Test::HeldObstacle(..) | Test::HeldLink(..) => return false,
        };
        let body = |s: &Side| match s {
            Side::Sphere(b, _) => *b,
            Side::Box(_) => 0,
        };
        let (child, parent) = if body(&near) > body(&far) { (near, far) } else { (far, near) };
        let Side::Sphere(child_body, sphere) = child else { return false };
        let joint = &self.joints[child_body - 1];
        if joint.parent_body != body(&parent) || !matches!(joint.kind, JointKind::Revolute | JointKind::Continuous) {
            return false;
        }
        // The axis in the parent body's frame; the child's sphere at zero angle.
        let (origin, axis) = (Point3::from(joint.mount.translation.vector), joint.mount.rotation * joint.axis.into_inner());
        let ring = |p: &Point3| {
            let d = p - origin;
            let h = d.dot(&axis);
            (h, (d - axis * h).norm())
        };
        let (h, rho) = ring(&(joint.mount * sphere.center));
        let (r, (axial, radial)) = (sphere.radius, parent_ranges(&parent, &origin, &axis, ring));
        let apart = |(lo, hi): (f64, f64), (a, b): (f64, f64)| hi < a || b < lo;
        apart((h - r, h + r), axial) || apart(((rho - r).max(0.0), rho + r), radial)
    }

    /// Whether `test`'s outcome is the same for every value of the group's joints.
    fn is_constant(&self, test: Test) -> bool {
        match test {
            Test::Links(x, y) => self.links[x].body == self.links[y].body,
            Test::LinkObstacle(l, _) => self.links[l].body == 0,
            Test::HeldObstacle(h, _) => self.held[h].body == 0,
            Test::HeldLink(h, l) => self.held[h].body == self.links[l].body,
        }
    }

    /// Runs `f` with the bodies' poses and the links' sphere centres (robot
    /// base frame) for `group`, in this thread's buffers.
    fn with_poses<R>(&self, group: &[f64], f: impl FnOnce(&[Pose], &[Point3]) -> R) -> R {
        SCRATCH.with(|cell| {
            // A nested call (none today) would find the buffers taken: it gets fresh ones.
            let mut fresh = Scratch::default();
            let mut guard = cell.try_borrow_mut();
            let scratch = match guard.as_deref_mut() {
                Ok(s) => s,
                Err(_) => &mut fresh,
            };
            scratch.bodies.clear();
            scratch.bodies.push(Pose::identity());
            for j in &self.joints {
                let value = group[j.slot];
                let motion = match j.kind {
                    JointKind::Prismatic => Pose::from_parts((j.axis.into_inner() * value).into(), Rotation::identity()),
                    JointKind::Fixed => Pose::identity(),
                    JointKind::Revolute | JointKind::Continuous => Pose::from_parts(Default::default(), Rotation::from_axis_angle(&j.axis, value)),
                };
                let pose = scratch.bodies[j.parent_body] * j.mount * motion;
                scratch.bodies.push(pose);
            }
            scratch.centers.clear();
            let bodies = &scratch.bodies;
            scratch.centers.extend(self.links.iter().map(|l| bodies[l.body] * l.sphere.center));
            scratch.centers.extend(self.held.iter().map(|h| bodies[h.body] * h.sphere.center));
            f(&scratch.bodies, &scratch.centers)
        })
    }

    /// Whether `test` finds a collision with the bodies at `bodies` (link sphere centres `centers`).
    fn collides(&self, test: Test, bodies: &[Pose], centers: &[Point3]) -> bool {
        self.broad_meets(&self.broad_test(test), centers) && self.narrow(test, bodies, centers)
    }

    /// The exact check of `test`, once its bounding volumes meet.
    #[inline(never)]
    fn narrow(&self, test: Test, bodies: &[Pose], centers: &[Point3]) -> bool {
        match test {
            Test::Links(x, y) => {
                let (a, b) = (&self.links[x], &self.links[y]);
                let (pa, pb) = (bodies[a.body], bodies[b.body]);
                a.shapes.iter().any(|sa| {
                    let ca = pa * sa.sphere.center;
                    let mut wa = None;
                    b.shapes.iter().any(|sb| {
                        let cb = pb * sb.sphere.center;
                        if !spheres_meet(&ca, sa.sphere.radius, &cb, sb.sphere.radius) {
                            return false;
                        }
                        // Each shape's sphere against the other's box, in that shape's frame.
                        let wa = *wa.get_or_insert_with(|| pa * sa.pose);
                        let wb = pb * sb.pose;
                        sphere_meets_box(&wa.inverse_transform_point(&cb), sb.sphere.radius, &sa.local_box)
                            && sphere_meets_box(&wb.inverse_transform_point(&ca), sa.sphere.radius, &sb.local_box)
                            && query::intersection_test(&wa, sa.shape.as_ref(), &wb, sb.shape.as_ref()).unwrap_or(true)
                    })
                })
            }
            Test::LinkObstacle(l, o) => {
                let (link, obstacle) = (&self.links[l], &self.obstacles[o]);
                let p = bodies[link.body];
                link.shapes.iter().any(|s| {
                    let center = p * s.sphere.center;
                    if !sphere_meets_box(&center, s.sphere.radius, obstacle.bounds()) {
                        return false;
                    }
                    // The sphere's box holds the shape's box: it only culls less.
                    obstacle.hits_convex(&(p * s.pose), &s.shape, &sphere_box(&center, s.sphere.radius))
                })
            }
            Test::HeldObstacle(h, o) => {
                self.held_obstacle(&self.held[h], bodies).hits(&self.obstacles[o])
            }
            Test::HeldLink(h, l) => {
                let (held, link) = (&self.held[h], &self.links[l]);
                let center = centers[self.links.len() + h];
                let p = bodies[link.body];
                let mut object = None;
                link.shapes.iter().any(|s| {
                    let shape_center = p * s.sphere.center;
                    if !spheres_meet(&center, held.sphere.radius, &shape_center, s.sphere.radius) {
                        return false;
                    }
                    object.get_or_insert_with(|| self.held_obstacle(held, bodies)).hits_convex(&(p * s.pose), &s.shape, &sphere_box(&shape_center, s.sphere.radius))
                })
            }
        }
    }

    /// A held object at its pose, as the exact check builds it.
    fn held_obstacle(&self, held: &Held, bodies: &[Pose]) -> Obstacle {
        Obstacle::solid("held", &held.solid, &(bodies[held.body] * held.pose))
    }
}

/// The smallest sphere about the spheres' common box centre that holds them all.
fn bounding_sphere_of(spheres: impl Iterator<Item = Sphere> + Clone) -> Sphere {
    let boxes = spheres.clone().map(|s| Aabb::new(s.center - Vec3::repeat(s.radius), s.center + Vec3::repeat(s.radius)));
    let Some(all) = boxes.reduce(|a, b| a.merged(&b)) else {
        return Sphere { center: Point3::origin(), radius: 0.0 };
    };
    let center = all.center();
    let radius = spheres.map(|s| (s.center - center).norm() + s.radius).fold(0.0, f64::max);
    Sphere { center, radius: radius + SPHERE_MARGIN }
}

/// One side of a check, in its body's frame: a sphere, or an obstacle's box (body 0).
enum Side {
    Sphere(usize, Sphere),
    Box(Aabb),
}

/// The ranges of axial and radial distance (m) from an axis through `origin`
/// along unit `axis` that `side` can occupy (`ring` gives both for a point).
fn parent_ranges(side: &Side, origin: &Point3, axis: &Vec3, ring: impl Fn(&Point3) -> (f64, f64)) -> ((f64, f64), (f64, f64)) {
    match side {
        Side::Sphere(_, s) => {
            let (h, rho) = ring(&s.center);
            ((h - s.radius, h + s.radius), ((rho - s.radius).max(0.0), rho + s.radius))
        }
        Side::Box(aabb) => {
            // A box's extreme axial and farthest radial distances are at its corners (both convex).
            let corners = aabb.vertices().map(|c| ring(&c));
            let axial = corners.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| (lo.min(c.0), hi.max(c.0)));
            let far = corners.iter().map(|c| c.1).fold(0.0, f64::max);
            // The nearest radial distance: exact for an axis along x, y or z (the distance
            // to the box's rectangle across it), otherwise 0 (a lower bound).
            let near = match (0..3).find(|&k| (axis[k].abs() - 1.0).abs() < 1e-12) {
                Some(k) => {
                    let gap = (aabb.mins - origin).sup(&Vec3::zeros()).sup(&(origin - aabb.maxs));
                    let mut g = gap;
                    g[k] = 0.0;
                    g.norm()
                }
                None => 0.0,
            };
            (axial, (near, far))
        }
    }
}

/// The box around a sphere.
fn sphere_box(center: &Point3, radius: f64) -> Aabb {
    Aabb::new(center - Vec3::repeat(radius), center + Vec3::repeat(radius))
}

/// Whether two spheres overlap or touch.
fn spheres_meet(a: &Point3, ra: f64, b: &Point3, rb: f64) -> bool {
    let r = ra + rb;
    (a - b).norm_squared() <= r * r
}

/// Whether a sphere overlaps or touches a box.
fn sphere_meets_box(center: &Point3, radius: f64, aabb: &Aabb) -> bool {
    let mut d2 = 0.0;
    for k in 0..3 {
        let v = center[k];
        let excess = if v < aabb.mins[k] { aabb.mins[k] - v } else if v > aabb.maxs[k] { v - aabb.maxs[k] } else { 0.0 };
        d2 += excess * excess;
    }
    d2 <= radius * radius
}
