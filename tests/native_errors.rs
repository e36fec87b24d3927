//! Errors inside the native libraries come back as `Err`, never as an abort:
//! a MuJoCo error (mju_error) in every entry point of the bridge, natural
//! ones where MuJoCo has a natural trigger and the bridge's test hook
//! (`sim::testing::inject_mujoco_error`, which makes the named guarded region
//! call mju_error) where it has none; errors in two threads at once; a
//! renderer given another simulation. And OMPL: a deadline stops a running solve.

use kumitate::motion::{plan, PlanOptions, Planner, Status};
use kumitate::sim::testing::inject_mujoco_error;
use kumitate::sim::{Camera, Renderer, Simulation};
use kumitate::Error;
use std::time::{Duration, Instant};

/// A free box above a plane. With `nstack` set to 100 mjtNums, MuJoCo's stack
/// is enough while the box is in the air and too small once it touches the
/// plane (the contact constraints need more): a natural "Stack overflow" error.
fn falling_box(nstack: Option<u32>) -> String {
    let size = nstack.map(|n| format!(r#"<size nstack="{n}"/>"#)).unwrap_or_default();
    format!(
        r#"<mujoco>{size}<visual><global offwidth="64" offheight="48"/></visual><worldbody><light pos="0 0 2"/><geom type="plane" size="1 1 0.1"/>
        <body name="box" pos="0 0 0.5"><joint name="z" type="slide" axis="0 0 1"/><geom type="box" size="0.1 0.1 0.1"/></body></worldbody></mujoco>"#
    )
}

/// The reason of a MuJoCo error; panics on anything else.
fn mujoco_reason<T>(result: kumitate::Result<T>) -> String {
    match result {
        Err(Error::Native { library: "mujoco", reason }) => reason,
        Err(other) => panic!("expected a MuJoCo error, got {other:?}"),
        Ok(_) => panic!("expected a MuJoCo error, got Ok"),
    }
}

/// Injects an error into `site` on this thread and checks that `call` reports
/// it, named by the region, with the injected message.
fn injected<T>(site: &str, call: impl FnOnce() -> kumitate::Result<T>) {
    let message = format!("injected into {site}");
    inject_mujoco_error(site, &message).expect("known site");
    let reason = mujoco_reason(call());
    assert_eq!(reason, format!("MuJoCo error in {site}: {message}"));
}

fn egl_available() -> bool {
    let probe = kumitate::sim::probe_offscreen();
    if !probe.available {
        println!("skipping the renderer part: no offscreen EGL context ({:?})", probe.reason);
    }
    probe.available
}

const CAMERA: Camera = Camera { lookat: [0.0, 0.0, 0.1], distance: 1.0, azimuth: 90.0, elevation: -30.0 };

#[test]
fn loading_errors_are_errs_with_a_reason() {
    // MuJoCo's parser and compiler report these as text (mj_loadXML).
    let reason = mujoco_reason(Simulation::from_mjcf(r#"<mujoco><worldbody><geom type="nonsense"/></worldbody></mujoco>"#));
    assert!(reason.starts_with("MuJoCo could not load the model: ") && reason.contains("nonsense"), "{reason}");
    let reason = mujoco_reason(Simulation::from_mjcf("not xml at all"));
    assert!(reason.contains("could not load"), "{reason}");
    let reason = mujoco_reason(Simulation::from_mjcf(""));
    assert!(reason.contains("empty"), "{reason}");
    // A stack too small for the compiler's own test of the model: MuJoCo's
    // compiler catches the engine error and says so.
    let reason = mujoco_reason(Simulation::from_mjcf(&falling_box(Some(10))));
    assert!(reason.contains("Stack overflow"), "{reason}");
    // Errors inside the guarded regions of loading: the in-memory file, and
    // mj_makeData and the first mj_forward (hook: no model the compiler accepts
    // fails its first mj_forward, which the compiler has just run itself).
    injected("in-memory model file", || Simulation::from_mjcf(&falling_box(None)));
    injected("simulation_new", || Simulation::from_mjcf(&falling_box(None)));
    // After all that, loading works on this thread.
    Simulation::from_mjcf(&falling_box(None)).expect("a good model loads");
}

#[test]
fn a_mujoco_error_in_a_step_is_an_err_and_the_simulation_is_then_refused() {
    // Natural: the box falls onto the plane and the contact overflows the stack.
    let mut sim = Simulation::from_mjcf(&falling_box(Some(100))).expect("model");
    sim.step(&[], 10, false).expect("in the air");
    let reason = mujoco_reason(sim.step(&[], 1000, false));
    assert_eq!(reason, "MuJoCo error in step: Stack overflow");
    // MuJoCo stopped half way: the state is refused from now on.
    for reason in [mujoco_reason(sim.step(&[], 1, false)), mujoco_reason(sim.body_pose("box")), mujoco_reason(sim.joint_positions(&["z".to_string()]))] {
        assert!(reason.contains("an earlier MuJoCo error (step: Stack overflow)"), "{reason}");
    }
    // Hook.
    let mut sim = Simulation::from_mjcf(&falling_box(None)).expect("model");
    injected("step", || sim.step(&[], 1, false));
    // Unaffected simulations keep working.
    let mut other = Simulation::from_mjcf(&falling_box(None)).expect("model");
    other.step(&[], 100, false).expect("step");
}

#[test]
fn a_mujoco_error_in_mj_forward_is_an_err() {
    // Natural: set_joint_positions puts the box into the plane; mj_forward
    // then needs more stack than the model has.
    let mut sim = Simulation::from_mjcf(&falling_box(Some(100))).expect("model");
    let reason = mujoco_reason(sim.set_joint_positions(&["z".to_string()], &[-0.45]));
    assert_eq!(reason, "MuJoCo error in set_joint_positions: Stack overflow");
    // Hook.
    let mut sim = Simulation::from_mjcf(&falling_box(None)).expect("model");
    injected("set_joint_positions", || sim.set_joint_positions(&["z".to_string()], &[0.1]));
    // The bridge's own errors are errors too, and leave the simulation usable.
    let mut sim = Simulation::from_mjcf(&falling_box(None)).expect("model");
    let reason = mujoco_reason(sim.set_joint_positions(&["nojoint".to_string()], &[0.1]));
    assert_eq!(reason, "no joint nojoint");
    sim.set_joint_positions(&["z".to_string()], &[0.1]).expect("a good name works");
    assert!((sim.joint_positions(&["z".to_string()]).expect("q")[0] - 0.1).abs() < 1e-12);
}

#[test]
fn mujoco_errors_while_reading_the_state_are_errs() {
    // No natural MuJoCo error here (name lookups, contact forces): the hook.
    let mut sim = Simulation::from_mjcf(&falling_box(None)).expect("model");
    sim.step(&[], 400, false).expect("the box lands");
    injected("body_pose", || sim.body_pose("box"));
    injected("body_contacts", || sim.body_contacts("box"));
    injected("body_wrench", || sim.body_wrench("box", &[]));
    injected("joint_positions", || sim.joint_positions(&["z".to_string()]));
    injected("compensate", || sim.compensate(&["z".to_string()]));
    injected("sleep", || sim.sleep(&["box".to_string()], 0, 0));
    injected("wake", || sim.wake("box"));
    injected("asleep", || sim.asleep("box"));
    injected("bare_step_loop", || kumitate::sim::bare_step_loop(&falling_box(None), 0.1));
    // These regions change nothing: the simulation still works, and the box
    // rests on the plane (world).
    assert!(sim.body_pose("box").is_ok());
    let contacts = sim.body_contacts("box").expect("contacts");
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    assert_eq!(contacts[0].0, "world");
    assert!(contacts[0].1 > 0.0, "{contacts:?}");
    assert!(mujoco_reason(sim.body_pose("nobody")).contains("no body nobody"));
    assert!(mujoco_reason(sim.body_wrench("box", &["nobody".to_string()])).contains("no body nobody"));
}

#[test]
fn mujoco_errors_in_mujoco_body_poses_are_errs() {
    let model = falling_box(None);
    let joints = vec!["z".to_string()];
    let bodies = vec!["box".to_string()];
    let poses = kumitate::sim::mujoco_body_poses(&model, "box.xml", &joints, &[0.25], &bodies).expect("poses");
    assert!((poses[0].translation.vector.z - 0.75).abs() < 1e-12);
    let reason = mujoco_reason(kumitate::sim::mujoco_body_poses("<mujoco><bad/></mujoco>", "box.xml", &joints, &[0.25], &bodies));
    assert!(reason.contains("could not load"), "{reason}");
    injected("mujoco_body_poses", || kumitate::sim::mujoco_body_poses(&model, "box.xml", &joints, &[0.25], &bodies));
    injected("in-memory model file", || kumitate::sim::mujoco_body_poses(&model, "box.xml", &joints, &[0.25], &bodies));
    let reason = mujoco_reason(kumitate::sim::mujoco_body_poses(&model, "box.xml", &joints, &[0.25], &["nobody".to_string()]));
    assert!(reason.contains("no body nobody"), "{reason}");
}

#[test]
fn mujoco_errors_in_the_renderer_are_errs() {
    if !egl_available() {
        return;
    }
    // Natural: an offscreen buffer larger than OpenGL allows.
    let huge = falling_box(None).replace(r#"offwidth="64" offheight="48""#, r#"offwidth="100000" offheight="100000""#);
    let sim = Simulation::from_mjcf(&huge).expect("model");
    let reason = mujoco_reason(Renderer::new(&sim, 64, 48));
    assert!(reason.starts_with("MuJoCo error in renderer_init: Offscreen framebuffer is not complete"), "{reason}");
    // Hook, for both init and render.
    let sim = Simulation::from_mjcf(&falling_box(None)).expect("model");
    injected("renderer_init", || Renderer::new(&sim, 64, 48));
    let mut renderer = Renderer::new(&sim, 64, 48).expect("renderer");
    injected("render", || renderer.render(&sim, &CAMERA));
    // The renderer still works after the error.
    assert_eq!(renderer.render(&sim, &CAMERA).expect("frame").len(), 64 * 48 * 3);
    // A simulation that a MuJoCo error left undefined is not rendered.
    let mut broken = Simulation::from_mjcf(&falling_box(None)).expect("model");
    let mut r = Renderer::new(&broken, 64, 48).expect("renderer");
    injected("step", || broken.step(&[], 1, false));
    assert!(mujoco_reason(r.render(&broken, &CAMERA)).contains("an earlier MuJoCo error"));
}

#[test]
fn a_renderer_draws_only_the_simulation_it_was_made_for() {
    if !egl_available() {
        return;
    }
    let a = Simulation::from_mjcf(&falling_box(None)).expect("model");
    let b = Simulation::from_mjcf(&falling_box(None)).expect("model");
    let mut renderer = Renderer::new(&a, 64, 48).expect("renderer");
    let reason = mujoco_reason(renderer.render(&b, &CAMERA));
    assert!(reason.contains("another simulation"), "{reason}");
    // Even when the other simulation reuses the first one's memory.
    drop(a);
    let c = Simulation::from_mjcf(&falling_box(None)).expect("model");
    assert!(mujoco_reason(renderer.render(&c, &CAMERA)).contains("another simulation"));
    // Rendering does not change the simulation (the renderer draws a copy of its state).
    let mut d = Simulation::from_mjcf(&falling_box(None)).expect("model");
    d.step(&[], 50, false).expect("step");
    let before = (d.body_pose("box").expect("pose"), d.time(), d.instabilities());
    let mut r = Renderer::new(&d, 64, 48).expect("renderer");
    let first = r.render(&d, &CAMERA).expect("frame");
    assert_eq!(r.render(&d, &CAMERA).expect("frame"), first, "the same state gives the same frame");
    assert_eq!((d.body_pose("box").expect("pose"), d.time(), d.instabilities()), before);
    // Two renderers on one thread, each drawing with its own context, and a
    // probe in between (which changes the current context).
    let mut r2 = Renderer::new(&d, 64, 48).expect("renderer");
    assert!(kumitate::sim::probe_offscreen().available);
    assert_eq!(r2.render(&d, &CAMERA).expect("frame"), first);
    assert_eq!(r.render(&d, &CAMERA).expect("frame"), first);
    drop(r2);
    assert_eq!(r.render(&d, &CAMERA).expect("frame"), first);
}

#[test]
fn mujoco_errors_in_two_threads_at_once_each_get_their_own_message() {
    let barrier = std::sync::Barrier::new(2);
    std::thread::scope(|scope| {
        for t in 0..2 {
            let barrier = &barrier;
            scope.spawn(move || {
                let mut sim = Simulation::from_mjcf(&falling_box(None)).expect("model");
                barrier.wait();
                for round in 0..300 {
                    // This thread's own message, injected into this thread's region.
                    let message = format!("thread {t} round {round}");
                    inject_mujoco_error("step", &message).expect("site");
                    let reason = mujoco_reason(sim.step(&[], 1, false));
                    assert_eq!(reason, format!("MuJoCo error in step: {message}"));
                    sim = Simulation::from_mjcf(&falling_box(None)).expect("model");
                    // And a natural error, while the other thread has its own.
                    let mut tight = Simulation::from_mjcf(&falling_box(Some(100))).expect("model");
                    let reason = mujoco_reason(tight.set_joint_positions(&["z".to_string()], &[-0.45]));
                    assert_eq!(reason, "MuJoCo error in set_joint_positions: Stack overflow");
                    sim.step(&[], 2, false).expect("a good step after the errors");
                }
            });
        }
    });
}

#[test]
fn an_unknown_injection_site_is_an_error() {
    let reason = mujoco_reason(inject_mujoco_error("nowhere", "x"));
    assert!(reason.contains("no guarded region \"nowhere\""), "{reason}");
}

/// A wall at 0.45 < x < 0.55 across the whole unit square: (0.1, 0.5) and
/// (0.9, 0.5) are both valid and not connected.
fn outside_wall(q: &[f64]) -> bool {
    !(0.45..=0.55).contains(&q[0])
}

#[test]
fn a_deadline_stops_a_running_solve_on_an_impossible_problem() {
    for planner in Planner::ALL {
        let started = Instant::now();
        let options = PlanOptions { planner, time_limit: 30.0, deadline: Some(started + Duration::from_millis(200)), ..Default::default() };
        let out = plan(&[0.0, 0.0], &[1.0, 1.0], &[0.1, 0.5], &[0.9, 0.5], outside_wall, &options).expect("plan");
        let elapsed = started.elapsed().as_secs_f64();
        println!("{planner:?}: {:?} after {elapsed:.2} s", out.status);
        assert!(elapsed < 5.0, "{planner:?} ran {elapsed} s past a 0.2 s deadline");
        assert!(elapsed >= 0.15, "{planner:?} stopped before the deadline ({elapsed} s)");
        assert_ne!(out.status, Status::Exact, "{planner:?}");
        assert!(matches!(out.status, Status::Timeout | Status::Approximate), "{planner:?}: {:?}", out.status);
    }
}

#[test]
fn a_passed_deadline_returns_at_once_and_a_distant_one_changes_nothing() {
    let started = Instant::now();
    let options = PlanOptions { time_limit: 30.0, deadline: Some(started), ..Default::default() };
    let out = plan(&[0.0, 0.0], &[1.0, 1.0], &[0.1, 0.5], &[0.9, 0.5], outside_wall, &options).expect("plan");
    assert_ne!(out.status, Status::Exact);
    assert!(started.elapsed() < Duration::from_secs(2));
    // Same seed, with and without a deadline that does not pass: the same path.
    let disc = |q: &[f64]| (q[0] - 0.5).hypot(q[1] - 0.5) > 0.3;
    let options = PlanOptions { planner: Planner::RRTConnect, time_limit: 2.0, resolution: 0.01, simplify: true, seed: 3, deadline: None };
    let a = plan(&[0.0, 0.0], &[1.0, 1.0], &[0.1, 0.5], &[0.9, 0.5], disc, &options).expect("plan");
    let later = PlanOptions { deadline: Some(Instant::now() + Duration::from_secs(3600)), ..options };
    let b = plan(&[0.0, 0.0], &[1.0, 1.0], &[0.1, 0.5], &[0.9, 0.5], disc, &later).expect("plan");
    assert_eq!(a.status, Status::Exact);
    assert_eq!(a.path, b.path);
}

#[test]
fn a_passed_deadline_stops_the_step_planner() {
    use kumitate::grasp::{plan_scene, Gripper};
    use kumitate::motion::steps::{plan_steps, StepOptions};
    use kumitate::robot::Robot;
    use kumitate::scene::{self, ContactGraph};
    use kumitate::sequence::{self, Search, SequenceOptions};
    let scene = scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soma3.toml")).expect("scene");
    let robot = std::sync::Arc::new(Robot::load(&Robot::bundled_path()).expect("robot"));
    let sets = plan_scene(&scene, &Gripper::bundled(), 0, false);
    let seq = sequence::plan(&scene, &ContactGraph::build(&scene), &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    let started = Instant::now();
    let options = StepOptions { deadline: Some(started), ..Default::default() };
    let error = plan_steps(&scene, robot, &sets, &seq, options).expect_err("the deadline has passed");
    assert!(error.to_string().contains("time limit ran out"), "{error}");
    assert!(started.elapsed() < Duration::from_secs(2), "{:?}", started.elapsed());
}
