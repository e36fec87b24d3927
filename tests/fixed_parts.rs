//! Fixed parts (issue #14, item 4): a part declared `fixed = true` is held by
//! a fixture at its goal on the table. It is never grasped or moved, every
//! order begins with it, it takes no part in the score, it is an obstacle of
//! every step, and MuJoCo holds it as a static body that the simulation checks
//! was not disturbed. The seed scene scenes/fixture.toml: a 90 mm base, wider
//! than the bundled hand's 85 mm stroke.

use crate::cli::{kumitate, text};
use crate::common::*;
use kumitate::grasp::{plan_scene, Gripper};
use kumitate::robot::collision::Obstacle;
use kumitate::robot::Robot;
use kumitate::scene::{load, load_str, ContactGraph, Scene};
use kumitate::sequence::{self, search::ties, Search, SequenceOptions, SequenceResult};
use serde_json::Value;
use std::path::Path;
use std::sync::Arc;

/// The seed scene's text without `fixed = true`: the same product with its base
/// to be picked and placed like the others.
fn fixture_without_fixed() -> String {
    let text = std::fs::read_to_string(manifest_dir().join("scenes/fixture.toml")).expect("scenes/fixture.toml");
    let line = text.lines().find(|l| l.trim_start().starts_with("fixed = true")).expect("the base is fixed");
    text.replace(&format!("{line}\n"), "")
}

fn sequence_of(scene: &Scene, search: Search) -> SequenceResult {
    let sets = plan_scene(scene, &Gripper::bundled(), 0, false);
    let contacts = ContactGraph::build(scene);
    sequence::plan(scene, &contacts, &sets, SequenceOptions::default(), search, None).expect("sequence")
}

fn names(scene: &Scene, order: &[usize]) -> Vec<String> {
    order.iter().map(|&i| scene.parts[i].name.clone()).collect()
}

fn array<'a>(v: &'a Value, key: &str) -> &'a Vec<Value> {
    v.get(key).and_then(Value::as_array).unwrap_or_else(|| panic!("{key} is not an array: {v}"))
}

#[test]
fn the_fixture_scene_plans_and_verifies_with_the_base_undisturbed() {
    let dir = scratch_path("fixture-plan");
    let out = kumitate(&["plan", "scenes/fixture.toml", "-o", dir.to_str().unwrap(), "--no-cache"]);
    assert!(out.status.success(), "exit {:?}\n{}", out.status.code(), text(&out.stderr));
    let summary = text(&out.stdout);
    assert!(summary.contains("fixed (held by a fixture at the goal, never moved): base"), "{summary}");
    assert!(summary.contains("base         fixed, undisturbed"), "{summary}");
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["fixed_parts"], serde_json::json!(["base"]));
    assert_eq!(plan["sequence"]["fixed_parts"], serde_json::json!(["base"]));
    assert_eq!(plan["order"][0], "base", "the fixed base comes first");
    let steps = array(&plan, "steps");
    let moved: Vec<&str> = steps.iter().map(|s| s["part"].as_str().unwrap()).collect();
    assert_eq!(moved.len(), 3, "no step for the fixed base: {moved:?}");
    assert!(!moved.contains(&"base"));
    let sim = &plan["simulation"];
    assert_eq!(sim["success"], true, "{sim}");
    let verdicts = array(sim, "steps");
    assert_eq!(verdicts.len(), 3, "only moved parts are verified");
    for v in verdicts {
        assert!(v["position_error_mm"].as_f64().unwrap() <= 2.0, "{v}");
        assert!(v["orientation_error_deg"].as_f64().unwrap() <= 2.0, "{v}");
        assert!(array(v, "disturbed").is_empty(), "the base (and earlier parts) stay put: {v}");
        assert!(array(v, "transfer_contacts").is_empty(), "nothing touched in the air: {v}");
        // The posts rest on the fixed base alone: their seats on it were
        // measured (a gap of soft contacts, not the 0 of no contact checked).
        if v["part"] != "bar" {
            assert_eq!(v["contacts_ok"], true, "{v}");
            assert!(v["largest_contact_gap_mm"].as_f64().unwrap() > 0.0, "the contacts with the fixed base are checked: {v}");
        }
    }
    // MuJoCo holds the base as a static body at its goal: no joint.
    let xml = std::fs::read_to_string(dir.join("scene.xml")).unwrap();
    let base = xml.split("<body name=\"part_base\"").nth(1).and_then(|rest| rest.split("</body>").next()).expect("part_base in scene.xml");
    assert!(!base.contains("freejoint"), "a fixed part has no free joint: {base}");
    assert_eq!(xml.matches("<freejoint/>").count(), 3, "the moved parts are free bodies");
    // The replay verifies the same, and refuses a hand-edited step that moves the base.
    let replay = kumitate(&["simulate", dir.join("plan.json").to_str().unwrap()]);
    assert!(replay.status.success(), "{}", text(&replay.stderr));
    let mut edited = plan.clone();
    edited["steps"][0]["part"] = Value::from("base");
    std::fs::write(dir.join("plan.json"), serde_json::to_string_pretty(&edited).unwrap()).unwrap();
    crate::cli::assert_bad_input(&kumitate(&["simulate", dir.join("plan.json").to_str().unwrap()]), "plan.json", &["steps[0].part", "\"base\" is fixed"]);
}

#[test]
fn without_fixed_the_wide_base_makes_the_product_infeasible() {
    let dir = scratch("fixture-unfixed");
    let scene_path = dir.join("unfixed.toml");
    std::fs::write(&scene_path, fixture_without_fixed()).unwrap();
    let scene = load(&scene_path).expect("scene");
    assert!(scene.parts.iter().all(|p| !p.fixed));
    let r = sequence_of(&scene, Search::Subsets);
    assert_eq!((r.best, r.optimal_count), (0.0, 0), "no feasible order");
    assert_eq!(r.orders_total, 24, "all 4! orders");
    let base = scene.part_index("base").unwrap();
    let grasp = r.deepest_failures.by_cause.iter().find(|c| c.quality == "graspability").expect("a graspability failure");
    assert_eq!((grasp.example_part, grasp.example_placed.len()), (base, 0), "the base cannot be taken from the table");
    assert!(grasp.example_reason.contains("no accessible grasp"), "{}", grasp.example_reason);
    // The command says why, and what to do.
    let out = kumitate(&["plan", scene_path.to_str().unwrap(), "-o", dir.join("out").to_str().unwrap(), "--quiet", "--no-cache"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no feasible assembly order") && stderr.contains("graspability failures, e.g. base first: no accessible grasp"), "{stderr}");
    assert!(stderr.contains("hint: if a fixture holds base on the table, declare it `fixed = true`"), "{stderr}");
}

#[test]
fn the_fixture_sequence_starts_from_the_base_and_does_not_score_it() {
    let scene = load(&manifest_dir().join("scenes/fixture.toml")).expect("scene");
    let base = scene.part_index("base").unwrap();
    assert!(scene.parts[base].fixed);
    assert_eq!(scene.parts[base].start, scene.parts[base].goal, "a fixed part waits at its goal");
    assert!(!scene.parts[base].start_is_auto, "the layout does not place it");
    let r = sequence_of(&scene, Search::Subsets);
    assert_eq!(r.orders_total, 6, "3! orders of the moved parts; the base is not permuted");
    assert_eq!(r.orders.len(), 6);
    assert!(r.orders.iter().all(|o| o.order[0] == base), "every order begins with the base");
    let optimal: Vec<Vec<String>> = r.optimal.iter().map(|o| names(&scene, o)).collect();
    assert_eq!(optimal, [["base", "post_left", "post_right", "bar"], ["base", "post_right", "post_left", "bar"]]);
    assert_eq!(r.optimal_count, 2);
    // The base, wider than the stroke, has no accessible grasp, yet the score is
    // the product of the moved parts' minima alone.
    let best = &r.orders[0];
    assert!(best.steps[0].fixed && best.steps[0].feasible() && best.steps[0].accessible.is_empty());
    let moved = &best.steps[1..];
    let min = |f: &dyn Fn(&kumitate::sequence::StepEval) -> f64| moved.iter().map(|s| f(s)).fold(f64::INFINITY, f64::min);
    let expected = min(&|s| s.stability) * min(&|s| s.graspability as f64) * min(&|s| s.assemblability);
    assert!(expected > 0.0 && ties(best.score, expected), "score {} vs {expected}", best.score);
    // The document and the table mark the base's step instead of scoring it.
    let report = kumitate::report::sequence::sequence_report(&scene, &r);
    let doc = serde_json::to_value(&report).unwrap();
    let first = &doc["orders"][0];
    assert_eq!(first["fixed"], serde_json::json!([true, false, false, false]));
    for key in ["stability", "graspability", "assemblability", "assemblability_case", "directions"] {
        assert_eq!(first[key][0], Value::Null, "{key} of the fixed step");
        assert!(first[key][1].is_number() || first[key][1].is_string() || first[key][1].is_array(), "{key}: {first}");
    }
    let table = kumitate::report::sequence::sequence_text(&report);
    assert!(table.contains("(fixed first: base)") && table.contains("fixed  0.79*"), "{table}");
}

/// Two fixed plates (90 mm, wider than the stroke) given second and fourth,
/// each with a cube on it given before it: the scene order of the fixed
/// parts, not their index among all, is every order's prefix.
const TWO_FIXTURES: &str = "schema = \"kumitate.scene/1\"\nname = \"two_fixtures\"\nunits = \"mm\"\n
[[part]]
name = \"cube_a\"
polycube = { cube = 30.0, cells = [[1, 1, 1]] }
pose = { xyz = [-105.0, -45.0, 0.0] }
density = 700.0

[[part]]
name = \"plate_b\"
polycube = { cube = 30.0, cells = [[4, 0, 0], [5, 0, 0], [6, 0, 0], [4, 1, 0], [5, 1, 0], [6, 1, 0], [4, 2, 0], [5, 2, 0], [6, 2, 0]] }
pose = { xyz = [-105.0, -45.0, 0.0] }
density = 700.0
fixed = true

[[part]]
name = \"cube_b\"
polycube = { cube = 30.0, cells = [[5, 1, 1]] }
pose = { xyz = [-105.0, -45.0, 0.0] }
density = 700.0

[[part]]
name = \"plate_a\"
polycube = { cube = 30.0, cells = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0], [0, 2, 0], [1, 2, 0], [2, 2, 0]] }
pose = { xyz = [-105.0, -45.0, 0.0] }
density = 700.0
fixed = true
";

#[test]
fn several_fixed_parts_come_first_in_scene_order_in_both_searches() {
    let scene = load_str(TWO_FIXTURES, Path::new("two_fixtures.toml")).expect("scene");
    assert_eq!(scene.fixed_parts(), [1, 3]);
    let subsets = sequence_of(&scene, Search::Subsets);
    let permutations = sequence_of(&scene, Search::Permutations);
    for r in [&subsets, &permutations] {
        assert_eq!(r.orders_total, 2, "2! orders of the two cubes");
        let listed: Vec<Vec<String>> = r.orders.iter().map(|o| names(&scene, &o.order)).collect();
        assert_eq!(listed.len(), 2, "{listed:?}");
        for o in &listed {
            assert_eq!(&o[..2], ["plate_b", "plate_a"], "{o:?}");
        }
        assert!(r.best > 0.0, "plates wider than the stroke do not make the product infeasible");
    }
    assert!(ties(subsets.best, permutations.best));
    assert_eq!(subsets.optimal, permutations.optimal);
    assert_eq!(subsets.optimal_count, permutations.optimal_count);
    for (a, b) in subsets.orders.iter().zip(&permutations.orders) {
        assert_eq!(a.order, b.order);
        assert!(ties(a.score, b.score) || a.score == b.score);
    }
    assert!(subsets.evaluations <= 2 * 2, "the fixed steps are not evaluations: {}", subsets.evaluations);
    // `check` says where each part's start pose comes from.
    let report = kumitate::report::check::check_report(&scene, &ContactGraph::build(&scene));
    let sources: Vec<(&str, bool)> = report.parts.iter().map(|p| (p.start_source, p.fixed)).collect();
    assert_eq!(sources, [("auto", false), ("fixed", true), ("auto", false), ("fixed", true)]);
}

#[test]
fn the_robot_never_touches_the_fixed_base() {
    let scene = load(&manifest_dir().join("scenes/fixture.toml")).expect("scene");
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let r = sequence_of(&scene, Search::Subsets);
    let motion = kumitate::motion::steps::plan_steps(&scene, robot.clone(), &sets, &r, Default::default()).expect("motion");
    let base = &scene.parts[scene.part_index("base").unwrap()];
    let obstacle = Obstacle::solid("base", &base.solid, &(scene.robot.base.inverse() * base.goal));
    let mut checked = 0;
    for step in &motion.steps {
        assert!(!scene.parts[step.part].fixed);
        for q in step.segments.iter().flat_map(|s| &s.waypoints) {
            let poses = robot.link_poses(&kumitate::math::Pose::identity(), q);
            assert_eq!(robot.collision.first_collision(&robot.model, &poses, std::slice::from_ref(&obstacle), &[]), None, "{}: the robot hits the fixed base", scene.parts[step.part].name);
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} waypoints");
}
