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
