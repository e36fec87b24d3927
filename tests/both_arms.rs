//! Both arms at once (`--schedule parallel`, the default): on the seed
//! scenes the next pick overlaps the previous step, the plan is shorter than
//! the same scene one arm at a time (`--schedule sequential`), every joint
//! stays within its velocity and acceleration limits with both arms moving,
//! the arms (and the parts in their hands) never touch each other at any 10
//! ms sample, checked with the robot's collision model, and the waist never
//! turns while the other arm moves. The plans are shared between the tests.

use kumitate::grasp::{plan_scene, Gripper};
use kumitate::math::Pose;
use kumitate::motion::overlap::ScheduleMode;
use kumitate::motion::steps::{plan_steps, MotionPlan, SegmentKind, StepOptions};
use kumitate::motion::timing::{build_trajectory, trajectory_joints, SAMPLE_RATE};
use kumitate::motion::trajectory::Trajectory;
use kumitate::robot::collision::Attached;
use kumitate::robot::Robot;
use kumitate::scene::{self, ContactGraph, Scene};
use kumitate::sequence::{self, Search, SequenceOptions};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// A seed scene planned both ways from the same grasps and sequence.
struct Both {
    scene: Scene,
    robot: Arc<Robot>,
    parallel: (MotionPlan, Trajectory, Vec<Vec<(f64, f64)>>),
    sequential: (MotionPlan, Trajectory, Vec<Vec<(f64, f64)>>),
}

fn plan_both(name: &str) -> Both {
    let mut scene = scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"))).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let seq = sequence::plan(&scene, &ContactGraph::build(&scene), &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    // The layout `kumitate plan` gives the order.
    kumitate::pipeline::lay_out_for_the_order(&mut scene, &sets, &seq, &robot, StepOptions::default().pregrasp_distance, 0).expect("layout");
    let timed = |schedule: ScheduleMode| {
        let motion = plan_steps(&scene, robot.clone(), &sets, &seq, StepOptions { schedule, ..Default::default() }).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (trajectory, spans) = build_trajectory(&robot, &motion);
        (motion, trajectory, spans)
    };
    let (parallel, sequential) = (timed(ScheduleMode::Parallel), timed(ScheduleMode::Sequential));
    Both { scene, robot, parallel, sequential }
}

fn planned(name: &str) -> &'static Both {
    static SOMA3: OnceLock<Both> = OnceLock::new();
    static SOMA5: OnceLock<Both> = OnceLock::new();
    static SWITCH: OnceLock<Both> = OnceLock::new();
    let cell = match name {
        "soma3" => &SOMA3,
        "soma5" => &SOMA5,
        _ => &SWITCH,
    };
    cell.get_or_init(|| plan_both(name))
}

const SCENES: [&str; 3] = ["soma3", "soma5", "switch"];

fn duration(t: &Trajectory) -> f64 {
    t.times.last().copied().unwrap_or(0.0)
}

#[test]
fn both_arms_at_once_are_faster_than_one_at_a_time_and_overlap_steps() {
    for name in SCENES {
        let b = planned(name);
        let (motion, trajectory, spans) = &b.parallel;
        assert_eq!(motion.schedule, ScheduleMode::Parallel);
        assert_eq!(b.sequential.0.schedule, ScheduleMode::Sequential);
        let (p, s) = (duration(trajectory), duration(&b.sequential.1));
        assert!(p < s, "{name}: parallel {p} s is not shorter than sequential {s} s");
        eprintln!("{name}: parallel {p:.2} s, sequential {s:.2} s");
        // Some step starts before the one before it ends, on the other arm.
        let overlaps = (1..motion.steps.len()).filter(|&k| spans[k][0].0 < spans[k - 1].last().expect("segments").1 && motion.steps[k].arm != motion.steps[k - 1].arm).count();
        assert!(overlaps > 0, "{name}: no step overlaps the one before it");
        // Sequential: each step starts where the one before ended.
        let seq_spans = &b.sequential.2;
        for k in 1..seq_spans.len() {
            assert!(seq_spans[k][0].0 >= seq_spans[k - 1].last().expect("segments").1 - 1e-9, "{name}: sequential steps {} and {k} overlap", k - 1);
        }
        // Both arms move at once at some sample: their own joints change.
        let moving = |arm: &str, k: usize| {
            let columns = arm_columns(&b.robot, arm);
            columns.iter().any(|&c| trajectory.samples[k][c] != trajectory.samples[k - 1][c])
        };
        assert!((1..trajectory.samples.len()).any(|k| moving("left", k) && moving("right", k)), "{name}: the arms never move at the same time");
    }
}

/// The trajectory columns of `arm`'s joints that no other arm moves.
fn arm_columns(robot: &Robot, arm: &str) -> Vec<usize> {
    let joints = trajectory_joints(robot);
    let mine = robot.arm(arm).expect("arm");
    (0..joints.len())
        .filter(|&c| {
            let joint = robot.model.movable[joints[c]];
            mine.joints.contains(&joint) && robot.arms.iter().filter(|a| a.joints.contains(&joint)).count() == 1
        })
        .collect()
}

#[test]
fn both_arms_at_once_keep_every_joint_within_its_limits() {
    for name in SCENES {
        let b = planned(name);
        crate::common::assert_joint_limits(name, &b.robot, &b.parallel.1);
    }
}

#[test]
fn the_arms_never_touch_each_other_or_the_other_hands_part() {
    for name in SCENES {
        let b = planned(name);
        let (motion, trajectory, spans) = &b.parallel;
        let robot = &b.robot;
        let model = &robot.model;
        let columns = trajectory_joints(robot);
        let dt = 1.0 / SAMPLE_RATE;
        let mut q = robot.home.clone();
        let mut poses = vec![Pose::identity(); model.links.len()];
        let mut checked = 0;
        for (k, row) in trajectory.samples.iter().enumerate() {
            let t = k as f64 * dt;
            for (c, &i) in columns.iter().enumerate() {
                q[i] = row[c];
            }
            for (side, opening) in ["left", "right"].iter().zip(trajectory.grippers[k]) {
                let stroke = robot.stroke(side).expect("hand");
                for j in robot.grippers.get(*side).into_iter().flatten() {
                    let i = model.joints[model.joint(j).expect("finger")].q_index.expect("movable");
                    q[i] = 0.5 * (stroke - opening);
                }
            }
            model.link_poses(&q, &mut poses);
            // The parts in the hands: from the grasp to the end of the release.
            let held: Vec<Attached> = motion
                .steps
                .iter()
                .zip(spans)
                .filter(|(s, sp)| {
                    let at = |kind: SegmentKind| s.segments.iter().position(|g| g.kind == kind).map(|i| sp[i]);
                    matches!((at(SegmentKind::Grasp), at(SegmentKind::Release)), (Some(g), Some(r)) if g.0 <= t && t <= r.1)
                })
                .map(|(s, _)| held_part(&b.scene, robot, s))
                .collect();
            assert_eq!(robot.collision.first_collision(model, &poses, &[], &held), None, "{name}: the robot at {t:.2} s");
            checked += 1;
        }
        assert_eq!(checked, trajectory.samples.len());
    }
}

/// Step `s`'s part attached to its hand, the fingers allowed to touch it.
fn held_part(scene: &Scene, robot: &Robot, s: &kumitate::motion::steps::PlannedStep) -> Attached {
    let arm = robot.arm(&s.arm).expect("arm");
    let model = &robot.model;
    let fingers = robot.grippers.get(&s.arm).into_iter().flatten().map(|j| model.joints[model.joint(j).expect("finger")].child).collect();
    let part = &scene.parts[s.part];
    Attached { name: part.name.clone(), link: arm.tcp_link, pose_in_link: s.tcp_in_part.inverse(), solid: part.solid.clone(), allowed_links: fingers }
}

#[test]
fn the_waist_turns_only_while_the_other_arm_is_still() {
    for name in SCENES {
        let b = planned(name);
        let trajectory = &b.parallel.1;
        let joints = trajectory_joints(&b.robot);
        let shared: Vec<usize> = (0..joints.len()).filter(|&c| b.robot.arms.iter().filter(|a| a.joints.contains(&b.robot.model.movable[joints[c]])).count() > 1).collect();
        assert!(!shared.is_empty(), "the NEXTAGE's waist is in both arm groups");
        let (left, right) = (arm_columns(&b.robot, "left"), arm_columns(&b.robot, "right"));
        let changes = |cols: &[usize], k: usize| cols.iter().any(|&c| trajectory.samples[k][c] != trajectory.samples[k - 1][c]);
        for k in 1..trajectory.samples.len() {
            if changes(&shared, k) {
                assert!(!(changes(&left, k) && changes(&right, k)), "{name}: the waist turns while both arms move at sample {k}");
            }
        }
    }
}
