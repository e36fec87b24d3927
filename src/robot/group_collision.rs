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

/// A link with shapes: its body, its bounding sphere and its shapes, each
/// with its pose in the body frame and its own bounding sphere.
struct BodyLink {
    body: usize,
    sphere: Sphere,
    shapes: Vec<(Pose, SharedShape, Sphere)>,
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
    /// Whether a check was decided to collide (then nothing is free).
    always_collides: bool,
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
                let shapes: Vec<(Pose, SharedShape, Sphere)> = model.links[l]
                    .shapes
                    .iter()
                    .map(|(local, shape)| {
                        let pose = offset * local;
                        let b = shape.compute_bounding_sphere(&pose);
                        (pose, shape.clone(), Sphere { center: *b.center(), radius: b.radius() + SPHERE_MARGIN })
                    })
                    .collect();
                let sphere = bounding_sphere_of(shapes.iter().map(|s| s.2));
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
        let mut prepared = GroupCollision { dof: arm.dof(), joints, links, link_names, obstacles, held, held_names, checks: Vec::new(), always_collides: false };
        // Checks within one body are decided at the base configuration (any group values give the same answer).
        let group_base = arm.group_values(model, q_base);
        let mut checks = Vec::new();
        prepared.with_poses(&group_base, |bodies, centers| {
            for test in tests {
                if !prepared.is_constant(test) {
                    checks.push(Check { test, always: false });
                } else if prepared.collides(test, bodies, centers) {
                    checks.push(Check { test, always: true });
                }
            }
        });
        prepared.always_collides = checks.iter().any(|c| c.always);
        prepared.checks = checks;
        Ok(prepared)
    }

    /// Number of checks left to run per configuration (the others were decided once).
    pub fn varying_checks(&self) -> usize {
        self.checks.iter().filter(|c| !c.always).count()
    }

    /// Whether the robot with the group at `group` (radians, group order) is
    /// collision-free. A configuration of the wrong length is not.
    pub fn is_free(&self, group: &[f64]) -> bool {
        if group.len() != self.dof || self.always_collides {
            return false;
        }
        self.with_poses(group, |bodies, centers| !self.checks.iter().any(|c| self.collides(c.test, bodies, centers)))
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
            f(&scratch.bodies, &scratch.centers)
        })
    }

    /// Whether `test` finds a collision with the bodies at `bodies` (link sphere centres `centers`).
    fn collides(&self, test: Test, bodies: &[Pose], centers: &[Point3]) -> bool {
        match test {
            Test::Links(x, y) => {
                let (a, b) = (&self.links[x], &self.links[y]);
                if !spheres_meet(&centers[x], a.sphere.radius, &centers[y], b.sphere.radius) {
                    return false;
                }
                let (pa, pb) = (bodies[a.body], bodies[b.body]);
                a.shapes.iter().any(|(la, sa, ba)| {
                    let ca = pa * ba.center;
                    b.shapes.iter().any(|(lb, sb, bb)| {
                        spheres_meet(&ca, ba.radius, &(pb * bb.center), bb.radius) && query::intersection_test(&(pa * la), sa.as_ref(), &(pb * lb), sb.as_ref()).unwrap_or(true)
                    })
                })
            }
            Test::LinkObstacle(l, o) => {
                let (link, obstacle) = (&self.links[l], &self.obstacles[o]);
                if !sphere_meets_box(&centers[l], link.sphere.radius, obstacle.bounds()) {
                    return false;
                }
                let p = bodies[link.body];
                link.shapes.iter().any(|(local, shape, sphere)| {
                    if !sphere_meets_box(&(p * sphere.center), sphere.radius, obstacle.bounds()) {
                        return false;
                    }
                    let pose = p * local;
                    obstacle.hits_convex(&pose, shape, &shape.compute_aabb(&pose))
                })
            }
            Test::HeldObstacle(h, o) => {
                let (held, obstacle) = (&self.held[h], &self.obstacles[o]);
                sphere_meets_box(&(bodies[held.body] * held.sphere.center), held.sphere.radius, obstacle.bounds()) && self.held_obstacle(held, bodies).hits(obstacle)
            }
            Test::HeldLink(h, l) => {
                let (held, link) = (&self.held[h], &self.links[l]);
                let center = bodies[held.body] * held.sphere.center;
                if !spheres_meet(&center, held.sphere.radius, &centers[l], link.sphere.radius) {
                    return false;
                }
                let p = bodies[link.body];
                let mut object = None;
                link.shapes.iter().any(|(local, shape, sphere)| {
                    if !spheres_meet(&center, held.sphere.radius, &(p * sphere.center), sphere.radius) {
                        return false;
                    }
                    let pose = p * local;
                    object.get_or_insert_with(|| self.held_obstacle(held, bodies)).hits_convex(&pose, shape, &shape.compute_aabb(&pose))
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
