//! Robot models: our URDF kinematics against MuJoCo's own (mj_kinematics on
//! the same URDF), the Jacobian against finite differences, IK round trips,
//! straight lines, reachability and collisions.

use kumitate::math::{Pose, Rotation, Vec3};
use kumitate::random::Rng;
use kumitate::robot::ik::{self, IkFailure, IkOptions};
use kumitate::robot::{Arm, KinematicModel, Robot};
use std::path::{Path, PathBuf};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn random_q(model: &KinematicModel, rng: &mut Rng) -> Vec<f64> {
    model
        .movable
        .iter()
        .map(|&j| {
            let joint = &model.joints[j];
            let (lo, hi) = (joint.lower.max(-3.0), joint.upper.min(3.0));
            rng.range(lo, hi)
        })
        .collect()
}

fn compare_with_mujoco(urdf: &Path) {
    let text = std::fs::read_to_string(urdf).expect("urdf");
    let model = KinematicModel::from_urdf_str(&text, urdf).expect("model");
    let names: Vec<String> = model.movable.iter().map(|&j| model.joints[j].name.clone()).collect();
    let bodies: Vec<String> = model.links.iter().skip(1).map(|l| l.name.clone()).collect();
    let mut rng = Rng::new(42);
    let mut out = vec![Pose::identity(); model.links.len()];
    for _ in 0..25 {
        let q = random_q(&model, &mut rng);
        model.link_poses(&q, &mut out);
        let theirs = kumitate::sim::mujoco_body_poses(&text, "robot.urdf", &names, &q, &bodies).expect("mujoco");
        for (k, name) in bodies.iter().enumerate() {
            let ours = out[k + 1];
            let dp = (ours.translation.vector - theirs[k].translation.vector).norm();
            let dr = ours.rotation.angle_to(&theirs[k].rotation);
            assert!(dp < 1e-9 && dr < 1e-9, "{}: link {name} differs from MuJoCo by {dp:e} m, {dr:e} rad at q = {q:?}", urdf.display());
        }
    }
}

#[test]
fn forward_kinematics_agrees_with_mujoco_on_a_urdf_with_every_joint_type() {
    compare_with_mujoco(&repo("tests/fixtures/all_joints.urdf"));
}

#[test]
fn forward_kinematics_agrees_with_mujoco_on_the_bundled_robot() {
    compare_with_mujoco(&repo("robots/nextage/nextage.urdf"));
}

fn test_arm() -> (KinematicModel, Arm) {
    let path = repo("tests/fixtures/all_joints.urdf");
    let model = KinematicModel::from_urdf_file(&path).expect("model");
    let joints: Vec<String> = ["j_revolute", "j_continuous", "j_prismatic", "j_revolute2"].iter().map(|s| s.to_string()).collect();
    let arm = Arm::new(&model, "test", &joints, "tip").expect("arm");
    (model, arm)
}

fn check_jacobian(model: &KinematicModel, arm: &Arm, seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..10 {
            let q_full = random_q(model, &mut rng);
            let q = arm.group_values(model, &q_full);
            let (pose, jac) = arm.jacobian(model, &q_full, &q);
            let h = 1e-7;
            for k in 0..arm.dof() {
                let mut qh = q.clone();
                qh[k] += h;
                let p2 = arm.tcp_pose(model, &q_full, &qh);
                let dv = (p2.translation.vector - pose.translation.vector) / h;
                let dw = (p2.rotation * pose.rotation.inverse()).scaled_axis() / h;
                for r in 0..3 {
                    assert!((jac[(r, k)] - dv[r]).abs() < 1e-5, "linear {r},{k}: {} vs {}", jac[(r, k)], dv[r]);
                    assert!((jac[(r + 3, k)] - dw[r]).abs() < 1e-5, "angular {r},{k}");
                }
            }
    }
}

#[test]
fn the_jacobian_matches_finite_differences() {
    let (model, arm) = test_arm();
    check_jacobian(&model, &arm, 4);
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    for arm in &robot.arms {
        check_jacobian(&robot.model, arm, 5);
    }
}

#[test]
fn ik_round_trips_within_tolerance() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let opt = IkOptions::default();
    let mut rng = Rng::new(9);
    for arm in &robot.arms {
        let mut solved = 0;
        for _ in 0..30 {
            let mut q_full = robot.home.clone();
            let q: Vec<f64> = (0..arm.dof()).map(|k| rng.range(arm.lower[k].max(-2.5), arm.upper[k].min(2.5))).collect();
            arm.set_group_values(&robot.model, &mut q_full, &q);
            let target = arm.tcp_pose(&robot.model, &q_full, &q);
            let reference = arm.group_values(&robot.model, &robot.home);
            match ik::solve(&robot.model, arm, &target, &robot.home, &reference, &opt) {
                Ok(s) => {
                    let reached = arm.tcp_pose(&robot.model, &robot.home, &s.q);
                    assert!((reached.translation.vector - target.translation.vector).norm() <= 1e-4);
                    assert!(reached.rotation.angle_to(&target.rotation) <= 0.1f64.to_radians());
                    for k in 0..arm.dof() {
                        assert!(s.q[k] >= arm.lower[k] - 1e-12 && s.q[k] <= arm.upper[k] + 1e-12);
                    }
                    solved += 1;
                }
                Err(e) => eprintln!("{}: {e}", arm.name),
            }
        }
        assert!(solved >= 27, "{}: only {solved} of 30 reachable targets solved", arm.name);
    }
}

#[test]
fn ik_says_out_of_reach_for_a_far_target() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let arm = &robot.arms[0];
    let target = Pose::translation(3.0, 0.0, 1.0);
    let reference = arm.group_values(&robot.model, &robot.home);
    let e = ik::solve(&robot.model, arm, &target, &robot.home, &reference, &IkOptions::default()).expect_err("must fail");
    assert!(matches!(e, IkFailure::OutOfReach { .. }), "{e}");
}

#[test]
fn a_straight_line_never_jumps() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    for arm in &robot.arms {
        let q0 = arm.group_values(&robot.model, &robot.home);
        let start = arm.tcp_pose(&robot.model, &robot.home, &q0);
        let goal = Pose::from_parts((start.translation.vector + Vec3::new(0.0, 0.0, -0.08)).into(), start.rotation);
        let path: Vec<Vec<f64>> = ik::straight_line(&robot.model, arm, &robot.home, &q0, &goal, 0.002, 0.05, &IkOptions::default()).expect("line").into_iter().map(|s| s.q).collect();
        assert!(path.len() >= 40);
        for (k, w) in path.windows(2).enumerate() {
            let jump = w[0].iter().zip(&w[1]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(jump <= 0.05, "waypoint {k}: jump {jump}");
            // Every waypoint lies on the line.
            let p = arm.tcp_pose(&robot.model, &robot.home, &w[1]).translation.vector;
            let off = (p - start.translation.vector).cross(&Vec3::z()).norm();
            assert!(off < 2e-4, "waypoint {k} is {off} m off the line");
        }
    }
}

#[test]
fn both_arms_reach_most_grasp_poses_over_the_workspace() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let ws = robot.workspace;
    let opt = IkOptions::default();
    let c = ws.assembly.translation.vector;
    let (mut total, mut reached) = (0, 0);
    for arm in &robot.arms {
        let reference = arm.group_values(&robot.model, &robot.home);
        for ix in -2..=1 {
            for iy in -2..=2 {
                let p = Vec3::new(c.x + 0.04 * ix as f64, c.y + 0.08 * iy as f64, ws.table.height + 0.03);
                // Top-down (approach -z) and a side grasp leaning 45 degrees away from the robot.
                for tilt in [0.0, -45f64.to_radians()] {
                    let down = Rotation::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI);
                    let r = Rotation::from_axis_angle(&Vec3::y_axis(), tilt) * down;
                    total += 1;
                    // A parallel-jaw grasp is the same turned 180 degrees about its approach axis.
                    let flipped = r * Rotation::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI);
                    if [r, flipped].iter().any(|r| ik::solve(&robot.model, arm, &Pose::from_parts(p.into(), *r), &robot.home, &reference, &opt).is_ok()) {
                        reached += 1;
                    }
                }
            }
        }
    }
    let fraction = reached as f64 / total as f64;
    eprintln!("reachability: {reached}/{total} = {fraction:.2}");
    assert!(fraction >= 0.9, "only {reached} of {total} grasp poses reachable");
}

#[test]
fn home_is_free_and_an_arm_folded_into_the_torso_collides_by_name() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let poses = robot.link_poses(&Pose::identity(), &robot.home);
    assert_eq!(robot.collision.first_collision(&robot.model, &poses, &[], &[]), None);
    // Swing the left arm's shoulder and elbow into the body.
    let arm = robot.arm("left").expect("left arm");
    let mut rng = Rng::new(1);
    let mut found = None;
    for _ in 0..400 {
        let mut q = robot.home.clone();
        let g: Vec<f64> = (0..arm.dof()).map(|k| rng.range(arm.lower[k], arm.upper[k])).collect();
        arm.set_group_values(&robot.model, &mut q, &g);
        let poses = robot.link_poses(&Pose::identity(), &q);
        if let Some(c) = robot.collision.first_collision(&robot.model, &poses, &[], &[]) {
            found = Some(c);
            break;
        }
    }
    let c = found.expect("some folded configuration collides");
    assert!(!c.a.is_empty() && !c.b.is_empty() && c.a != c.b, "{c}");
}

#[test]
fn forward_kinematics_agrees_with_mujoco_on_the_ur5e_cell() {
    compare_with_mujoco(&repo("robots/ur5e_cell/ur5e_cell.urdf"));
}

/// The bundled UR5e cell (robots/ur5e_cell, read through its SRDF).
fn ur5e_cell() -> Robot {
    Robot::load(&kumitate::robot::bundled::bundled_robot_named("ur5e_cell").expect("bundled")).expect("robot")
}

#[test]
fn ik_solves_nearly_every_reachable_pose_from_home() {
    ik_solves_nearly_every_reachable_pose_of(&Robot::load(&Robot::bundled_path()).expect("robot"));
}

#[test]
fn ik_converges_on_the_six_joint_arms_of_the_ur5e_cell() {
    // The numeric IK is generic: the same solver, no waist, six joints.
    ik_solves_nearly_every_reachable_pose_of(&ur5e_cell());
}

fn ik_solves_nearly_every_reachable_pose_of(robot: &Robot) {
    // Targets are FK of random configurations, so every one is reachable.
    let opt = IkOptions::default();
    let mut rng = Rng::new(77);
    let (mut total, mut solved) = (0, 0);
    for arm in &robot.arms {
        let reference = arm.group_values(&robot.model, &robot.home);
        for _ in 0..100 {
            let q: Vec<f64> = (0..arm.dof()).map(|k| rng.range(arm.lower[k], arm.upper[k])).collect();
            let target = arm.tcp_pose(&robot.model, &robot.home, &q);
            total += 1;
            if ik::solve(&robot.model, arm, &target, &robot.home, &reference, &opt).is_ok() {
                solved += 1;
            }
        }
    }
    eprintln!("{}: IK solved {solved}/{total} reachable targets", robot.name);
    assert!(solved as f64 >= 0.97 * total as f64, "IK solved only {solved} of {total} reachable targets");
}

/// The bundled URDF's hands are the bundled gripper file's: mounting that
/// gripper changes no box, joint origin or limit (the file is the one source of
/// the hand's dimensions); the 140 mm hand opens wider and reaches farther.
#[test]
fn mounting_the_bundled_gripper_reproduces_the_urdf_hands() {
    use kumitate::grasp::Gripper;
    use kumitate::motion::hand::hand_geometry;
    use parry3d_f64::shape::Cuboid;
    let original = Robot::load(&Robot::bundled_path()).expect("robot");
    let mut mounted = Robot::load(&Robot::bundled_path()).expect("robot");
    mounted.mount_hand(&hand_geometry(&Gripper::bundled())).expect("mounts");
    for (a, b) in original.model.links.iter().zip(&mounted.model.links) {
        assert_eq!(a.shapes.len(), b.shapes.len(), "link {}", a.name);
        for ((pa, sa), (pb, sb)) in a.shapes.iter().zip(&b.shapes) {
            assert!((pa.translation.vector - pb.translation.vector).norm() < 1e-12, "link {}: box moved", a.name);
            if let (Some(ca), Some(cb)) = (sa.as_shape::<Cuboid>(), sb.as_shape::<Cuboid>()) {
                assert!((ca.half_extents - cb.half_extents).norm() < 1e-12, "link {}: box resized", a.name);
            }
        }
    }
    for (a, b) in original.model.joints.iter().zip(&mounted.model.joints) {
        assert!((a.origin.translation.vector - b.origin.translation.vector).norm() < 1e-12, "joint {}", a.name);
        assert!((a.upper - b.upper).abs() < 1e-12, "joint {} limit", a.name);
    }
    assert_eq!(mounted.stroke("left"), Some(0.085));

    let mut wide = Robot::load(&Robot::bundled_path()).expect("robot");
    wide.mount_hand(&hand_geometry(&Gripper::named("robotiq_2f140").expect("bundled"))).expect("mounts");
    assert!((wide.stroke("right").unwrap() - 0.140).abs() < 1e-12);
    let tcp = |r: &Robot| {
        let arm = r.arm("left").unwrap();
        r.link_poses(&kumitate::math::Pose::identity(), &r.home)[arm.tcp_link].translation.vector
    };
    assert!((tcp(&wide) - tcp(&original)).norm() > 0.04, "the longer fingers move the TCP 45 mm");
}

#[test]
fn the_reach_check_finds_the_assembly_reachable_and_the_far_corners_not() {
    // `kumitate robot --check`: the bundled robot reaches the spot where it
    // builds (both arms, hand pointing down), not the table's far corners
    // (more than an arm's length from either shoulder).
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let reach = kumitate::robot::reachability::top_down_reach(&robot, 0.1, 0.05);
    let a = robot.workspace.assembly.translation.vector;
    let nearest = |values: &[f64], v: f64| (0..values.len()).min_by(|&i, &j| (values[i] - v).abs().total_cmp(&(values[j] - v).abs())).unwrap();
    let (ix, iy) = (nearest(&reach.xs, a.x), nearest(&reach.ys, a.y));
    assert_eq!(reach.arms.len(), 2);
    for (k, (arm, grid)) in reach.arms.iter().enumerate() {
        assert!(grid[iy][ix], "{arm} reaches the assembly");
        let far = reach.xs.len() - 1;
        assert!(!grid[0][far] && !grid[reach.ys.len() - 1][far], "{arm} does not reach the far corners");
        let f = reach.fraction(k);
        assert!(f > 0.2 && f < 1.0, "{arm}: {f}");
    }
    let text = kumitate::report::robot_check::robot_check_text(&robot, &reach);
    for needle in ["group left: 7 joints", "group right: 7 joints", "stroke 85 mm", "2 link pairs skipped", "reach of left", "assumed: a dual-arm robot"] {
        assert!(text.contains(needle), "{needle}: {text}");
    }
    let svg = kumitate::report::robot_check::reach_svg(&robot, &reach);
    assert_eq!(svg.matches("<rect").count(), reach.xs.len() * reach.ys.len() + 4, "a cell per grid point and the legend");
}

#[test]
fn the_reach_check_of_the_ur5e_cell_covers_the_assembly_with_both_arms() {
    // Both arms reach the default assembly spot top-down, each most of its own
    // side of the table, and the check reports six joints per arm.
    let robot = ur5e_cell();
    let reach = kumitate::robot::reachability::top_down_reach(&robot, 0.1, 0.05);
    let a = robot.workspace.assembly.translation.vector;
    let nearest = |values: &[f64], v: f64| (0..values.len()).min_by(|&i, &j| (values[i] - v).abs().total_cmp(&(values[j] - v).abs())).unwrap();
    let (ix, iy) = (nearest(&reach.xs, a.x), nearest(&reach.ys, a.y));
    for (k, (arm, grid)) in reach.arms.iter().enumerate() {
        assert!(grid[iy][ix], "{arm} reaches the assembly");
        let f = reach.fraction(k);
        assert!(f > 0.5 && f < 1.0, "{arm}: {f}");
    }
    let text = kumitate::report::robot_check::robot_check_text(&robot, &reach);
    for needle in ["group left: 6 joints", "group right: 6 joints", "TCP left_tcp", "stroke 85 mm", "2 link pairs skipped (SRDF)"] {
        assert!(text.contains(needle), "{needle}: {text}");
    }
}

#[test]
fn the_ur5e_cell_takes_another_hand() {
    // Its URDF mounts the hands as the NEXTAGE's: the 140 mm gripper mounts too.
    use kumitate::grasp::Gripper;
    use kumitate::motion::hand::hand_geometry;
    let mut robot = ur5e_cell();
    robot.mount_hand(&hand_geometry(&Gripper::named("robotiq_2f140").expect("bundled"))).expect("mounts");
    assert!((robot.stroke("left").unwrap() - 0.140).abs() < 1e-12);
}
