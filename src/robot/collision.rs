//! Collision checks of a robot configuration: self-collision (links connected
//! by at most one joint, through fixed joints, and listed pairs are skipped),
//! the robot against its environment (the table, and parts by their exact
//! geometry: the boxes of an orthogonal solid, the triangle mesh of any other),
//! and objects attached to a link (a part held by the hand).
//! A bounding-box broad phase precedes parry's narrow phase; the first
//! colliding pair is reported by name.

use super::model::{JointKind, KinematicModel};
use crate::geometry::proximity::{intersects_convex, solids_intersect};
use crate::geometry::{Decomposition, Solid};
use crate::math::{Point3, Pose};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::query;
use parry3d_f64::shape::{Cuboid, SharedShape};
use std::sync::Arc;

/// A named rigid obstacle at a world pose: convex pieces that are exact (the
/// table slab, the boxes of an orthogonal solid), or a solid's mesh.
#[derive(Clone)]
pub struct Obstacle {
    /// Name used in reports ("table", a part name).
    pub name: String,
    pieces: Vec<(Pose, SharedShape, Aabb)>,
    /// A solid that is not an orthogonal solid, queried on its mesh (then `pieces` is empty).
    mesh: Option<(Arc<Solid>, Pose)>,
    aabb: Aabb,
}

impl Obstacle {
    /// A solid at `pose`, by its exact geometry.
    pub fn solid(name: &str, solid: &Arc<Solid>, pose: &Pose) -> Obstacle {
        if solid.decomposition != Decomposition::ExactBoxes {
            return Obstacle { name: name.to_string(), pieces: Vec::new(), mesh: Some((solid.clone(), *pose)), aabb: solid.world_aabb(pose) };
        }
        let pieces: Vec<(Pose, SharedShape, Aabb)> = solid
            .pieces
            .iter()
            .map(|p| {
                let world = pose * p.local;
                (world, p.shape.clone(), p.shape.compute_aabb(&world))
            })
            .collect();
        let aabb = pieces.iter().map(|p| p.2).reduce(|a, b| a.merged(&b)).unwrap_or_else(|| Aabb::new(Point3::origin(), Point3::origin()));
        Obstacle { name: name.to_string(), pieces, mesh: None, aabb }
    }

    /// Its bounding box (robot base frame).
    pub fn bounds(&self) -> &Aabb {
        &self.aabb
    }

    /// Whether the convex `shape` at world `pose` (bounding box `aabb`) overlaps this obstacle.
    pub(super) fn hits_convex(&self, pose: &Pose, shape: &SharedShape, aabb: &Aabb) -> bool {
        if !aabb.intersects(&self.aabb) {
            return false;
        }
        match &self.mesh {
            Some((solid, at)) => intersects_convex(solid, at, shape.as_ref(), pose),
            None => self.pieces.iter().any(|(pb, sb, bb)| aabb.intersects(bb) && query::intersection_test(pose, shape.as_ref(), pb, sb.as_ref()).unwrap_or(true)),
        }
    }

    /// Whether two obstacles overlap (touching counts).
    pub fn hits(&self, other: &Obstacle) -> bool {
        if !self.aabb.intersects(&other.aabb) {
            return false;
        }
        match (&self.mesh, &other.mesh) {
            (Some((a, pa)), Some((b, pb))) => solids_intersect(a, pa, b, pb),
            (Some(_), None) => other.pieces.iter().any(|(p, s, bb)| self.hits_convex(p, s, bb)),
            (None, _) => self.pieces.iter().any(|(p, s, bb)| other.hits_convex(p, s, bb)),
        }
    }

    /// The table top as a 5 cm thick slab under z = `height`, `size` (x, y) centred at `center`.
    pub fn table(height: f64, center: [f64; 2], size: [f64; 2]) -> Obstacle {
        Obstacle::table_in(&Pose::identity(), height, center, size)
    }

    /// The table of a world frame, expressed in `frame` (e.g. world to robot base).
    pub fn table_in(frame: &Pose, height: f64, center: [f64; 2], size: [f64; 2]) -> Obstacle {
        let half = crate::math::Vec3::new(size[0] / 2.0, size[1] / 2.0, 0.025);
        let pose = frame * Pose::translation(center[0], center[1], height - 0.025);
        let shape = SharedShape::new(Cuboid::new(half));
        let aabb = shape.compute_aabb(&pose);
        Obstacle { name: "table".into(), pieces: vec![(pose, shape, aabb)], mesh: None, aabb }
    }
}

/// An object rigidly attached to a link (e.g. a part in the hand).
#[derive(Clone)]
pub struct Attached {
    /// Name used in reports.
    pub name: String,
    /// The link it moves with.
    pub link: usize,
    /// Its pose in the link frame.
    pub pose_in_link: Pose,
    /// Its geometry.
    pub solid: Arc<Solid>,
    /// Links allowed to touch it (the fingers holding it).
    pub allowed_links: Vec<usize>,
}

/// The first collision found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CollisionPair {
    /// First body (a link or an attached object).
    pub a: String,
    /// Second body (a link, an obstacle or an attached object).
    pub b: String,
}

impl std::fmt::Display for CollisionPair {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} collides with {}", self.a, self.b)
    }
}

/// The collision model of a robot: which link pairs to check. Immutable, thread-safe.
#[derive(Debug, Clone)]
pub struct RobotCollision {
    /// Link pairs checked for self-collision.
    pub self_pairs: Vec<(usize, usize)>,
    links_with_shapes: Vec<usize>,
}

impl RobotCollision {
    /// Builds the pair list: every pair of links with shapes, except links joined
    /// by fixed joints only or by one movable joint (through fixed ones), and
    /// the `skip` pairs (by link name).
    pub fn new(model: &KinematicModel, skip: &[(String, String)]) -> Result<RobotCollision, String> {
        let n = model.links.len();
        // Rigid groups: links joined by fixed joints share a group.
        let mut group: Vec<usize> = (0..n).collect();
        for j in &model.joints {
            if j.kind == JointKind::Fixed {
                let (g, c) = (group[j.parent], group[j.child]);
                for x in group.iter_mut() {
                    if *x == c {
                        *x = g;
                    }
                }
            }
        }
        let adjacent = |a: usize, b: usize| {
            group[a] == group[b]
                || model.joints.iter().any(|j| j.kind != JointKind::Fixed && ((group[j.parent] == group[a] && group[j.child] == group[b]) || (group[j.parent] == group[b] && group[j.child] == group[a])))
        };
        let mut skipped = Vec::new();
        for (a, b) in skip {
            let ia = model.link(a).ok_or_else(|| format!("self_collision.skip: link \"{a}\" does not exist"))?;
            let ib = model.link(b).ok_or_else(|| format!("self_collision.skip: link \"{b}\" does not exist"))?;
            skipped.push((ia.min(ib), ia.max(ib)));
        }
        let links_with_shapes: Vec<usize> = (0..n).filter(|&l| !model.links[l].shapes.is_empty()).collect();
        let mut self_pairs = Vec::new();
        for (x, &a) in links_with_shapes.iter().enumerate() {
            for &b in &links_with_shapes[x + 1..] {
                if !adjacent(a, b) && !skipped.contains(&(a.min(b), a.max(b))) {
                    self_pairs.push((a, b));
                }
            }
        }
        Ok(RobotCollision { self_pairs, links_with_shapes })
    }

    /// The links that have collision shapes, in model order.
    pub fn links_with_shapes(&self) -> &[usize] {
        &self.links_with_shapes
    }

    /// The first collision of the robot at `link_poses` (from
    /// [`KinematicModel::link_poses`]) with itself, the `obstacles` and the
    /// `attached` objects; `None` when free. Touching counts as colliding.
    pub fn first_collision(&self, model: &KinematicModel, link_poses: &[Pose], obstacles: &[Obstacle], attached: &[Attached]) -> Option<CollisionPair> {
        let world: Vec<Vec<(Pose, &SharedShape, Aabb)>> = (0..model.links.len())
            .map(|l| {
                model.links[l]
                    .shapes
                    .iter()
                    .map(|(local, shape)| {
                        let pose = link_poses[l] * local;
                        (pose, shape, shape.compute_aabb(&pose))
                    })
                    .collect()
            })
            .collect();
        let hit = |a: &[(Pose, &SharedShape, Aabb)], b: &[(Pose, &SharedShape, Aabb)]| {
            a.iter().any(|(pa, sa, ba)| b.iter().any(|(pb, sb, bb)| ba.intersects(bb) && query::intersection_test(pa, sa.as_ref(), pb, sb.as_ref()).unwrap_or(true)))
        };
        let name = |l: usize| model.links[l].name.clone();
        for &(a, b) in &self.self_pairs {
            if hit(&world[a], &world[b]) {
                return Some(CollisionPair { a: name(a), b: name(b) });
            }
        }
        let link_hits = |l: usize, o: &Obstacle| world[l].iter().any(|(p, s, bb)| o.hits_convex(p, s, bb));
        for o in obstacles {
            for &l in &self.links_with_shapes {
                if link_hits(l, o) {
                    return Some(CollisionPair { a: name(l), b: o.name.clone() });
                }
            }
        }
        for object in attached {
            let pose = link_poses[object.link] * object.pose_in_link;
            let held = Obstacle::solid(&object.name, &object.solid, &pose);
            for o in obstacles {
                if held.hits(o) {
                    return Some(CollisionPair { a: object.name.clone(), b: o.name.clone() });
                }
            }
            for &l in &self.links_with_shapes {
                if object.allowed_links.contains(&l) || l == object.link {
                    continue;
                }
                if link_hits(l, &held) {
                    return Some(CollisionPair { a: object.name.clone(), b: name(l) });
                }
            }
        }
        None
    }
}
