//! Robot-aware graspability (`--graspability reachable`): which grasps an arm
//! can take both where the part waits and where it is placed.

use crate::grasp::GraspSet;
use crate::math::{Pose, Rotation, Vec3};
use crate::robot::ik::{self, IkOptions};
use crate::robot::Robot;
use crate::scene::Scene;
use rayon::prelude::*;
use std::sync::Arc;

/// Per part and grasp id: true when some arm has IK solutions (the grasp as
/// planned or turned 180 degrees about its approach axis, which a parallel-jaw
/// hand cannot tell apart) at the pick pose and at the place pose.
pub fn reachable_grasps(scene: &Scene, robot: &Robot, grasps: &[Arc<GraspSet>], seed: u64) -> Vec<Vec<bool>> {
    let base_inv = scene.robot.base.inverse();
    let opt = IkOptions { restarts: 6, seed, ..IkOptions::default() };
    let flip = Pose::from_parts(Default::default(), Rotation::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI));
    scene
        .parts
        .iter()
        .zip(grasps)
        .map(|(part, set)| {
            // A fixed part is never grasped.
            if part.fixed {
                return vec![false; set.grasps.len()];
            }
            set.grasps
                .par_iter()
                .map(|g| {
                    robot.arms.iter().any(|arm| {
                        let reference = arm.group_values(&robot.model, &robot.home);
                        [g.tcp, g.tcp * flip].iter().any(|tcp| {
                            let pick = base_inv * (part.start * tcp);
                            let place = base_inv * (part.goal * tcp);
                            ik::solve(&robot.model, arm, &pick, &robot.home, &reference, &opt).is_ok()
                                && ik::solve(&robot.model, arm, &place, &robot.home, &reference, &opt).is_ok()
                        })
                    })
                })
                .collect()
        })
        .collect()
}
