//! The prepared collision check of one arm group (robot::group_collision)
//! against the exact full-configuration check it replaces in the joint
//! planner: the same verdict and the same first pair on random
//! configurations, for both robots, with box and mesh obstacles and a held
//! part, and with idle-arm bases that already collide.

use kumitate::math::Pose;
use kumitate::random::Rng;
use kumitate::robot::collision::{Attached, Obstacle};
use kumitate::robot::group_collision::GroupCollision;
use kumitate::robot::{Arm, Robot};
use kumitate::scene::Scene;
use std::path::Path;
use std::sync::Arc;

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The table and the scene's parts at their goals (robot base = world).
fn goal_world(scene: &Scene) -> Arc<Vec<Obstacle>> {
    let mut world = vec![Obstacle::table(scene.table.height, scene.table.center, scene.table.size)];
    world.extend(scene.parts.iter().map(|p| Obstacle::solid(&p.name, &p.solid, &p.goal)));
    Arc::new(world)
}

/// A random full configuration within the joint limits (clipped to +-pi).
fn random_full(robot: &Robot, rng: &mut Rng) -> Vec<f64> {
    let pi = std::f64::consts::PI;
    robot.model.movable.iter().map(|&j| rng.range(robot.model.joints[j].lower.max(-pi), robot.model.joints[j].upper.min(pi))).collect()
}

/// Compares the two checks on `count` random group configurations per base
/// (home first, then random bases); returns (colliding, free) counts.
fn compare(robot: &Robot, arm: &Arm, world: &Arc<Vec<Obstacle>>, attached: &[Attached], bases: usize, count: usize, seed: u64) -> (usize, usize) {
    let mut rng = Rng::new(seed);
    let (mut colliding, mut free) = (0, 0);
    for b in 0..bases {
        let base = if b == 0 { robot.home.clone() } else { random_full(robot, &mut rng) };
        let prepared = GroupCollision::new(&robot.model, &robot.collision, arm, &base, world.clone(), attached).expect("prepared");
        for _ in 0..count {
            let g: Vec<f64> = (0..arm.dof()).map(|k| rng.range(arm.lower[k].max(-3.2), arm.upper[k].min(3.2))).collect();
            let mut q = base.clone();
            arm.set_group_values(&robot.model, &mut q, &g);
            let poses = robot.link_poses(&Pose::identity(), &q);
            let exact = robot.collision.first_collision(&robot.model, &poses, world, attached);
            assert_eq!(prepared.first_collision(&g), exact, "{} arm at {g:?}, base {base:?}", arm.name);
            assert_eq!(prepared.is_free(&g), exact.is_none(), "{} arm at {g:?}", arm.name);
            if exact.is_some() {
                colliding += 1;
            } else {
                free += 1;
            }
        }
    }
    (colliding, free)
}

#[test]
fn the_prepared_check_agrees_with_the_exact_check_on_nextage_among_boxes() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let scene = kumitate::scene::load(&repo("scenes/soma3.toml")).expect("soma3");
    let world = goal_world(&scene);
    for arm in &robot.arms {
        let (colliding, free) = compare(&robot, arm, &world, &[], 6, 500, 5);
        assert!(colliding > 100 && free > 100, "{}: {colliding} colliding, {free} free: the sample must hold both", arm.name);
    }
}

#[test]
fn the_prepared_check_agrees_with_a_held_part_and_mesh_obstacles() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let scene = kumitate::scene::load(&repo("scenes/switch.toml")).expect("switch");
    let world = goal_world(&scene);
    let arm = &robot.arms[0];
    // A capacitor held between the fingers, 5 cm beyond the TCP (the fingers may touch it).
    let fingers: Vec<usize> = robot.model.links.iter().enumerate().filter(|(_, l)| l.name.starts_with("l_finger")).map(|(k, _)| k).collect();
    assert_eq!(fingers.len(), 2);
    let part = scene.parts.iter().find(|p| p.name.contains("capacitor")).unwrap_or(&scene.parts[1]);
    let held = Attached { name: part.name.clone(), link: arm.tcp_link, pose_in_link: Pose::translation(0.0, 0.0, 0.05), solid: part.solid.clone(), allowed_links: fingers };
    let (colliding, free) = compare(&robot, arm, &world, &[held], 4, 400, 9);
    assert!(colliding > 50 && free > 50, "{colliding} colliding, {free} free");
}

#[test]
fn the_prepared_check_agrees_on_the_ur5e_cell() {
    let robot = Robot::load(&repo("robots/ur5e_cell/robot.toml")).expect("ur5e cell");
    let scene = kumitate::scene::load_str_for_robot(&std::fs::read_to_string(repo("scenes/soma3.toml")).expect("soma3"), &repo("scenes/soma3.toml"), Some(&repo("robots/ur5e_cell/robot.toml"))).expect("soma3 for the cell");
    let world = goal_world(&scene);
    for arm in &robot.arms {
        let (colliding, free) = compare(&robot, arm, &world, &[], 3, 400, 13);
        assert!(colliding > 20 && free > 20, "{}: {colliding} colliding, {free} free", arm.name);
    }
}

#[test]
fn a_check_that_cannot_change_is_decided_once_and_names_the_exact_pair() {
    let robot = Robot::load(&Robot::bundled_path()).expect("robot");
    let left = &robot.arms[0];
    // A slab through the robot's stand (base_link, which no group joint moves).
    let slab = Arc::new(vec![Obstacle::table(0.5, [0.0, 0.0], [0.2, 0.2])]);
    let prepared = GroupCollision::new(&robot.model, &robot.collision, left, &robot.home, slab.clone(), &[]).expect("prepared");
    let exact = robot.collision.first_collision(&robot.model, &robot.link_poses(&Pose::identity(), &robot.home), &slab, &[]);
    assert_eq!(exact.as_ref().map(|p| p.a.as_str()), Some("base_link"), "the test needs the stand inside the slab");
    let mut rng = Rng::new(3);
    for _ in 0..50 {
        let g: Vec<f64> = (0..left.dof()).map(|k| rng.range(left.lower[k], left.upper[k])).collect();
        assert!(!prepared.is_free(&g));
        let mut q = robot.home.clone();
        left.set_group_values(&robot.model, &mut q, &g);
        assert_eq!(prepared.first_collision(&g), robot.collision.first_collision(&robot.model, &robot.link_poses(&Pose::identity(), &q), &slab, &[]));
    }
    // A configuration of the wrong length is never free.
    let home = left.group_values(&robot.model, &robot.home);
    assert!(!prepared.is_free(&home[1..]));
    assert!(prepared.first_collision(&home[1..]).is_some());
}
