//! MuJoCo: basic physics through our bridge, and the verifier on real plans
//! (it passes a good plan and fails a broken one).

use kumitate::grasp::{plan_scene, Gripper};
use kumitate::math::{Pose, Vec3};
use kumitate::motion::steps::{plan_steps, StepOptions};
use kumitate::motion::timing::build_trajectory;
use kumitate::robot::Robot;
use kumitate::scene::{self, ContactGraph, Scene};
use kumitate::sequence::{self, Search, SequenceOptions};
use kumitate::sim::execute::{execute, SimulationReport};
use kumitate::sim::Simulation;
use std::path::Path;
use std::sync::Arc;

const HEADER: &str = r#"<mujoco><compiler angle="radian" autolimits="true"/><option timestep="0.002" cone="elliptic" impratio="100" solver="Newton"/>
<default><geom condim="4" friction="1 0.005 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001"/></default>"#;

#[test]
fn a_dropped_box_rests_at_its_half_height() {
    let xml = format!(
        r#"{HEADER}<worldbody><geom type="plane" size="1 1 0.1"/>
        <body name="box" pos="0 0 0.3"><freejoint/><geom type="box" size="0.02 0.03 0.015" density="700"/></body></worldbody></mujoco>"#
    );
    let mut sim = Simulation::from_mjcf(&xml).expect("model");
    sim.step(&[], 1000, false).expect("step");
    let pose = sim.body_pose("box").expect("pose");
    assert!((pose.translation.vector.z - 0.015).abs() < 5e-4, "rests at {}", pose.translation.vector.z);
    assert!((sim.time() - 2.0).abs() < 1e-9);
}

#[test]
fn the_contact_wrench_on_a_resting_box_is_its_weight_and_excluding_its_support_leaves_none() {
    // A 0.5 kg box (0.04 x 0.06 x 0.03 m at 694.4 kg/m^3) resting off-centre
    // of its frame: the floor pushes up with m g, and the torque about the
    // box's origin is that of the support under its centre (zero) up to
    // rounding; a box pressed sideways against a wall feels the wall.
    let xml = format!(
        r#"{HEADER}<worldbody><geom name="floor" type="plane" size="1 1 0.1"/>
        <body name="box" pos="0.1 0.2 0.3"><freejoint/><geom type="box" size="0.02 0.03 0.015" density="694.444444"/></body></worldbody></mujoco>"#
    );
    let mut sim = Simulation::from_mjcf(&xml).expect("model");
    sim.step(&[], 1000, false).expect("step");
    let w = sim.body_wrench("box", &[]).expect("wrench");
    let weight = 0.04 * 0.06 * 0.03 * 694.444444 * 9.81;
    assert!((w.force.z - weight).abs() < 0.01 * weight && w.force.x.abs() < 1e-3 && w.force.y.abs() < 1e-3, "{w:?}, weight {weight}");
    assert!(w.torque.norm() < 1e-3, "{w:?}");
    let none = sim.body_wrench("box", &["world".to_string()]).expect("wrench");
    assert_eq!(none.force.norm(), 0.0, "the floor is the world body");
}

/// A table plane (bit 1), a box resting on it (a part: bit 2, touching 1|2|4)
/// and a box above it on a slide joint, held up by a position servo (the
/// "robot": bit 4), as kumitate's MJCF assigns the collision bits.
fn waiting_box() -> String {
    format!(
        r#"{HEADER}<worldbody><geom type="plane" size="1 1 0.1" contype="1" conaffinity="0"/>
        <body name="box" pos="0 0 0.015"><freejoint/><geom type="box" size="0.02 0.03 0.015" density="700" contype="2" conaffinity="7"/></body>
        <body name="pusher" pos="0 0 0.2"><joint name="z" type="slide" axis="0 0 1" damping="2"/><geom type="box" size="0.01 0.01 0.01" density="1000" contype="4" conaffinity="0"/></body>
        <body name="fixed" pos="0.5 0 0.1"><geom type="box" size="0.01 0.01 0.01"/></body></worldbody>
        <actuator><position joint="z" kp="200"/></actuator></mujoco>"#
    )
}

#[test]
fn a_sleeping_body_stays_exactly_put_off_its_support_and_wakes_when_touched() {
    let mut sim = Simulation::from_mjcf(&waiting_box()).expect("model");
    let start = sim.body_pose("box").expect("pose");
    sim.sleep(&["box".to_string()], 8, 2 | 4).expect("sleep");
    assert!(sim.asleep("box").expect("asleep"));
    sim.step(&[0.0], 400, false).expect("step");
    // No contact with the table, no fall, no drift: its gravity is balanced.
    assert!(sim.body_contacts("box").expect("contacts").is_empty());
    let still = sim.body_pose("box").expect("pose");
    assert!((still.translation.vector - start.translation.vector).norm() < 1e-12 && still.rotation.angle_to(&start.rotation) < 1e-12, "{still:?}");
    assert_eq!(sim.statistics().contacts, 0.0);
    // The servo lowers the pusher onto it: the contact wakes it, and it rests
    // on the table again with the pusher on top.
    sim.step(&[-0.17], 800, false).expect("step");
    assert!(!sim.asleep("box").expect("asleep"));
    let touching: Vec<String> = sim.body_contacts("box").expect("contacts").into_iter().map(|(b, _)| b).collect();
    assert_eq!(touching, ["pusher", "world"]);
    let pose = sim.body_pose("box").expect("pose");
    assert!((pose.translation.vector.z - 0.015).abs() < 5e-4, "rests at {}", pose.translation.vector.z);
}

#[test]
fn a_body_woken_by_name_settles_on_its_support_and_only_free_bodies_sleep() {
    let mut sim = Simulation::from_mjcf(&waiting_box()).expect("model");
    sim.sleep(&["box".to_string()], 8, 2 | 4).expect("sleep");
    sim.step(&[0.0], 100, false).expect("step");
    sim.wake("box").expect("wake");
    sim.wake("box").expect("waking an awake body changes nothing");
    sim.step(&[0.0], 400, false).expect("step");
    assert!(!sim.asleep("box").expect("asleep"));
    let touching: Vec<String> = sim.body_contacts("box").expect("contacts").into_iter().map(|(b, _)| b).collect();
    assert_eq!(touching, ["world"]);
    assert!((sim.body_pose("box").expect("pose").translation.vector.z - 0.015).abs() < 5e-4);
    for body in ["pusher", "fixed", "nobody"] {
        assert!(sim.sleep(&[body.to_string()], 8, 6).is_err(), "{body} cannot sleep");
    }
    assert!(sim.asleep("nobody").is_err() && sim.wake("nobody").is_err());
}

#[test]
fn the_bare_step_loop_simulates_the_time_asked_for() {
    let b = kumitate::sim::bare_step_loop(&waiting_box(), 0.5).expect("loop");
    assert_eq!(b.steps, 250, "0.5 s of 2 ms steps");
    assert!((b.simulated_s - 0.5).abs() < 1e-9 && b.wall_s >= 0.0);
    assert!(kumitate::sim::bare_step_loop(&waiting_box(), f64::NAN).is_err());
    assert!(kumitate::sim::bare_step_loop("<mujoco><nonsense/></mujoco>", 1.0).is_err());
}

#[test]
fn a_position_controlled_joint_reaches_its_target() {
    let xml = format!(
        r#"{HEADER}<worldbody><body name="link"><joint name="hinge" type="hinge" axis="0 0 1" damping="2" armature="0.01"/>
        <geom type="box" size="0.1 0.01 0.01" pos="0.1 0 0" density="1000"/></body></worldbody>
        <actuator><position joint="hinge" kp="50"/></actuator></mujoco>"#
    );
    let mut sim = Simulation::from_mjcf(&xml).expect("model");
    sim.step(&[0.7], 2000, false).expect("step");
    let q = sim.joint_positions(&["hinge".to_string()]).expect("q")[0];
    assert!((q - 0.7).abs() < 1e-3, "joint at {q}");
}

#[test]
fn an_unstable_simulation_is_detected_and_writes_no_log_file() {
    // A servo a trillion times too stiff for a 2 ms step blows up.
    let xml = format!(
        r#"{HEADER}<worldbody><body name="link"><joint name="hinge" type="hinge" axis="0 0 1"/>
        <geom type="box" size="0.1 0.01 0.01" pos="0.1 0 0" density="1000"/></body></worldbody>
        <actuator><position joint="hinge" kp="1e15"/></actuator></mujoco>"#
    );
    let mut sim = Simulation::from_mjcf(&xml).expect("model");
    assert_eq!(sim.instabilities(), 0);
    let _ = sim.step(&[0.7], 200, false);
    assert!(sim.instabilities() > 0, "MuJoCo reset an unstable state and we noticed");
    assert!(!Path::new(env!("CARGO_MANIFEST_DIR")).join("MUJOCO_LOG.TXT").exists(), "MuJoCo's warning log is not written into the user's folder");
}

#[test]
fn bad_models_are_errors_not_exits() {
    assert!(Simulation::from_mjcf("<mujoco><worldbody><geom type=\"nonsense\"/></worldbody></mujoco>").is_err());
    assert!(Simulation::from_mjcf("not xml at all").is_err());
    let mut sim = Simulation::from_mjcf(&format!("{HEADER}<worldbody/></mujoco>")).expect("empty model");
    assert!(sim.step(&[1.0], 1, false).is_err(), "controls must match the actuators");
    assert!(sim.body_pose("nobody").is_err());
}

fn simulate(scene: &Scene) -> SimulationReport {
    let robot = Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(scene, &Gripper::bundled(), 0, false);
    let contacts = ContactGraph::build(scene);
    let seq = sequence::plan(scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    let motion = plan_steps(scene, robot.clone(), &sets, &seq, StepOptions::default()).expect("motion");
    let (trajectory, spans) = build_trajectory(&robot, &motion);
    execute(scene, &robot, &motion, &trajectory, &spans).expect("simulation")
}

fn soma3() -> Scene {
    scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soma3.toml")).expect("scene")
}

#[test]
fn the_soma3_plan_executes_and_every_step_verifies() {
    let report = simulate(&soma3());
    assert_eq!(report.grasp_model, "friction");
    assert_eq!(report.steps.len(), 3);
    for s in &report.steps {
        assert!(s.held && s.stable_after_release && s.disturbed.is_empty(), "{s:?}");
        assert!(s.position_error_mm <= 2.0 && s.orientation_error_deg <= 2.0, "{s:?}");
        // The planned transfers are collision-free: in the air the part touches only the fingers.
        assert!(s.transfer_contacts.is_empty(), "{s:?}");
        // Nor does the robot touch itself, the other arm or a part it does not hold.
        assert!(s.robot_contacts.is_empty(), "{s:?}");
    }
    assert!(report.success);
    // Newton converged at every step (a step cut short at the iteration
    // limit leaves outcomes hanging on unrelated contacts).
    assert_eq!(report.solver.capped, 0, "{:?}", report.solver);
    assert!(report.solver.steps > 0 && report.solver.iterations >= 1.0, "{:?}", report.solver);
}

#[test]
fn a_plan_whose_grasp_misses_the_part_fails_verification() {
    // Plan for soma3, then execute it in a world where T waits 8 cm further
    // along y than planned: the hand closes on air where T should have been.
    let scene = soma3();
    let crate::common::PlannedMotion { robot, motion, trajectory, spans } = crate::common::planned_motion(&scene);
    let mut moved = scene.clone();
    let t = moved.part_index("T").expect("T");
    let p = moved.parts[t].start;
    moved.parts[t].start = Pose::from_parts((p.translation.vector + Vec3::new(0.0, -0.08, 0.0)).into(), p.rotation);
    let report = execute(&moved, &robot, &motion, &trajectory, &spans).expect("simulation");
    assert!(!report.success, "a missed grasp must fail verification");
    let verdict = report.steps.iter().find(|s| s.part == "T").expect("T verdict");
    assert!(!verdict.success && verdict.position_error_mm > 2.0, "{verdict:?}");
}

#[test]
fn the_same_plan_gives_the_same_simulation() {
    let a = simulate(&soma3());
    let b = simulate(&soma3());
    for (x, y) in a.steps.iter().zip(&b.steps) {
        assert_eq!(x.position_error_mm, y.position_error_mm);
        assert_eq!(x.slip_mm, y.slip_mm);
    }
}

#[test]
fn offscreen_rendering_draws_the_scene() {
    let xml = format!(
        r#"{HEADER}<visual><global offwidth="320" offheight="240"/></visual><worldbody><light pos="0 0 2"/><geom type="plane" size="1 1 0.1" rgba="0.2 0.6 0.2 1"/>
        <body name="box" pos="0 0 0.1"><geom type="box" size="0.1 0.1 0.1" rgba="0.9 0.1 0.1 1"/></body></worldbody></mujoco>"#
    );
    let sim = Simulation::from_mjcf(&xml).expect("model");
    let mut r = kumitate::sim::Renderer::new(&sim, 320, 240).expect("renderer");
    let rgb = r.render(&sim, &kumitate::sim::Camera { lookat: [0.0, 0.0, 0.1], distance: 1.0, azimuth: 90.0, elevation: -30.0 }).expect("frame");
    assert_eq!(rgb.len(), 320 * 240 * 3);
    // The red box fills the middle of the frame; the green floor shows around it.
    let px = |x: usize, y: usize| &rgb[3 * (y * 320 + x)..3 * (y * 320 + x) + 3];
    let c = px(160, 120);
    assert!(c[0] > 2 * c[1] && c[0] > 80, "centre pixel {c:?} is not the red box");
    let reds = rgb.chunks(3).filter(|p| p[0] > 2 * p[1] && p[0] > 80).count();
    assert!(reds > 2000 && reds < 320 * 240 / 2, "{reds} red pixels");
    std::fs::write(std::env::temp_dir().join("kumitate-render-test.png"), kumitate::output::image::png(320, 240, &rgb)).expect("png");
}

/// A pad (a box whose geom name ends in `_pad`, as src/sim/mjcf.rs names a
/// finger's) pressing 0.5 mm into an inner box (geom group 1), a slab 0.58 mm
/// thick that its edge cuts
/// 0.3 mm from the slab's side: the slab is pushed out across the pad's face,
/// not along it. The same box under another name gets MuJoCo's own box-box
/// contact, whose normal is the axis of least overlap: along the face (the
/// contacts that pushed the plumber's block's bearing along the pads).
#[test]
fn a_finger_pad_pushes_a_thin_slab_across_its_face_not_along_it() {
    let wrench = |pad: &str| {
        let mjcf = format!(
            r#"<mujoco><option gravity="0 0 0" timestep="0.0025" cone="elliptic" solver="Newton"/><worldbody>
  <geom name="{pad}" type="box" size="0.011 0.003175 0.01875" pos="0 0 0"/>
  <body name="slab" pos="0.01099 0.0032 0"><freejoint/>
    <geom type="box" group="1" size="0.00029 0.0005 0.01" pos="0 -0.000025 0" mass="0.01"/>
  </body></worldbody></mujoco>"#
        );
        let mut sim = kumitate::sim::Simulation::from_mjcf(&mjcf).expect("the model loads");
        sim.step(&[], 1, false).expect("a step");
        sim.body_wrench("slab", &[]).expect("the slab's contact wrench").force
    };
    let pad = wrench("l_finger_left_pad");
    // Across the face; what little acts along it is friction (the push, off
    // the slab's centre, turns it).
    assert!(pad.y > 0.0 && pad.x.abs() < 0.1 * pad.y && pad.z.abs() < 0.1 * pad.y, "pad contact: {pad:?}");
    let plain = wrench("l_finger_left_box");
    assert!(plain.x.abs() > plain.y.abs(), "MuJoCo's own box-box contact pushes along the face: {plain:?}");
}
