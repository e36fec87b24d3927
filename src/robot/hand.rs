//! Mounting a parallel-jaw hand on a robot: the hand links of the URDF (the
//! body the finger joints hang from, the two fingers, the TCP) take the
//! geometry and stroke of a gripper model, so that a scene can choose its hand
//! and the gripper file stays the one source of its dimensions.
//!
//! Convention (the bundled robot's): the finger joints' parent link is the
//! hand body, whose frame is the mounting face with +z the approach axis; the
//! TCP hangs from it by a fixed joint along +z; each finger joint is prismatic
//! along the closing axis y, its frame the TCP frame, 0 = fully open, and its
//! axis points towards the TCP (-y for the +y finger).

use super::config::Robot;
use super::model::JointKind;
use crate::math::{Point3, Pose, Vec3};
use parry3d_f64::shape::SharedShape;

/// A box of the hand in the TCP frame, m.
#[derive(Debug, Clone, Copy)]
pub struct HandBoxGeometry {
    /// Centre, TCP frame.
    pub center: Point3,
    /// Half extents along the TCP axes.
    pub half_extents: Vec3,
}

/// The index of the pad among a finger link's shapes (the finger's linkage
/// first, then its pad): the MJCF writer marks that geom as a pad.
pub const PAD_SHAPE: usize = 1;

/// What a robot needs of a parallel-jaw hand, m.
#[derive(Debug, Clone, Copy)]
pub struct HandGeometry {
    /// Largest opening between the pads.
    pub stroke: f64,
    /// Mounting face to TCP along +z.
    pub flange_to_tcp: f64,
    /// The body, TCP frame.
    pub palm: HandBoxGeometry,
    /// The +y finger's linkage, fully open, TCP frame (the other is mirrored).
    pub finger: HandBoxGeometry,
    /// The +y pad, fully open, TCP frame.
    pub pad: HandBoxGeometry,
}

fn shape(b: &HandBoxGeometry, mirror: f64) -> (Pose, SharedShape) {
    let h = b.half_extents;
    (Pose::translation(b.center.x, mirror * b.center.y, b.center.z), SharedShape::cuboid(h.x, h.y, h.z))
}

impl Robot {
    /// The largest opening of the hand of arm `arm`: twice the travel of its
    /// first finger joint, m (`None` when the arm has no hand).
    pub fn stroke(&self, arm: &str) -> Option<f64> {
        let joint = self.grippers.get(arm)?.first()?;
        let j = self.model.joint(joint)?;
        Some(2.0 * self.model.joints[j].upper)
    }

    /// Replaces every hand of the robot by `hand` (see the module's convention);
    /// an error says which link or joint does not follow it.
    pub fn mount_hand(&mut self, hand: &HandGeometry) -> Result<(), String> {
        let tcp_pose = Pose::translation(0.0, 0.0, hand.flange_to_tcp);
        for arm in self.arms.clone() {
            let Some(fingers) = self.grippers.get(&arm.name).cloned() else { continue };
            let tcp_joint = self.model.links[arm.tcp_link].parent_joint.ok_or_else(|| format!("arm {}: the TCP link has no parent joint", arm.name))?;
            let body = self.model.joints[tcp_joint].parent;
            let t = &self.model.joints[tcp_joint];
            if t.kind != JointKind::Fixed || t.origin.rotation.angle() > 1e-9 || t.origin.translation.vector.xy().norm() > 1e-9 {
                return Err(format!("joint \"{}\": a hand is mounted on a TCP fixed on its body's z axis", t.name));
            }
            self.model.joints[tcp_joint].origin = tcp_pose;
            self.model.links[body].shapes = vec![shape(&hand.palm, 1.0)].into_iter().map(|(p, s)| (tcp_pose * p, s)).collect();
            for name in &fingers {
                let j = self.model.joint(name).ok_or_else(|| format!("finger joint \"{name}\" does not exist"))?;
                let joint = &self.model.joints[j];
                if joint.kind != JointKind::Prismatic || joint.parent != body || joint.axis.y.abs() < 1.0 - 1e-9 {
                    return Err(format!("finger joint \"{name}\": a hand is mounted on prismatic fingers along y, hanging from the hand body"));
                }
                // The finger on +y closes along -y.
                let side = -joint.axis.y.signum();
                let child = joint.child;
                self.model.joints[j].origin = tcp_pose;
                self.model.joints[j].lower = 0.0;
                self.model.joints[j].upper = 0.5 * hand.stroke;
                // The pad at PAD_SHAPE.
                self.model.links[child].shapes = vec![shape(&hand.finger, side), shape(&hand.pad, side)];
            }
        }
        self.collision = super::collision::RobotCollision::new(&self.model, &self.self_collision_skip)?;
        Ok(())
    }
}
