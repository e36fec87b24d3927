//! Insertions in MuJoCo: compliant, corrected for the observed poses, and
//! verified by the final contact state (docs/motion.md, "Insertion in the
//! simulation"). Fixed seeds; the expensive plans are shared with OnceLock.

use crate::common::{round_peg_scene, scratch};
use kumitate::math::{Pose, Vec3};
use kumitate::motion::steps::MotionPlan;
use kumitate::motion::trajectory::Trajectory;
use kumitate::robot::Robot;
use kumitate::scene::{self, ContactGraph, Scene};
use kumitate::sim::execute::{execute, SimulationReport, StepVerdict};
use kumitate::sim::insertion::Reference;
use kumitate::sim::seated::{contact_state, seat_tolerance};
use std::sync::{Arc, OnceLock};

/// A planned scene, its motion and the simulation of that motion.
struct Planned {
    scene: Scene,
    robot: Arc<Robot>,
    motion: MotionPlan,
    trajectory: Trajectory,
    spans: Vec<Vec<(f64, f64)>>,
    report: SimulationReport,
}

fn plan_and_simulate(scene: Scene) -> Planned {
    let crate::common::PlannedMotion { robot, motion, trajectory, spans } = crate::common::planned_motion(&scene);
    let report = execute(&scene, &robot, &motion, &trajectory, &spans).expect("simulation");
    Planned { scene, robot, motion, trajectory, spans, report }
}

/// A 60 x 60 x 40 mm block of 20 mm cubes with a 20 mm square blind pocket
/// in the middle of its top, and a 20 x 20 x 60 mm peg that fills the pocket
/// exactly (zero clearance) and sticks 40 mm out of it.
const SQUARE_PEG: &str = r#"schema = "kumitate.scene/1"
name = "square-peg"
units = "mm"
[[part]]
name = "block"
polycube = { cube = 20.0, cells = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0], [0, 2, 0], [1, 2, 0], [2, 2, 0],
                                   [0, 0, 1], [1, 0, 1], [2, 0, 1], [0, 1, 1], [2, 1, 1], [0, 2, 1], [1, 2, 1], [2, 2, 1]] }
pose = { xyz = [-30.0, -30.0, 0.0] }
density = 700.0
[[part]]
name = "peg"
polycube = { cube = 20.0, cells = [[1, 1, 1], [1, 1, 2], [1, 1, 3]] }
pose = { xyz = [-30.0, -30.0, 0.0] }
density = 700.0
"#;

fn square_peg_scene() -> Scene {
    let dir = scratch("square-peg");
    let path = dir.join("square_peg.toml");
    std::fs::write(&path, SQUARE_PEG).expect("scene file");
    scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn square_peg() -> &'static Planned {
    static PLANNED: OnceLock<Planned> = OnceLock::new();
    // Both arms at once (the default): the peg goes to the other arm than
    // the block's, which reaches it with the waist locked.
    PLANNED.get_or_init(|| plan_and_simulate(square_peg_scene()))
}

fn verdict<'a>(report: &'a SimulationReport, part: &str) -> &'a StepVerdict {
    report.steps.iter().find(|s| s.part == part).unwrap_or_else(|| panic!("no verdict for {part}: {report:?}"))
}

/// The verdict's figures, for the record (cargo test -- --nocapture).
fn describe(what: &str, v: &StepVerdict) {
    let i = v.insertion.as_ref().expect("an insertion");
    eprintln!(
        "{what} {}: {:.3} mm {:.3} deg, largest contact gap {:.3} mm, peak force {:.2} N (axial {:.2} N), final {:.2} N, back-off {:.3} mm, TCP correction {:.3} mm {:.3} deg, tracking {:.3} mm; corrections {:?}",
        v.part,
        v.position_error_mm,
        v.orientation_error_deg,
        v.largest_contact_gap_mm,
        i.peak_contact_force_n,
        i.peak_axial_force_n,
        i.final_contact_force_n,
        i.largest_backoff_mm,
        i.tcp_correction_mm,
        i.tcp_correction_deg,
        i.tracking_mm,
        i.corrections.iter().map(|c| (c.part.as_str(), c.position_mm, c.orientation_deg, c.applied)).collect::<Vec<_>>()
    );
}

#[test]
fn a_zero_clearance_square_peg_plans_and_verifies_in_its_blind_pocket() {
    let p = square_peg();
    let order: Vec<&str> = p.motion.order.iter().map(|&i| p.scene.parts[i].name.as_str()).collect();
    assert_eq!(order, ["block", "peg"]);
    for v in &p.report.steps {
        describe("square peg", v);
        assert!(v.success && v.contacts_ok, "{v:?}");
        assert!(v.position_error_mm <= 2.0 && v.orientation_error_deg <= 2.0, "{v:?}");
        assert!(v.correction_failures.is_empty(), "{v:?}");
    }
    let peg = verdict(&p.report, "peg");
    let insertion = peg.insertion.as_ref().expect("the peg's insertion");
    // The peg's line was corrected for the block as observed, and for the grasp.
    let references: Vec<(Reference, &str)> = insertion.corrections.iter().map(|c| (c.reference, c.part.as_str())).collect();
    assert_eq!(references, [(Reference::PlacedPart, "block"), (Reference::Grasp, "peg")]);
    assert!(insertion.corrections.iter().all(|c| c.applied), "{insertion:?}");
    // Seated on the pocket's floor, not jammed at its rim: within the seat
    // tolerance of the floor, and pushed with no more than the force limit
    // (plus the impact's transient).
    assert!(peg.largest_contact_gap_mm <= 1e3 * seat_tolerance(&p.scene), "{peg:?}");
    assert!(insertion.final_contact_force_n < kumitate::sim::insertion::FORCE_LIMIT, "{insertion:?}");
    assert!(p.report.success);
}

#[test]
fn a_round_peg_from_meshes_with_0_2_mm_radial_clearance_plans_and_verifies() {
    // A 19.6 mm peg (48 facets) in a 20 mm hole 20 mm deep (shorter than the
    // 50 mm starting offset), standing 20 mm out of it.
    let dir = scratch("round-peg-insertion");
    let scene = round_peg_scene(&dir, [48, 48], 9.8, [25.0, 40.0]);
    let p = plan_and_simulate(scene);
    for v in &p.report.steps {
        describe("round peg", v);
        assert!(v.success && v.contacts_ok, "{v:?}");
    }
    let peg = verdict(&p.report, "peg");
    assert!(peg.position_error_mm <= 2.0 && peg.orientation_error_deg <= 2.0, "{peg:?}");
    assert!(peg.insertion.as_ref().is_some_and(|i| i.corrections.iter().any(|c| c.reference == Reference::PlacedPart && c.part == "cup")), "{peg:?}");
    assert!(p.report.success);
}

#[test]
fn the_contact_state_check_fails_a_part_left_short_of_its_seat() {
    let scene = &square_peg().scene;
    let graph = ContactGraph::build(scene);
    let (block, peg) = (scene.part_index("block").expect("block"), scene.part_index("peg").expect("peg"));
    let goals: Vec<Pose> = scene.parts.iter().map(|p| p.goal).collect();
    let tolerance = seat_tolerance(scene);
    assert!((tolerance - 0.001).abs() < 1e-12, "contact_tolerance 0.5 mm + 0.5 mm");
    let at = |dz: f64| {
        let mut poses = goals.clone();
        poses[peg] = Pose::from_parts((goals[peg].translation.vector + Vec3::new(0.0, 0.0, dz)).into(), goals[peg].rotation);
        contact_state(scene, &graph, peg, &[block], &poses, tolerance)
    };
    let seated = at(0.0);
    assert!(seated.missing.is_empty() && seated.largest_gap < 1e-9, "{seated:?}");
    // 0.3 mm up (a soft contact's worth and more): still resting.
    assert!(at(0.0003).missing.is_empty());
    // 1.5 mm up: jammed above the floor. The walls still touch it; the floor does not.
    let short = at(0.0015);
    assert_eq!(short.missing.len(), 1, "{short:?}");
    let floor = &short.missing[0];
    assert_eq!(floor.with, "block");
    assert_eq!(floor.normal, [0.0, 0.0, 1.0]);
    assert!((floor.gap_mm - 1.5).abs() < 1e-6, "{floor:?}");
    // The block, lifted off the table the same way, misses the table.
    let mut poses = goals.clone();
    poses[block] = Pose::from_parts((goals[block].translation.vector + Vec3::new(0.0, 0.0, 0.0015)).into(), goals[block].rotation);
    let lifted = contact_state(scene, &graph, block, &[], &poses, tolerance);
    assert_eq!(lifted.missing.iter().map(|m| m.with.as_str()).collect::<Vec<_>>(), ["table"], "{lifted:?}");
}

#[test]
fn a_correction_above_the_limit_fails_the_step_that_left_it() {
    // The square-peg plan run in a world where the block waits 3 mm off its
    // planned start, along the pads (not the closing axis, where the fingers
    // would centre it): the hand takes it 3 mm off its planned grasp. The
    // executor does not correct 3 mm (the limit is 2 mm): the block's step
    // fails for its grasp, and again when the peg is to go into it.
    let p = square_peg();
    let block = p.scene.part_index("block").expect("block");
    let step = p.motion.steps.iter().find(|s| s.part == block).expect("block step");
    let start = p.scene.parts[block].start;
    let closing = start.rotation * (step.tcp_in_part.rotation * Vec3::y());
    let along_pads = Vec3::z().cross(&closing).normalize();
    let mut moved = p.scene.clone();
    moved.parts[block].start = Pose::from_parts((start.translation.vector + along_pads * 0.003).into(), start.rotation);
    let report = execute(&moved, &p.robot, &p.motion, &p.trajectory, &p.spans).expect("simulation");
    assert!(!report.success);
    let b = verdict(&report, "block");
    let grasp = b.insertion.as_ref().and_then(|i| i.corrections.iter().find(|c| c.reference == Reference::Grasp)).expect("grasp correction");
    assert!(!grasp.applied && grasp.position_mm > 2.0, "{grasp:?}");
    assert!(!b.success, "{b:?}");
    assert!(b.correction_failures.iter().any(|f| f.contains("off its planned grasp")), "{b:?}");
    assert!(b.correction_failures.iter().any(|f| f.contains("when peg was to be inserted onto it")), "{b:?}");
    let peg = verdict(&report, "peg");
    let seen = peg.insertion.as_ref().and_then(|i| i.corrections.iter().find(|c| c.reference == Reference::PlacedPart)).expect("block observed");
    assert!(seen.part == "block" && !seen.applied && seen.position_mm > 2.0, "{seen:?}");
}
