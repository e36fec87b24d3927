//! The stages every subcommand shares: the hand and the grasps of every part,
//! and the sequence search with every option `kumitate sequence` has (so that
//! `plan` and `demo` search exactly as `sequence` does).

use crate::error::Result;
use crate::grasp::{self, GraspSet, Gripper};
use crate::robot::Robot;
use crate::scene::{ContactGraph, Scene};
use crate::sequence::{self, Search, SequenceOptions, SequenceResult};
use std::sync::Arc;
use std::time::Instant;

/// The grasp stage: the scene's hand and every part's grasps (from the cache
/// when `use_cache` and an entry matches).
pub fn grasps(scene: &Scene, seed: u64, use_cache: bool) -> Result<(Gripper, Vec<Arc<GraspSet>>)> {
    let gripper = Gripper::for_scene(scene)?;
    let sets = grasp::plan_scene(scene, &gripper, seed, use_cache);
    Ok((gripper, sets))
}

/// How the sequence stage searches.
#[derive(Debug, Clone, Copy)]
pub struct SequenceStage {
    /// The planner's options (assemblability mode, direction repair, whole stability).
    pub options: SequenceOptions,
    /// Exact subset search or the paper's permutations.
    pub search: Search,
    /// Count only grasps an arm reaches at pick and place (`--graspability reachable`).
    pub reachable_graspability: bool,
}

impl Default for SequenceStage {
    fn default() -> Self {
        SequenceStage { options: SequenceOptions::default(), search: Search::Auto, reachable_graspability: false }
    }
}

/// The sequence stage. `robot` is the scene's robot with its hand, needed
/// only for reachable graspability (loaded here when not given). A scene of
/// more than [`sequence::MAX_PARTS`] parts is bad input naming the scene file
/// (refused here, not at load time: `check` and `grasps` take it).
pub fn sequence(scene: &Scene, contacts: &ContactGraph, sets: &[Arc<GraspSet>], stage: &SequenceStage, seed: u64, robot: Option<&Robot>, deadline: Option<Instant>) -> Result<SequenceResult> {
    // Before the reachability checks, which would be wasted.
    sequence::check_part_count(scene)?;
    let reachable = if stage.reachable_graspability {
        let loaded;
        let robot = match robot {
            Some(r) => r,
            None => {
                loaded = crate::motion::hand::robot_for_scene(scene, &scene.robot.model.clone().unwrap_or_else(Robot::bundled_path))?;
                &loaded
            }
        };
        Some(crate::motion::reach::reachable_grasps(scene, robot, sets, seed))
    } else {
        None
    };
    sequence::plan_with_reachability(scene, contacts, sets, stage.options, stage.search, deadline, reachable.as_deref())
}
