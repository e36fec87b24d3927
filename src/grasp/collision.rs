//! Does the hand at a grasp collide with the table or with placed parts? A broad
//! phase on bounding boxes, then parry's narrow phase on the hand's boxes
//! against the obstacles' exact geometry: the boxes of an orthogonal solid, the
//! triangle mesh (as a solid) of any other part.

use super::gripper::HandBox;
use super::Grasp;
use crate::geometry::clearing::shape_clearing_distance;
use crate::geometry::proximity::intersects_convex;
use crate::geometry::{Decomposition, Solid};
use crate::math::{Point3, Pose, Vec3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::query;
use parry3d_f64::shape::{Cuboid, Shape, SharedShape};

/// What the hand ran into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandHit {
    /// The table plane.
    Table,
    /// The obstacle with this index in the [`Obstacles`] list.
    Solid(usize),
}

/// A collision of the hand: which hand box hit what.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HandCollision {
    /// The hand box ("palm", "pad+", ...).
    pub hand_box: &'static str,
    /// The obstacle.
    pub obstacle: HandHit,
}

struct Piece {
    pose: Pose,
    shape: SharedShape,
    aabb: Aabb,
}

/// An obstacle's exact geometry.
enum Exact<'a> {
    /// The exact boxes of an orthogonal solid.
    Boxes(Vec<Piece>),
    /// Any other solid: its mesh, at a world pose.
    Mesh(&'a Solid, Pose),
}

struct Item<'a> {
    aabb: Aabb,
    exact: Exact<'a>,
}

/// A fixed set of obstacles, world frame, prepared for many hand queries.
pub struct Obstacles<'a> {
    table_height: Option<f64>,
    items: Vec<Item<'a>>,
}

impl<'a> Obstacles<'a> {
    /// The table plane z = `table_height` (if any) and solids at world poses.
    pub fn new(table_height: Option<f64>, solids: &[(&'a Solid, Pose)]) -> Obstacles<'a> {
        let items = solids
            .iter()
            .map(|&(solid, pose)| Item {
                aabb: solid.world_aabb(&pose),
                exact: if solid.decomposition == Decomposition::ExactBoxes {
                    Exact::Boxes(
                        solid
                            .pieces
                            .iter()
                            .map(|p| {
                                let world = pose * p.local;
                                Piece { aabb: p.shape.compute_aabb(&world), pose: world, shape: p.shape.clone() }
                            })
                            .collect(),
                    )
                } else {
                    Exact::Mesh(solid, pose)
                },
            })
            .collect();
        Obstacles { table_height, items }
    }
}

/// The hand's boxes for a grasp in the TCP frame, prepared once per grasp.
#[derive(Debug, Clone)]
pub struct HandShape {
    boxes: Vec<(&'static str, Pose, Cuboid)>,
    aabb: Aabb,
}

impl HandShape {
    /// The box around the hand with its TCP at `tcp_world` (world frame).
    pub fn world_aabb(&self, tcp_world: &Pose) -> Aabb {
        self.aabb.transform_by(tcp_world)
    }

    /// From hand boxes in the TCP frame.
    pub fn new(boxes: &[HandBox]) -> HandShape {
        let aabb = boxes.iter().map(|b| b.aabb()).reduce(|a, b| a.merged(&b)).unwrap_or_else(|| Aabb::new(Point3::origin(), Point3::origin()));
        HandShape {
            boxes: boxes.iter().map(|b| {
                let (pose, cuboid) = b.shape();
                (b.name, pose, cuboid)
            }).collect(),
            aabb,
        }
    }
}

/// The first collision of `hand` (TCP at `tcp_world`) with `obstacles`, if any.
/// Touching the table plane counts as a collision; so does touching a part.
pub fn hand_collision(hand: &HandShape, tcp_world: &Pose, obstacles: &Obstacles) -> Option<HandCollision> {
    if let Some(height) = obstacles.table_height {
        for (name, local, cuboid) in &hand.boxes {
            let pose = tcp_world * local;
            let r = pose.rotation.to_rotation_matrix();
            let h = cuboid.half_extents;
            let reach = r[(2, 0)].abs() * h.x + r[(2, 1)].abs() * h.y + r[(2, 2)].abs() * h.z;
            if pose.translation.vector.z - reach < height {
                return Some(HandCollision { hand_box: name, obstacle: HandHit::Table });
            }
        }
    }
    let hand_aabb = hand.aabb.transform_by(tcp_world);
    for (index, item) in obstacles.items.iter().enumerate() {
        if !hand_aabb.intersects(&item.aabb) {
            continue;
        }
        for (name, local, cuboid) in &hand.boxes {
            let pose = tcp_world * local;
            let box_aabb = cuboid.compute_aabb(&pose);
            if !box_aabb.intersects(&item.aabb) {
                continue;
            }
            let hit = match &item.exact {
                Exact::Boxes(pieces) => pieces
                    .iter()
                    .filter(|p| p.aabb.intersects(&box_aabb))
                    .any(|piece| query::intersection_test(&pose, cuboid, &piece.pose, piece.shape.as_ref()).unwrap_or(true)),
                Exact::Mesh(solid, solid_pose) => intersects_convex(solid, solid_pose, cuboid, &pose),
            };
            if hit {
                return Some(HandCollision { hand_box: name, obstacle: HandHit::Solid(index) });
            }
        }
    }
    None
}

/// Whether two hands overlap, each with its TCP at a world pose: two grasps
/// of one part held at once (a handover), checked box against box.
pub fn hands_collide(a: &HandShape, tcp_a: &Pose, b: &HandShape, tcp_b: &Pose) -> bool {
    if !a.aabb.transform_by(tcp_a).intersects(&b.aabb.transform_by(tcp_b)) {
        return false;
    }
    a.boxes.iter().any(|(_, local_a, box_a)| {
        let pose_a = tcp_a * local_a;
        b.boxes.iter().any(|(_, local_b, box_b)| query::intersection_test(&pose_a, box_a, &(tcp_b * local_b), box_b).unwrap_or(true))
    })
}

/// How far the hand (TCP at `tcp_world`) must move along the unit vector
/// `direction` (world) before every one of its boxes is farther than
/// `tolerance` from every solid (at world poses) for good: where a retreat
/// has cleared the assembly, m.
pub fn hand_clearing(hand: &HandShape, tcp_world: &Pose, direction: &Vec3, solids: &[(&Solid, Pose)], tolerance: f64) -> f64 {
    let mut clearing: f64 = 0.0;
    for (_, local, cuboid) in &hand.boxes {
        let pose = tcp_world * local;
        for (solid, solid_pose) in solids {
            clearing = clearing.max(shape_clearing_distance(cuboid, &pose, direction, solid, solid_pose, tolerance));
        }
    }
    clearing
}

/// Whether the hand at `grasp` on a part at `part_pose` collides with `obstacles`.
pub fn grasp_collision(grasp: &Grasp, hand: &HandShape, part_pose: &Pose, obstacles: &Obstacles) -> Option<HandCollision> {
    hand_collision(hand, &(part_pose * grasp.tcp), obstacles)
}
