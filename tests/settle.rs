//! Parts the file leaves floating are moved to where they rest
//! (src/scene/settle.rs): a peg standing 2 mm above the floor of its hole,
//! held only by the hole's walls, is planned on the floor; a part that rests
//! where the file puts it, one that would fall farther than
//! `planner.settle_limit`, and every part with the limit at 0 stay where the
//! file puts them. The duct's six bolts, 2.5 mm above the flange they clamp
//! in the Fabrica CAD, settle onto it.

use crate::common::{cup, cylinder, manifest_dir, scratch, write_obj};
use kumitate::scene::{load, ContactGraph, Scene};
use kumitate::sequence::{self, Search, SequenceOptions};

/// A peg (corner radius 9.8 mm, 48 facets, 30 mm long) in a 10 mm hole with a
/// 5 mm floor, its foot `height` mm above the floor; `planner` lines are added
/// to the scene's `[planner]`.
fn floating_peg(name: &str, height: f64, planner: &str) -> Scene {
    let dir = scratch(name);
    write_obj(&dir, "cup.obj", &cup(10.0, 20.0, 5.0, 25.0, 48));
    write_obj(&dir, "peg.obj", &cylinder(9.8, 0.0, 30.0, 48));
    let text = format!(
        "schema = \"kumitate.scene/1\"\nname = \"{name}\"\nunits = \"mm\"\n[planner]\n{planner}\n\
         [[part]]\nname = \"cup\"\nmesh = \"cup.obj\"\ndensity = 2700.0\n\
         [[part]]\nname = \"peg\"\nmesh = \"peg.obj\"\npose = {{ xyz = [0.0, 0.0, {}] }}\ndensity = 7800.0\n",
        5.0 + height
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn peg_foot_mm(scene: &Scene) -> f64 {
    let peg = &scene.parts[1];
    peg.goal.translation.vector.z * 1e3 - scene.table.height * 1e3
}

#[test]
fn a_peg_standing_above_the_floor_of_its_hole_is_planned_on_the_floor() {
    let scene = floating_peg("settle_peg", 2.0, "");
    assert_eq!(scene.settled.len(), 1, "{:?}", scene.settled);
    let s = &scene.settled[0];
    assert_eq!(s.part, "peg");
    assert_eq!(s.onto, vec!["cup".to_string()]);
    assert!((s.distance - 0.002).abs() < 1e-6, "it drops 2 mm: {s:?}");
    assert!(s.direction[2] < -1.0 + 1e-9, "straight down: {s:?}");
    // The goal is on the floor (5 mm up the cup); the cup stays where it was.
    assert!((peg_foot_mm(&scene) - 5.0).abs() < 1e-3, "the peg's foot at {} mm", peg_foot_mm(&scene));
    assert!(scene.warnings.iter().any(|w| w.contains("\"peg\" does not rest where the file puts it")), "{:?}", scene.warnings);
    // The sequence planner finds it stable there (it was not: the walls hold
    // nothing from below).
    let best = |scene: &Scene| {
        let sets = kumitate::grasp::plan_scene(scene, &kumitate::grasp::Gripper::bundled(), 0, false);
        sequence::plan(scene, &ContactGraph::build(scene), &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence").best
    };
    assert!(best(&scene) > 0.0, "cup then peg is feasible once the peg rests on the floor");
    assert_eq!(best(&floating_peg("settle_peg_off", 2.0, "settle_limit = 0.0")), 0.0, "and infeasible where the file puts it");
}

#[test]
fn parts_that_rest_or_would_fall_farther_than_the_limit_stay_where_the_file_puts_them() {
    // On the floor already: nothing to settle.
    let resting = floating_peg("settle_resting", 0.0, "");
    assert!(resting.settled.is_empty(), "{:?}", resting.settled);
    // 8 mm above the floor, beyond the default 5 mm limit: not a rest.
    let high = floating_peg("settle_high", 8.0, "");
    assert!(high.settled.is_empty(), "{:?}", high.settled);
    assert!((peg_foot_mm(&high) - 13.0).abs() < 1e-9);
    // With a 10 mm limit it drops the 8 mm.
    let far = floating_peg("settle_far", 8.0, "settle_limit = 10.0");
    assert_eq!(far.settled.len(), 1);
    assert!((peg_foot_mm(&far) - 5.0).abs() < 1e-3);
    // A limit of 0 turns settling off.
    let off = floating_peg("settle_off", 2.0, "settle_limit = 0.0");
    assert!(off.settled.is_empty());
    assert!((peg_foot_mm(&off) - 7.0).abs() < 1e-9);
}

#[test]
fn a_negative_settle_limit_is_refused_naming_the_field() {
    let dir = scratch("settle_negative");
    write_obj(&dir, "peg.obj", &cylinder(9.8, 0.0, 30.0, 48));
    let path = dir.join("scene.toml");
    std::fs::write(&path, "schema = \"kumitate.scene/1\"\nname = \"n\"\nunits = \"mm\"\n[planner]\nsettle_limit = -1.0\n[[part]]\nname = \"peg\"\nmesh = \"peg.obj\"\n").unwrap();
    let err = load(&path).expect_err("a negative limit");
    assert!(err.to_string().contains("planner.settle_limit"), "{err}");
}

#[test]
fn the_ducts_bolts_settle_onto_the_flange_they_clamp() {
    let scene = load(&manifest_dir().join("scenes/realcad/duct.toml")).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = scene.settled.iter().map(|s| s.part.as_str()).collect();
    assert_eq!(names.len(), 6, "the six clips: {names:?}");
    // Down the duct's axis, 30 degrees from vertical, onto the cap's flange:
    // the CAD has them 2.5 mm above it.
    for s in &scene.settled {
        assert!(s.part.starts_with("clip"), "{s:?}");
        assert!((s.distance - 0.0025).abs() < 5e-5, "{s:?}");
        let axis = [-0.5, 0.0, -(3f64.sqrt()) / 2.0];
        let along: f64 = s.direction.iter().zip(axis).map(|(a, b)| a * b).sum();
        assert!(along > 0.9999, "{s:?}");
        assert_eq!(s.onto, vec!["cap".to_string()], "{s:?}");
    }
}
