//! The sequence planner: the assemblability cases a..i, the swept-volume check,
//! the seed scenes, and the subset search against the paper's permutation search.

use kumitate::grasp::{self, Gripper};
use kumitate::math::{Rotation, Vec3};
use kumitate::random::Rng;
use kumitate::scene::{ContactGraph, Scene};
use kumitate::sequence::assemblability::{classify, distinct_normals, Case};
use kumitate::sequence::search::{self, TIE_TOLERANCE};
use kumitate::sequence::{self as seq, Evaluator, Search, SequenceOptions, SequenceResult, DEFAULT_MAX_ORDERS};
use std::collections::{BTreeMap, HashSet};
use std::path::Path;

fn v(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z).normalize()
}

/// Classifies `normals` and checks the case, the first candidate n_o, the value,
/// and that every candidate is free (n_o . n_i >= 0 for every normal).
fn check_case(normals: &[Vec3], case: Case, letter: &str, value: f64, first: Option<Vec3>) {
    let c = classify(normals);
    assert_eq!(c.case, case, "normals {normals:?}");
    assert_eq!(c.case.letter(), letter);
    assert_eq!(c.case.value(), value, "value of case {letter}");
    for (k, d) in c.candidates.iter().enumerate() {
        assert!((d.norm() - 1.0).abs() < 1e-9, "case {letter}: candidate {k} {d:?} is not a unit vector");
        for n in normals {
            assert!(d.dot(n) >= -1e-9, "case {letter}: candidate {k} {d:?} is not free of normal {n:?} (dot {})", d.dot(n));
        }
    }
    match first {
        Some(expected) => {
            let got = c.candidates.first().unwrap_or_else(|| panic!("case {letter}: no candidate direction"));
            assert!((got - expected).norm() < 1e-6, "case {letter}: n_o {got:?}, expected {expected:?}");
        }
        None => assert!(c.candidates.is_empty(), "case {letter}: no direction is free, got {:?}", c.candidates),
    }
}

#[test]
fn case_a_one_normal() {
    // A part resting on the table: +z only.
    check_case(&[Vec3::z()], Case::A, "a", 100.0, Some(Vec3::z()));
    // Also for a tilted normal, and for repeated (near-equal) normals.
    let n = v(0.3, -0.2, 1.0);
    let rotated = Rotation::from_euler_angles(0.5f64.to_radians(), 0.0, 0.0) * n;
    check_case(&[n, n, rotated], Case::A, "a", 100.0, Some(n));
}

#[test]
fn case_b_two_opposite_normals() {
    // Clamped between two walls: +x and -x. Any direction perpendicular to x; the
    // deterministic rule tries the most upward one first.
    check_case(&[Vec3::x(), -Vec3::x()], Case::B, "b", 10.0, Some(Vec3::z()));
    let c = classify(&[Vec3::x(), -Vec3::x()]);
    assert!(c.candidates.len() > 1, "b offers a ring of directions");
    assert!(c.candidates.iter().all(|d| d.x.abs() < 1e-9));
}

#[test]
fn case_c_coplanar_origin_a_vertex() {
    // On the table against one wall: +z and +x; the paper's n_o is their normalised sum.
    check_case(&[Vec3::z(), Vec3::x()], Case::C, "c", 100.0, Some(v(1.0, 0.0, 1.0)));
    // Three coplanar normals spanning less than a half-plane.
    check_case(&[Vec3::z(), v(1.0, 0.0, 1.0), Vec3::x()], Case::C, "c", 100.0, Some(v(1.0 + 0.5f64.sqrt(), 0.0, 1.0 + 0.5f64.sqrt())));
}

#[test]
fn case_d_coplanar_origin_on_an_edge() {
    // On the table in a slot: +z, +x, -x. Up is the only way out.
    check_case(&[Vec3::z(), Vec3::x(), -Vec3::x()], Case::D, "d", 3.0, Some(Vec3::z()));
}

#[test]
fn case_e_coplanar_origin_inside() {
    // A horizontal ring of walls (a tube around the part): +-x, +-y. Up or down; up first.
    check_case(&[Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y()], Case::E, "e", 2.0, Some(Vec3::z()));
    // Three normals 120 degrees apart in the x-z plane: along +-y only.
    let c = classify(&[Vec3::z(), v(0.866, 0.0, -0.5), v(-0.866, 0.0, -0.5)]);
    assert_eq!(c.case, Case::E);
    assert_eq!(c.candidates.len(), 2);
    assert!(c.candidates.iter().all(|d| (d.y.abs() - 1.0).abs() < 1e-9), "{:?}", c.candidates);
}

#[test]
fn case_f_3d_origin_a_vertex() {
    // In a corner: +x, +y, +z.
    check_case(&[Vec3::x(), Vec3::y(), Vec3::z()], Case::F, "f", 100.0, Some(v(1.0, 1.0, 1.0)));
}

#[test]
fn case_g_3d_origin_on_an_edge() {
    // In a slot, against its end wall: +z, +x, -x, +y. n_o is the others' sum projected
    // off the x axis: (0, 1, 1) normalised.
    check_case(&[Vec3::z(), Vec3::x(), -Vec3::x(), Vec3::y()], Case::G, "g", 3.0, Some(v(0.0, 1.0, 1.0)));
}

#[test]
fn case_h_peg_in_a_blind_hole() {
    // The floor of the hole pushes up (+z), the walls push inwards (+-x, +-y).
    let normals = [Vec3::z(), Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y()];
    check_case(&normals, Case::H, "h", 1.0, Some(Vec3::z()));
    // Straight down is not free (it goes into the floor).
    assert_eq!(classify(&normals).candidates.len(), 1);
}

#[test]
fn case_i_fully_enclosed() {
    let normals = [Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z(), -Vec3::z()];
    check_case(&normals, Case::I, "i", 0.0, None);
    // A tetrahedral set also blocks every direction.
    check_case(&[v(1.0, 1.0, 1.0), v(1.0, -1.0, -1.0), v(-1.0, 1.0, -1.0), v(-1.0, -1.0, 1.0)], Case::I, "i", 0.0, None);
}

#[test]
fn cases_are_invariant_under_rotation() {
    // The case does not depend on the frame; where the rule gives one direction
    // (a, c, d, f, g, and h whose other candidate is blocked) it rotates with the normals.
    let sets: Vec<(Vec<Vec3>, Case, bool)> = vec![
        (vec![Vec3::z()], Case::A, true),
        (vec![Vec3::x(), -Vec3::x()], Case::B, false),
        (vec![Vec3::z(), Vec3::x()], Case::C, true),
        (vec![Vec3::z(), Vec3::x(), -Vec3::x()], Case::D, true),
        (vec![Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y()], Case::E, false),
        (vec![Vec3::x(), Vec3::y(), Vec3::z()], Case::F, true),
        (vec![Vec3::z(), Vec3::x(), -Vec3::x(), Vec3::y()], Case::G, true),
        (vec![Vec3::z(), Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y()], Case::H, true),
        (vec![Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z(), -Vec3::z()], Case::I, false),
    ];
    let mut rng = Rng::new(77);
    for trial in 0..20 {
        let r = Rotation::from_euler_angles(rng.range(-3.1, 3.1), rng.range(-1.5, 1.5), rng.range(-3.1, 3.1));
        for (normals, case, unique) in &sets {
            let reference = classify(normals);
            let rotated: Vec<Vec3> = normals.iter().map(|n| r * n).collect();
            let c = classify(&rotated);
            assert_eq!(c.case, *case, "trial {trial}: rotated {case:?} classified as {:?}", c.case);
            for d in &c.candidates {
                assert!(rotated.iter().all(|n| d.dot(n) >= -1e-9), "trial {trial}, case {case:?}: candidate {d:?} not free");
            }
            if *unique {
                let expected = r * reference.candidates[0];
                assert!((c.candidates[0] - expected).norm() < 1e-6, "trial {trial}, case {case:?}: n_o {:?} vs {expected:?}", c.candidates[0]);
            }
            if *case == Case::I {
                assert!(c.candidates.is_empty());
            } else {
                assert!(!c.candidates.is_empty(), "trial {trial}, case {case:?} has a direction");
            }
        }
    }
}

#[test]
fn near_equal_normals_are_one() {
    let a = Vec3::z();
    let b = Rotation::from_euler_angles(1f64.to_radians(), 0.0, 0.0) * a;
    let c = Rotation::from_euler_angles(5f64.to_radians(), 0.0, 0.0) * a;
    assert_eq!(distinct_normals(&[a, b]).len(), 1, "1 degree apart: one normal");
    assert_eq!(distinct_normals(&[a, c]).len(), 2, "5 degrees apart: two normals");
    assert_eq!(distinct_normals(&[a * 3.0, b])[0], a, "normalised, first kept");
    assert!(distinct_normals(&[]).is_empty());
    // Nothing touching: every direction is free, straight up first.
    let free = classify(&[]);
    assert_eq!(free.case, Case::A);
    assert_eq!(free.candidates, vec![Vec3::z()]);
}

// ---------------------------------------------------------------------------
// Scenes.

fn part_toml(name: &str, cube: f64, cells: &[[i64; 3]]) -> String {
    let cells: Vec<String> = cells.iter().map(|c| format!("[{}, {}, {}]", c[0], c[1], c[2])).collect();
    format!("[[part]]\nname = \"{name}\"\npolycube = {{ cube = {cube:.1}, cells = [{}] }}\ndensity = 700.0\n\n", cells.join(", "))
}

fn scene_toml(name: &str, cube: f64, parts: &[(String, Vec<[i64; 3]>)]) -> String {
    let mut text = format!("schema = \"kumitate.scene/1\"\nname = \"{name}\"\nunits = \"mm\"\n\n");
    for (part, cells) in parts {
        text.push_str(&part_toml(part, cube, cells));
    }
    text
}

struct Planned {
    scene: Scene,
    contacts: ContactGraph,
    grasps: Vec<std::sync::Arc<grasp::GraspSet>>,
}

fn prepare(scene: Scene, seed: u64) -> Planned {
    let contacts = ContactGraph::build(&scene);
    let grasps = grasp::plan_scene(&scene, &Gripper::bundled(), seed, false);
    Planned { scene, contacts, grasps }
}

impl Planned {
    fn evaluator(&self) -> Evaluator<'_> {
        Evaluator { scene: &self.scene, contacts: &self.contacts, grasps: &self.grasps, options: SequenceOptions::default(), reachable: None, sweeps: Default::default() }
    }

    fn plan(&self, search: Search) -> SequenceResult {
        self.plan_with(SequenceOptions::default(), search)
    }

    fn evaluator_with(&self, options: SequenceOptions) -> Evaluator<'_> {
        Evaluator { options, ..self.evaluator() }
    }

    fn plan_with(&self, options: SequenceOptions, search: Search) -> SequenceResult {
        seq::plan(&self.scene, &self.contacts, &self.grasps, options, search, None).expect("sequence plan")
    }

    fn index(&self, name: &str) -> usize {
        self.scene.part_index(name).unwrap_or_else(|| panic!("no part {name}"))
    }
}

fn ties(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIE_TOLERANCE * a.abs().max(b.abs()) + 1e-12
}

/// Both searches on one scene: the same optimum, ties, best score, per-order
/// scores and per-step evaluations; the subset search within its evaluation bound.
/// Returns the best score.
fn compare_searches(label: &str, p: &Planned) -> f64 {
    let n = p.scene.parts.len();
    let subsets = p.plan(Search::Subsets);
    let permutations = p.plan(Search::Permutations);
    assert!(ties(subsets.best, permutations.best), "{label}: best {} (subsets) vs {} (permutations)", subsets.best, permutations.best);
    if subsets.best > 0.0 {
        assert!(!subsets.optimal.is_empty(), "{label}: a positive best needs an optimal order");
    } else {
        assert!(subsets.optimal.is_empty(), "{label}: no feasible order, yet optimal {:?}", subsets.optimal);
    }
    let bound = n * (1usize << (n - 1));
    assert!(subsets.evaluations <= bound, "{label}: {} evaluations > n 2^(n-1) = {bound}", subsets.evaluations);
    assert_eq!(subsets.orders_total, permutations.orders_total);
    if n <= 6 {
        let scores = |r: &SequenceResult| r.orders.iter().map(|o| (o.order.clone(), o.score)).collect::<BTreeMap<_, _>>();
        let (a, b) = (scores(&subsets), scores(&permutations));
        assert_eq!(a.len() as u128, subsets.orders_total, "{label}: all orders listed");
        assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
        for (order, s) in &a {
            assert!(ties(*s, b[order]), "{label}: order {order:?} scores {s} (subsets) vs {} (permutations)", b[order]);
        }
        // Every order scoring the best is counted, and listed as optimal by the reference
        // search unless the listing is full; every order either search calls optimal
        // scores the best.
        let tied = a.values().filter(|s| subsets.best > 0.0 && ties(**s, subsets.best)).count() as u128;
        assert_eq!(subsets.optimal_count, tied, "{label}: the counted ties are the orders scoring the best");
        for (order, s) in &a {
            let scores_best = subsets.best > 0.0 && ties(*s, subsets.best);
            let full = permutations.optimal.len() == DEFAULT_MAX_ORDERS;
            assert!(full || scores_best == permutations.optimal.contains(order), "{label}: order {order:?} score {s}, best {} (permutations)", subsets.best);
            if subsets.optimal.contains(order) {
                assert!(scores_best, "{label}: subsets calls {order:?} optimal with score {s}, best {}", subsets.best);
            }
        }
    }
    // The same (placed set, part) steps are evaluated, with equal results.
    let evaluator = p.evaluator();
    let sub = search::subsets(&evaluator).expect("the lattice is small");
    let perm = search::permutations(&evaluator, None).expect("no deadline");
    let keys = |m: &search::Memo| m.keys().copied().collect::<HashSet<_>>();
    assert_eq!(keys(&sub.memo), keys(&perm.memo), "{label}: the searches evaluate different steps");
    for (key, e) in &sub.memo {
        assert_eq!(**e, *perm.memo[key], "{label}: step {key:?} evaluated differently");
    }
    // The memo also holds the steps of fixed parts, which are not evaluations.
    let evaluated = |m: &search::Memo| m.values().filter(|e| !e.fixed).count();
    assert_eq!(sub.evaluations, evaluated(&sub.memo));
    assert!(perm.evaluations >= evaluated(&perm.memo));
    // The reference search counts its ties one by one.
    assert_eq!(subsets.optimal_count, permutations.optimal_count, "{label}: tie counts differ (best {})", subsets.best);
    assert_eq!(subsets.optimal.len() as u128, subsets.optimal_count.min(DEFAULT_MAX_ORDERS as u128), "{label}: the first max_orders ties are listed");
    check_best_first(label, p, &subsets, &evaluator, &sub.memo);
    // Last, so that everything above is checked even when this fails.
    assert_eq!(subsets.optimal, permutations.optimal, "{label}: optimal orders differ (best {})", subsets.best);
    subsets.best
}

/// The best-first search against the subset search's result on the same
/// scene: the same optimum, ties (counted exactly) and listed optimal orders;
/// a subset of its evaluations, each equal; up to 6! orders, the same listing.
#[track_caller]
/// `evaluator` and `subsets_memo` are the subset search's own (its sweeps are
/// cached there: comparing the memos costs no sweep again).
fn check_best_first(label: &str, p: &Planned, subsets: &SequenceResult, evaluator: &Evaluator, subsets_memo: &search::Memo) {
    let best_first = p.plan(Search::BestFirst);
    assert_eq!(best_first.search, Search::BestFirst);
    assert!(ties(best_first.best, subsets.best), "{label}: best {} (best-first) vs {} (subsets)", best_first.best, subsets.best);
    assert!(best_first.optimal_count_exact, "{label}: the ties of a small scene are all counted");
    assert_eq!(best_first.optimal_count, subsets.optimal_count, "{label}: tie counts differ");
    assert_eq!(best_first.optimal, subsets.optimal, "{label}: optimal orders differ");
    assert!(best_first.evaluations <= subsets.evaluations, "{label}: best-first evaluated {} steps, subsets {}", best_first.evaluations, subsets.evaluations);
    assert!(best_first.sets_expanded <= subsets.sets_expanded, "{label}: best-first expanded {} sets, subsets {}", best_first.sets_expanded, subsets.sets_expanded);
    if subsets.orders_total <= seq::LIST_ALL_ORDERS_UP_TO as u128 {
        assert_same_result(label, subsets, &best_first);
    }
    let bf = seq::best_first::best_first(evaluator, None).expect("no deadline");
    for (key, e) in &bf.memo {
        let reference = subsets_memo.get(key).unwrap_or_else(|| panic!("{label}: best-first evaluated {key:?}, which the subset search never reaches"));
        assert_eq!(**e, **reference, "{label}: step {key:?} evaluated differently");
    }
}

/// A bridge (two pillars and a lintel) with a block on the table beneath it,
/// 30 mm below the lintel and 30 mm from each pillar; grasps from seed 0.
fn bridge() -> Planned {
    let parts: Vec<(String, Vec<[i64; 3]>)> = vec![
        ("block".into(), vec![[0, 0, 0]]),
        ("left".into(), vec![[-2, 0, 0], [-2, 0, 1]]),
        ("right".into(), vec![[2, 0, 0], [2, 0, 1]]),
        ("lintel".into(), vec![[-2, 0, 2], [-1, 0, 2], [0, 0, 2], [1, 0, 2], [2, 0, 2]]),
    ];
    let text = scene_toml("bridge", 30.0, &parts);
    let scene = kumitate::scene::load_str(&text, Path::new("bridge.toml")).unwrap_or_else(|e| panic!("scene loads: {e}\n{text}"));
    prepare(scene, 0)
}

#[test]
fn block_under_a_bar_cannot_go_straight_up() {
    // The block under the bridge touches only the table, and straight up (case a)
    // runs into the lintel within the 50 mm starting offset.
    let p = bridge();
    let (block, left, right, lintel) = (p.index("block"), p.index("left"), p.index("right"), p.index("lintel"));
    assert!(!p.contacts.with_table(block).is_empty(), "the block rests on the table");
    for other in [left, right, lintel] {
        assert!(p.contacts.between(block, other).is_empty(), "the block touches only the table, not part {other}");
    }
    let evaluator = p.evaluator();
    let bit = |i: usize| 1u64 << i;

    // Control: with only the pillars placed, straight up is clear.
    let open = evaluator.evaluate(bit(left) | bit(right), block);
    assert!(open.feasible(), "block between the pillars: {:?}", open.failure);
    assert_eq!(open.case, Some(Case::A));
    assert_eq!(open.assemblability, 100.0);
    assert!((open.direction - Vec3::z()).norm() < 1e-9);

    // Under the finished bridge.
    let under = evaluator.evaluate(bit(left) | bit(right) | bit(lintel), block);
    assert!(under.stability > 0.0, "stable on the table");
    assert!(under.graspability > 0, "the block can still be grasped under the bridge: {:?}", under.failure);
    assert_eq!(under.case, Some(Case::A));
    assert_eq!(under.assemblability, 0.0);
    assert_eq!(under.failed_quality, Some("assemblability"), "{:?}", under.failure);
    let reason = under.failure.clone().expect("a reason");
    assert!(reason.contains("\"lintel\""), "the reason names the lintel: {reason}");
    assert!((under.direction - Vec3::z()).norm() < 1e-9, "the direction tried is straight up: {:?}", under.direction);

    // The planner places the block before the lintel in every feasible order.
    let result = p.plan(Search::Subsets);
    assert!(result.best > 0.0, "the bridge can be built");
    for o in &result.orders {
        let pos = |i: usize| o.order.iter().position(|&x| x == i).unwrap();
        if o.score > 0.0 {
            assert!(pos(block) < pos(lintel), "feasible order {:?} places the block after the lintel", o.order);
        }
    }
    let bridge_first = result.orders.iter().find(|o| o.order == vec![left, right, lintel, block]).expect("all 24 orders are listed");
    assert_eq!(bridge_first.score, 0.0);
    assert_eq!(bridge_first.failed_step(), Some(3), "the pillars and the lintel go in; the block does not");
    assert_eq!(bridge_first.steps[3].failed_quality, Some("assemblability"));
    compare_searches("bridge", &p);
}

fn scenes_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

#[test]
fn soma3_has_the_unique_optimum_t_tri_z() {
    let scene = kumitate::scene::load(&scenes_dir().join("soma3.toml")).expect("soma3 loads");
    let p = prepare(scene, 0);
    for search in [Search::Subsets, Search::Permutations] {
        let result = p.plan(search);
        let names: Vec<Vec<&str>> = result.optimal.iter().map(|o| o.iter().map(|&i| p.scene.parts[i].name.as_str()).collect()).collect();
        assert_eq!(names, vec![vec!["T", "Tri", "Z"]], "{search:?}: optimal orders (best {})", result.best);
        assert!(result.best > 0.0);
        // The optimum is strictly better than every other order.
        let best_order = &result.orders[0];
        assert_eq!(best_order.order, result.optimal[0]);
        assert!(result.orders[1..].iter().all(|o| o.score < result.best && !ties(o.score, result.best)));
    }
}

/// Scenes of more parts than this get the subset search only: the
/// permutation search of 8 parts already walks up to 8! = 40,320 orders.
const PERMUTATIONS_UP_TO: usize = 7;

/// What the subset search alone guarantees on one scene: at most n 2^(n-1)
/// evaluations, n! orders counted, an optimal order exactly when the best
/// score is positive, every listed optimal order a permutation of the parts
/// scoring the best, and the same result from the memoised evaluation (its
/// steps, its count). Returns the best score.
fn check_subsets_only(label: &str, p: &Planned) -> f64 {
    let n = p.scene.parts.len();
    let subsets = p.plan(Search::Subsets);
    let bound = n * (1usize << (n - 1));
    assert!(subsets.evaluations <= bound, "{label}: {} evaluations > n 2^(n-1) = {bound}", subsets.evaluations);
    assert_eq!(subsets.orders_total, (1..=n as u128).product::<u128>(), "{label}: n! orders");
    assert_eq!(subsets.best > 0.0, !subsets.optimal.is_empty(), "{label}: best {} with optimal {:?}", subsets.best, subsets.optimal);
    assert_eq!(subsets.optimal.len() as u128, subsets.optimal_count.min(DEFAULT_MAX_ORDERS as u128), "{label}: {} ties, {} listed", subsets.optimal_count, subsets.optimal.len());
    for order in &subsets.optimal {
        let mut sorted = order.clone();
        sorted.sort();
        assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "{label}: {order:?} places every part once");
        let listed = subsets.orders.iter().find(|o| &o.order == order).unwrap_or_else(|| panic!("{label}: optimal {order:?} is listed"));
        assert!(ties(listed.score, subsets.best), "{label}: optimal {order:?} scores {} of best {}", listed.score, subsets.best);
    }
    let evaluator = p.evaluator();
    let sub = search::subsets(&evaluator).expect("the lattice is small");
    assert_eq!(sub.evaluations, sub.memo.len(), "{label}: one evaluation per (placed set, part)");
    assert_eq!(sub.evaluations, subsets.evaluations, "{label}");
    check_best_first(label, p, &subsets, &evaluator, &sub.memo);
    subsets.best
}

#[test]
fn searches_agree_on_every_seed_scene() {
    let mut paths: Vec<_> = std::fs::read_dir(scenes_dir())
        .expect("scenes/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty(), "scenes/ has scene files");
    let mut failures = Vec::new();
    let (mut compared, mut subsets_only) = (0, 0);
    for path in paths {
        let scene = kumitate::scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let n = scene.parts.len();
        let p = prepare(scene, 0);
        let label = path.file_name().unwrap().to_string_lossy().to_string();
        let check = |p: &Planned| if n <= PERMUTATIONS_UP_TO { compare_searches(&label, p) } else { check_subsets_only(&label, p) };
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(&p))) {
            Ok(best) if n <= PERMUTATIONS_UP_TO => {
                compared += 1;
                eprintln!("{label}: the searches agree (best {best:.3})");
            }
            Ok(best) => {
                subsets_only += 1;
                eprintln!("{label}: {n} parts, the subset search only (best {best:.3})");
            }
            Err(e) => failures.push(e.downcast_ref::<String>().cloned().unwrap_or_else(|| format!("{label}: panicked"))),
        }
    }
    assert!(failures.is_empty(), "{} seed scenes fail:\n{}", failures.len(), failures.join("\n"));
    assert!(compared > 0, "at least one seed scene is compared with the permutation search ({subsets_only} subsets only)");
}

#[test]
fn the_subset_only_checks_hold_on_the_10_brick_wall() {
    // No seed scene has more than 7 parts today: the checks for larger ones
    // are exercised here, on a scene that needs them.
    let scene = kumitate::scene::load_str(&kumitate::bench::brick_wall_scene(), Path::new("wall10.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.parts.len() > PERMUTATIONS_UP_TO);
    let best = check_subsets_only("wall10", &prepare(scene, 0));
    assert!(best > 0.0, "the wall can be built");
}

#[test]
fn best_first_proves_the_optimum_of_a_21_brick_wall_without_every_feasible_subset() {
    // Above 20 moved parts the default search is best-first.
    let scene = kumitate::scene::load_str(&kumitate::bench::brick_wall(&[6, 5, 4, 3, 2, 1]), Path::new("wall21.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.parts.len(), 21);
    let p = prepare(scene, 0);
    let auto = p.plan(Search::Auto);
    assert_eq!(auto.search, Search::BestFirst, "auto above 20 parts");
    let subsets = p.plan(Search::Subsets);
    assert!(auto.best > 0.0, "the wall can be built");
    assert!(ties(auto.best, subsets.best), "best {} (best-first) vs {} (subsets)", auto.best, subsets.best);
    assert_eq!((auto.optimal_count, &auto.optimal), (subsets.optimal_count, &subsets.optimal), "the same ties");
    assert!(auto.optimal_count_exact);
    assert!(
        auto.sets_expanded < subsets.sets_expanded && auto.evaluations < subsets.evaluations,
        "best-first expanded {} sets ({} evaluations), the subset search's lattice has {} ({} evaluations)",
        auto.sets_expanded,
        auto.evaluations,
        subsets.sets_expanded,
        subsets.evaluations
    );
    eprintln!("wall21: best-first {} sets, {} evaluations; subsets {} sets, {} evaluations", auto.sets_expanded, auto.evaluations, subsets.sets_expanded, subsets.evaluations);
}

#[test]
fn best_first_says_when_its_tie_count_is_only_a_lower_bound() {
    // Eight cubes far apart: every order ties, 8! of them over all 2^8 sets.
    let parts: Vec<(String, Vec<[i64; 3]>)> = (0..8).map(|k| (format!("c{k}"), vec![[6 * (k % 4), 6 * (k / 4), 0]])).collect();
    let scene = kumitate::scene::load_str(&scene_toml("cubes8", 30.0, &parts), Path::new("cubes8.toml")).unwrap_or_else(|e| panic!("{e}"));
    let p = prepare(scene, 0);
    let evaluator = p.evaluator();
    let exact = seq::best_first::best_first(&evaluator, None).expect("no deadline");
    let cut = seq::best_first::best_first_counting_ties(&evaluator, None, 4).expect("no deadline");
    assert!(exact.optimal_count_exact, "{} ties over {} sets", exact.optimal_count, exact.sets_expanded);
    assert!(!cut.optimal_count_exact, "4 sets after the first optimal order cannot count {} ties", exact.optimal_count);
    assert!(ties(cut.best, exact.best), "the optimum is proven before the ties are counted");
    assert!(cut.optimal_count >= 1 && cut.optimal_count < exact.optimal_count, "{} of {} ties", cut.optimal_count, exact.optimal_count);
    assert!(cut.sets_expanded < exact.sets_expanded, "the plateau was cut: {} of {} sets", cut.sets_expanded, exact.sets_expanded);
    for order in &cut.optimal {
        let mut placed = 0u64;
        let steps: Vec<&seq::StepEval> = order
            .iter()
            .map(|&j| {
                let e = exact.memo.get(&(placed, j)).unwrap_or_else(|| panic!("{order:?}: step {j} evaluated"));
                placed |= bit(j);
                e.as_ref()
            })
            .collect();
        assert!(ties(search::score(&steps), exact.best), "{order:?} is listed optimal");
    }
}

/// A random assembly of `count` polycubes on a grid (cells x, y in 0..3, z in
/// 0..3): each part starts next to or on top of the parts so far and grows by up
/// to two face-adjacent cells. Parts touch but never overlap.
fn random_assembly(rng: &mut Rng, count: usize) -> Vec<(String, Vec<[i64; 3]>)> {
    let in_grid = |c: &[i64; 3]| (0..3).contains(&c[0]) && (0..3).contains(&c[1]) && (0..3).contains(&c[2]);
    let pick = |rng: &mut Rng, n: usize| ((rng.uniform() * n as f64) as usize).min(n - 1);
    const SIDEWAYS_OR_UP: [[i64; 3]; 5] = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]];
    const ALL: [[i64; 3]; 6] = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];
    let add = |c: &[i64; 3], d: &[i64; 3]| [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
    let mut occupied: HashSet<[i64; 3]> = HashSet::new();
    let mut parts = Vec::new();
    for k in 0..count {
        let all: Vec<[i64; 3]> = occupied.iter().copied().collect::<std::collections::BTreeSet<_>>().into_iter().collect();
        let mut seed = None;
        for _ in 0..200 {
            let candidate = if all.is_empty() {
                [pick(rng, 3) as i64, pick(rng, 3) as i64, 0]
            } else {
                add(&all[pick(rng, all.len())], &SIDEWAYS_OR_UP[pick(rng, 5)])
            };
            let supported = candidate[2] == 0 || occupied.contains(&[candidate[0], candidate[1], candidate[2] - 1]);
            if in_grid(&candidate) && !occupied.contains(&candidate) && supported {
                seed = Some(candidate);
                break;
            }
        }
        let Some(seed) = seed else { break };
        let mut cells = vec![seed];
        occupied.insert(seed);
        let size = 1 + pick(rng, 3);
        for _ in 0..20 {
            if cells.len() >= size {
                break;
            }
            let candidate = add(&cells[pick(rng, cells.len())], &ALL[pick(rng, 6)]);
            if in_grid(&candidate) && !occupied.contains(&candidate) {
                cells.push(candidate);
                occupied.insert(candidate);
            }
        }
        parts.push((format!("p{k}"), cells));
    }
    parts
}

#[test]
fn searches_agree_on_random_polycube_assemblies() {
    let mut rng = Rng::new(20160);
    let mut feasible = 0;
    let mut with_ties = 0;
    let trials = 40;
    let mut failures = Vec::new();
    for trial in 0..trials {
        let count = 3 + ((rng.uniform() * 3.0) as usize).min(2);
        let parts = random_assembly(&mut rng, count);
        assert!(parts.len() >= 3, "trial {trial}: the generator placed {} parts", parts.len());
        let text = scene_toml(&format!("random{trial}"), 30.0, &parts);
        let scene = kumitate::scene::load_str(&text, Path::new("random.toml")).unwrap_or_else(|e| panic!("trial {trial}: {e}\n{text}"));
        let p = prepare(scene, trial as u64);
        let label = format!("trial {trial} ({} parts: {:?})", parts.len(), parts.iter().map(|(_, c)| c.clone()).collect::<Vec<_>>());
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| compare_searches(&label, &p))) {
            Ok(best) if best > 0.0 => {
                feasible += 1;
                if p.plan(Search::Permutations).optimal.len() > 1 {
                    with_ties += 1;
                }
            }
            Ok(_) => {}
            Err(e) => failures.push(e.downcast_ref::<String>().cloned().unwrap_or_else(|| format!("{label}: panicked"))),
        }
    }
    assert!(failures.is_empty(), "{} of {trials} random assemblies fail:\n{}", failures.len(), failures.join("\n"));
    eprintln!("random assemblies: {feasible} of {trials} feasible, {with_ties} with tied optima");
    assert!(feasible >= 2, "only {feasible} of {trials} random assemblies are feasible: the property is barely exercised");
}


/// A tie that appears only after a dominated prefix. Both orders reach {p1, p2, p3}:
/// p2, p1, p3 with minima (S 0.46, G 65, A 100) and p2, p3, p1 with (0.46, 100, 100),
/// which dominates it. The last step, p0, has G 64, so both orders end at
/// (0.46, 64, 100): they tie, and both are optimal (grasps of seed 14; the
/// counts moved with the 64-sample minimum of grasp sampling, and seed 7's
/// no longer made the tie).
#[test]
fn subsets_search_keeps_ties_that_appear_after_a_dominated_prefix() {
    let parts: Vec<(String, Vec<[i64; 3]>)> = vec![
        ("p0".into(), vec![[1, 0, 0], [1, 0, 1]]),
        ("p1".into(), vec![[0, 0, 0], [0, 0, 1]]),
        ("p2".into(), vec![[0, 1, 0]]),
        ("p3".into(), vec![[1, 1, 0], [2, 1, 0], [1, 2, 0]]),
    ];
    let text = scene_toml("late_tie", 30.0, &parts);
    let scene = kumitate::scene::load_str(&text, Path::new("late_tie.toml")).expect("scene loads");
    let p = prepare(scene, 14);
    let permutations = p.plan(Search::Permutations);
    let subsets = p.plan(Search::Subsets);
    // The premise: the two orders tie in the reference search.
    assert_eq!(permutations.optimal, vec![vec![2, 1, 3, 0], vec![2, 3, 1, 0]], "premise (grasp counts depend on the seed)");
    // And the first's prefix is dominated: the same S and A, fewer grasps.
    let prefix_minima = |order: &[usize]| {
        let steps = &permutations.orders.iter().find(|o| o.order == order).expect("listed").steps[..3];
        let min = |f: &dyn Fn(&kumitate::sequence::StepEval) -> f64| steps.iter().map(|s| f(s)).fold(f64::INFINITY, f64::min);
        (min(&|s| s.stability), min(&|s| s.graspability as f64), min(&|s| s.assemblability))
    };
    let (dominated, dominating) = (prefix_minima(&[2, 1, 3, 0]), prefix_minima(&[2, 3, 1, 0]));
    assert!(dominated.0 == dominating.0 && dominated.2 == dominating.2 && dominated.1 < dominating.1, "premise: {dominated:?} against {dominating:?}");
    assert!(ties(subsets.best, permutations.best));
    assert_eq!(subsets.optimal, permutations.optimal, "the subset search lists every tied optimum");
}


// ---------------------------------------------------------------------------
// Stability (the tipping angle) and the options beyond the paper.

/// A scene of 30 mm polycubes, loaded from TOML text, with grasps from `seed`.
fn polycubes(name: &str, parts: &[(&str, Vec<[i64; 3]>)], seed: u64) -> Planned {
    let parts: Vec<(String, Vec<[i64; 3]>)> = parts.iter().map(|(n, c)| (n.to_string(), c.clone())).collect();
    let text = scene_toml(name, 30.0, &parts);
    let scene = kumitate::scene::load_str(&text, Path::new("x.toml")).unwrap_or_else(|e| panic!("{name} loads: {e}\n{text}"));
    prepare(scene, seed)
}

/// A seed scene from scenes/, with grasps from seed 0.
fn seed_scene(name: &str) -> Planned {
    let scene = kumitate::scene::load(&scenes_dir().join(format!("{name}.toml"))).unwrap_or_else(|e| panic!("{name} loads: {e}"));
    prepare(scene, 0)
}

fn bit(i: usize) -> u64 {
    1 << i
}

fn names_of(p: &Planned, orders: &[Vec<usize>]) -> Vec<Vec<String>> {
    orders.iter().map(|o| o.iter().map(|&i| p.scene.parts[i].name.clone()).collect()).collect()
}

/// The listed orders by part indices.
fn by_order(r: &SequenceResult) -> BTreeMap<Vec<usize>, &seq::OrderResult> {
    r.orders.iter().map(|o| (o.order.clone(), o)).collect()
}

/// Two results are the same: the same optimum, best score, and per order the same score and step evaluations.
#[track_caller]
fn assert_same_result(label: &str, a: &SequenceResult, b: &SequenceResult) {
    assert_eq!(a.optimal, b.optimal, "{label}: optimal orders");
    assert_eq!(a.optimal_count, b.optimal_count, "{label}: optimal count");
    assert_eq!(a.best, b.best, "{label}: best score");
    let (a, b) = (by_order(a), by_order(b));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{label}: listed orders");
    for (order, x) in &a {
        let y = b[order];
        assert_eq!(x.score, y.score, "{label}: score of {order:?}");
        assert_eq!(x.steps.len(), y.steps.len(), "{label}: steps of {order:?}");
        for (k, (s, t)) in x.steps.iter().zip(&y.steps).enumerate() {
            assert_eq!(**s, **t, "{label}: order {order:?}, step {k}");
        }
    }
}

#[track_caller]
fn assert_angle(got: f64, expected: f64, what: &str) {
    assert!(
        (got - expected).abs() < 1e-9,
        "{what}: stability {got} rad ({:.4} deg), expected {expected} rad ({:.4} deg)",
        got.to_degrees(),
        expected.to_degrees()
    );
}

#[test]
fn stability_on_the_table_is_the_tipping_angle_at_the_nearest_edge() {
    use std::f64::consts::FRAC_PI_4;
    // Tipping angle = atan(horizontal distance to the nearest support edge / height of
    // the centre of mass above it). A cube: atan(15 / 15). A 2x1x1 bar lying flat:
    // atan(15 / 15) over a long edge (its ends, atan(30 / 15) = 63.4 deg, are further).
    // A 1x1x3 bar standing upright: atan(15 / 45) = 18.4 deg.
    let cases: Vec<(&str, Vec<[i64; 3]>, f64)> = vec![
        ("cube", vec![[0, 0, 0]], FRAC_PI_4),
        ("bar_flat", vec![[0, 0, 0], [1, 0, 0]], FRAC_PI_4),
        ("bar_along_y", vec![[3, 1, 0], [3, 2, 0]], FRAC_PI_4),
        ("bar_upright", vec![[0, 0, 0], [0, 0, 1], [0, 0, 2]], (15.0f64 / 45.0).atan()),
        // An L of three cubes flat on the table: the support is the hull of its footprint,
        // (0, 0) (60, 0) (60, 30) (30, 60) (0, 60); the centre of mass (25, 25) mm is 25 mm
        // from the edges x = 0 and y = 0, 35 mm from x = 60 and y = 60, and 40 / sqrt(2) =
        // 28.3 mm from the cut corner x + y = 90: atan(25 / 15) = 59.0 deg.
        ("l_flat", vec![[0, 0, 0], [1, 0, 0], [0, 1, 0]], (25.0f64 / 15.0).atan()),
    ];
    for (name, cells, expected) in cases {
        let p = polycubes(name, &[(name, cells)], 0);
        let e = p.evaluator().evaluate(0, 0);
        assert!(e.feasible(), "{name} on the table: {:?}", e.failure);
        assert_angle(e.stability, expected, name);
    }
}

/// A contact normal (from the support into the part) over a patch of `points`.
fn patch(normal: Vec3, points: &[[f64; 3]]) -> kumitate::geometry::contacts::ContactNormal {
    kumitate::geometry::contacts::ContactNormal { normal: normal.normalize(), area: 1e-4, points: points.iter().map(|p| kumitate::math::Point3::new(p[0], p[1], p[2])).collect() }
}

#[test]
fn a_part_in_a_v_groove_is_wedged_and_stable_but_leaning_on_one_steep_face_is_not() {
    use kumitate::sequence::stability::stability;
    // A prism in a 90-degree V-groove along y: its two faces push up and
    // inwards at 45 degrees, steeper than the 30-degree support angle.
    let support = 30f64.to_radians();
    let com = kumitate::math::Point3::new(0.0, 0.0, 0.02);
    let left = patch(Vec3::new(1.0, 0.0, 1.0), &[[-0.01, -0.02, 0.01], [-0.01, 0.02, 0.01], [-0.005, 0.02, 0.015], [-0.005, -0.02, 0.015]]);
    let right = patch(Vec3::new(-1.0, 0.0, 1.0), &[[0.01, -0.02, 0.01], [0.01, 0.02, 0.01], [0.005, 0.02, 0.015], [0.005, -0.02, 0.015]]);
    let wedged = stability([&left, &right], &com, support);
    assert!(wedged.failure.is_none() && wedged.angle > 0.0, "{wedged:?}");
    // One face alone pushes it sideways: nothing balances that without friction.
    let leaning = stability([&left], &com, support);
    assert_eq!(leaning.failure.as_deref(), Some("unstable: nothing supports it from below"));
    // The V's faces off to one side of the centre of mass cannot hold its torque.
    let shifted: Vec<_> = [&left, &right].iter().map(|n| patch(n.normal, &n.points.iter().map(|p| [p.x + 0.03, p.y, p.z]).collect::<Vec<_>>())).collect();
    assert!(stability(shifted.iter(), &com, support).failure.is_some(), "a groove beside the part does not hold it");
}

#[test]
fn an_overhanging_part_is_unstable_and_the_reason_gives_the_overhang() {
    // A bar lying on a one-cube post with only its end cube on it: its centre of mass
    // is length / 2 - 30 mm beyond the post's edge, 15 mm for three cubes, 30 mm for four.
    for (cubes, overhang) in [(3, "15.0"), (4, "30.0")] {
        let bar: Vec<[i64; 3]> = (0..cubes).map(|x| [x, 0, 1]).collect();
        let p = polycubes("overhang", &[("post", vec![[0, 0, 0]]), ("bar", bar)], 0);
        let (post, bar) = (p.index("post"), p.index("bar"));
        assert!(p.contacts.with_table(bar).is_empty(), "the bar is 30 mm above the table");
        assert_eq!(p.contacts.between(bar, post).len(), 1, "the bar rests on the post's top only");
        let e = p.evaluator().evaluate(bit(post), bar);
        assert_eq!(e.stability, 0.0, "{cubes} cubes");
        assert_eq!(e.failed_quality, Some("stability"));
        assert_eq!(e.graspability, 0, "nothing after the failing quality is evaluated");
        assert_eq!(e.failure.as_deref(), Some(format!("unstable: centre of mass outside the support polygon by {overhang} mm").as_str()), "{cubes} cubes");
        // The post alone stands (a cube: 45 deg); the bar first has nothing under it.
        assert_angle(p.evaluator().evaluate(0, post).stability, std::f64::consts::FRAC_PI_4, "the post");
        assert_eq!(p.evaluator().evaluate(0, bar).failure.as_deref(), Some("unstable: nothing supports it from below"));
        let result = p.plan(Search::Subsets);
        assert_eq!(result.best, 0.0, "no order builds it");
        assert!(result.optimal.is_empty());
    }
    // Two cubes: the centre of mass right above the post's edge counts as unstable.
    let p = polycubes("balanced", &[("post", vec![[0, 0, 0]]), ("bar", vec![[0, 0, 1], [1, 0, 1]])], 0);
    let e = p.evaluator().evaluate(bit(p.index("post")), p.index("bar"));
    assert_eq!(e.stability, 0.0);
    assert_eq!(e.failure.as_deref(), Some("unstable: the centre of mass is on the edge of the support polygon"));
}

#[test]
fn the_tipping_angle_is_measured_from_the_boundary_points_own_height() {
    use std::f64::consts::FRAC_PI_4;
    // A plank (z = 30..60, four cubes along x, three along y) on a leg at its x = 0 end
    // (the leg stands on the table) and on a bar beneath its second cube (x = 30..60,
    // top at z = 30): the support polygon x = 0..60, y = 0..90 has its x = 0 side on the
    // table (z = 0) and its x = 60 side on the bar (z = 30). The plank's centre of mass:
    // x = (15 + 15 + 45 + 75 + 105) / 5 = 51 mm, z = (15 + 4 * 45) / 5 = 39 mm. The nearest
    // edge is x = 60 (9 mm; the sides y = 0, 90 are 45 mm away), at the bar's height:
    // atan(9 / (39 - 30)) = 45 deg. From the table's height it would be atan(9 / 39) = 13 deg.
    let plank: Vec<[i64; 3]> = (0..3).flat_map(|y| [[0, y, 0], [0, y, 1], [1, y, 1], [2, y, 1], [3, y, 1]]).collect();
    let bar: Vec<[i64; 3]> = (0..3).map(|y| [1, y, 0]).collect();
    let p = polycubes("plank", &[("bar", bar), ("plank", plank)], 0);
    let (bar, plank) = (p.index("bar"), p.index("plank"));
    assert!(!p.contacts.with_table(plank).is_empty() && !p.contacts.between(plank, bar).is_empty(), "the plank touches the table and the bar");
    let e = p.evaluator().evaluate(bit(bar), plank);
    // (Stability is evaluated first; the hand then finds no grasp of this plank that
    // clears the table, which does not matter here.)
    assert_ne!(e.failed_quality, Some("stability"), "{:?}", e.failure);
    assert_angle(e.stability, FRAC_PI_4, "plank on the leg and the bar");
    assert!((e.stability - (9.0f64 / 39.0).atan()).abs() > 0.5, "not measured from the table");
    // Without the bar only the leg holds it: 51 - 30 = 21 mm outside.
    let alone = p.evaluator().evaluate(0, plank);
    assert_eq!(alone.failure.as_deref(), Some("unstable: centre of mass outside the support polygon by 21.0 mm"));

    // An edge whose two ends are at different heights: the height of p_b is interpolated
    // along it. An L (a foot x = 30..60 on the table, an arm x = 0..30 at z = 30..60 on
    // a cube) has its centre of mass at (35, 15, 35) mm; its nearest boundary point is
    // on the long edge y = 0, at x = 35, between the corner x = 0 (on the cube, 30 mm) and
    // x = 60 (on the table, 0): 30 * (1 - 35 / 60) = 12.5 mm, so atan(15 / (35 - 12.5)) =
    // 33.7 deg (from the table: atan(15 / 35) = 23.2 deg; from the cube: atan(15 / 5) = 71.6 deg).
    let p = polycubes("step", &[("cube", vec![[0, 0, 0]]), ("l", vec![[1, 0, 0], [1, 0, 1], [0, 0, 1]])], 0);
    let (cube, l) = (p.index("cube"), p.index("l"));
    let e = p.evaluator().evaluate(bit(cube), l);
    assert!(e.failure.is_none(), "{:?}", e.failure);
    assert_angle(e.stability, (15.0f64 / 22.5).atan(), "L on the table and the cube");
}

#[test]
fn repair_directions_finds_a_way_out_from_under_the_bridge() {
    let p = bridge();
    let (block, left, right, lintel) = (p.index("block"), p.index("left"), p.index("right"), p.index("lintel"));
    let placed = bit(left) | bit(right) | bit(lintel);
    let repair = SequenceOptions { repair_directions: true, ..SequenceOptions::default() };

    // The paper's only direction for case a, straight up, is swept into the lintel.
    let paper = p.evaluator().evaluate(placed, block);
    assert_eq!((paper.case, paper.assemblability, paper.failed_quality), (Some(Case::A), 0.0, Some("assemblability")), "{:?}", paper.failure);

    // Repaired: a free direction whose sweep is clear, with case a's value.
    let repaired = p.evaluator_with(repair).evaluate(placed, block);
    assert!(repaired.feasible(), "repaired: {:?}", repaired.failure);
    assert_eq!(repaired.case, Some(Case::A));
    assert_eq!(repaired.assemblability, 100.0, "the paper's value of case a");
    assert_eq!((repaired.stability, repaired.graspability), (paper.stability, paper.graspability), "only assemblability changes");
    let d = repaired.direction;
    eprintln!("bridge: repaired n_o = ({:.3}, {:.3}, {:.3}), {:.1} deg above the horizontal", d.x, d.y, d.z, d.z.asin().to_degrees());
    assert!((d.norm() - 1.0).abs() < 1e-9);
    assert!(d.z >= 0.0, "free of the table's normal: {d:?}");
    // Out through the bridge's open side (y), not towards a pillar (x): rising steeper
    // than 45 deg, the block's top (z = 30 mm) reaches the lintel (z = 60 mm) before it
    // has left the bridge's 30 mm depth. The sweep lets a part graze an obstacle up to the
    // contact tolerance (0.5 mm) deep, which allows up to atan(61 / 59) = 45.95 deg.
    assert!(d.y.abs() > d.x.abs(), "sideways out of the bridge: {d:?}");
    assert!(d.z.asin().to_degrees() < 45.95, "no steeper than 45 deg (and the tolerance): {d:?}");
    let part = &p.scene.parts[block];
    let obstacles: Vec<(&kumitate::geometry::Solid, kumitate::math::Pose)> =
        [left, right, lintel].iter().map(|&i| (p.scene.parts[i].solid.as_ref(), p.scene.parts[i].goal)).collect();
    let sweep = |d: &Vec3| {
        kumitate::geometry::sweep::sweep(&part.solid, &part.goal, d, p.scene.planner.starting_offset, &obstacles, Some(p.scene.table.height), p.scene.planner.contact_tolerance)
    };
    assert!(sweep(&d).is_none(), "the repaired direction is clear");
    let strict = kumitate::geometry::sweep::sweep(&part.solid, &part.goal, &d, p.scene.planner.starting_offset, &obstacles, Some(p.scene.table.height), 0.0);
    eprintln!("bridge: the repaired direction swept with no tolerance: {strict:?}");
    assert!(sweep(&Vec3::z()).is_some(), "straight up is not");
    // Clearest first: 10 degrees steeper (towards +z) is blocked.
    let horizontal = Vec3::new(d.x, d.y, 0.0).normalize();
    let elevation = d.z.asin() + 10f64.to_radians();
    let steeper = horizontal * elevation.cos() + Vec3::z() * elevation.sin();
    assert!(sweep(&steeper).is_some(), "a steeper direction {steeper:?} would have been chosen first");

    // The option leaves every clear step alone: with only the pillars placed, still straight up.
    let open = p.evaluator_with(repair).evaluate(bit(left) | bit(right), block);
    assert!((open.direction - Vec3::z()).norm() < 1e-12 && open.assemblability == 100.0);

    // The plan: building the bridge first becomes feasible.
    let paper_plan = p.plan(Search::Subsets);
    let repaired_plan = p.plan_with(repair, Search::Subsets);
    let bridge_first = vec![left, right, lintel, block];
    assert_eq!(by_order(&paper_plan)[&bridge_first].score, 0.0);
    assert!(by_order(&repaired_plan)[&bridge_first].score > 0.0, "with repaired directions the block goes in last");
    assert!(repaired_plan.best >= paper_plan.best);
    // Both searches agree with the option on.
    let permutations = p.plan_with(repair, Search::Permutations);
    assert_eq!(repaired_plan.optimal, permutations.optimal);
    assert!(ties(repaired_plan.best, permutations.best));
    eprintln!(
        "bridge: paper best {:.3} ({} feasible orders), repaired best {:.3} ({} feasible orders)",
        paper_plan.best,
        paper_plan.orders.iter().filter(|o| o.score > 0.0).count(),
        repaired_plan.best,
        repaired_plan.orders.iter().filter(|o| o.score > 0.0).count()
    );
}

#[test]
fn repair_directions_does_not_change_soma3() {
    let p = seed_scene("soma3");
    let paper = p.plan(Search::Subsets);
    let repaired = p.plan_with(SequenceOptions { repair_directions: true, ..SequenceOptions::default() }, Search::Subsets);
    assert_eq!(names_of(&p, &repaired.optimal), vec![vec!["T", "Tri", "Z"]]);
    assert_same_result("soma3 with --repair-directions", &paper, &repaired);
}

#[test]
fn whole_stability_rejects_a_sub_assembly_that_topples() {
    // A: a cube on the table with an arm reaching out over x = 30..60 at z = 30..60;
    // its centre of mass x = 25 mm is 5 mm inside its foot (x = 0..30): stable.
    // B: two cubes standing on the arm's end, centred over it: stable on A.
    // Together: x = (3 * 25 + 2 * 45) / 5 = 33 mm, 3 mm beyond the foot.
    let p = polycubes("tower", &[("a", vec![[0, 0, 0], [0, 0, 1], [1, 0, 1]]), ("b", vec![[1, 0, 2], [1, 0, 3]])], 0);
    let (a, b) = (p.index("a"), p.index("b"));
    let whole = SequenceOptions { whole_stability: true, ..SequenceOptions::default() };

    let paper = p.evaluator().evaluate(bit(a), b);
    assert!(paper.feasible(), "per part, B on A stands: {:?}", paper.failure);
    assert_angle(paper.stability, (15.0f64 / 30.0).atan(), "B on A's arm");
    assert_angle(p.evaluator().evaluate(0, a).stability, (5.0f64 / 35.0).atan(), "A on its foot");

    let e = p.evaluator_with(whole).evaluate(bit(a), b);
    assert_eq!(e.failed_quality, Some("stability"));
    assert_eq!(e.failure.as_deref(), Some("the sub-assembly as a whole is unstable: centre of mass outside the support polygon by 3.0 mm"));
    // A alone is its own sub-assembly, and stands.
    assert_eq!(p.evaluator_with(whole).evaluate(0, a), p.evaluator().evaluate(0, a));

    let default_plan = p.plan(Search::Subsets);
    assert_eq!(default_plan.optimal, vec![vec![a, b]], "the paper's planner builds the tower");
    let whole_plan = p.plan_with(whole, Search::Subsets);
    assert_eq!(whole_plan.best, 0.0, "the tower topples");
    assert!(whole_plan.optimal.is_empty());
}

/// Every order's score under an option that only adds a failure condition is either
/// the default's or 0 (and then the added condition is why).
#[track_caller]
fn assert_only_removes_orders(label: &str, default: &SequenceResult, option: &SequenceResult, why: &str) -> usize {
    let (d, o) = (by_order(default), by_order(option));
    let mut removed = 0;
    for (order, x) in &o {
        let reference = d.get(order).unwrap_or_else(|| panic!("{label}: order {order:?} is not listed by default"));
        if x.score != reference.score {
            assert_eq!(x.score, 0.0, "{label}: order {order:?} scores {} (default {})", x.score, reference.score);
            let k = x.failed_step().expect("a failing step");
            let reason = x.steps[k].failure.as_deref().unwrap();
            assert!(reason.contains(why), "{label}: order {order:?} fails at step {k} for another reason: {reason}");
            removed += 1;
        }
    }
    removed
}

#[test]
fn whole_stability_keeps_the_documented_seed_scene_results() {
    let whole = SequenceOptions { whole_stability: true, ..SequenceOptions::default() };
    for name in ["soma3", "switch"] {
        let p = seed_scene(name);
        let default = p.plan(Search::Subsets);
        let optimal = names_of(&p, &default.optimal);
        match name {
            "soma3" => assert_eq!(optimal, vec![vec!["T", "Tri", "Z"]], "soma3's documented unique optimum"),
            _ => {
                assert_eq!(optimal.len(), 6, "switch: 6 co-optimal orders: {optimal:?}");
                assert!(optimal.iter().all(|o| o[0] == "base" && o[4] == "button"), "{optimal:?}");
            }
        }
        let result = p.plan_with(whole, Search::Subsets);
        assert!(result.best > 0.0 && !result.optimal.is_empty(), "{name} with --whole-stability: no feasible order");
        let removed = assert_only_removes_orders(&format!("{name} --whole-stability"), &default, &result, "as a whole");
        eprintln!("{name} --whole-stability: best {:.3} (default {:.3}), optimal {:?}, {removed} orders removed", result.best, default.best, names_of(&p, &result.optimal));
        assert!(result.best <= default.best);
        // Both searches agree with the option on.
        let permutations = p.plan_with(whole, Search::Permutations);
        assert_eq!(result.optimal, permutations.optimal, "{name}");
    }
}

#[test]
fn clearance_assemblability_is_continuous_and_leaves_the_paper_mode_alone() {
    use kumitate::sequence::evaluate::clearance_angle;
    use kumitate::sequence::AssemblabilityMode;
    let clearance = SequenceOptions { assemblability: AssemblabilityMode::Clearance, ..SequenceOptions::default() };
    let off = SequenceOptions { assemblability: AssemblabilityMode::Paper, repair_directions: false, whole_stability: false, max_orders: DEFAULT_MAX_ORDERS };
    assert_eq!(off, SequenceOptions::default(), "the defaults are the paper's planner");
    let paper_values = [0.0, 1.0, 2.0, 3.0, 10.0, 100.0];
    for name in ["soma3", "switch"] {
        let p = seed_scene(name);
        let before = p.plan(Search::Subsets);
        let with = p.plan_with(clearance, Search::Subsets);
        let after = p.plan_with(off, Search::Subsets);
        assert_same_result(&format!("{name}: paper mode before and after a clearance run"), &before, &after);
        assert!(before.orders.iter().flat_map(|o| &o.steps).all(|s| paper_values.contains(&s.assemblability)), "{name}: paper values are discrete");

        assert!(with.best > 0.0 && !with.optimal.is_empty(), "{name} with --assemblability clearance: no feasible order");
        // The same steps succeed and fail, with the same S, G, case and n_o; only A changes,
        // to 1 + the clearance angle of n_o in degrees.
        let (b, w) = (by_order(&before), by_order(&with));
        let mut continuous = 0;
        for (order, x) in &w {
            let y = b[order];
            assert_eq!(x.steps.len(), y.steps.len(), "{name}: {order:?}");
            assert_eq!(x.score > 0.0, y.score > 0.0, "{name}: {order:?} feasible in one mode only");
            let mut placed = 0u64;
            for (k, (s, t)) in x.steps.iter().zip(&y.steps).enumerate() {
                let what = format!("{name}: {order:?} step {k}");
                assert_eq!((s.stability, s.graspability, s.case, s.direction, s.failed_quality), (t.stability, t.graspability, t.case, t.direction, t.failed_quality), "{what}");
                let j = order[k];
                if s.feasible() {
                    let base = (0..p.scene.parts.len()).filter(|i| placed & bit(*i) != 0);
                    let normals: Vec<Vec3> = p.contacts.with_table(j).iter().chain(base.flat_map(|i| p.contacts.between(j, i).iter())).map(|n| n.normal).collect();
                    let expected = 1.0 + clearance_angle(&s.direction, &distinct_normals(&normals)).to_degrees();
                    assert!((s.assemblability - expected).abs() < 1e-9, "{what}: A = {} vs 1 + clearance {expected}", s.assemblability);
                    assert!((1.0 - 1e-9..=91.0 + 1e-9).contains(&s.assemblability), "{what}: A = {}", s.assemblability);
                    if !paper_values.contains(&s.assemblability) && (s.assemblability - s.assemblability.round()).abs() > 1e-3 {
                        continuous += 1;
                    }
                }
                placed |= bit(j);
            }
        }
        eprintln!("{name} --assemblability clearance: best {:.3}, optimal {:?}, {continuous} steps with non-integer values", with.best, names_of(&p, &with.optimal));
        let step_of = |order: &[&str], k: usize| {
            let o: Vec<usize> = order.iter().map(|n| p.index(n)).collect();
            w[&o].steps[k].assemblability
        };
        match name {
            "soma3" => {
                assert!(continuous > 0, "soma3: clearance values are continuous");
                assert_eq!(names_of(&p, &with.optimal), vec![vec!["T", "Tri", "Z"]], "soma3: the optimum under clearance values");
                // T on the table: 1 + 90. Tri against T (normals +z, +y, -x; case f):
                // n_o = (-1, 1, 1) / sqrt(3), 1 + asin(1 / sqrt(3)) = 36.26. Z on both (+z, -y; case c):
                // n_o = (0, -1, 1) / sqrt(2), 1 + 45.
                let expected = [91.0, 1.0 + (1.0f64 / 3f64.sqrt()).asin().to_degrees(), 46.0];
                for (k, e) in expected.iter().enumerate() {
                    assert!((step_of(&["T", "Tri", "Z"], k) - e).abs() < 1e-6, "soma3 T Tri Z step {k}: {} vs {e}", step_of(&["T", "Tri", "Z"], k));
                }
            }
            _ => {
                // Capacitors in their slots (case h): n_o straight up along the walls, 1 as the paper.
                let order = ["base", "cap_left", "cap_middle", "cap_right", "button"];
                for (k, e) in [91.0, 1.0, 1.0, 1.0, 91.0].iter().enumerate() {
                    assert!((step_of(&order, k) - e).abs() < 1e-6, "switch step {k}: {} vs {e}", step_of(&order, k));
                }
            }
        }
    }
}

/// Char columns of `|` in a line.
fn bars(line: &str) -> Vec<usize> {
    line.chars().enumerate().filter(|(_, c)| *c == '|').map(|(i, _)| i).collect()
}

#[test]
fn the_text_table_lines_up_its_columns() {
    use kumitate::report::sequence::{sequence_report, sequence_text};
    use kumitate::sequence::AssemblabilityMode;
    // The switch's labels ("base cap_left cap_middle cap_right button") are longer than
    // the order column's old fixed width; clearance values have decimals.
    for (name, options) in [
        ("soma3", SequenceOptions::default()),
        ("switch", SequenceOptions::default()),
        ("soma3", SequenceOptions { assemblability: AssemblabilityMode::Clearance, ..SequenceOptions::default() }),
    ] {
        let p = seed_scene(name);
        let result = p.plan_with(options, Search::Subsets);
        let report = sequence_report(&p.scene, &result);
        let text = sequence_text(&report);
        let lines: Vec<&str> = text.lines().collect();
        let header = bars(lines[1]);
        assert_eq!(header.len(), 3, "{name}: header {:?}", lines[1]);
        let rows = &lines[2..2 + report.orders.len()];
        for row in rows {
            assert_eq!(bars(row)[..3], header[..], "{name}: row and header columns differ:\n{}\n{row}", lines[1]);
        }
        // Each step within a column starts at the same place in every row: the rows of
        // complete orders have the same text up to the tail at the same width.
        let complete: Vec<&&str> = rows.iter().filter(|r| r.contains("score ")).collect();
        let tail = complete[0].find("score ").unwrap();
        assert!(complete.iter().all(|r| r.find("score ") == Some(tail)), "{name}: the scores start in one column:\n{text}");
        let longest = report.orders.iter().map(|o| o.order.join(" ").chars().count()).max().unwrap();
        assert_eq!(header[0], 2 + longest + 1, "{name}: the order column is as wide as the longest label");
        eprintln!("{text}");
    }
}

/// Seven cubes: one in the middle of a plus of six. Every side cube of the
/// middle layer touches the centre by a side face only and floats (unstable),
/// so no order is feasible; with 7! = 5040 orders nothing is listed, yet the
/// reasons are: the deepest placement (bottom, centre, top) and the side cubes'
/// stability failures after it, counted.
#[test]
fn an_infeasible_seven_part_product_reports_its_deepest_failures_by_cause() {
    use kumitate::report::sequence::{sequence_report, sequence_text};
    let p = polycubes(
        "plus",
        &[
            ("centre", vec![[0, 0, 1]]),
            ("bottom", vec![[0, 0, 0]]),
            ("top", vec![[0, 0, 2]]),
            ("east", vec![[1, 0, 1]]),
            ("west", vec![[-1, 0, 1]]),
            ("north", vec![[0, 1, 1]]),
            ("south", vec![[0, -1, 1]]),
        ],
        0,
    );
    let r = p.plan(Search::Subsets);
    assert_eq!(r.best, 0.0, "no order is feasible");
    assert!(r.orders.is_empty(), "above 720 orders only feasible ones are listed");
    let d = &r.deepest_failures;
    assert_eq!(d.placed_parts, 3, "bottom, centre and top can be placed, nothing after them");
    let stability = d.by_cause.iter().find(|c| c.quality == "stability").expect("a stability failure");
    assert_eq!(stability.count, 4, "each side cube fails after bottom, centre, top");
    assert_eq!(d.by_cause.iter().map(|c| c.count).sum::<usize>(), 4, "nothing else fails at that depth");
    let mut placed: Vec<usize> = stability.example_placed.clone();
    placed.sort();
    let mut expected = vec![p.index("bottom"), p.index("centre"), p.index("top")];
    expected.sort();
    assert_eq!(placed, expected);
    let text = sequence_text(&sequence_report(&p.scene, &r));
    assert!(text.contains("no feasible order; the search got 3 of 7 parts placed"), "{text}");
    assert!(text.contains("4 stability failures"), "{text}");
}

// ---------------------------------------------------------------------------
// Co-optimal orders: counted exactly, listed up to a bound.

/// `n` identical 30 mm cubes, the same polycube placed by `pose`, 120 mm apart
/// in rows of five: free of each other (no contact, no hand reaches a
/// neighbour), so every step of every order evaluates alike and all n! orders
/// tie. The scene is written out as a file would be.
pub fn free_cubes_toml(n: usize) -> String {
    let mut text = format!("schema = \"kumitate.scene/1\"\nname = \"cubes{n}\"\nunits = \"mm\"\n\n");
    for k in 0..n {
        let (x, y) = ((k % 5) as f64 * 120.0 - 240.0, (k / 5) as f64 * 120.0 - 120.0);
        text.push_str(&format!("[[part]]\nname = \"c{k}\"\npolycube = {{ cube = 30.0, cells = [[0, 0, 0]] }}\npose = {{ xyz = [{x:.1}, {y:.1}, 0.0] }}\ndensity = 700.0\n\n"));
    }
    text
}

fn free_cubes(n: usize) -> Planned {
    let text = free_cubes_toml(n);
    let scene = kumitate::scene::load_str(&text, Path::new("cubes.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"));
    prepare(scene, 0)
}

/// The first `count` permutations of 0..n in lexicographic order.
fn first_permutations(n: usize, count: usize) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..n).collect();
    let mut out = vec![order.clone()];
    while out.len() < count && search::next_permutation(&mut order) {
        out.push(order.clone());
    }
    out
}

/// 9 and 10 identical free cubes tie in 9! and 10! orders: the count is exact,
/// 100 are listed (the lexicographically first) and nothing grows with n!
/// (the listing used to hold every tie: more than 3 GB for nine cubes).
#[test]
fn identical_free_cubes_count_every_tie_and_list_a_hundred() {
    use kumitate::report::sequence::{sequence_report, sequence_text};
    for n in [9usize, 10] {
        let p = free_cubes(n);
        let r = p.plan(Search::Subsets);
        let factorial: u128 = (1..=n as u128).product();
        assert!(r.best > 0.0, "cubes{n}: feasible");
        assert_eq!(r.optimal_count, factorial, "cubes{n}: every order ties");
        assert_eq!(r.optimal.len(), DEFAULT_MAX_ORDERS, "cubes{n}: the listing is bounded");
        assert!(r.optimal_truncated());
        assert_eq!(r.optimal, first_permutations(n, DEFAULT_MAX_ORDERS), "cubes{n}: the first orders, lexicographic");
        // Every order ties, so the table has the listed optimal ones and no others.
        assert_eq!(r.orders.len(), DEFAULT_MAX_ORDERS, "cubes{n}: orders listed");
        assert!(r.orders.iter().zip(&r.optimal).all(|(o, q)| &o.order == q && o.steps.len() == n));
        let doc = serde_json::to_value(sequence_report(&p.scene, &r)).expect("document");
        assert_eq!(doc["optimal_count"].as_u64(), Some(factorial as u64), "cubes{n}");
        assert_eq!(doc["optimal_truncated"], true);
        assert_eq!(doc["max_orders"], DEFAULT_MAX_ORDERS);
        assert_eq!(doc["optimal"].as_array().map(Vec::len), Some(DEFAULT_MAX_ORDERS));
        let text = sequence_text(&sequence_report(&p.scene, &r));
        assert!(text.contains(&format!("optimal ({factorial}, showing {DEFAULT_MAX_ORDERS}): c0 <- c1 <- ")), "cubes{n}: {}", text.lines().last().unwrap_or(""));
    }
}

/// A smaller bound lists fewer; the permutation search (which enumerates its
/// ties one by one) agrees on the count and the listed orders.
#[test]
fn max_orders_bounds_the_listing_of_both_searches() {
    let p = free_cubes(7);
    let three = SequenceOptions { max_orders: 3, ..SequenceOptions::default() };
    let subsets = p.plan_with(three, Search::Subsets);
    let permutations = p.plan_with(three, Search::Permutations);
    for r in [&subsets, &permutations] {
        assert_eq!(r.optimal_count, 5040);
        assert_eq!(r.optimal, first_permutations(7, 3));
        assert_eq!(r.orders.len(), 3, "above 720 orders: the listed ties, no others (all tie)");
    }
    // 0 is taken as 1: a feasible scene always lists an optimal order.
    let none = p.plan_with(SequenceOptions { max_orders: 0, ..SequenceOptions::default() }, Search::Subsets);
    assert_eq!((none.optimal.len(), none.optimal_count), (1, 5040));
}

/// Up to 6 parts every order is listed, so a truncated listing leaves tied
/// rows in the table: they are still marked optimal.
#[test]
fn a_truncated_listing_of_a_small_scene_still_marks_every_tied_row() {
    use kumitate::report::sequence::{sequence_report, sequence_text};
    let p = free_cubes(4);
    let r = p.plan_with(SequenceOptions { max_orders: 5, ..SequenceOptions::default() }, Search::Subsets);
    assert_eq!((r.optimal_count, r.optimal.len(), r.orders.len()), (24, 5, 24));
    let text = sequence_text(&sequence_report(&p.scene, &r));
    assert_eq!(text.lines().filter(|l| l.starts_with("> ")).count(), 24, "{text}");
    assert!(text.contains("optimal (24, showing 5): "), "{text}");
}
