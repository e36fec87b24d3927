//! The layout `plan` gives the order: every waiting part where an arm can
//! pick it (a collision-free IK solution at the grasp and the pregrasp of a
//! grasp its step leaves accessible, with the assembly so far in the way),
//! and a place out of reach fails that test.

use kumitate::geometry::Solid;
use kumitate::grasp::{plan_scene, Gripper};
use kumitate::math::{Pose, Vec3};
use kumitate::motion::reach::picks_at;
use kumitate::motion::steps::{rank_grasps, StepOptions};
use kumitate::robot::Robot;
use kumitate::scene::{self, ContactGraph};
use kumitate::sequence::{self, Search, SequenceOptions};
use std::path::Path;
use std::sync::Arc;

#[test]
fn every_waiting_part_is_laid_out_where_an_arm_can_pick_it_and_a_place_out_of_reach_is_refused() {
    let mut scene = scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soma5.toml")).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let seq = sequence::plan(&scene, &ContactGraph::build(&scene), &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    let pregrasp = StepOptions::default().pregrasp_distance;
    let layout = kumitate::pipeline::lay_out_for_the_order(&mut scene, &sets, &seq, &robot, pregrasp, 0).expect("layout");
    assert!(layout.warnings.is_empty(), "{:?}", layout.warnings);
    let best = &seq.orders[0];
    for (k, &i) in best.order.iter().enumerate() {
        let part = &scene.parts[i];
        let around: Vec<(Arc<Solid>, Pose)> = best.order[..k].iter().map(|&p| (scene.parts[p].solid.clone(), scene.parts[p].goal)).collect();
        let grasps = rank_grasps(&sets[i], &part.goal, &best.steps[k].accessible);
        let pick = |start: &Pose| picks_at(&robot, &scene.robot.base, &scene.table, &around, &sets[i], &grasps, 24, start, pregrasp, 0);
        let hand = pick(&part.start).unwrap_or_else(|| panic!("{} waits where no arm picks it: {:?}", part.name, part.start.translation.vector));
        assert_eq!(hand.len(), 2, "the hand's boxes at the grasp and at the pregrasp");
        // The same part 1.5 m farther from the robot than where it waits is out of reach.
        let away = (part.start.translation.vector - scene.robot.base.translation.vector).component_mul(&Vec3::new(1.0, 1.0, 0.0)).normalize() * 1.5;
        let far = Pose::from_parts((part.start.translation.vector + away).into(), part.start.rotation);
        assert!(pick(&far).is_none(), "{} is picked 1.5 m farther away", part.name);
    }
}
