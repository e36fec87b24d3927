//! The layout the sequence asks for: waiting parts turned so that a grasp the
//! assembly leaves accessible is free on the table, and on alternate sides of
//! the table so that both arms can work at once.

use crate::error::{Error, Result};
use crate::geometry::Solid;
use crate::grasp::{self, GraspSet};
use crate::math::{Pose, Rotation, Vec3};
use crate::motion::reach::picks_at;
use crate::motion::steps::rank_grasps;
use crate::robot::Robot;
use crate::scene::layout::{self, Side};
use crate::scene::Scene;
use crate::sequence::SequenceResult;
use std::sync::Arc;

/// How many of a part's accessible grasps (those whose hand is free there,
/// in the step planner's order) the pick test tries at a place on the table
/// before it gives the place up.
const PICK_GRASPS_TRIED: usize = 24;

/// What [`lay_out_for_the_order`] did.
#[derive(Debug, Clone, Default)]
pub struct Layout {
    /// The parts turned onto another resting face.
    pub turned: Vec<String>,
    /// Parts left where the robot cannot pick them, and why.
    pub warnings: Vec<String>,
}

/// The paper's accessible grasps at both poses: a part that waits on the table
/// in an orientation where none of the grasps accessible at its step of the best
/// order is free of the table (a post lying down, grasped from the side in the
/// assembly) is turned onto the resting face that frees the most of them; the
/// layout is then redone. Parts with a free accessible grasp keep their
/// orientation. With two arms, waiting parts also alternate between the
/// robot's left and right in the order of insertion
/// ([`alternating_sides`]). Every waiting part is laid out again where the
/// robot can pick it ([`picks_at`]: the best [`PICK_GRASPS_TRIED`]
/// accessible grasps, with the `pregrasp_distance` of the motion planner),
/// the nearest such place to the assembly first.
pub fn lay_out_for_the_order(scene: &mut Scene, sets: &[Arc<GraspSet>], result: &SequenceResult, robot: &Robot, pregrasp_distance: f64, seed: u64) -> Result<Layout> {
    let two_arms = robot.arms.len() >= 2;
    let Some(best) = result.orders.first().filter(|o| o.score > 0.0) else { return Ok(Layout::default()) };
    let table = grasp::Obstacles::new(Some(scene.table.height), &[]);
    let free_grasps = |part: usize, rotation: &Rotation| -> usize {
        let Some(k) = best.order.iter().position(|&p| p == part) else { return 0 };
        let solid = &scene.parts[part].solid;
        let lowest = solid.surface.vertices.iter().map(|v| (rotation * v).z).fold(f64::INFINITY, f64::min);
        let pose = Pose::from_parts(Vec3::new(0.0, 0.0, scene.table.height - lowest).into(), *rotation);
        best.steps[k].accessible.iter().filter(|&&g| grasp::grasp_collision(&sets[part].grasps[g], &sets[part].hands[g], &pose, &table).is_none()).count()
    };
    let mut turned = Vec::new();
    let mut choice: Vec<Option<usize>> = vec![None; scene.parts.len()];
    for (i, p) in scene.parts.iter().enumerate().filter(|(_, p)| p.start_is_auto) {
        if free_grasps(i, &p.start.rotation) > 0 {
            continue;
        }
        let orientations = layout::resting_orientations(&p.solid.surface.vertices, &p.solid.unit_mass.center_of_mass, &p.goal.rotation);
        // The most freed grasps among stable faces; the nearer orientation wins ties.
        let best_face = orientations
            .iter()
            .enumerate()
            .filter(|(_, o)| o.tipping_angle >= layout::MIN_RESTING_TIPPING_ANGLE)
            .map(|(k, o)| (k, free_grasps(i, &o.rotation)))
            .filter(|&(_, n)| n > 0)
            .fold(None, |best: Option<(usize, usize)>, x| if best.is_none_or(|b| x.1 > b.1) { Some(x) } else { best });
        if let Some((k, _)) = best_face {
            choice[i] = Some(k);
            turned.push(p.name.clone());
        }
    }
    let sides = if two_arms { alternating_sides(scene, &best.order) } else { vec![None; scene.parts.len()] };
    // The grasps each part's step leaves accessible, in the order the step
    // planner tries them.
    let pickable: Vec<Vec<usize>> =
        (0..scene.parts.len()).map(|i| best.order.iter().position(|&p| p == i).map_or_else(Vec::new, |k| rank_grasps(&sets[i], &scene.parts[i].goal, &best.steps[k].accessible))).collect();
    // What is in the way of each pick: the parts placed before it, at their
    // goals, and the parts whose start the scene gives.
    let around: Vec<Vec<(Arc<Solid>, Pose)>> = (0..scene.parts.len())
        .map(|i| {
            let before = best.order.iter().take_while(|&&p| p != i).map(|&p| (scene.parts[p].solid.clone(), scene.parts[p].goal));
            let given = scene.parts.iter().enumerate().filter(|&(k, p)| k != i && !p.start_is_auto && !p.fixed).map(|(_, p)| (p.solid.clone(), p.start));
            before.chain(given).collect()
        })
        .collect();
    let (base, table) = (scene.robot.base, scene.table);
    let pick = |i: usize, start: &Pose| picks_at(robot, &base, &table, &around[i], &sets[i], &pickable[i], PICK_GRASPS_TRIED, start, pregrasp_distance, seed);
    let path = scene.path.display().to_string();
    let warnings = layout::assign_start_poses_where(scene, &best.order, |i, _| choice[i], |i| sides[i], pick).map_err(|reason| Error::Infeasible(format!("{path}: {reason}")))?;
    Ok(Layout { turned, warnings })
}

/// The side of the table part `i` waits on now (`None`: a fixed part).
fn current_side(scene: &Scene, i: usize) -> Option<Side> {
    let p = &scene.parts[i];
    let centre = p.solid.world_aabb(&p.start).center();
    (!p.fixed).then(|| Side::of(&scene.robot.base, &[centre.x, centre.y]))
}

/// Both arms at once need the next part on the other arm's side: the side
/// each automatically laid-out part should wait on, alternating along
/// `order` from the side its first moved part waits on now (a part whose
/// start the scene gives keeps it, and the alternation goes on from there;
/// fixed parts are skipped).
fn alternating_sides(scene: &Scene, order: &[usize]) -> Vec<Option<Side>> {
    let mut sides = vec![None; scene.parts.len()];
    let mut next: Option<Side> = None;
    for &i in order {
        let Some(now) = current_side(scene, i) else { continue };
        let p = &scene.parts[i];
        let side = if p.start_is_auto { next.unwrap_or(now) } else { now };
        if p.start_is_auto {
            sides[i] = Some(side);
        }
        next = Some(side.other());
    }
    sides
}

