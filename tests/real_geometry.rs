//! Real geometry: parts that are not orthogonal solids are planned on their
//! exact meshes. Regression tests for the symptoms of issue 13: convex pieces
//! filled holes, so a round peg "hit" the hole it goes into, and real CAD
//! assemblies (Fabrica's beam and plumber's block, scenes/realcad/) had no
//! feasible order at all.

use crate::common::{cuboid, cylinder, manifest_dir, round_peg_scene, scratch};
use kumitate::geometry::sweep::sweep;
use kumitate::geometry::Decomposition;
use kumitate::grasp::{self, Gripper};
use kumitate::math::{Pose, Vec3};
use kumitate::scene::{load, ContactGraph, Scene};
use kumitate::sequence::assemblability::Case;
use kumitate::sequence::{self as seq, Search, SequenceOptions, SequenceResult};

fn sequence(scene: &Scene) -> (ContactGraph, SequenceResult) {
    let contacts = ContactGraph::build(scene);
    let grasps = grasp::plan_scene(scene, &Gripper::bundled(), 0, false);
    let result = seq::plan(scene, &contacts, &grasps, SequenceOptions::default(), Search::Subsets, None).expect("a feasible order");
    (contacts, result)
}

/// A round peg (48 facets, radius 9.8 mm) in a round blind hole (48 facets,
/// radius 10 mm, 55 mm deep in a 60 mm cup): 0.2 mm clearance, no chamfer.
fn tight_peg_scene() -> Scene {
    round_peg_scene(&scratch("tight_round_peg"), [48, 48], 9.8, [60.0, 80.0])
}

#[test]
fn round_peg_with_0_2_mm_clearance_is_case_h_and_its_exact_sweep_is_free() {
    let scene = tight_peg_scene();
    let (cup_i, peg_i) = (scene.part_index("cup").unwrap(), scene.part_index("peg").unwrap());
    let (cup, peg) = (&scene.parts[cup_i], &scene.parts[peg_i]);
    assert_eq!(peg.solid.decomposition, Decomposition::InnerBoxes, "a round peg is no orthogonal solid");
    // Out of the hole along +z: free on the meshes (the pieces would fill the hole).
    let obstacles = [(cup.solid.as_ref(), cup.goal)];
    let out = sweep(&peg.solid, &peg.goal, &Vec3::z(), 0.06, &obstacles, Some(scene.table.height), scene.planner.contact_tolerance);
    assert_eq!(out, None, "the peg slides out of its hole");
    // Sideways it hits the wall, about 1.2 mm deep at the first point it can
    // (the wall is 10 mm thick: deeper further out).
    let sideways = sweep(&peg.solid, &peg.goal, &Vec3::x(), 0.05, &obstacles, None, scene.planner.contact_tolerance).expect("the wall blocks +x");
    assert!(sideways.depth > 0.005, "deep into the wall: {sideways:?}");
    // Tilted by 5 degrees out of the axis it jams on the rim.
    let tilted = Vec3::new(5f64.to_radians().sin(), 0.0, 5f64.to_radians().cos());
    assert!(sweep(&peg.solid, &peg.goal, &tilted, 0.05, &obstacles, None, scene.planner.contact_tolerance).is_some(), "a tilted insertion jams");

    // The planner: the cup first, then the peg, case h (value 1), straight down along -z.
    let (_, result) = sequence(&scene);
    assert_eq!(result.optimal, vec![vec![cup_i, peg_i]]);
    let order = result.orders.iter().find(|o| o.order == vec![cup_i, peg_i]).expect("the order");
    let step = &order.steps[1];
    assert_eq!(step.case, Some(Case::H), "{:?}", step.failure);
    assert_eq!(step.assemblability, 1.0);
    assert!((step.direction - Vec3::z()).norm() < 1e-9, "n_o {:?}", step.direction);
}

#[test]
fn an_overhang_shallower_than_the_tolerance_does_not_block_but_a_deeper_one_does() {
    // A block over the mouth of the hole reaches over the peg's corner (radius
    // 9.8 mm, on +x) by 0.2 mm or by 0.8 mm; the tolerance is 0.5 mm.
    let peg = kumitate::geometry::Solid::from_mesh(cylinder(9.8, 5.0, 25.0, 48).scaled(1e-3)).expect("a solid");
    for (overlap, blocked) in [(0.2, false), (0.8, true)] {
        let x0 = (9.8 - overlap) * 1e-3;
        let block = kumitate::geometry::Solid::from_mesh(cuboid([x0, -0.005, 0.030], [0.020, 0.005, 0.035])).expect("a solid");
        let hit = sweep(&peg, &Pose::identity(), &Vec3::z(), 0.04, &[(&block, Pose::identity())], None, 0.0005);
        assert_eq!(hit.is_some(), blocked, "overlap {overlap} mm: {hit:?}");
        if let Some(h) = hit {
            assert!((h.depth - 0.0008).abs() < 0.0001, "0.8 mm deep: {h:?}");
        }
    }
}

fn names(scene: &Scene, order: &[usize]) -> Vec<String> {
    order.iter().map(|&i| scene.parts[i].name.clone()).collect()
}

fn position(scene: &Scene, order: &[usize], name: &str) -> usize {
    let i = scene.part_index(name).unwrap();
    order.iter().position(|&k| k == i).unwrap()
}

#[test]
fn beam_orders_respect_the_precedence_of_its_geometry() {
    let scene = load(&manifest_dir().join("scenes/realcad/beam.toml")).unwrap_or_else(|e| panic!("{e}"));
    let (_, result) = sequence(&scene);
    assert!(result.best > 0.0 && !result.optimal.is_empty(), "the beam can be assembled");
    for order in &result.optimal {
        let at = |name: &str| position(&scene, order, name);
        assert_eq!(at("base"), 0, "{:?}", names(&scene, order));
        assert!(at("post_left") < at("bar_left") && at("post_right") < at("bar_right"), "each bar after its post: {:?}", names(&scene, order));
    }
    // Every feasible order: the posts go into the base's holes straight down (n_o = +z).
    for order in result.orders.iter().filter(|o| o.score > 0.0) {
        for (k, &i) in order.order.iter().enumerate().skip(1) {
            if scene.parts[i].name.starts_with("post") && position(&scene, &order.order, "base") < k {
                assert!((order.steps[k].direction - Vec3::z()).norm() < 1e-6, "{}: n_o {:?}", scene.parts[i].name, order.steps[k].direction);
            }
        }
    }
}

#[test]
fn plumbers_block_orders_respect_the_precedence_of_its_geometry() {
    let scene = load(&manifest_dir().join("scenes/realcad/plumbers_block.toml")).unwrap_or_else(|e| panic!("{e}"));
    let (_, result) = sequence(&scene);
    assert!(result.best > 0.0 && !result.optimal.is_empty(), "the plumber's block can be assembled");
    let first = &result.optimal[0];
    assert_eq!(names(&scene, first), ["base", "bearing", "cap", "bolt_left", "bolt_right"], "the first optimum is the README's order");
    for order in &result.optimal {
        let at = |name: &str| position(&scene, order, name);
        assert_eq!(at("base"), 0, "{:?}", names(&scene, order));
        // The bolts pass through the cap into the base: after the cap.
        assert!(at("cap") < at("bolt_left") && at("cap") < at("bolt_right"), "{:?}", names(&scene, order));
    }
    // A bolt goes down through the cap (n_o = +z).
    let step = |name: &str| &first_order_steps(&result, first)[position(&scene, first, name)];
    assert!((step("bolt_left").direction - Vec3::z()).norm() < 1e-6, "{:?}", step("bolt_left").direction);
    // The bearing goes down into its seat, not along its axis: the seat's
    // faces just above the equator are near-contacts the exact sweep passes,
    // and from above it is worth more (case c) than the slide (case e).
    let bearing = step("bearing");
    assert!((bearing.direction - Vec3::z()).norm() < 1e-6, "the bearing's n_o: {:?}", bearing.direction);
    assert!(bearing.near_contacts > 0, "the seat's faces above the equator are near-contacts");
    assert_eq!(bearing.case, Some(kumitate::sequence::assemblability::Case::C));
}

#[test]
fn duct_orders_put_the_base_and_the_cap_before_the_bolts_that_clamp_them() {
    // The loader settles the six bolts 2.5 mm onto the cap's flange
    // (tests/settle.rs); there they are stable, and every co-optimal order
    // is the README's: base, cap along its 30-degree axis, then the bolts.
    let scene = load(&manifest_dir().join("scenes/realcad/duct.toml")).unwrap_or_else(|e| panic!("{e}"));
    let (_, result) = sequence(&scene);
    assert!(result.best > 0.0 && !result.optimal.is_empty(), "the duct can be assembled");
    // Any order of the six bolts after base and cap: 6! = 720.
    assert_eq!(result.optimal_count, 720);
    for order in &result.optimal {
        let names = names(&scene, order);
        assert_eq!(&names[..2], ["base", "cap"], "{names:?}");
        assert!(names[2..].iter().all(|n| n.starts_with("clip")), "{names:?}");
    }
    let first = &result.optimal[0];
    let cap = &first_order_steps(&result, first)[1];
    let axis = Vec3::new(0.5, 0.0, 3f64.sqrt() / 2.0);
    assert!((cap.direction - axis).norm() < 1e-3, "the cap comes along (0.5, 0, 0.87): {:?}", cap.direction);
}

fn first_order_steps<'a>(result: &'a SequenceResult, order: &[usize]) -> &'a [std::sync::Arc<kumitate::sequence::StepEval>] {
    &result.orders.iter().find(|o| o.order == order).expect("the optimum is listed").steps
}
