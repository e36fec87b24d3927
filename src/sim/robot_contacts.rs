//! What the robot itself touches during the execution, per step: robot links
//! against parts they do not hold (MuJoCo's contacts), and the robot against
//! itself, one arm against the other (the robot's own collision model on the
//! simulated joint positions, since the MJCF gives robot links no contact
//! pairs with each other). A collision-free plan reports nothing; what is
//! found is reported, like a transfer's contacts, not part of `success`.

use super::mjcf::part_body;
use super::schedule::Marks;
use super::Simulation;
use crate::error::Result;
use crate::math::Pose;
use crate::robot::Robot;
use crate::scene::Scene;
use crate::sim::execute::StepTiming;
use std::collections::{BTreeSet, HashMap};

/// Watches the robot's contacts, sample by sample.
pub struct RobotContactWatch {
    /// The simulated joints (MJCF names), and the movable joint (model order) each sets.
    joint_names: Vec<String>,
    joint_slots: Vec<usize>,
    /// The robot's links by MuJoCo body name (link names).
    links: HashMap<String, usize>,
    /// Per hand side, its finger links.
    fingers: HashMap<String, Vec<usize>>,
    /// Per part, its name and body name.
    parts: Vec<(String, String)>,
    /// Per step: its part, its arm, and the samples from its grasp to the end
    /// of its retreat (its fingers may touch its part then).
    holds: Vec<(usize, String, (usize, usize))>,
    /// Per step, the samples it owns: up to its `settled` mark.
    ends: Vec<usize>,
    /// Scratch: the full configuration and the link poses.
    q: Vec<f64>,
    poses: Vec<Pose>,
    /// Per step, what was touched ("link touched part", "link touched link").
    found: Vec<BTreeSet<String>>,
}

impl RobotContactWatch {
    /// A watch for the steps of `timings` (at the samples of `marks`); the
    /// simulated joints are `simulated` (the actuated arm and finger joints),
    /// the others stay at `start` (model order).
    pub fn new(scene: &Scene, robot: &Robot, timings: &[StepTiming], marks: &[Marks], simulated: &[String], start: &[f64]) -> RobotContactWatch {
        let model = &robot.model;
        let (joint_names, joint_slots) = simulated.iter().filter_map(|name| model.movable.iter().position(|&j| &model.joints[j].name == name).map(|i| (name.clone(), i))).unzip();
        let links = model.links.iter().enumerate().map(|(k, l)| (l.name.clone(), k)).collect();
        let fingers = robot.grippers.iter().map(|(side, names)| (side.clone(), model.joints.iter().filter(|j| names.contains(&j.name)).map(|j| j.child).collect())).collect();
        // A handover's part may touch both hands: the giver's from its grasp
        // to the end of its retreat after the handoff, the taker's from its
        // regrasp to the end of its own retreat.
        let mut holds: Vec<(usize, String, (usize, usize))> = timings.iter().zip(marks).map(|(t, m)| (t.part, t.arm.clone(), (m.held.0, m.retreat.1))).collect();
        holds.extend(timings.iter().zip(marks).filter_map(|(t, m)| Some((t.part, t.handover.as_ref()?.arm.clone(), m.giver.map(|g| (g.held.0, g.retreat_end))?))));
        RobotContactWatch {
            joint_names,
            joint_slots,
            links,
            fingers,
            parts: scene.parts.iter().map(|p| (p.name.clone(), part_body(&p.name))).collect(),
            holds,
            ends: marks.iter().map(|m| m.settled).collect(),
            q: start.to_vec(),
            poses: vec![Pose::identity(); model.links.len()],
            found: vec![BTreeSet::new(); timings.len()],
        }
    }

    /// Checks the simulation's state at sample `i`.
    pub fn sample(&mut self, sim: &Simulation, robot: &Robot, i: usize) -> Result<()> {
        if self.found.is_empty() {
            return Ok(());
        }
        let step = self.ends.iter().position(|&end| i <= end).unwrap_or(self.found.len() - 1);
        let model = &robot.model;
        for (part, (name, body)) in self.parts.iter().enumerate() {
            for (other, _) in sim.body_contacts(body)? {
                let Some(&link) = self.links.get(&other) else { continue };
                if !self.may_touch(link, part, i) {
                    self.found[step].insert(format!("{} touched {name}", model.links[link].name));
                }
            }
        }
        for (slot, value) in self.joint_slots.iter().zip(sim.joint_positions(&self.joint_names)?) {
            self.q[*slot] = value;
        }
        model.link_poses(&self.q, &mut self.poses);
        if let Some(pair) = robot.collision.first_collision(model, &self.poses, &[], &[]) {
            self.found[step].insert(format!("{} touched {}", pair.a, pair.b));
        }
        Ok(())
    }

    /// Whether robot `link` may touch `part` at sample `i`: a finger of the
    /// hand of a step that holds the part, from its grasp to its retreat's end.
    fn may_touch(&self, link: usize, part: usize, i: usize) -> bool {
        self.holds.iter().any(|(p, arm, (from, to))| *p == part && (*from..=*to).contains(&i) && self.fingers.get(arm).is_some_and(|f| f.contains(&link)))
    }

    /// What step `s`'s samples found, sorted.
    pub fn of_step(&self, s: usize) -> Vec<String> {
        self.found.get(s).map(|f| f.iter().cloned().collect()).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::mjcf::{actuated_joints, write_mjcf};

    /// One step of part 0 by the left arm, over samples 0 to 100.
    fn one_step() -> (Vec<StepTiming>, Vec<Marks>) {
        let timing = StepTiming { part: 0, arm: "left".into(), transfer: (0.2, 0.4), insert: (0.4, 0.5), held: (0.1, 0.6), retreat: (0.6, 0.7), settled: 1.0, handover: None };
        let marks = Marks { side: Some(0), wake: 0, transfer: (20, 40), insert: (40, 50), retreat: (60, 70), held: (10, 60), settled: 100, giver: None };
        (vec![timing], vec![marks])
    }

    /// Whether the watch finds something with the robot at `q` (model order).
    fn found_at(scene: &Scene, robot: &Robot, q: &[f64]) -> Vec<String> {
        let mut sim = Simulation::from_mjcf(&write_mjcf(scene, robot, q)).expect("model");
        let (arm, fingers) = actuated_joints(robot);
        let simulated: Vec<String> = arm.into_iter().chain(fingers).collect();
        let value = |name: &String| robot.model.movable.iter().position(|&j| &robot.model.joints[j].name == name).map(|i| q[i]).expect("a movable joint");
        sim.set_joint_positions(&simulated, &simulated.iter().map(value).collect::<Vec<f64>>()).expect("joint positions");
        let (timings, marks) = one_step();
        let mut watch = RobotContactWatch::new(scene, robot, &timings, &marks, &simulated, q);
        watch.sample(&sim, robot, 5).expect("sample");
        watch.of_step(0)
    }

    #[test]
    fn the_robot_through_itself_is_reported_and_home_is_not() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let scene = crate::scene::load(&root.join("scenes/soma3.toml")).expect("soma3");
        let robot = Robot::load(&Robot::bundled_path()).expect("robot");
        assert!(found_at(&scene, &robot, &robot.home).is_empty(), "nothing touches at home");
        // Random left arm configurations (fixed seed) until one passes through the robot.
        let mut rng = crate::random::Rng::new(7);
        let left = robot.arm("left").expect("left arm");
        let mut poses = vec![Pose::identity(); robot.model.links.len()];
        let (q, pair) = (0..20_000)
            .find_map(|_| {
                let mut q = robot.home.clone();
                let group: Vec<f64> = left.lower.iter().zip(&left.upper).map(|(lo, hi)| rng.range(*lo, *hi)).collect();
                left.set_group_values(&robot.model, &mut q, &group);
                robot.model.link_poses(&q, &mut poses);
                robot.collision.first_collision(&robot.model, &poses, &[], &[]).map(|pair| (q, pair))
            })
            .expect("some left arm configuration passes through the robot");
        let found = found_at(&scene, &robot, &q);
        assert!(found.contains(&format!("{} touched {}", pair.a, pair.b)), "{} and {} touch: {found:?}", pair.a, pair.b);
    }
}
