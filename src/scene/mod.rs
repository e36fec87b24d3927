//! Scenes: the parts of a product, their poses in the finished assembly, the
//! table, the robot and the planner's parameters. Loading validates everything
//! and converts to metres and radians (see [`load`]).

pub mod bundled;
pub mod contact_graph;
pub(crate) mod file;
pub mod layout;
mod load;
pub mod settle;

pub use contact_graph::{ContactGraph, PairContact};
pub use load::{load, load_str, load_str_for_robot, read_scene_file, MAX_SCENE_BYTES};
/// The table belongs to the robot's workspace; scenes name it too.
pub use crate::robot::workspace::Table;

use crate::geometry::Solid;
use crate::math::Pose;
use std::path::PathBuf;
use std::sync::Arc;

/// Length unit of a scene file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Metres (the default).
    M,
    /// Millimetres.
    Mm,
    /// Centimetres (common in CAD datasets).
    Cm,
}

impl Units {
    /// Metres per scene unit.
    pub fn to_metres(self) -> f64 {
        match self {
            Units::M => 1.0,
            Units::Mm => 1e-3,
            Units::Cm => 1e-2,
        }
    }
}

/// Where a part's geometry came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum PartSource {
    /// A polycube: cube edge (m) and cells.
    Polycube { cube: f64, cells: Vec<[i64; 3]> },
    /// A mesh file, as given in the scene (relative to the scene file).
    Mesh { path: String },
}

/// One part, validated. Poses are world poses of the part frame.
#[derive(Debug, Clone)]
pub struct Part {
    /// Unique name.
    pub name: String,
    /// Geometry in the part frame (shared between identical parts).
    pub solid: Arc<Solid>,
    /// Where the geometry came from.
    pub source: PartSource,
    /// Pose in the finished assembly (assembly pose * part pose).
    pub goal: Pose,
    /// Waiting pose on the table before it is picked (a fixed part's is its goal).
    pub start: Pose,
    /// True when `start` was laid out automatically.
    pub start_is_auto: bool,
    /// Held by a fixture at its goal on the table (`fixed = true`): never
    /// grasped or moved, placed before every other part, an obstacle from
    /// the start.
    pub fixed: bool,
    /// kg/m^3.
    pub density: f64,
    /// kg.
    pub mass: f64,
    /// Display colour, "#rrggbb".
    pub color: String,
}

/// The robot a scene names: a model file (None = the bundled robot) and its base pose.
#[derive(Debug, Clone)]
pub struct RobotRef {
    /// Path of the robot.toml, resolved against the scene's folder.
    pub model: Option<PathBuf>,
    /// Base pose in world.
    pub base: Pose,
    /// The hand the scene asks for instead of the robot's own.
    pub gripper: Option<GripperChoice>,
}

/// `robot.gripper`: a bundled gripper's name, or a gripper file.
#[derive(Debug, Clone, PartialEq)]
pub enum GripperChoice {
    /// A name such as "robotiq_2f140" (checked when the gripper is loaded).
    Bundled(String),
    /// A gripper TOML, resolved against the scene's folder.
    File(PathBuf),
}

/// Planner parameters from `[planner]`, converted to metres and radians.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlannerParams {
    /// Coulomb friction coefficient of the fingers on parts (default 0.5).
    pub friction: f64,
    /// Hand poses about each grasp axis (default 8: 45 degree steps).
    pub grasp_rotations: u32,
    /// Distance along n_o where an insertion starts, m (default 0.05).
    pub starting_offset: f64,
    /// Gap below which two surfaces touch, m (default 0.0005).
    pub contact_tolerance: f64,
    /// Surface samples per cm^2 for antipodal grasp sampling (default 0.7).
    pub grasp_sample_density: f64,
    /// Largest angle of a supporting contact normal from vertical, radians (default 30 degrees).
    #[serde(rename = "support_angle_rad")]
    pub support_angle: f64,
    /// Farthest a part the CAD leaves floating is moved to its rest, m
    /// (default 5 mm; 0: never; [`settle`]).
    #[serde(rename = "settle_limit_m")]
    pub settle_limit: f64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            friction: 0.5,
            grasp_rotations: 8,
            starting_offset: 0.05,
            contact_tolerance: 0.0005,
            grasp_sample_density: 0.7,
            support_angle: 30f64.to_radians(),
            settle_limit: settle::DEFAULT_SETTLE_LIMIT,
        }
    }
}

/// A validated scene: every length in metres, every pose a world pose.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The scene file.
    pub path: PathBuf,
    /// Short id used in output names.
    pub name: String,
    /// What the scene shows.
    pub description: String,
    /// Units of the file (already converted).
    pub units: Units,
    /// The robot.
    pub robot: RobotRef,
    /// The table.
    pub table: Table,
    /// Pose of the assembly frame in world.
    pub assembly: Pose,
    /// Parts, in file order.
    pub parts: Vec<Part>,
    /// Planner parameters.
    pub planner: PlannerParams,
    /// Things that are legal but suspicious.
    pub warnings: Vec<String>,
    /// The parts moved from their CAD poses to where they rest (their
    /// `goal` is the rest; [`settle`]).
    pub settled: Vec<settle::Settlement>,
}

impl Scene {
    /// The index of the part called `name`.
    pub fn part_index(&self, name: &str) -> Option<usize> {
        self.parts.iter().position(|p| p.name == name)
    }

    /// The indices of the fixed parts, in scene order: the initial
    /// sub-assembly every order starts with.
    pub fn fixed_parts(&self) -> Vec<usize> {
        (0..self.parts.len()).filter(|&i| self.parts[i].fixed).collect()
    }
}
