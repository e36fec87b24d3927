//! The `kumitate` command line, run as a separate process.

use crate::common::*;
use std::process::{Command, Output};

/// Runs the `kumitate` binary with `args` in the crate's root folder.
pub fn kumitate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kumitate")).args(args).current_dir(manifest_dir()).output().expect("run kumitate")
}

/// Bytes as (lossy) UTF-8 text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Asserts exit status 2, a message on stderr naming `file_name` and
/// containing each of `also`, and no panic or backtrace.
#[track_caller]
pub fn assert_bad_input(output: &Output, file_name: &str, also: &[&str]) {
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "bad input exits with 2; stderr: {stderr}");
    assert!(stderr.contains(file_name), "stderr should name {file_name}: {stderr}");
    for needle in also {
        assert!(stderr.contains(needle), "stderr should contain {needle:?}: {stderr}");
    }
    assert_no_panic(&stderr);
}

/// Asserts that `stderr` shows no panic and no backtrace.
#[track_caller]
pub fn assert_no_panic(stderr: &str) {
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    assert!(!stderr.to_ascii_lowercase().contains("backtrace"), "no backtrace: {stderr}");
}

#[test]
fn check_soma3_json() {
    let output = kumitate(&["check", "scenes/soma3.toml", "--json"]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "stderr: {stderr}");
    let doc: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", text(&output.stdout)));
    assert_eq!(doc["schema"], "kumitate.check/1");
    assert_eq!(doc["scene"], "soma3");
    let parts = doc["parts"].as_array().expect("parts");
    let names: Vec<&str> = parts.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["T", "Tri", "Z"]);
    for p in parts {
        let volume = p["volume_m3"].as_f64().unwrap();
        assert!((volume - 1.08e-4).abs() < 1e-12, "{}: volume {volume}", p["name"]);
    }
    let contacts = doc["contacts"].as_array().expect("contacts");
    // Each pair is listed once, its normals pointing into the part listed first.
    let pair = |a: &str, b: &str| contacts.iter().filter(|c| (c["part"] == a && c["other"] == b) || (c["part"] == b && c["other"] == a)).count();
    assert_eq!(pair("Z", "Tri"), 1, "Z and Tri touch: {contacts:?}");
    assert_eq!(pair("Z", "T"), 1, "Z lies on T: {contacts:?}");
    assert_eq!(pair("T", "Tri"), 1, "T and Tri touch: {contacts:?}");
    assert_eq!(contacts.len(), 5, "two table contacts and three pairs: {contacts:?}");
    assert!(!contacts.iter().any(|c| c["part"] == "Z" && c["other"] == "table"), "Z is not on the table");
}

#[test]
fn check_soma3_text() {
    let output = kumitate(&["check", "scenes/soma3.toml"]);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", text(&output.stderr));
    let stdout = text(&output.stdout);
    assert!(stdout.contains("soma3") && stdout.contains("Tri"), "{stdout}");
}

#[test]
fn check_a_bad_scene_exits_2_naming_the_file() {
    let output = kumitate(&["check", "tests/fixtures/negative_density.toml"]);
    assert_bad_input(&output, "negative_density.toml", &["part[1].density", "must be positive"]);
    assert!(output.stdout.is_empty(), "nothing on stdout: {}", text(&output.stdout));
    let output = kumitate(&["check", "tests/fixtures/negative_density.toml", "--json"]);
    assert_bad_input(&output, "negative_density.toml", &["part[1].density"]);
}

#[test]
fn check_an_open_mesh_exits_2() {
    let output = kumitate(&["check", "tests/fixtures/open_mesh.toml"]);
    assert_bad_input(&output, "open_box.stl", &["part[0].mesh", "open"]);
}

#[test]
fn check_a_missing_scene_exits_2() {
    let output = kumitate(&["check", "tests/fixtures/no-such-scene.toml"]);
    assert_bad_input(&output, "no-such-scene.toml", &[]);
}

#[test]
fn check_garbage_scenes_does_not_panic() {
    let dir = scratch("cli_garbage");
    let cases: [(&str, &[u8]); 4] = [
        ("binary.toml", &[0xff, 0xfe, 0x00, 0x13, 0x80, 0x81]),
        ("empty.toml", b""),
        ("not_toml.toml", b"[[part]\nname = "),
        ("wrong_types.toml", b"schema = \"kumitate.scene/1\"\nname = \"x\"\n[[part]]\nname = 3\n"),
    ];
    for (name, bytes) in cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let output = kumitate(&["check", path.to_str().unwrap()]);
        assert_bad_input(&output, name, &[]);
    }
}

/// `sequence --json` on a scene: exit 0 and the document.
fn sequence_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["sequence", "--json", "--no-cache"];
    all.extend_from_slice(args);
    let output = kumitate(&all);
    assert_eq!(output.status.code(), Some(0), "{args:?}: stderr: {}", text(&output.stderr));
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON ({e})"))
}

#[test]
fn max_orders_bounds_the_optimal_orders_listed_never_their_count() {
    // soma5 has 2 ties: a bound of 3 lists both, not truncated.
    let doc = sequence_json(&["scenes/soma5.toml", "--max-orders", "3"]);
    assert_eq!(doc["optimal"].as_array().map(Vec::len), Some(2), "{}", doc["optimal"]);
    assert_eq!(doc["optimal_count"], 2);
    assert_eq!(doc["optimal_truncated"], false);
    assert_eq!(doc["max_orders"], 3);
    // 10 identical free cubes: 10! ties, counted; the default bound lists 100.
    let dir = scratch("cli_cubes");
    let scene = dir.join("cubes10.toml");
    std::fs::write(&scene, crate::sequence::free_cubes_toml(10)).expect("write scene");
    let doc = sequence_json(&[scene.to_str().expect("utf-8 path")]);
    assert_eq!(doc["optimal_count"].as_u64(), Some(3_628_800));
    assert_eq!(doc["optimal"].as_array().map(Vec::len), Some(100));
    assert_eq!(doc["orders"].as_array().map(Vec::len), Some(100), "every order ties: no others are listed");
    assert_eq!(doc["optimal_truncated"], true);
    let output = kumitate(&["sequence", scene.to_str().expect("utf-8 path"), "--no-cache", "--max-orders", "2"]);
    assert_eq!(output.status.code(), Some(0), "stderr: {}", text(&output.stderr));
    assert!(text(&output.stdout).contains("optimal (3628800, showing 2): c0 <- c1 <- "), "{}", text(&output.stdout));
    // A bound below 1 (or not a number) is a usage error.
    for bad in ["0", "-1", "many"] {
        let output = kumitate(&["sequence", "scenes/soma3.toml", &format!("--max-orders={bad}")]);
        assert_eq!(output.status.code(), Some(2), "--max-orders {bad}: {}", text(&output.stderr));
        assert!(text(&output.stderr).contains("--max-orders"), "{}", text(&output.stderr));
        assert_no_panic(&text(&output.stderr));
    }
}

/// 21 free cubes with their start poses (the automatic layout has no room for
/// them on the default table).
/// `count` (at most 90) separate 30 mm cubes, each with a start pose of its own.
fn cubes_toml(count: usize) -> String {
    let mut text = format!("schema = \"kumitate.scene/1\"\nname = \"cubes{count}\"\nunits = \"mm\"\n\n[table]\nheight = 0.0\ncenter = [450.0, 0.0]\nsize = [800.0, 1200.0]\n\n[assembly]\npose = {{ xyz = [450.0, 0.0, 0.0] }}\n\n");
    for k in 0..count {
        let (x, y) = ((k % 9) as f64 * 50.0 - 200.0, (k / 9) as f64 * 50.0 - 150.0);
        // Three rows of 15 on each side of the assembly.
        let row = k / 15;
        let (sx, sy) = (100.0 + (k % 15) as f64 * 50.0, if row < 3 { -550.0 + row as f64 * 50.0 } else { 450.0 + (row - 3) as f64 * 50.0 });
        text.push_str(&format!(
            "[[part]]\nname = \"c{k}\"\npolycube = {{ cube = 30.0, cells = [[0, 0, 0]] }}\npose = {{ xyz = [{x:.1}, {y:.1}, 0.0] }}\nstart = {{ xyz = [{sx:.1}, {sy:.1}, 0.0] }}\ndensity = 700.0\n\n"
        ));
    }
    text
}

#[test]
fn more_parts_than_the_sequence_planner_takes_is_bad_input_naming_the_scene() {
    let dir = scratch("cli_cubes65");
    let scene = dir.join("cubes65.toml");
    std::fs::write(&scene, cubes_toml(65)).expect("write scene");
    let path = scene.to_str().expect("utf-8 path");
    // Loading, check and grasps take any number of parts.
    for args in [vec!["check", path], vec!["grasps", path, "--no-cache", "--quiet"]] {
        let output = kumitate(&args);
        assert_eq!(output.status.code(), Some(0), "{args:?}: stderr: {}", text(&output.stderr));
    }
    let output = kumitate(&["sequence", path, "--no-cache"]);
    assert_bad_input(&output, "cubes65.toml", &["part", "at most 64 parts", "the scene has 65"]);
    let output = kumitate(&["plan", path, "--no-cache", "--quiet", "-o", dir.join("out").to_str().expect("utf-8 path")]);
    assert_bad_input(&output, "cubes65.toml", &["at most 64 parts"]);
}

#[test]
fn a_reader_that_stops_early_ends_the_output_quietly() {
    // `kumitate sequence ... | head -1`: the reader has gone before the table is written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_kumitate"))
        .args(["sequence", "scenes/soma5.toml", "--no-cache"])
        .current_dir(manifest_dir())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run kumitate");
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("wait for kumitate");
    let stderr = text(&output.stderr);
    assert!(!stderr.contains("panicked"), "no panic on a closed pipe: {stderr}");
    assert_eq!(output.status.code(), Some(0), "stderr: {stderr}");
}

#[test]
fn an_unknown_timing_is_a_usage_error_naming_the_choices() {
    let out = kumitate(&["plan", "scenes/soma3.toml", "--timing", "fast", "-o", "/nonexistent/never"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("stop or blend"), "{err}");
}
