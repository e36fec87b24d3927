//! Robot-aware graspability (`--graspability reachable`): which grasps an arm
//! can take where the part waits and where it is placed, and which a
//! handover would use when no arm can do both.

use crate::geometry::Solid;
use crate::grasp::{grasp_collision, GraspSet, Obstacles};
use crate::math::{Pose, Rotation, Vec3};
use crate::robot::collision::Obstacle;
use crate::robot::ik::{self, IkOptions};
use crate::robot::Robot;
use crate::scene::{Scene, Table};
use parry3d_f64::bounding_volume::Aabb;
use rayon::prelude::*;
use std::sync::Arc;

/// Where the arms reach one grasp of one part: per arm (robot order),
/// whether the hand is free of the table and the arm has an IK solution
/// (the grasp as planned or turned 180 degrees about its approach axis,
/// which a parallel-jaw hand cannot tell apart) at the pick pose (the part
/// at its start) and at the place pose (the part at its goal).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GraspReach {
    pub pick: Vec<bool>,
    pub place: Vec<bool>,
}

impl GraspReach {
    /// Whether one arm reaches the grasp both at the pick and at the place.
    pub fn one_arm(&self) -> bool {
        self.pick.iter().zip(&self.place).any(|(a, b)| *a && *b)
    }
}

/// Per part and grasp id, where the arms reach it ([`GraspReach`]); a fixed
/// part's grasps are reached by none (it is never grasped).
pub fn grasp_reach(scene: &Scene, robot: &Robot, grasps: &[Arc<GraspSet>], seed: u64) -> Vec<Vec<GraspReach>> {
    let base_inv = scene.robot.base.inverse();
    let opt = IkOptions { restarts: 6, seed, ..IkOptions::default() };
    let flip = Pose::from_parts(Default::default(), Rotation::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI));
    let none = || GraspReach { pick: vec![false; robot.arms.len()], place: vec![false; robot.arms.len()] };
    let table = Obstacles::new(Some(scene.table.height), &[]);
    scene
        .parts
        .iter()
        .zip(grasps)
        .map(|(part, set)| {
            if part.fixed {
                return vec![none(); set.grasps.len()];
            }
            set.grasps
                .par_iter()
                .zip(&set.hands)
                .map(|(g, hand)| {
                    let reaches = |arm: &crate::robot::Arm, at: &Pose| {
                        let reference = arm.group_values(&robot.model, &robot.home);
                        grasp_collision(g, hand, at, &table).is_none() && [g.tcp, g.tcp * flip].iter().any(|tcp| ik::solve(&robot.model, arm, &(base_inv * (at * tcp)), &robot.home, &reference, &opt).is_ok())
                    };
                    GraspReach { pick: robot.arms.iter().map(|a| reaches(a, &part.start)).collect(), place: robot.arms.iter().map(|a| reaches(a, &part.goal)).collect() }
                })
                .collect()
        })
        .collect()
}

/// Whether some arm of the robot standing at `robot_base` (world) can pick a
/// part waiting on `table` at `start` (world) with one of `grasp_ids` of its
/// `set`, with `around` (solids at world poses: the assembly so far, the
/// other waiting parts) in the way: the hand free of the table and of
/// `around` there, and a collision-free IK solution (the robot against
/// itself, the table and `around`) both at the grasp and
/// `pregrasp_distance` (m) back along the approach axis, the grasp as
/// planned or turned 180 degrees about that axis. The first `budget` grasps
/// whose hand is free are tried, in the order given. The arm moves its own
/// joints, the ones it shares with the other arm (the waist) at home as when
/// both arms work at once, or failing that its whole group. Returns the
/// hand's world boxes at the grasp and at the pregrasp of the first grasp
/// that fits (what must stay clear for the pick), or `None`.
#[allow(clippy::too_many_arguments)]
pub fn picks_at(
    robot: &Robot,
    robot_base: &Pose,
    table: &Table,
    around: &[(Arc<Solid>, Pose)],
    set: &GraspSet,
    grasp_ids: &[usize],
    budget: usize,
    start: &Pose,
    pregrasp_distance: f64,
    seed: u64,
) -> Option<Vec<Aabb>> {
    let base_inv = robot_base.inverse();
    let solids: Vec<(&Solid, Pose)> = around.iter().map(|(s, p)| (s.as_ref(), *p)).collect();
    let hand_obstacles = Obstacles::new(Some(table.height), &solids);
    let mut obstacles = vec![Obstacle::table_in(&base_inv, table.height, table.center, table.size)];
    obstacles.extend(around.iter().enumerate().map(|(k, (s, p))| Obstacle::solid(&format!("around {k}"), s, &(base_inv * p))));
    let opt = IkOptions { restarts: 6, seed, ..IkOptions::default() };
    let flip = Pose::from_parts(Default::default(), Rotation::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI));
    let back = Pose::translation(0.0, 0.0, -pregrasp_distance);
    let arms: Vec<crate::robot::Arm> = robot.arms.iter().flat_map(|a| super::overlap::locked_arm(robot, a).into_iter().chain([a.clone()])).collect();
    // A collision-free configuration of `arm` with its TCP at `target` (robot base frame).
    let free_at = |arm: &crate::robot::Arm, target: &Pose| {
        let reference = arm.group_values(&robot.model, &robot.home);
        ik::solve_several(&robot.model, arm, target, &robot.home, &reference, &opt, 6).is_ok_and(|solutions| {
            solutions.iter().any(|s| {
                let mut q = robot.home.clone();
                arm.set_group_values(&robot.model, &mut q, &s.q);
                robot.collision.first_collision(&robot.model, &robot.link_poses(&Pose::identity(), &q), &obstacles, &[]).is_none()
            })
        })
    };
    let mut free = grasp_ids.iter().filter_map(|&id| set.grasps.get(id).zip(set.hands.get(id))).filter(|(g, hand)| grasp_collision(g, hand, start, &hand_obstacles).is_none());
    free.by_ref().take(budget).find_map(|(g, hand)| {
        let tcp = [g.tcp, g.tcp * flip].into_iter().find(|tcp| {
            let at = base_inv * (start * tcp);
            arms.iter().any(|arm| free_at(arm, &at) && free_at(arm, &(at * back)))
        })?;
        let at = start * tcp;
        Some(vec![hand.world_aabb(&at), hand.world_aabb(&(at * back))])
    })
}

/// Per part and grasp id: whether the grasp is usable. A grasp some arm
/// reaches both at the pick and at the place is; when no grasp of a part is
/// (no arm can carry it alone), the part is handed over ([`super::handover`])
/// and the grasps usable at its step are those the inserting arm (the
/// taker) reaches at the place while the other arm (the giver) reaches some
/// grasp at the pick. Whether a giver's and a taker's grasp can hold the
/// part at once is decided by the step planner.
pub fn reachable_grasps(scene: &Scene, robot: &Robot, grasps: &[Arc<GraspSet>], seed: u64) -> Vec<Vec<bool>> {
    grasp_reach(scene, robot, grasps, seed).iter().map(|part| usable(part)).collect()
}

/// [`reachable_grasps`] of one part from its grasps' reach.
fn usable(part: &[GraspReach]) -> Vec<bool> {
    if part.iter().any(GraspReach::one_arm) {
        return part.iter().map(GraspReach::one_arm).collect();
    }
    let arms = part.first().map_or(0, |g| g.pick.len());
    // Arm `a` can pick the part with some grasp.
    let picks: Vec<bool> = (0..arms).map(|a| part.iter().any(|g| g.pick[a])).collect();
    part.iter().map(|g| (0..arms).any(|taker| g.place[taker] && (0..arms).any(|giver| giver != taker && picks[giver]))).collect()
}

#[cfg(test)]
mod tests {
    use super::{usable, GraspReach};

    fn reach(pick: [bool; 2], place: [bool; 2]) -> GraspReach {
        GraspReach { pick: pick.to_vec(), place: place.to_vec() }
    }

    #[test]
    fn a_grasp_one_arm_carries_is_usable_and_a_handover_counts_the_takers_grasps() {
        // One arm carries grasp 0: only such grasps count.
        assert_eq!(usable(&[reach([true, false], [true, false]), reach([false, true], [true, false])]), vec![true, false]);
        // No arm carries any: the left arm picks grasp 0, the right places grasp 1 (a handover).
        assert_eq!(usable(&[reach([true, false], [false, false]), reach([false, false], [false, true])]), vec![false, true]);
        // The same arm at both ends with different grasps is no handover, and nothing is usable.
        assert_eq!(usable(&[reach([true, false], [false, false]), reach([false, false], [true, false])]), vec![false, false]);
    }
}
