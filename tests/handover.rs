//! Handover (issue #17, item 3), on two scenes of the UR5e cell (its arms
//! reach different sides of the table): in tests/fixtures/handover_needed.toml
//! a bar waits where only the left arm reaches and goes where only the right
//! arm reaches (checked here with IK over every grasp), so the left arm hands
//! it to the right in the air, and the plan verifies in MuJoCo with both
//! schedules; in tests/fixtures/handover_not_needed.toml the same bar goes
//! between places both arms reach, and no handover is planned.

use crate::common::{fixture, scratch_path};
use kumitate::motion::hand::robot_for_scene;
use kumitate::motion::reach::{grasp_reach, reachable_grasps};
use kumitate::robot::Robot;
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn kumitate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kumitate")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().expect("kumitate runs")
}

/// Plans `scene` into a scratch folder with `extra` flags; its plan.json.
fn plan(scene: &Path, name: &str, extra: &[&str]) -> (crate::common::Scratch, Value) {
    let dir = scratch_path(name);
    let mut args = vec!["plan", scene.to_str().expect("utf-8"), "-o", dir.to_str().expect("utf-8"), "--quiet", "--no-cache"];
    args.extend_from_slice(extra);
    let out = kumitate(&args);
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).expect("plan.json")).expect("json");
    (dir, plan)
}

/// The scene's robot (the UR5e cell) and the index of its arm `name`.
fn scene_robot(scene: &kumitate::scene::Scene) -> Robot {
    robot_for_scene(scene, scene.robot.model.as_deref().expect("the scene names its robot")).expect("robot")
}

#[test]
fn the_handover_scenes_bar_is_reachable_by_one_arm_at_the_pick_and_only_the_other_at_the_goal() {
    let scene = kumitate::scene::load(&fixture("handover_needed.toml")).expect("scene");
    let robot = scene_robot(&scene);
    let sets = kumitate::grasp::plan_scene(&scene, &kumitate::grasp::Gripper::for_scene(&scene).expect("hand"), 0, false);
    let bar = scene.part_index("bar").expect("bar");
    let arm = |name: &str| robot.arms.iter().position(|a| a.name == name).expect("arm");
    let (left, right) = (arm("left"), arm("right"));
    let reach = &grasp_reach(&scene, &robot, &sets, 0)[bar];
    let count = |f: &dyn Fn(&kumitate::motion::reach::GraspReach) -> bool| reach.iter().filter(|g| f(g)).count();
    let (left_picks, right_picks) = (count(&|g| g.pick[left]), count(&|g| g.pick[right]));
    let (left_places, right_places) = (count(&|g| g.place[left]), count(&|g| g.place[right]));
    eprintln!("bar, {} grasps: picks left {left_picks} right {right_picks}, places left {left_places} right {right_places}", reach.len());
    assert!(left_picks > 0 && right_places > 0, "the left arm must reach the pick and the right arm the goal");
    assert_eq!((right_picks, left_places), (0, 0), "the right arm must not reach the pick, nor the left arm the goal");
    assert_eq!(count(&|g| g.one_arm()), 0, "no arm reaches both");
    // The graspability of its step counts the grasps the taker can insert with.
    let usable = reachable_grasps(&scene, &robot, &sets, 0);
    let expected: Vec<bool> = reach.iter().map(|g| g.place[right]).collect();
    assert_eq!(usable[bar], expected);
}

#[test]
fn a_part_no_arm_can_carry_alone_is_handed_over_and_verifies_in_mujoco() {
    let scene_file = fixture("handover_needed.toml");
    let mut makespans = Vec::new();
    for mode in ["parallel", "sequential"] {
        let (dir, plan) = plan(&scene_file, &format!("handover_needed_{mode}"), &["--schedule", mode]);
        assert_eq!(plan["schedule"]["mode"], mode);
        let steps = plan["steps"].as_array().expect("steps");
        let bar = steps.iter().find(|s| s["part"] == "bar").expect("the bar's step");
        let h = &bar["handover"];
        assert_eq!((h["giver"].as_str(), h["taker"].as_str(), bar["arm"].as_str()), (Some("left"), Some("right"), Some("right")), "{mode}: {h}");
        assert_eq!(h["taker_grasp_id"], bar["grasp_id"]);
        assert!(h["giver_grasp_id"].is_u64());
        // Between the arms (the cell's arms stand at y = -0.32 and +0.32 m), above the table.
        let at: Vec<f64> = h["pose"]["xyz"].as_array().expect("xyz").iter().filter_map(Value::as_f64).collect();
        assert!(at[1].abs() < 0.1 && at[2] > 0.1, "{mode}: the handover pose {at:?}");
        let (start, end) = (h["start_s"].as_f64().expect("start"), h["end_s"].as_f64().expect("end"));
        assert!(start < end);
        // The exchange as segments: the taker closes, then the giver opens; both arms' timelines have them.
        let kinds = |arm: &str| -> Vec<String> { bar["segments"].as_array().expect("segments").iter().filter(|g| g["arm"] == arm).map(|g| g["kind"].as_str().unwrap_or("").to_string()).collect() };
        let (giver, taker) = (kinds("left"), kinds("right"));
        assert_eq!(giver, ["preshape", "transit", "approach", "grasp", "lift", "pass", "handoff", "retreat", "transit"], "{mode}");
        assert_eq!(taker, ["preshape", "transit", "approach", "regrasp", "transfer", "insert", "release", "retreat", "transit"], "{mode}");
        let timeline = |arm: &str| -> Vec<String> {
            let a = plan["schedule"]["arms"].as_array().expect("arms").iter().find(|a| a["arm"] == arm).expect("arm");
            a["segments"].as_array().expect("segments").iter().filter(|g| g["part"] == "bar").map(|g| g["kind"].as_str().unwrap_or("").to_string()).collect()
        };
        assert_eq!((timeline("left"), timeline("right")), (giver, taker), "{mode}: plan.json's schedule");
        let svg = std::fs::read_to_string(dir.join("schedule.svg")).expect("schedule.svg");
        assert!(svg.contains("Regrasp") && svg.contains("Handoff") && svg.contains("Pass"), "{mode}: schedule.svg draws the handover");
        // trajectory.csv: one row per 10 ms, every joint; both hands closed on the bar between the regrasp and the handoff.
        let csv = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
        let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().expect("number")).collect()).collect();
        let duration = plan["trajectory"]["duration_s"].as_f64().expect("duration");
        assert_eq!(rows.len(), (duration * 100.0).round() as usize + 1, "{mode}");
        assert_eq!(rows[0].len(), plan["trajectory"]["joint_names"].as_array().expect("joints").len() + 3);
        let row = &rows[(end * 100.0).round() as usize - 35];
        let (l, r) = (row[row.len() - 2], row[row.len() - 1]);
        assert!(l < 0.04 && r < 0.04, "{mode}: both hands hold the 30 mm bar just before the handoff ends (openings {l} and {r} m)");
        // MuJoCo: held by friction in both hands, placed, nothing touched but the bar by the hands holding it.
        let sim = &plan["simulation"];
        assert_eq!(sim["success"], true, "{mode}: {sim}");
        for v in sim["steps"].as_array().expect("steps") {
            assert_eq!(v["robot_contacts"].as_array().map(Vec::len), Some(0), "{mode}: {v}");
            assert!(v["position_error_mm"].as_f64().expect("error") <= 2.0, "{mode}: {v}");
            eprintln!("{mode}: {} {:.3} mm {:.3} deg, slip {:.2} mm{}", v["part"], v["position_error_mm"].as_f64().unwrap_or(f64::NAN), v["orientation_error_deg"].as_f64().unwrap_or(f64::NAN), v["slip_mm"].as_f64().unwrap_or(f64::NAN), v.get("handover").map(|h| format!(", giver slip {} mm", h["giver_slip_mm"])).unwrap_or_default());
        }
        let verdict = sim["steps"].as_array().expect("steps").iter().find(|v| v["part"] == "bar").expect("bar's verdict");
        assert_eq!(verdict["handover"]["giver"], "left");
        assert!(verdict["handover"]["giver_slip_mm"].as_f64().expect("slip") < 5.0);
        eprintln!("{mode}: makespan {duration} s");
        makespans.push(duration);
        // Both arms at once: the cube's step (on the giver's arm) starts once
        // the giver is home, before the taker has inserted the bar.
        let bounds = |s: &Value| (s["segments"][0]["start_s"].as_f64().unwrap_or(f64::NAN), s["segments"].as_array().and_then(|g| g.last()).and_then(|g| g["end_s"].as_f64()).unwrap_or(f64::NAN));
        let (bar_span, cube_span) = (bounds(bar), bounds(steps.iter().find(|s| s["part"] == "cube").expect("the cube's step")));
        let giver_home = bar["segments"].as_array().expect("segments").iter().filter(|g| g["arm"] == "left").filter_map(|g| g["end_s"].as_f64()).fold(0.0, f64::max);
        if mode == "parallel" {
            assert!(cube_span.0 < bar_span.1 && cube_span.0 >= giver_home - 1e-9, "{mode}: the cube's step {cube_span:?}, the bar's {bar_span:?}, the giver home at {giver_home} s");
        } else {
            assert!(cube_span.0 >= bar_span.1 - 1e-9, "{mode}: the steps overlap");
        }
        // The written plan replays.
        let replay = kumitate(&["simulate", dir.join("plan.json").to_str().expect("utf-8")]);
        assert!(replay.status.success(), "{mode}: replay: {}", String::from_utf8_lossy(&replay.stderr));
        // A hand-edited handover is refused, naming the field.
        let k = steps.iter().position(|s| s["part"] == "bar").expect("bar");
        let original = std::fs::read_to_string(dir.join("plan.json")).expect("plan.json");
        for (edit, field) in [("giver", format!("steps[{k}].handover.giver")), ("arm", format!("steps[{k}].segments[0].arm"))] {
            let mut doc: Value = serde_json::from_str(&original).expect("json");
            match edit {
                "giver" => doc["steps"][k]["handover"]["giver"] = Value::from("right"),
                _ => doc["steps"][k]["segments"][0]["arm"] = Value::from("middle"),
            }
            std::fs::write(dir.join("plan.json"), doc.to_string()).expect("write");
            let out = kumitate(&["simulate", dir.join("plan.json").to_str().expect("utf-8")]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{mode}: {edit}: {err}");
            assert!(err.contains(&field), "{mode}: {edit}: {err}");
        }
        std::fs::write(dir.join("plan.json"), original).expect("write");
    }
    assert!(makespans[0] < makespans[1], "both arms at once ({} s) must be faster than one at a time ({} s)", makespans[0], makespans[1]);
}

#[test]
fn a_part_one_arm_can_carry_is_not_handed_over() {
    let scene_file = fixture("handover_not_needed.toml");
    let scene = kumitate::scene::load(&scene_file).expect("scene");
    let robot = scene_robot(&scene);
    let sets = kumitate::grasp::plan_scene(&scene, &kumitate::grasp::Gripper::for_scene(&scene).expect("hand"), 0, false);
    let reach = &grasp_reach(&scene, &robot, &sets, 0)[scene.part_index("bar").expect("bar")];
    assert!(reach.iter().any(|g| g.one_arm()), "some arm reaches the bar at both ends");
    let (_, plan) = plan(&scene_file, "handover_not_needed", &[]);
    for s in plan["steps"].as_array().expect("steps") {
        assert!(s.get("handover").is_none(), "{s}");
        assert!(s["segments"].as_array().expect("segments").iter().all(|g| g["arm"] == s["arm"]), "every segment on the step's arm");
        assert!(s["segments"].as_array().expect("segments").iter().all(|g| !matches!(g["kind"].as_str(), Some("pass" | "regrasp" | "handoff"))));
    }
    assert!(plan["fallbacks"].as_array().expect("fallbacks").iter().all(|f| f["cause"] != "no_handover"));
    assert_eq!(plan["simulation"]["success"], true, "{}", plan["simulation"]);
}

/// On the NEXTAGE, whose arms share the waist: a bar on the left of its
/// table going to the right, handed from one arm to the other (asked for
/// directly, since either arm could carry it alone): every segment starts
/// where the one before ended, the waist holds from the pass to the handoff
/// (the taker moves its arm joints only while the giver holds the part),
/// and the step verifies in MuJoCo with the part held by friction in both
/// hands and no robot contact.
#[test]
fn a_handover_with_the_waist_shared_plans_and_verifies() {
    use kumitate::motion::steps::{MotionPlan, SegmentKind, StepOptions};
    use std::sync::Arc;
    let dir = crate::common::scratch("handover_nextage");
    let path = dir.join("bar.toml");
    let text = "schema = \"kumitate.scene/1\"\nname = \"bar\"\nunits = \"mm\"\n[assembly]\npose = { xyz = [420, -200, 800] }\n[[part]]\nname = \"bar\"\npolycube = { cube = 30.0, cells = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]] }\ndensity = 700.0\nstart = { xyz = [420, 200, 800] }\n";
    std::fs::write(&path, text).expect("scene file");
    let scene = kumitate::scene::load(&path).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let grasps = kumitate::grasp::plan_scene(&scene, &kumitate::grasp::Gripper::bundled(), 0, false);
    let bar = scene.part_index("bar").expect("bar");
    let step = kumitate::motion::handover::plan_first_step_handover(&scene, robot.clone(), &grasps, bar, StepOptions::default()).unwrap_or_else(|e| panic!("no handover: {e:?}"));
    let giver = step.handover.as_ref().expect("a handover").giver.clone();
    assert_ne!(giver, step.arm);
    let model = &robot.model;
    let fingers: Vec<usize> = robot.grippers.values().flatten().filter_map(|j| model.joint(j).and_then(|i| model.joints[i].q_index)).collect();
    let mut last = robot.home.clone();
    for seg in &step.segments {
        let first = &seg.waypoints[0];
        let jump = (0..first.len()).filter(|i| !fingers.contains(i)).map(|i| (first[i] - last[i]).abs()).fold(0.0, f64::max);
        assert!(jump < 1e-6, "{:?} of {} starts {jump} rad from where the step was", seg.kind, step.arm_of(seg));
        last = seg.waypoints.last().cloned().expect("waypoints");
    }
    let waist = model.joint("CHEST_JOINT0").and_then(|j| model.joints[j].q_index).expect("waist");
    let at = |kind: SegmentKind| step.segments.iter().position(|g| g.kind == kind).expect("segment");
    let at_exchange = step.segments[at(SegmentKind::Pass)].waypoints.last().expect("pass end")[waist];
    for seg in &step.segments[at(SegmentKind::Pass) + 1..=at(SegmentKind::Handoff)] {
        assert!(seg.waypoints.iter().all(|q| (q[waist] - at_exchange).abs() < 1e-9), "{:?} turns the waist", seg.kind);
    }
    let plan = MotionPlan { order: vec![bar], steps: vec![step], fallbacks: Vec::new(), start: robot.home.clone(), schedule: kumitate::motion::overlap::ScheduleMode::Sequential };
    let (trajectory, spans) = kumitate::motion::timing::build_trajectory(&robot, &plan);
    crate::common::assert_joint_limits("NEXTAGE handover", &robot, &trajectory);
    let report = kumitate::sim::execute::execute(&scene, &robot, &plan, &trajectory, &spans).expect("simulation");
    let verdict = &report.steps[0];
    eprintln!("NEXTAGE handover of the bar: {giver} gives, {} takes; {:.3} mm {:.3} deg, slip {:.2} mm, {:?}", plan.steps[0].arm, verdict.position_error_mm, verdict.orientation_error_deg, verdict.slip_mm, verdict.handover);
    assert!(verdict.success, "{verdict:?}");
    assert!(verdict.robot_contacts.is_empty(), "{:?}", verdict.robot_contacts);
}
