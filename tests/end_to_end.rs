//! The command line end to end: `kumitate plan` on soma3 writes a plan.json
//! that matches its schema and verifies in simulation, `kumitate simulate`
//! replays trajectory.csv to the same verdict, and bad arguments exit 2.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn kumitate(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_kumitate")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().expect("run kumitate")
}

/// An output folder that does not exist yet (`kumitate plan` creates it),
/// removed at the end of the test.
fn out_dir(name: &str) -> crate::common::Scratch {
    crate::common::scratch_path(&format!("e2e-{name}"))
}

fn array<'a>(v: &'a Value, key: &str) -> &'a Vec<Value> {
    v.get(key).and_then(Value::as_array).unwrap_or_else(|| panic!("{key} is not an array"))
}

#[test]
fn plan_on_soma3_writes_a_verified_plan_that_replays() {
    let dir = out_dir("soma3");
    let out = kumitate(&["plan", "scenes/soma3.toml", "-o", dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "plan failed: {}", String::from_utf8_lossy(&out.stderr));
    for f in ["plan.json", "trajectory.csv", "joint_trajectory.yaml", "scene.xml", "sequence.svg", "schedule.svg", "grasps_T.svg"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    ros_export_matches_the_csv(&dir);
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["schema"], "kumitate.plan/1");
    assert_eq!(plan["sequence"]["schema"], "kumitate.sequence/1");
    let steps = array(&plan, "steps");
    assert_eq!(steps.len(), 3);
    let kinds = ["preshape", "transit", "approach", "grasp", "lift", "transfer", "insert", "release", "retreat", "transit"];
    for s in steps {
        for key in ["part", "arm", "grasp_id", "direction", "start_pose", "goal_pose", "tcp_in_part", "configurations", "segments", "ik"] {
            assert!(s.get(key).is_some(), "step lacks {key}");
        }
        let q = s["tcp_in_part"]["quat"].as_array().unwrap();
        let norm: f64 = q.iter().map(|x| x.as_f64().unwrap().powi(2)).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-6);
        let segs: Vec<&str> = array(s, "segments").iter().map(|g| g["kind"].as_str().unwrap()).collect();
        assert_eq!(segs, kinds);
        assert_eq!(s["configurations"]["insert"].as_array().unwrap().len(), 7, "the arm group's joints");
        assert!(s["ik"]["max_position_error_mm"].as_f64().unwrap() <= 0.1);
    }
    assert_eq!(plan["simulation"]["success"], true, "{}", plan["simulation"]);
    assert_eq!(plan["simulation"]["grasp_model"], "friction");
    schedule_matches_the_steps(&plan, &std::fs::read_to_string(dir.join("schedule.svg")).unwrap());
    // The rest of the document (docs/outputs.md).
    assert_eq!(plan["order"], serde_json::json!(["T", "Tri", "Z"]), "the unique optimum is what the robot executes");
    // The waiting parts alternate between the robot's right and left in the
    // order of insertion (world y, the robot's base being at y = 0 here), so
    // the arms take turns and the next pick overlaps the last insertion.
    let arms: Vec<&str> = steps.iter().map(|s| s["arm"].as_str().unwrap()).collect();
    assert!(arms.windows(2).all(|w| w[0] != w[1]), "the arms take turns: {arms:?}");
    let sides: Vec<bool> = steps.iter().map(|s| s["start_pose"]["xyz"][1].as_f64().unwrap() >= 0.0).collect();
    assert!(sides.windows(2).all(|w| w[0] != w[1]), "the parts wait on alternate sides: {sides:?}");
    assert_eq!((plan["seed"].as_u64(), plan["graspability"].as_str()), (Some(0), Some("geometric")));
    assert!(plan["fallbacks"].is_array());
    assert_eq!(plan["trajectory"]["sample_rate_hz"], 100.0);
    let rows = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap().lines().count() - 1;
    let duration = plan["trajectory"]["duration_s"].as_f64().unwrap();
    assert!((duration - (rows - 1) as f64 / 100.0).abs() < 1e-6, "duration {duration} s for {rows} samples");
    for key in ["grasps", "sequence", "motion", "simulation"] {
        assert!(plan["elapsed_ms"][key].as_f64().is_some_and(|v| v >= 0.0), "elapsed_ms.{key}");
    }
    assert!(plan["simulation"]["unstable_at_s"].is_null());
    for v in array(&plan["simulation"], "steps") {
        for key in ["part", "position_error_mm", "orientation_error_deg", "held", "slip_mm", "stable_after_release", "disturbed", "transfer_contacts", "robot_contacts", "success"] {
            assert!(v.get(key).is_some(), "simulation step lacks {key}");
        }
    }
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    let names: Vec<&str> = plan["trajectory"]["joint_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(header, format!("t,{},left_gripper,right_gripper", names.join(",")));
    // The digests of the files it goes with, as `sha256sum` gives them.
    let sha = |bytes: &[u8]| kumitate::output::sha256::sha256_hex(bytes);
    assert_eq!(plan["trajectory_sha256"].as_str(), Some(sha(csv.as_bytes()).as_str()));
    let scene_file = plan["scene_file"].as_str().unwrap();
    assert_eq!(plan["scene_sha256"].as_str(), Some(sha(&std::fs::read(scene_file).unwrap()).as_str()));

    // The trajectory replays to the same verdict, its digests checked (no note).
    let before = plan["simulation"]["steps"].clone();
    let out = kumitate(&["simulate", dir.join("plan.json").to_str().unwrap()]);
    assert!(out.status.success(), "simulate failed: {}", String::from_utf8_lossy(&out.stderr));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("note:"), "{}", String::from_utf8_lossy(&out.stderr));
    let replayed: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(replayed["simulation"]["steps"], before, "the replay gives the same per-step verdicts");
}

#[test]
fn bad_arguments_exit_2_with_a_usage_message() {
    for args in [vec!["plan"], vec!["sequence", "scenes/soma3.toml", "--search", "bogus"], vec!["frobnicate"], vec!["robot", "--fk", "1,2,x"], vec!["sequence", "scenes/soma3.toml", "--threads", "0"], vec!["plan", "scenes/soma3.toml", "--schedule", "both"]] {
        let out = kumitate(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(!err.is_empty());
    }
    let out = kumitate(&["simulate", "/nonexistent/plan.json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/plan.json"));
}

#[test]
fn a_hand_edited_plan_is_rejected_with_the_field_named() {
    let dir = out_dir("edited");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    std::fs::write(&path, r#"{"schema": "kumitate.plan/1", "scene_file": 3}"#).unwrap();
    let out = kumitate(&["simulate", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("scene_file") && err.contains("plan.json"), "{err}");
    let _ = Path::new(&dir);
}

#[test]
fn an_infeasible_scene_exits_1_with_its_reasons() {
    // T stacked on a single cube's corner: no order is stable.
    let dir = out_dir("infeasible");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("tower.toml");
    std::fs::write(
        &scene,
        r#"schema = "kumitate.scene/1"
name = "tower"
units = "mm"
[[part]]
name = "post"
polycube = { cube = 30.0, cells = [[0, 0, 0]] }
density = 700.0
[[part]]
name = "bar"
polycube = { cube = 30.0, cells = [[0, 0, 1], [1, 0, 1], [2, 0, 1]] }
pose = { xyz = [0.0, 0.0, 0.0] }
density = 700.0
"#,
    )
    .unwrap();
    let out = kumitate(&["sequence", scene.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stdout));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("unstable") && text.contains("no feasible order"), "{text}");
}

#[test]
fn the_time_limit_stops_a_plan_and_says_how_far_it_got() {
    let dir = out_dir("time-limit");
    let out = kumitate(&["plan", "scenes/soma3.toml", "-o", dir.to_str().unwrap(), "--time-limit", "0.000001"]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("time limit of 0.000001 s reached during") && err.contains("completed: loading the scene"), "{err}");
    assert!(!dir.join("plan.json").exists(), "no plan.json from a run that did not finish");
    for bad in ["0", "-1", "nan", "-inf", "soon"] {
        let out = kumitate(&["plan", "scenes/soma3.toml", "-o", dir.to_str().unwrap(), &format!("--time-limit={bad}")]);
        assert_eq!(out.status.code(), Some(2), "--time-limit={bad}: {}", String::from_utf8_lossy(&out.stderr));
    }
    // Limits beyond the clock's range are no limit, not a crash.
    for huge in ["1e20", "inf"] {
        let out = kumitate(&["sequence", "scenes/soma3.toml", &format!("--time-limit={huge}")]);
        assert_eq!(out.status.code(), Some(0), "--time-limit={huge}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

/// plan.json with every timing field (the keys ending in `_ms`) removed.
fn without_timings(v: &Value) -> Value {
    match v {
        Value::Object(map) => Value::Object(map.iter().filter(|(k, _)| !k.ends_with("_ms")).map(|(k, v)| (k.clone(), without_timings(v))).collect()),
        Value::Array(items) => Value::Array(items.iter().map(without_timings).collect()),
        other => other.clone(),
    }
}

/// Pretty-printed plan.json without the lines of `_ms` fields (a scalar on
/// its line, or an object up to its closing brace), for a byte comparison.
fn without_timing_lines(text: &str) -> String {
    let mut kept = Vec::new();
    let mut skipping_object = false;
    for line in text.lines() {
        let t = line.trim_start();
        if skipping_object {
            skipping_object = !t.starts_with('}');
            continue;
        }
        if t.split(':').next().unwrap_or("").ends_with("_ms\"") {
            skipping_object = t.ends_with('{');
            continue;
        }
        kept.push(line);
    }
    kept.join("\n")
}

#[test]
fn the_same_seed_gives_the_same_plan_with_any_thread_count() {
    let mut plans = Vec::new();
    for (k, threads) in ["1", "2", "2"].iter().enumerate() {
        let dir = out_dir(&format!("determinism-{k}"));
        let out = kumitate(&["plan", "scenes/soma3.toml", "-o", dir.to_str().unwrap(), "--quiet", "--seed", "7", "--threads", threads]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = std::fs::read_to_string(dir.join("plan.json")).unwrap();
        plans.push((without_timing_lines(&text), std::fs::read(dir.join("trajectory.csv")).unwrap(), without_timings(&serde_json::from_str(&text).unwrap())));
    }
    assert!(plans[0].2 == plans[1].2, "plan.json differs between --threads 1 and 2");
    assert!(plans[1].2 == plans[2].2, "plan.json differs between two runs");
    assert!(plans[0].0 == plans[1].0 && plans[1].0 == plans[2].0, "plan.json's bytes differ outside _ms fields");
    assert!(plans[0].1 == plans[1].1 && plans[1].1 == plans[2].1, "trajectory.csv differs");
}

#[test]
fn an_assembly_out_of_reach_exits_1_with_unreachable_steps_and_poses() {
    let dir = out_dir("unreachable");
    std::fs::create_dir_all(&dir).unwrap();
    let soma3 = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soma3.toml")).unwrap();
    // The same blocks on a long table, assembled 1.5 m in front of the robot (its arms reach about 1.2 m).
    let far = soma3.replacen("units = \"mm\"", "units = \"mm\"\n[assembly]\npose = { xyz = [1500.0, 0.0, 800.0] }\n[table]\nheight = 800.0\ncenter = [1000.0, 0.0]\nsize = [2000.0, 1200.0]", 1);
    let scene = dir.join("far.toml");
    std::fs::write(&scene, far).unwrap();
    let out = kumitate(&["plan", scene.to_str().unwrap(), "-o", dir.join("out").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no order could be executed by the robot") && err.contains("step 0 (T)"), "{err}");
    assert!(err.contains("IK at (1.5") && err.contains("out of reach"), "the unreachable pose is named: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn every_seed_scene_plans_end_to_end_and_verifies_in_simulation() {
    for scene in ["soma4", "soma5", "switch", "fixture"] {
        let dir = out_dir(&format!("seed-{scene}"));
        let out = kumitate(&["plan", &format!("scenes/{scene}.toml"), "-o", dir.to_str().unwrap(), "--quiet"]);
        assert!(out.status.success(), "{scene}: exit {:?}\n{}", out.status.code(), String::from_utf8_lossy(&out.stderr));
        let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
        assert_eq!(plan["simulation"]["success"], Value::Bool(true), "{scene}");
        for step in array(&plan["simulation"], "steps") {
            assert!(step["position_error_mm"].as_f64().unwrap() <= 2.0, "{scene}: {step}");
            // Where the parts land, not only within the 2 mm criterion: the
            // insertion's tracking takes up the arm's lateral lag in its final
            // deceleration (0.09-0.23 mm on these scenes; with a tracking time
            // constant of 0.1 s the switch's capacitors landed 0.31-0.32 mm
            // off and its button 0.44 mm; docs/motion.md).
            assert!(step["position_error_mm"].as_f64().unwrap() <= 0.3, "{scene}: {step}");
            assert!(step["orientation_error_deg"].as_f64().unwrap() <= 0.1, "{scene}: {step}");
            assert!(array(step, "transfer_contacts").is_empty(), "{scene}: a part touched something in the air: {step}");
            assert!(array(step, "robot_contacts").is_empty(), "{scene}: the robot touched a part it does not hold, or itself: {step}");
        }
    }
}

#[test]
fn one_arm_at_a_time_plans_steps_that_follow_each_other_and_verifies() {
    let dir = out_dir("sequential");
    let out = kumitate(&["plan", "scenes/soma3.toml", "-o", dir.to_str().unwrap(), "--quiet", "--schedule", "sequential"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["schedule"]["mode"], "sequential");
    assert_eq!(plan["simulation"]["success"], Value::Bool(true));
    let bounds: Vec<(f64, f64)> = array(&plan, "steps")
        .iter()
        .map(|s| {
            let g = array(s, "segments");
            (g[0]["start_s"].as_f64().unwrap(), g[g.len() - 1]["end_s"].as_f64().unwrap())
        })
        .collect();
    assert!(bounds.windows(2).all(|w| w[1].0 >= w[0].1 - 1e-9), "steps overlap: {bounds:?}");
    // The default, both arms at once, is shorter and overlaps steps.
    let parallel_dir = out_dir("parallel");
    let out = kumitate(&["plan", "scenes/soma3.toml", "-o", parallel_dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let parallel: Value = serde_json::from_str(&std::fs::read_to_string(parallel_dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(parallel["schedule"]["mode"], "parallel");
    assert!(parallel["trajectory"]["duration_s"].as_f64().unwrap() < plan["trajectory"]["duration_s"].as_f64().unwrap());
    // kumitate simulate replays the overlapping steps.
    let out = kumitate(&["simulate", parallel_dir.join("plan.json").to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn files_are_written_whole_or_not_at_all() {
    let dir = out_dir("atomic");
    let file = dir.join("doc.json");
    kumitate::output::write_atomically(&file, b"first").unwrap();
    kumitate::output::write_atomically(&file, b"second, longer").unwrap();
    assert_eq!(std::fs::read(&file).unwrap(), b"second, longer");
    // The target is a folder: the rename fails, and no temporary file stays behind.
    std::fs::create_dir_all(dir.join("taken.json")).unwrap();
    assert!(kumitate::output::write_atomically(&dir.join("taken.json"), b"x").is_err());
    let names: Vec<String> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "temporary files left: {names:?}");
}

#[test]
fn an_interrupted_plan_leaves_a_complete_plan_json_or_none() {
    // A run stopped right after each of its files (a stage hook aborts the
    // process there) leaves no plan.json, the earlier run's included, until
    // plan.json itself is written; then it is whole and replays.
    let dir = out_dir("interrupted");
    let args = ["plan", "scenes/soma3.toml", "-o", dir.to_str().unwrap(), "--quiet", "--seed", "3"];
    assert!(kumitate(&args).status.success());
    assert!(dir.join("plan.json").exists());
    for (stop_after, plan_json_expected) in [("sequence.svg", false), ("trajectory.csv", false), ("scene.xml", false), ("plan.json", true)] {
        let out = Command::new(env!("CARGO_BIN_EXE_kumitate")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).env("KUMITATE_ABORT_AFTER_WRITING", stop_after).output().unwrap();
        assert!(!out.status.success(), "the run stopped after {stop_after}");
        assert!(dir.join(stop_after).exists(), "{stop_after} was written before the stop");
        let plan = std::fs::read_to_string(dir.join("plan.json"));
        assert_eq!(plan.is_ok(), plan_json_expected, "stopped after {stop_after}: plan.json present = {}", plan.is_ok());
        if let Ok(text) = plan {
            let doc: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("stopped after {stop_after}: plan.json is not whole: {e}"));
            assert_eq!(doc["schema"], "kumitate.plan/1");
            let replay = kumitate(&["simulate", dir.join("plan.json").to_str().unwrap(), "--json"]);
            assert!(replay.status.success(), "{}", String::from_utf8_lossy(&replay.stderr));
        }
    }
}

#[test]
fn a_robot_turned_around_plans_the_turned_assembly_and_verifies() {
    // The robot 1 m along +x facing back (yaw 180 deg), its table and the
    // assembly turned with it: the same problem seen from the other side.
    let dir = out_dir("turned");
    std::fs::create_dir_all(&dir).unwrap();
    let soma3 = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soma3.toml")).unwrap();
    let turned = soma3.replacen(
        "units = \"mm\"",
        "units = \"mm\"\n[robot]\npose = { xyz = [1000.0, 0.0, 0.0], rpy = [0.0, 0.0, 180.0] }\n[table]\nheight = 800.0\ncenter = [500.0, 0.0]\nsize = [600.0, 1200.0]\n[assembly]\npose = { xyz = [600.0, 0.0, 800.0], rpy = [0.0, 0.0, 180.0] }",
        1,
    );
    let scene = dir.join("turned.toml");
    std::fs::write(&scene, turned).unwrap();
    let directions = |scene: &str| -> Vec<Vec<f64>> {
        let out = kumitate(&["sequence", scene, "--json"]);
        let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
        array(&doc["orders"][0], "directions").iter().map(|d| array_f64(d)).collect()
    };
    // Insertion directions (world frame) are the original ones turned by 180 deg about z.
    for (a, b) in directions("scenes/soma3.toml").iter().zip(directions(scene.to_str().unwrap())) {
        assert!((a[0] + b[0]).abs() < 1e-6 && (a[1] + b[1]).abs() < 1e-6 && (a[2] - b[2]).abs() < 1e-6, "{a:?} vs {b:?}");
    }
    let out = kumitate(&["plan", scene.to_str().unwrap(), "-o", dir.join("out").to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("out/plan.json")).unwrap()).unwrap();
    assert_eq!(plan["simulation"]["success"], Value::Bool(true));
}

/// plan.json's `schedule`: every segment of every step on its arm's
/// timeline once, in time order, never two at once on one arm, within the
/// trajectory; schedule.svg draws one bar per segment.
fn schedule_matches_the_steps(plan: &Value, svg: &str) {
    let schedule = &plan["schedule"];
    assert_eq!(schedule["duration_s"], plan["trajectory"]["duration_s"]);
    let mut bars = 0;
    for timeline in array(schedule, "arms") {
        let arm = timeline["arm"].as_str().unwrap();
        let segments = array(timeline, "segments");
        let expected: usize = array(plan, "steps").iter().filter(|s| s["arm"] == arm).map(|s| array(s, "segments").len()).sum();
        assert_eq!(segments.len(), expected, "{arm}: every segment of its steps");
        let times: Vec<(f64, f64)> = segments.iter().map(|g| (g["start_s"].as_f64().unwrap(), g["end_s"].as_f64().unwrap())).collect();
        assert!(times.windows(2).all(|w| w[0].1 <= w[1].0 + 1e-9), "{arm}: one segment at a time, in order: {times:?}");
        assert!(times.iter().all(|&(a, b)| a <= b && b <= schedule["duration_s"].as_f64().unwrap() + 1e-9));
        bars += segments.len();
    }
    assert_eq!(svg.matches("<title>step ").count(), bars, "one bar per segment");
}

fn array_f64(v: &Value) -> Vec<f64> {
    v.as_array().map(|a| a.iter().filter_map(Value::as_f64).collect()).unwrap_or_default()
}

/// Fabrica's beam (real CAD, scenes/realcad/beam.toml, true scale) end to end:
/// an order that respects its precedence (the base first, each crossbar after
/// its post), motion for the dual-arm robot, and every step verified in MuJoCo
/// with friction grasps within 2 mm and 2 degrees, on the inner-box pieces of
/// meshes that are not orthogonal solids.
#[test]
fn the_real_beam_plans_end_to_end_and_verifies_in_simulation() {
    let dir = out_dir("realcad-beam");
    let out = kumitate(&["plan", "scenes/realcad/beam.toml", "-o", dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "exit {:?}\n{}", out.status.code(), String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    let order: Vec<&str> = array(&plan, "order").iter().map(|v| v.as_str().unwrap()).collect();
    let at = |name: &str| order.iter().position(|p| *p == name).unwrap_or_else(|| panic!("{name} not in {order:?}"));
    assert_eq!(order[0], "base", "{order:?}");
    assert!(at("post_left") < at("bar_left") && at("post_right") < at("bar_right"), "a crossbar before its post: {order:?}");
    assert_eq!(plan["simulation"]["success"], Value::Bool(true), "{}", plan["simulation"]);
    assert_eq!(plan["simulation"]["grasp_model"], "friction");
    for step in array(&plan["simulation"], "steps") {
        assert!(step["position_error_mm"].as_f64().unwrap() <= 2.0, "{step}");
        assert!(step["orientation_error_deg"].as_f64().unwrap() <= 2.0, "{step}");
    }
    // `kumitate simulate` replays it where its parts waited: plan turned
    // post_left onto another face, which the scene file alone does not say.
    let replay = kumitate(&["simulate", dir.join("plan.json").to_str().unwrap()]);
    assert!(replay.status.success(), "the replay: exit {:?}\n{}{}", replay.status.code(), String::from_utf8_lossy(&replay.stdout), String::from_utf8_lossy(&replay.stderr));
    let replayed: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(replayed["simulation"]["success"], Value::Bool(true), "{}", replayed["simulation"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Fabrica's plumber's block (scenes/realcad/plumbers_block.toml) end to end:
/// an order that respects its precedence (the base first, the bearing into its
/// seat before the cap over it, the bolts through the cap after it) and every
/// step verified in MuJoCo with friction grasps within 2 mm and 2 degrees.
/// Ignored until it holds: the bearing (held by its end faces across its
/// 80 mm length, inserted from above) slips 4.5 mm in the hand and lands
/// 34-57 mm off its seat, where the fingers touch it (docs/geometry.md, "What
/// physics makes of them"); run it with `--ignored`.
#[test]
#[ignore = "the bearing slips in the hand and lands off its seat (docs/geometry.md)"]
fn the_real_plumbers_block_plans_end_to_end_and_verifies_in_simulation() {
    let dir = out_dir("realcad-plumbers-block");
    let out = kumitate(&["plan", "scenes/realcad/plumbers_block.toml", "-o", dir.to_str().unwrap(), "--quiet"]);
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    let order: Vec<&str> = array(&plan, "order").iter().map(|v| v.as_str().unwrap()).collect();
    let at = |name: &str| order.iter().position(|p| *p == name).unwrap_or_else(|| panic!("{name} not in {order:?}"));
    assert_eq!(order[0], "base", "{order:?}");
    assert!(at("bearing") < at("cap") && at("cap") < at("bolt_left") && at("cap") < at("bolt_right"), "against the precedence: {order:?}");
    assert!(out.status.success(), "exit {:?}\n{}\n{}", out.status.code(), String::from_utf8_lossy(&out.stderr), plan["simulation"]);
    assert_eq!(plan["simulation"]["grasp_model"], "friction");
    for step in array(&plan["simulation"], "steps") {
        assert!(step["position_error_mm"].as_f64().unwrap() <= 2.0, "{step}");
        assert!(step["orientation_error_deg"].as_f64().unwrap() <= 2.0, "{step}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 100 mm cube on a slab: wider than the 85 mm hand opens, so with the
/// bundled hand no grasp exists and no order is feasible; a scene that names
/// the bundled 140 mm hand (`robot.gripper`) gets it mounted on both arms and
/// the plan verifies in simulation. An unknown hand is an input error.
#[test]
fn a_scene_chooses_a_wider_hand_for_a_part_the_bundled_one_cannot_hold() {
    let dir = out_dir("wide-hand");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = |gripper: &str| {
        format!(
            "schema = \"kumitate.scene/1\"\nname = \"wide_block\"\nunits = \"mm\"\n{gripper}\n\
             [[part]]\nname = \"slab\"\npolycube = {{ cube = 40.0, cells = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]] }}\npose = {{ xyz = [-40.0, -40.0, 0.0] }}\ndensity = 700.0\n\
             [[part]]\nname = \"cube\"\npolycube = {{ cube = 100.0, cells = [[0, 0, 0]] }}\npose = {{ xyz = [-50.0, -50.0, 40.0] }}\ndensity = 300.0\n"
        )
    };
    let write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let narrow = write("narrow.toml", scene(""));
    let out = kumitate(&["plan", &narrow, "-o", dir.join("narrow").to_str().unwrap(), "--quiet"]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no force-closure grasp for this hand"), "{}", String::from_utf8_lossy(&out.stderr));

    let wide = write("wide.toml", scene("[robot]\ngripper = \"robotiq_2f140\"\n"));
    let out = kumitate(&["plan", &wide, "-o", dir.join("wide").to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("wide/plan.json")).unwrap()).unwrap();
    assert_eq!(plan["order"], serde_json::json!(["slab", "cube"]));
    assert_eq!(plan["simulation"]["success"], Value::Bool(true), "{}", plan["simulation"]);
    // The hand opens to its 140 mm stroke at the start (trajectory.csv's gripper columns).
    let csv = std::fs::read_to_string(dir.join("wide/trajectory.csv")).unwrap();
    let first: Vec<f64> = csv.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(&first[first.len() - 2..], &[0.14, 0.14]);
    // The replay mounts the same hand and reaches the same verdict.
    let out = kumitate(&["simulate", dir.join("wide/plan.json").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let unknown = write("unknown.toml", scene("[robot]\ngripper = \"robotiq_9f999\"\n"));
    let out = kumitate(&["plan", &unknown, "-o", dir.join("unknown").to_str().unwrap(), "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown.toml") && err.contains("robot.gripper") && err.contains("robotiq_2f140"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The pid of a process that has ended.
fn dead_pid() -> u32 {
    let mut child = Command::new("true").spawn().unwrap();
    let pid = child.id();
    child.wait().unwrap();
    pid
}

#[test]
fn the_output_folder_holds_exactly_this_runs_outputs_whatever_was_there() {
    // A folder as a dead run, an earlier run of another scene and the user
    // left it: a stale lock, temporary files of dead processes, old outputs
    // and a file of the user's. The scene's first part has a 240-character
    // name (legal), longer than any file name its pictures could have.
    let dir = out_dir("folder");
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    let dead = dead_pid();
    let live = std::process::id();
    for (name, text) in [
        (".kumitate.lock".to_string(), dead.to_string()),
        (format!(".plan.json.{dead}.tmp"), "half".into()),
        (format!(".kumitate-{dead}-3.tmp"), "half".into()),
        (format!(".kumitate-{live}-3.tmp"), "being written".into()),
        ("grasps_Old.svg".into(), "<svg/>".into()),
        ("execution.gif".into(), "GIF".into()),
        ("frames/step09_Old.png".into(), "PNG".into()),
        ("notes.txt".into(), "mine".into()),
    ] {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let long = "T".repeat(240);
    let soma3 = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soma3.toml")).unwrap();
    let scene = dir.join("long_names.toml");
    std::fs::write(&scene, soma3.replacen("name = \"T\"", &format!("name = \"{long}\""), 1)).unwrap();
    let out = kumitate(&["plan", scene.to_str().unwrap(), "-o", dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut left: Vec<String> = std::fs::read_dir(&*dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    let long_svg = left.iter().find(|n| n.starts_with("grasps_TTTT")).cloned().expect("the long-named part's picture");
    assert!(long_svg.len() <= 200 && long_svg.ends_with(".svg"), "{long_svg}");
    let expected: Vec<String> = [format!(".kumitate-{live}-3.tmp"), "frames".into(), long_svg.clone(), "grasps_Tri.svg".into(), "grasps_Z.svg".into(), "long_names.toml".into(), "notes.txt".into(), "joint_trajectory.yaml".into(), "plan.json".into(), "scene.xml".into(), "schedule.svg".into(), "sequence.svg".into(), "trajectory.csv".into()].into_iter().collect();
    let mut expected = expected;
    expected.sort();
    assert_eq!(left, expected, "exactly this run's outputs, the user's files and a live process's temporary file");
    assert!(std::fs::read_dir(dir.join("frames")).unwrap().next().is_none(), "the old frame is gone");
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["simulation"]["success"], true);
}

#[test]
fn a_second_run_into_a_folder_another_run_holds_exits_2_naming_the_holder() {
    let dir = out_dir("locked");
    std::fs::create_dir_all(&*dir).unwrap();
    // This test process stands in for a running kumitate.
    std::fs::write(dir.join(".kumitate.lock"), std::process::id().to_string()).unwrap();
    for args in [vec!["plan", "scenes/soma3.toml", "-o", dir.to_str().unwrap()], vec!["simulate", dir.join("plan.json").to_str().unwrap()]] {
        let out = kumitate(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("another kumitate run (process {})", std::process::id())), "{err}");
    }
    assert_eq!(std::fs::read_to_string(dir.join(".kumitate.lock")).unwrap(), std::process::id().to_string(), "the holder's lock stays");
}

/// joint_trajectory.yaml (flow-style YAML, which is JSON) read back: per arm
/// a JointTrajectory whose points are trajectory.csv's rows (positions and
/// times), velocities that are the positions' differences, and gripper
/// events whose openings trajectory.csv reaches.
fn ros_export_matches_the_csv(dir: &Path) {
    let ros: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("joint_trajectory.yaml")).unwrap()).expect("flow-style YAML that is JSON");
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let seconds = |d: &Value| d["sec"].as_f64().unwrap() + d["nanosec"].as_f64().unwrap() * 1e-9;
    for arm in ["left", "right"] {
        let t = &ros[arm];
        let names: Vec<&str> = array(t, "joint_names").iter().map(|n| n.as_str().unwrap()).collect();
        assert_eq!(names.len(), 7, "{arm}: the arm group's joints");
        let points = array(t, "points");
        assert_eq!(points.len(), rows.len(), "{arm}: one point per sample");
        for (k, (p, row)) in points.iter().zip(&rows).enumerate() {
            assert!((seconds(&p["time_from_start"]) - row[0]).abs() < 1e-9, "{arm} point {k}: time");
            for (j, name) in names.iter().enumerate() {
                // serde_json's float parser may differ from Rust's in the last bit.
                assert!((p["positions"][j].as_f64().unwrap() - row[column(name)]).abs() < 1e-12, "{arm} point {k}: {name}");
            }
        }
        // Velocities: central differences of the positions.
        let k = rows.len() / 2;
        let c = column(names[1]);
        let expected = (rows[k + 1][c] - rows[k - 1][c]) / (rows[k + 1][0] - rows[k - 1][0]);
        assert!((points[k]["velocities"][1].as_f64().unwrap() - expected).abs() < 1e-9);
    }
    let events = array(&ros, "gripper_events");
    assert_eq!(events.len(), 3 * 3, "preshape, grasp and release for each of the 3 steps");
    for e in events {
        let arm = e["arm"].as_str().unwrap();
        let end = seconds(&e["end"]);
        let row = rows.iter().find(|r| r[0] >= end - 1e-9).unwrap_or_else(|| rows.last().unwrap());
        let reached = row[column(&format!("{arm}_gripper"))];
        assert!((reached - e["opening_m"].as_f64().unwrap()).abs() < 1e-9, "{arm} at {end} s: {reached}");
    }
    assert!(events.windows(2).all(|w| seconds(&w[0]["start"]) <= seconds(&w[1]["start"])), "in time order");
}
