//! The paper's qualitative results on the seed scenes, through the sequence
//! planner's default (subset) search.

use kumitate::grasp::{plan_scene, Gripper};
use kumitate::scene::{self, ContactGraph};
use kumitate::sequence::{self, Search, SequenceOptions, SequenceResult};
use std::path::Path;

fn plan(name: &str) -> (kumitate::scene::Scene, SequenceResult) {
    let scene = scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"))).expect("scene");
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let contacts = ContactGraph::build(&scene);
    let result = sequence::plan(&scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    (scene, result)
}

fn names(scene: &kumitate::scene::Scene, order: &[usize]) -> Vec<String> {
    order.iter().map(|&i| scene.parts[i].name.clone()).collect()
}

#[test]
fn soma4_has_two_feasible_optima_that_differ_only_in_the_middle() {
    // T first (the widest support), Z last (it rests on Tri and L); Tri and L
    // may swap: both orders share their minima (L's 0.59 rad margin, Z's grasps).
    let (scene, r) = plan("soma4");
    assert!(r.best > 0.0);
    let optima: Vec<Vec<String>> = r.optimal.iter().map(|o| names(&scene, o)).collect();
    assert_eq!(optima, [["T", "Tri", "L", "Z"], ["T", "L", "Tri", "Z"]]);
}

#[test]
fn soma5_has_feasible_tied_optima() {
    let (scene, r) = plan("soma5");
    assert!(r.best > 0.0);
    assert!(r.optimal.len() >= 2, "soma5 has ties (the paper found nine for its structure); ours: {}", r.optimal.len());
    for o in &r.optimal {
        let score = r.orders.iter().find(|x| &x.order == o).expect("listed").score;
        assert!((score - r.best).abs() <= 1e-9 * r.best);
    }
    eprintln!("soma5 co-optimal orders: {:?}", r.optimal.iter().map(|o| names(&scene, o).join("-")).collect::<Vec<_>>());
}

#[test]
fn switch_base_first_and_button_last_in_every_feasible_order() {
    let (scene, r) = plan("switch");
    let feasible: Vec<_> = r.orders.iter().filter(|o| o.score > 0.0).collect();
    assert!(!feasible.is_empty());
    for o in &feasible {
        let n = names(&scene, &o.order);
        assert_eq!(n[0], "base", "{n:?}");
        assert_eq!(n[n.len() - 1], "button", "{n:?}");
    }
    // A capacitor left out once the button is on cannot be inserted.
    for o in r.orders.iter().filter(|o| o.score == 0.0) {
        let n = names(&scene, &o.order);
        if let (Some(b), Some(k)) = (n.iter().position(|x| x == "button"), o.failed_step()) {
            if k > b {
                assert!(n[k].starts_with("cap_"), "{n:?}");
            }
        }
    }
}

#[test]
fn switch_middle_capacitor_after_both_neighbours_has_fewer_grasps() {
    let (scene, r) = plan("switch");
    let grasps_of_middle = |o: &kumitate::sequence::OrderResult| {
        let n = names(&scene, &o.order);
        let k = n.iter().position(|x| x == "cap_middle")?;
        let before = |x: &str| n.iter().position(|y| y == x).is_some_and(|i| i < k);
        o.steps.get(k).filter(|s| s.feasible()).map(|s| (s.graspability, before("cap_left") && before("cap_right"), !before("cap_left") && !before("cap_right")))
    };
    let after_both: Vec<usize> = r.orders.iter().filter_map(grasps_of_middle).filter(|g| g.1).map(|g| g.0).collect();
    let before_both: Vec<usize> = r.orders.iter().filter_map(grasps_of_middle).filter(|g| g.2).map(|g| g.0).collect();
    assert!(!after_both.is_empty() && !before_both.is_empty());
    let (max_after, min_before) = (after_both.iter().max().unwrap(), before_both.iter().min().unwrap());
    assert!(max_after < min_before, "middle capacitor: {max_after} grasps after both neighbours vs {min_before} before them");
}

#[test]
fn fixture_base_first_posts_in_either_order_bar_last() {
    // The 90 mm base, wider than the stroke, is held by a fixture: it is
    // placed first in every order and not scored; the two posts tie; the bar
    // bridges them last (on either post alone its centre of mass is on the edge).
    let (scene, r) = plan("fixture");
    assert!(r.best > 0.0);
    assert_eq!(r.orders_total, 6, "the base is not permuted");
    let optima: Vec<Vec<String>> = r.optimal.iter().map(|o| names(&scene, o)).collect();
    assert_eq!(optima, [["base", "post_left", "post_right", "bar"], ["base", "post_right", "post_left", "bar"]]);
    for o in &r.orders {
        assert_eq!(scene.parts[o.order[0]].name, "base");
        assert!(o.steps[0].fixed && o.steps[0].feasible());
    }
}
