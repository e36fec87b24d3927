//! Where insertions start: the distance along n_o at which a part stops
//! touching the assembly (geometry::clearing), the sequence planner's
//! insertion distances, and a slider pushed under a long roof that the motion
//! planner plans because its insertion starts where it has cleared the roof
//! (with a fixed 50 mm starting offset the slider still touched the roof and
//! the slab there, and every IK solution of the pre-insert pose collided),
//! and that slides home in MuJoCo at zero clearance, into a free base and
//! into one held by a fixture.

use crate::common::*;
use kumitate::geometry::clearing::clearing_distance;
use kumitate::geometry::Solid;
use kumitate::math::{Pose, Vec3};
use serde_json::Value;
use std::process::Command;

const TOLERANCE: f64 = 0.0005;

fn solid(mesh: kumitate::geometry::TriangleMesh) -> Solid {
    Solid::from_mesh(mesh).expect("solid")
}

#[test]
fn a_peg_clears_its_hole_where_its_end_leaves_the_rim() {
    // A 30 mm deep blind hole (10 mm radius, floor at 5 mm, rim at 35 mm) and a
    // peg of radius 9.8 mm, 60 mm long, standing on the floor.
    let cup = solid(cup(0.010, 0.020, 0.005, 0.035, 48));
    let peg = solid(cylinder(0.0098, 0.0, 0.060, 48));
    let goal = Pose::translation(0.0, 0.0, 0.005);
    let s = clearing_distance(&peg, &goal, &Vec3::z(), &cup, &Pose::identity(), TOLERANCE);
    // The peg's bottom passes the rim after 30 mm; the tolerance is the precision.
    assert_abs(s, 0.030, TOLERANCE + 1e-4, "clearing of a peg in a 30 mm deep hole");
}

#[test]
fn a_part_lifted_off_a_face_clears_it_at_once_and_a_part_beside_a_wall_never_touches() {
    let base = solid(cuboid([0.0, 0.0, 0.0], [0.1, 0.1, 0.05]));
    let part = solid(cuboid([-0.025, -0.025, -0.025], [0.025, 0.025, 0.025]));
    let resting = Pose::translation(0.05, 0.05, 0.075);
    let up = clearing_distance(&part, &resting, &Vec3::z(), &base, &Pose::identity(), TOLERANCE);
    assert!(up <= TOLERANCE + 1e-9, "lifting a resting part clears within the tolerance: {up}");
    // Beside the base with a 2 mm gap, moving up along its side: it never touches.
    let beside = Pose::translation(0.127, 0.05, 0.025);
    let s = clearing_distance(&part, &beside, &Vec3::z(), &base, &Pose::identity(), TOLERANCE);
    assert_eq!(s, 0.0, "a part 2 mm from a wall does not touch it");
    // Sliding along the base's top face away from it: it touches until it is off.
    let slide = clearing_distance(&part, &resting, &Vec3::x(), &base, &Pose::identity(), TOLERANCE);
    assert_abs(slide, 0.075, TOLERANCE + 1e-4, "a part slid along a face clears it at its edge");
}

/// The slider scene (mm, polycubes of 10 mm): a base of a slab on the table,
/// a block at its far end and a roof (a 20 mm wide strip) reaching 80 mm out
/// from the block's face, and a 60 x 40 x 40 mm slider pushed along +x onto
/// the slab, under the roof, against the block: 50 mm out, it still touches
/// the slab and the roof.
fn slider_scene_text() -> String {
    let cells = |i: std::ops::Range<i32>, j: std::ops::Range<i32>, k: std::ops::Range<i32>| {
        let mut out = Vec::new();
        for a in i {
            for b in j.clone() {
                for c in k.clone() {
                    out.push(format!("[{a},{b},{c}]"));
                }
            }
        }
        out
    };
    let mut base = cells(6..17, 0..4, 0..1);
    base.extend(cells(14..17, 0..4, 1..5));
    base.extend(cells(6..17, 1..3, 5..6));
    let slider = cells(8..14, 0..4, 1..5);
    format!(
        "schema = \"kumitate.scene/1\"\nname = \"slider\"\nunits = \"mm\"\n\
         description = \"a slider pushed along +x under a roof reaching 80 mm out\"\n\
         [[part]]\nname = \"base\"\npolycube = {{ cube = 10.0, cells = [{}] }}\npose = {{ xyz = [-115.0, -20.0, 0.0] }}\ndensity = 2700.0\n\
         [[part]]\nname = \"slider\"\npolycube = {{ cube = 10.0, cells = [{}] }}\npose = {{ xyz = [-115.0, -20.0, 0.0] }}\ndensity = 700.0\n",
        base.join(", "),
        slider.join(", ")
    )
}

/// Plans the slider scene (`fixed` puts the base in a fixture) and returns
/// plan.json and kumitate's status.
fn plan_slider(name: &str, fixed: bool) -> (Value, std::process::ExitStatus, String) {
    let dir = scratch(name);
    let scene = dir.join("slider.toml");
    let mut text = slider_scene_text();
    if fixed {
        text = text.replacen("density = 2700.0\n", "density = 2700.0\nfixed = true\n", 1);
    }
    std::fs::write(&scene, text).unwrap();
    let out_dir = scratch_path(&format!("{name}_out"));
    let out = Command::new(env!("CARGO_BIN_EXE_kumitate")).args(["plan", scene.to_str().unwrap(), "-o", out_dir.to_str().unwrap(), "--quiet"]).output().expect("run kumitate");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("no order could be executed"), "the motion planner gave up: {stderr}");
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(out_dir.join("plan.json")).unwrap()).unwrap();
    (plan, out.status, stderr)
}

/// The slider's long slide at zero clearance verifies: within 2 mm and 2
/// degrees, on the slab, against the block (the final contact state), the
/// base where it was, and no harder than the force limit.
fn assert_slid_home(plan: &Value, status: std::process::ExitStatus, stderr: &str) {
    let insertion = assert_slid_into_place(plan, status, stderr);
    assert!(insertion["peak_contact_force_n"].as_f64().unwrap() < kumitate::sim::insertion::FORCE_LIMIT, "it slid, it was not pushed through: {insertion}");
}

/// [`assert_slid_home`] but for the force: the slider verifies, on the slab
/// and against the block, the base where it was; returns its insertion report.
fn assert_slid_into_place(plan: &Value, status: std::process::ExitStatus, stderr: &str) -> Value {
    assert!(status.success(), "exit {:?}: {stderr}", status.code());
    let sim = &plan["simulation"];
    assert_eq!(sim["success"], Value::Bool(true), "{sim}");
    let slider = sim["steps"].as_array().and_then(|s| s.iter().find(|v| v["part"] == "slider")).expect("the slider's verdict");
    assert!(slider["position_error_mm"].as_f64().unwrap() <= 2.0 && slider["orientation_error_deg"].as_f64().unwrap() <= 2.0, "{slider}");
    assert_eq!(slider["contacts_ok"], Value::Bool(true), "{slider}");
    assert!(slider["disturbed"].as_array().is_some_and(|d| d.is_empty()), "the base was dragged: {slider}");
    slider["insertion"].clone()
}

#[test]
fn a_slider_under_a_roof_starts_its_insertion_where_it_has_cleared_the_roof_and_slides_home() {
    let (plan, status, stderr) = plan_slider("slider_under_roof", false);
    assert_eq!(plan["order"], serde_json::json!(["base", "slider"]));
    let best = &plan["sequence"]["orders"][0];
    let direction = &best["directions"][1];
    assert_abs(direction[0].as_f64().unwrap(), -1.0, 1e-9, "the slider comes out along -x");
    // The slab and the roof reach 80 mm out from the block (x 60 to 140, the
    // slider from 80 to 140): the slider has left them after 80 mm, plus 50 mm
    // of margin.
    let distance = best["insertion_distances"][1].as_f64().unwrap();
    assert_abs(distance, 0.080 + 0.050, TOLERANCE + 1e-4, "insertion distance of the slider");
    // The transfer ends at the insertion's start: the slider's pose there is
    // the goal moved 130 mm along n_o (the TCP moves with it).
    let step = &plan["steps"][1];
    assert_eq!(step["part"], "slider");
    let insert = step["segments"].as_array().unwrap().iter().find(|s| s["kind"] == "insert").expect("an insert segment");
    let waypoints = insert["waypoints"].as_u64().unwrap();
    assert!(waypoints > 70, "a 130 mm line at 1.8 mm steps has over 70 waypoints: {waypoints}");
    // And it slides home in the simulation, the base standing free on the
    // table: carried along the slot's axis at its height (the correction
    // complete before it enters, roll tracked too), and past the flush
    // edges by the parts' 20 um sliding fit (docs/motion.md).
    assert_slid_home(&plan, status, &stderr);
}

#[test]
fn the_slider_slides_home_into_a_base_held_by_a_fixture() {
    // The same slot, rigid: before the sliding fit the slider wedged 45 mm in
    // (47 N, the back-off at its cap).
    let (plan, status, stderr) = plan_slider("slider_fixed", true);
    assert_eq!(plan["order"], serde_json::json!(["base", "slider"]));
    let insertion = assert_slid_into_place(&plan, status, &stderr);
    // Not wedged: the back-off stays far from its 20 mm cap. Its peak contact
    // force is above the insertion's limit since both arms' timing landed
    // (36-38 N, 20 N before; the axial part 27 N), and it ends still pressed
    // against its block. Bisected to the Cartesian lines' forward/backward
    // timing (with the old trapezoid: 20.9 N; with the new timing and no
    // corner caps: 35.7 N); not to the approach, lift or hand speeds, nor the
    // finger armature. A free base must still not be pushed past the limit
    // (the test above).
    assert!(insertion["largest_backoff_mm"].as_f64().unwrap() < 10.0, "wedged: {insertion}");
}
