//! The step planner on the seed scenes: every step planned, key poses and
//! straight-line waypoints within the IK tolerance, OMPL paths free of
//! self-collision and of the table when re-checked densely here, the timed
//! trajectory within the joint limits, and the same seed giving the same plan.

use kumitate::grasp::{plan_scene, Gripper};
use kumitate::math::Pose;
use kumitate::motion::overlap::ScheduleMode;
use kumitate::motion::steps::{plan_steps, SegmentKind, StepOptions};
use kumitate::motion::timing::build_trajectory;
use kumitate::motion::totg::smooth_pieces;
use kumitate::robot::collision::Obstacle;
use kumitate::robot::Robot;
use kumitate::scene::{self, ContactGraph};
use kumitate::sequence::{self, Search, SequenceOptions};
use std::path::Path;
use std::sync::Arc;

fn plan(name: &str, seed: u64) -> (kumitate::scene::Scene, Arc<Robot>, kumitate::motion::steps::MotionPlan) {
    plan_scheduled(name, seed, ScheduleMode::default())
}

fn plan_scheduled(name: &str, seed: u64, schedule: ScheduleMode) -> (kumitate::scene::Scene, Arc<Robot>, kumitate::motion::steps::MotionPlan) {
    let scene = scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"))).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), seed, false);
    let contacts = ContactGraph::build(&scene);
    let seq = sequence::plan(&scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    let motion = plan_steps(&scene, robot.clone(), &sets, &seq, StepOptions { seed, schedule, ..Default::default() }).unwrap_or_else(|e| panic!("{name}: {e}"));
    (scene, robot, motion)
}

fn check_scene(name: &str) {
    let (scene, robot, motion) = plan(name, 0);
    check_motion(name, &scene, &robot, &motion);
}

/// Checks a scene's motion plan; returns how many corners are blended.
fn check_motion(name: &str, scene: &kumitate::scene::Scene, robot: &Robot, motion: &kumitate::motion::steps::MotionPlan) -> usize {
    assert_eq!(motion.steps.len(), scene.parts.iter().filter(|p| !p.fixed).count(), "{name}: every part but the fixed ones gets a step");
    let table = Obstacle::table(scene.table.height, scene.table.center, scene.table.size);
    let mut blended = 0;
    for step in &motion.steps {
        let part = &scene.parts[step.part];
        assert!(step.ik.max_position_error <= 1e-4 + 1e-12, "{name} {}: IK error {} m", part.name, step.ik.max_position_error);
        assert!(step.ik.max_orientation_error <= 0.1f64.to_radians() + 1e-12);
        assert!(step.ik.waypoints_checked > 100, "approach, lift, insertion and retreat are checked waypoint by waypoint");
        // The insertion ends with the TCP at the goal grasp.
        let arm = robot.arm(&step.arm).expect("arm");
        let insert = step.segments.iter().find(|s| s.kind == SegmentKind::Insert).expect("insert segment");
        let last = insert.waypoints.last().expect("waypoints");
        let tcp = scene.robot.base * arm.tcp_pose(&robot.model, last, &arm.group_values(&robot.model, last));
        let goal = part.goal * step.tcp_in_part;
        assert!((tcp.translation.vector - goal.translation.vector).norm() < 1e-4, "{name} {}: insertion ends off the goal", part.name);
        // Insertion waypoints at most 2 mm apart.
        for w in insert.waypoints.windows(2) {
            let a = arm.tcp_pose(&robot.model, &w[0], &arm.group_values(&robot.model, &w[0]));
            let b = arm.tcp_pose(&robot.model, &w[1], &arm.group_values(&robot.model, &w[1]));
            assert!((a.translation.vector - b.translation.vector).norm() <= 0.002 + 1e-6);
        }
        // OMPL paths, re-checked densely (0.005 rad) against self-collision and the table.
        for seg in step.segments.iter().filter(|s| s.planner.is_some()) {
            for w in seg.waypoints.windows(2) {
                let d = w[0].iter().zip(&w[1]).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
                let n = ((d / 0.005).ceil() as usize).max(1);
                for k in 0..=n {
                    let t = k as f64 / n as f64;
                    let q: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| a + t * (b - a)).collect();
                    let poses = robot.link_poses(&Pose::identity(), &q);
                    assert_eq!(robot.collision.first_collision(&robot.model, &poses, std::slice::from_ref(&table), &[]), None, "{name} {}: {:?} path collides", part.name, seg.kind);
                }
            }
            // The blends the trajectory takes instead of the corners, re-checked as densely.
            assert_eq!(seg.blends.len(), seg.waypoints.len(), "{name}: a blend deviation per waypoint");
            for path in smooth_pieces(&seg.waypoints, &seg.blends) {
                for (_, arc) in path.arcs(0.005) {
                    blended += 1;
                    for q in arc {
                        let poses = robot.link_poses(&Pose::identity(), &q);
                        assert_eq!(robot.collision.first_collision(&robot.model, &poses, std::slice::from_ref(&table), &[]), None, "{name} {}: a blend of the {:?} path collides", part.name, seg.kind);
                    }
                }
            }
        }
    }
    // The timed trajectory respects velocity and acceleration limits (finite
    // differences), blended (the default) and stopping at every vertex.
    let mut stopping = motion.clone();
    stopping.steps.iter_mut().flat_map(|s| s.segments.iter_mut()).for_each(|s| s.blends.clear());
    let (fast, _) = build_trajectory(&robot, &motion);
    let (slow, _) = build_trajectory(&robot, &stopping);
    let duration = |t: &kumitate::motion::trajectory::Trajectory| t.times.last().copied().unwrap_or(0.0);
    // Blending never slows a plan down; with a blended corner it is faster.
    assert!(duration(&fast) <= duration(&slow), "{name}: blended {} s, stopping {} s", duration(&fast), duration(&slow));
    assert_eq!(blended > 0, duration(&fast) < duration(&slow), "{name}: {blended} blends, blended {} s, stopping {} s", duration(&fast), duration(&slow));
    for trajectory in [fast, slow] {
        crate::common::assert_joint_limits(name, robot, &trajectory);
    }
    blended
}

#[test]
fn soma3_plans_with_ik_feasible_collision_free_motion() {
    check_scene("soma3");
}

#[test]
fn soma4_plans_with_ik_feasible_collision_free_motion() {
    // soma4's OMPL paths (seed 0, one arm at a time) have a corner after
    // simplification: it is blended. (Both arms at once, its paths are straight.)
    let (scene, robot, motion) = plan_scheduled("soma4", 0, ScheduleMode::Sequential);
    assert!(check_motion("soma4", &scene, &robot, &motion) > 0, "soma4: a corner is blended");
}

/// soma3 planned with OMPL's raw RRTConnect paths (no simplifier): many
/// corners, each blended where the robot checker passes the arc.
fn soma3_unsimplified() -> (kumitate::scene::Scene, Arc<Robot>, kumitate::motion::steps::MotionPlan) {
    use kumitate::motion::joint_planner::Ompl;
    use kumitate::motion::steps::plan_steps_with;
    use kumitate::motion::PlanOptions;
    let scene = scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soma3.toml")).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let contacts = ContactGraph::build(&scene);
    let seq = sequence::plan(&scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    let options = StepOptions::default();
    let ompl = Ompl { options: PlanOptions { simplify: false, seed: 1, ..PlanOptions::default() } };
    let motion = plan_steps_with(&scene, robot.clone(), &sets, &seq, options, &[], &ompl).expect("motion");
    (scene, robot, motion)
}

#[test]
fn raw_rrt_paths_are_blended_through_their_corners_within_the_limits() {
    let (scene, robot, motion) = soma3_unsimplified();
    let corners: usize = motion.steps.iter().flat_map(|s| &s.segments).map(|s| s.blends.len().saturating_sub(2)).sum();
    let blended = check_motion("soma3 unsimplified", &scene, &robot, &motion);
    assert!(corners >= 10 && blended * 2 >= corners, "{blended} of {corners} corners blended");
}

#[test]
fn soma5_plans_with_ik_feasible_collision_free_motion() {
    check_scene("soma5");
}

#[test]
fn switch_plans_with_ik_feasible_collision_free_motion() {
    check_scene("switch");
}

#[test]
fn fixture_plans_with_ik_feasible_collision_free_motion() {
    check_scene("fixture");
}

#[test]
fn the_same_seed_gives_the_same_motion() {
    let (_, _, a) = plan("soma3", 3);
    let (_, _, b) = plan("soma3", 3);
    assert_eq!(a.order, b.order);
    for (x, y) in a.steps.iter().zip(&b.steps) {
        assert_eq!((x.arm.as_str(), x.grasp_id), (y.arm.as_str(), y.grasp_id));
        for (s, t) in x.segments.iter().zip(&y.segments) {
            assert_eq!(s.waypoints, t.waypoints);
        }
    }
}

// ------------------------------------------------ the fallback order, with a scripted joint planner

use kumitate::motion::failure::StepFailure;
use kumitate::motion::joint_planner::{JointPath, JointPlanner, JointQuery};
use std::sync::Mutex;

/// A joint planner that answers from a script: a straight path from start to
/// goal, or a failure when `fails` says so. Every query is logged.
struct Scripted {
    fails: Box<dyn Fn(&JointQuery, &[(String, String, &'static str)]) -> bool + Sync>,
    log: Mutex<Vec<(String, String, &'static str)>>,
}

impl JointPlanner for Scripted {
    fn plan(&self, query: JointQuery) -> Result<JointPath, StepFailure> {
        let mut log = self.log.lock().unwrap();
        let fail = (self.fails)(&query, &log);
        log.push((query.arm.to_string(), query.part.to_string(), query.segment));
        if fail {
            return Err(StepFailure::JointPath { segment: query.segment, status: None, error: Some("scripted failure".into()) });
        }
        Ok(JointPath { waypoints: vec![query.start.to_vec(), query.goal.to_vec()], planning_ms: 0.0 })
    }
}

fn plan_scripted(name: &str, fails: impl Fn(&JointQuery, &[(String, String, &'static str)]) -> bool + Sync + 'static) -> (kumitate::scene::Scene, kumitate::Result<kumitate::motion::steps::MotionPlan>, Vec<(String, String, &'static str)>) {
    let scene = scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"))).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let contacts = ContactGraph::build(&scene);
    let seq = sequence::plan(&scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    let planner = Scripted { fails: Box::new(fails), log: Mutex::new(Vec::new()) };
    let motion = kumitate::motion::steps::plan_steps_with(&scene, robot, &sets, &seq, StepOptions::default(), &[], &planner);
    let log = planner.log.into_inner().unwrap();
    (scene, motion, log)
}

#[test]
fn a_failed_transfer_moves_on_to_the_next_grasp_of_the_same_arm() {
    // The first two transfers fail: the first step takes its third grasp.
    let (_, motion, _) = plan_scripted("soma3", |q, log| q.segment == "transfer" && log.iter().filter(|e| e.2 == "transfer").count() < 2);
    let motion = motion.expect("a plan");
    let joint: Vec<_> = motion.fallbacks.iter().filter(|f| f.cause == "joint_path").collect();
    assert_eq!(joint.len(), 2, "{:?}", motion.fallbacks);
    assert_eq!((joint[0].step, joint[1].step), (Some(0), Some(0)));
    assert_eq!(joint[0].arm, joint[1].arm, "the same arm, next grasp");
    assert_ne!(joint[0].grasp_id, joint[1].grasp_id);
    assert_eq!(motion.steps[0].arm, joint[0].arm.clone().unwrap(), "and the arm then succeeds");
    assert!(!joint.iter().any(|f| Some(f.grasp_id.unwrap()) == Some(motion.steps[0].grasp_id)), "the grasp used is not one that failed");
    assert!(matches!(joint[0].failure, StepFailure::BothTurns { .. }), "a grasp is given up after both turns: {:?}", joint[0].failure);
}

#[test]
fn an_arm_that_never_gets_a_path_hands_the_step_to_the_other_arm() {
    let (scene, motion, log) = plan_scripted("soma3", |q, _| q.arm == "left");
    let motion = motion.expect("the right arm does everything");
    assert!(motion.steps.iter().all(|s| s.arm == "right"), "{:?}", motion.steps.iter().map(|s| &s.arm).collect::<Vec<_>>());
    // The left arm is tried first for parts waiting on its side (+y in the
    // robot's frame), and it failed there before the right arm took over.
    let on_left: Vec<&str> = scene.parts.iter().filter(|p| (scene.robot.base.inverse() * p.start).translation.vector.y >= 0.0).map(|p| p.name.as_str()).collect();
    assert!(!on_left.is_empty(), "soma3 has parts waiting on the left");
    for part in on_left {
        assert!(log.iter().any(|e| e.0 == "left" && e.1 == part), "the left arm was tried for {part}");
    }
    assert!(motion.fallbacks.iter().filter(|f| f.cause == "joint_path").all(|f| f.arm.as_deref() == Some("left")));
}

#[test]
fn a_step_no_candidate_can_plan_moves_on_to_the_next_order() {
    // soma4: L fails whenever Tri has not been planned yet in the current
    // order (each order starts again with T): T-Tri-L-Z works, T-L-Tri-Z not.
    // The first optimal order is T-Tri-L-Z, so to see the order fallback, L
    // fails in the first order tried and then never again.
    let (scene, motion, _) = plan_scripted("soma4", |q, log| {
        let orders_started = log.iter().filter(|e| e.1 == "T" && e.2 == "transit").count();
        q.part == "L" && orders_started <= 1
    });
    let motion = motion.expect("a later order works");
    let names: Vec<&str> = motion.order.iter().map(|&i| scene.parts[i].name.as_str()).collect();
    let given_up: Vec<_> = motion.fallbacks.iter().filter(|f| f.cause == "no_candidate").collect();
    assert_eq!(given_up.len(), 1, "exactly the first order is given up: {:?}", motion.fallbacks.iter().map(|f| (&f.cause, &f.reason)).collect::<Vec<_>>());
    assert!(given_up[0].step.is_none() && given_up[0].arm.is_none(), "an order-level record has no step or arm");
    assert!(matches!(&given_up[0].failure, StepFailure::NoCandidate { part, .. } if part == "L"));
    assert_ne!(given_up[0].order.iter().map(String::as_str).collect::<Vec<_>>(), names, "the executed order is another one");
    assert_eq!(names.len(), 4);
}

#[test]
fn when_no_path_exists_anywhere_the_error_counts_the_failures_by_kind() {
    let (_, motion, log) = plan_scripted("soma3", |_, _| true);
    let message = motion.err().expect("nothing can be planned").to_string();
    assert!(message.contains("no order could be executed by the robot"), "{message}");
    // Both arms' budgets of 40 grasps, each tried as found and turned.
    let transits = log.iter().filter(|e| e.2 == "transit").count();
    assert!(transits >= 2, "{transits}");
    assert!(message.contains(" x left arm: transit: scripted failure; turned 180 deg: transit: scripted failure"), "{message}");
    assert!(message.contains(" x right arm: transit: scripted failure"), "{message}");
}

/// Seven identical free cubes (crate::sequence::free_cubes_toml): all 7! = 5040
/// orders tie, and the sequence lists `max_orders` of them. The step planner
/// tries those, optimal first, and nothing else. Part c5 fails until c6 has
/// been planned, so the first listed order (c0 .. c5, c6) is given up and the
/// second (c0 .. c6, c5) executed; with one order listed, nothing is.
#[test]
fn the_step_planner_tries_only_the_listed_optimal_orders_in_order() {
    let text = crate::sequence::free_cubes_toml(7);
    let scene = scene::load_str(&text, Path::new("cubes7.toml")).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let contacts = ContactGraph::build(&scene);
    let c5_waits_for_c6 = |q: &JointQuery, log: &[(String, String, &'static str)]| q.part == "c5" && !log.iter().any(|e| e.1 == "c6");
    for max_orders in [2, 1] {
        let options = SequenceOptions { max_orders, ..SequenceOptions::default() };
        let seq = sequence::plan(&scene, &contacts, &sets, options, Search::Subsets, None).expect("sequence");
        assert_eq!((seq.optimal_count, seq.orders.len()), (5040, max_orders), "every order ties; only the listed ones are orders to try");
        let planner = Scripted { fails: Box::new(c5_waits_for_c6), log: Mutex::new(Vec::new()) };
        let motion = kumitate::motion::steps::plan_steps_with(&scene, robot.clone(), &sets, &seq, StepOptions::default(), &[], &planner);
        if max_orders == 1 {
            let message = motion.err().expect("the only listed order fails").to_string();
            assert!(message.contains("no order could be executed by the robot"), "{message}");
            assert!(message.contains("5039 more co-optimal orders were not listed and not tried"), "{message}");
            continue;
        }
        let motion = motion.unwrap_or_else(|e| panic!("the second listed order works: {e}"));
        assert_eq!(motion.order, vec![0, 1, 2, 3, 4, 6, 5]);
        let given_up: Vec<_> = motion.fallbacks.iter().filter(|f| f.cause == "no_candidate").collect();
        assert_eq!(given_up.len(), 1, "only the first listed order is given up");
        assert_eq!(given_up[0].order, ["c0", "c1", "c2", "c3", "c4", "c5", "c6"]);
    }
}
