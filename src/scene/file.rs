//! The scene file as written (`schema = "kumitate.scene/1"`, SPEC section 1):
//! plain serde structs, unknown keys rejected. Values are in the file's units
//! and degrees; [`super::load`] converts and validates them.

use serde::Deserialize;

/// The schema string every scene file must carry.
pub const SCENE_SCHEMA: &str = "kumitate.scene/1";

/// The top level of a scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub schema: String,
    pub name: String,
    #[serde(default)]
    pub description: Option<String>,
    /// "m" (default), "cm" or "mm".
    #[serde(default)]
    pub units: Option<String>,
    #[serde(default)]
    pub robot: Option<RobotSection>,
    #[serde(default)]
    pub table: Option<TableSection>,
    #[serde(default)]
    pub assembly: Option<AssemblySection>,
    #[serde(default, rename = "part")]
    pub parts: Vec<PartSection>,
    #[serde(default)]
    pub planner: Option<PlannerSection>,
}

/// `{ xyz = [..], rpy = [..] }` or `{ xyz = [..], quat = [w, x, y, z] }`; angles in degrees.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSection {
    #[serde(default)]
    pub xyz: Option<[f64; 3]>,
    #[serde(default)]
    pub rpy: Option<[f64; 3]>,
    #[serde(default)]
    pub quat: Option<[f64; 4]>,
}

/// `[robot]`: which robot model and where its base stands.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    #[serde(default)]
    pub model: Option<String>,
    #[serde(default)]
    pub gripper: Option<String>,
    #[serde(default)]
    pub pose: Option<PoseSection>,
}

/// `[table]`: the horizontal table surface.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSection {
    #[serde(default)]
    pub height: Option<f64>,
    #[serde(default)]
    pub center: Option<[f64; 2]>,
    #[serde(default)]
    pub size: Option<[f64; 2]>,
}

/// `[assembly]`: the frame the parts' poses are given in.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssemblySection {
    #[serde(default)]
    pub pose: Option<PoseSection>,
}

/// `{ cube = 30.0, cells = [[0,0,0], ...] }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolycubeSection {
    pub cube: f64,
    pub cells: Vec<[i64; 3]>,
}

/// One `[[part]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSection {
    pub name: String,
    #[serde(default)]
    pub polycube: Option<PolycubeSection>,
    #[serde(default)]
    pub mesh: Option<String>,
    #[serde(default)]
    pub pose: Option<PoseSection>,
    /// kg/m^3.
    #[serde(default)]
    pub density: Option<f64>,
    /// kg.
    #[serde(default)]
    pub mass: Option<f64>,
    #[serde(default)]
    pub start: Option<PoseSection>,
    /// Held by a fixture at its goal on the table: never grasped or moved.
    #[serde(default)]
    pub fixed: Option<bool>,
    #[serde(default)]
    pub color: Option<String>,
}

/// `[planner]`: every key optional, defaults in [`super::PlannerParams`].
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSection {
    #[serde(default)]
    pub friction: Option<f64>,
    #[serde(default)]
    pub grasp_rotations: Option<i64>,
    #[serde(default)]
    pub starting_offset: Option<f64>,
    #[serde(default)]
    pub contact_tolerance: Option<f64>,
    /// Surface samples per cm^2 for antipodal grasp sampling.
    #[serde(default)]
    pub grasp_sample_density: Option<f64>,
    /// Degrees from vertical within which a contact normal supports a part.
    #[serde(default)]
    pub support_angle: Option<f64>,
    /// Farthest (scene units) a floating part is moved to its rest; 0: never.
    #[serde(default)]
    pub settle_limit: Option<f64>,
}
