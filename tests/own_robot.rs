//! Bringing your own robot: a robot.toml that names a URDF + SRDF pair, the
//! bundled UR5e cell (read through that path) planning and verifying every
//! seed scene, the same cell loaded from a user folder, and SRDF errors
//! (exit 2, naming the SRDF and the element).

use crate::common::{scratch, scratch_path};
use kumitate::robot::Robot;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn manifest_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn kumitate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kumitate")).args(args).current_dir(manifest_dir()).output().expect("run kumitate")
}

fn cell_file(name: &str) -> String {
    std::fs::read_to_string(manifest_dir().join("robots/ur5e_cell").join(name)).expect("bundled file")
}

/// A user folder with the cell's URDF (with what a URDF made for MoveIt and
/// ROS carries besides: visual meshes by package:// paths, transmissions),
/// `srdf` as its SRDF and a one-line robot.toml naming it; the robot.toml's path.
fn user_folder(dir: &Path, srdf: &str) -> PathBuf {
    let extras = r#"
  <transmission name="left_shoulder_pan_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_shoulder_pan_joint"><hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface></joint>
    <actuator name="left_shoulder_pan_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>"#;
    // A visual mesh next to the link's other <visual> (urdf-rs reads repeated elements only when they are adjacent).
    let mut urdf = cell_file("ur5e_cell.urdf");
    let link = urdf.find("<link name=\"left_wrist_3_link\">").expect("wrist 3");
    let visual = link + urdf[link..].find("<visual>").expect("its visual");
    urdf.insert_str(visual, "<visual><geometry><mesh filename=\"package://ur_description/meshes/ur5e/visual/wrist3.dae\"/></geometry></visual>\n    ");
    let urdf = urdf.replacen("</robot>", extras, 1);
    std::fs::write(dir.join("ur5e_cell.urdf"), urdf).expect("write");
    std::fs::write(dir.join("ur5e_cell.srdf"), srdf).expect("write");
    let toml = dir.join("robot.toml");
    std::fs::write(&toml, "srdf = \"ur5e_cell.srdf\"\n").expect("write");
    toml
}

/// Exit 2 with every needle in stderr.
fn assert_exit_2(out: &Output, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "\"{n}\" not in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn the_bundled_ur5e_cell_reads_its_srdf() {
    let robot = Robot::load(&kumitate::robot::bundled::bundled_robot_named("ur5e_cell").expect("bundled")).expect("loads");
    assert_eq!(robot.name, "ur5e_cell");
    let names: Vec<&str> = robot.arms.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["left", "right"]);
    for arm in &robot.arms {
        let joints: Vec<&str> = arm.joints.iter().map(|&j| robot.model.joints[j].name.as_str()).collect();
        let side = &arm.name;
        let expected: Vec<String> = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"].iter().map(|j| format!("{side}_{j}_joint")).collect();
        assert_eq!(joints, expected, "a chain of six joints, no waist");
        assert_eq!(robot.model.links[arm.tcp_link].name, format!("{side}_tcp"), "the end effector's parent_link");
        assert_eq!(robot.grippers[side], [format!("{side}_finger_1_joint"), format!("{side}_finger_2_joint")]);
        assert_eq!(robot.stroke(side), Some(0.085));
        // UR's published figures: +-360 deg, 180 deg/s.
        for &j in &arm.joints {
            let joint = &robot.model.joints[j];
            assert!((joint.upper - 2.0 * std::f64::consts::PI).abs() < 1e-6 && (joint.velocity - std::f64::consts::PI).abs() < 1e-6, "{}", joint.name);
        }
    }
    assert_eq!(robot.self_collision_skip.len(), 2, "the finger pairs of disable_collisions");
    // No [workspace]: the built-in one (the cell's root frame is on the table top).
    assert_eq!(robot.workspace.table.height, 0.0);
    assert!((robot.workspace.assembly.translation.vector - kumitate::math::Vec3::new(0.45, 0.0, 0.0)).norm() < 1e-12);
    // Home (the SRDF's group_state "home"): collision-free, both TCPs pointing down above the table.
    let poses = robot.link_poses(&kumitate::math::Pose::identity(), &robot.home);
    let table = kumitate::robot::collision::Obstacle::table(0.0, robot.workspace.table.center, robot.workspace.table.size);
    assert_eq!(robot.collision.first_collision(&robot.model, &poses, &[table], &[]), None);
    for arm in &robot.arms {
        let tcp = poses[arm.tcp_link];
        assert!((tcp.rotation * kumitate::math::Vec3::z()).z < -0.999, "{} points down", arm.name);
        assert!((tcp.translation.vector.z - 0.25).abs() < 1e-3, "{} TCP 0.25 m above the table", arm.name);
    }
}

/// One plan per seed scene on the UR5e cell, each verified in MuJoCo: soma4,
/// soma5, switch and fixture with `--robot ur5e_cell`; soma3 through a user folder
/// holding the same URDF + SRDF pair (made for MoveIt) and a one-line
/// robot.toml. The soma4 plan then replays (`kumitate simulate`).
#[test]
fn every_seed_scene_plans_and_verifies_on_the_ur5e_cell() {
    let user = scratch("own_robot_user");
    let user_toml = user_folder(&user, &cell_file("ur5e_cell.srdf"));
    // The user folder's robot is the bundled cell.
    let bundled = Robot::load(&kumitate::robot::bundled::bundled_robot_named("ur5e_cell").expect("bundled")).expect("bundled cell");
    let own = Robot::load(&user_toml).expect("user cell");
    assert_eq!((own.model.dof(), own.home.clone(), own.arms.len()), (bundled.model.dof(), bundled.home.clone(), 2));
    for (name, robot) in [("soma3", user_toml.to_str().expect("utf-8")), ("soma4", "ur5e_cell"), ("soma5", "ur5e_cell"), ("switch", "ur5e_cell"), ("fixture", "ur5e_cell")] {
        let dir = scratch_path(&format!("own_robot_{name}"));
        let started = std::time::Instant::now();
        let out = kumitate(&["plan", &format!("scenes/{name}.toml"), "--robot", robot, "-o", dir.to_str().expect("utf-8"), "--quiet", "--no-cache"]);
        assert!(out.status.success(), "{name} on {robot}: {}", String::from_utf8_lossy(&out.stderr));
        let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).expect("plan.json")).expect("json");
        let arms: std::collections::BTreeSet<&str> = plan["steps"].as_array().expect("steps").iter().filter_map(|s| s["arm"].as_str()).collect();
        let width = plan["steps"][0]["configurations"]["insert"].as_array().map(Vec::len);
        assert_eq!(width, Some(6), "{name}: the arm group's six joints");
        assert_eq!(plan["simulation"]["success"], true, "{name}: {}", plan["simulation"]);
        let mut figures = Vec::new();
        for v in plan["simulation"]["steps"].as_array().expect("steps") {
            let (mm, deg) = (v["position_error_mm"].as_f64().unwrap_or(f64::NAN), v["orientation_error_deg"].as_f64().unwrap_or(f64::NAN));
            assert!(mm <= 2.0 && deg <= 2.0, "{name}: {v}");
            figures.push(format!("{} {mm:.2} mm {deg:.2} deg", v["part"].as_str().unwrap_or("?")));
        }
        eprintln!("{name} on the UR5e cell ({:.1} s, arms {arms:?}): {}", started.elapsed().as_secs_f64(), figures.join(", "));
        if name == "soma4" {
            let replay = kumitate(&["simulate", dir.join("plan.json").to_str().expect("utf-8")]);
            assert!(replay.status.success(), "soma4 replay: {}", String::from_utf8_lossy(&replay.stderr));
        }
    }
}

#[test]
fn a_scene_can_name_a_bundled_robot() {
    let dir = scratch("own_robot_scene");
    let scene = std::fs::read_to_string(manifest_dir().join("scenes/soma3.toml")).expect("soma3").replacen("[[part]]", "[robot]\nmodel = \"ur5e_cell\"\n\n[[part]]", 1);
    let path = dir.join("soma3.toml");
    std::fs::write(&path, &scene).expect("write");
    let loaded = kumitate::scene::load(&path).expect("loads");
    assert_eq!(loaded.table.height, 0.0, "the cell's workspace");
    assert_eq!(loaded.robot.model.as_deref(), Some(Path::new("bundled:robots/ur5e_cell/robot.toml")));
    std::fs::write(&path, scene.replace("\"ur5e_cell\"", "\"ur6_cell\"")).expect("write");
    assert_exit_2(&kumitate(&["check", path.to_str().expect("utf-8")]), &["soma3.toml", "robot.model", "no bundled robot is called \"ur6_cell\"", "nextage, ur5e_cell"]);
    assert_exit_2(&kumitate(&["robot", "ur6_cell"]), &["no bundled robot is called \"ur6_cell\""]);
}

#[test]
fn bad_srdf_content_exits_2_naming_the_element() {
    let srdf = cell_file("ur5e_cell.srdf");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("unknown element", srdf.replacen("<group name=\"left\">", "<sphere_approximation link=\"x\"/>\n  <group name=\"left\">", 1), vec!["<sphere_approximation> (line", "unknown or unsupported SRDF element"]),
        ("unknown attribute", srdf.replacen("<group name=\"left\">", "<group name=\"left\" colour=\"red\">", 1), vec!["<group name=\"left\"> (line", "unknown attribute \"colour\""]),
        ("group naming a missing joint", srdf.replacen("<joint name=\"left_finger_1_joint\"/>", "<joint name=\"left_finger_9_joint\"/>", 1), vec!["<group name=\"left_hand\"> (line", "joint \"left_finger_9_joint\" is not in the URDF"]),
        ("disable_collisions naming a missing link", srdf.replacen("link1=\"left_finger_1\"", "link1=\"left_finger_7\"", 1), vec!["<disable_collisions link1=\"left_finger_7\" link2=\"left_finger_2\"> (line", "link \"left_finger_7\" is not in the URDF"]),
        ("missing home state", srdf.replace("<group_state name=\"home\"", "<group_state name=\"ready\""), vec!["<group_state name=\"home\">", "missing"]),
        ("home state naming a joint outside its group", srdf.replacen("<joint name=\"left_wrist_3_joint\" value=\"0\"/>", "<joint name=\"right_wrist_3_joint\" value=\"0\"/>", 1), vec!["<group_state name=\"home\" group=\"left\"> (line", "\"right_wrist_3_joint\" is not a movable joint of group \"left\""]),
        ("chain backwards", srdf.replacen("<chain base_link=\"left_base_link\" tip_link=\"left_tcp\"/>", "<chain base_link=\"left_tcp\" tip_link=\"left_base_link\"/>", 1), vec!["<group name=\"left\">", "not an ancestor"]),
        ("hand of one finger", srdf.replacen("<joint name=\"right_finger_2_joint\"/>", "", 1), vec!["<end_effector name=\"right_gripper\"", "2 prismatic finger joints"]),
        ("no end effector", srdf.replacen("<end_effector name=\"left_gripper\" parent_link=\"left_tcp\" group=\"left_hand\" parent_group=\"left\"/>", "", 1), vec!["<group name=\"left\">", "no <end_effector>"]),
        ("another robot", srdf.replacen("<robot name=\"ur5e_cell\">", "<robot name=\"ur10e_cell\">", 1), vec!["<robot name=\"ur10e_cell\">", "another robot"]),
        ("arm groups named otherwise", srdf.replace("\"left\"", "\"port\""), vec!["robot.toml", "srdf", "no group \"left\"", "arms = {"]),
        ("not XML", srdf.replacen("</robot>", "</robt>", 1), vec!["document", "not well-formed XML"]),
    ];
    for (what, text, needles) in cases {
        let dir = scratch("own_robot_srdf");
        let toml = user_folder(&dir, &text);
        let mut all = vec![if what == "arm groups named otherwise" { "robot.toml" } else { "ur5e_cell.srdf" }];
        all.extend(needles);
        let stderr = assert_exit_2(&kumitate(&["robot", toml.to_str().expect("utf-8")]), &all);
        eprintln!("{what}: {}", stderr.trim());
    }
}

#[test]
fn robot_toml_maps_srdf_groups_and_names_the_home_state() {
    let dir = scratch("own_robot_map");
    // MoveIt-style names: left_arm, right_arm and a state called "ready".
    let srdf = cell_file("ur5e_cell.srdf").replace("\"left\"", "\"left_arm\"").replace("\"right\"", "\"right_arm\"").replace("<group_state name=\"home\"", "<group_state name=\"ready\"");
    let toml = user_folder(&dir, &srdf);
    std::fs::write(&toml, "srdf = \"ur5e_cell.srdf\"\narms = { left = \"left_arm\", right = \"right_arm\" }\nhome_state = \"ready\"\n").expect("write");
    let robot = Robot::load(&toml).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(robot.arms.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), ["left", "right"]);
    assert!(robot.home.iter().any(|q| *q != 0.0));
    // What the SRDF gives may not be given twice; an SRDF key needs an SRDF.
    std::fs::write(&toml, "srdf = \"ur5e_cell.srdf\"\narms = { left = \"left_arm\", right = \"right_arm\" }\nhome_state = \"ready\"\n[home]\nleft_elbow_joint = 1.0\n").expect("write");
    assert_exit_2(&kumitate(&["robot", toml.to_str().expect("utf-8")]), &["robot.toml", "home", "the SRDF gives this"]);
    std::fs::write(&toml, "name = \"x\"\nurdf = \"ur5e_cell.urdf\"\nhome_state = \"ready\"\n").expect("write");
    assert_exit_2(&kumitate(&["robot", toml.to_str().expect("utf-8")]), &["robot.toml", "home_state", "only with srdf"]);
    std::fs::write(&toml, "srdf = \"ur5e_cell.srdf\"\narms = { middle = \"left_arm\" }\n").expect("write");
    assert_exit_2(&kumitate(&["robot", toml.to_str().expect("utf-8")]), &["robot.toml", "arms.middle", "left and right"]);
}
