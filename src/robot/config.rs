//! robot.toml: a robot's URDF, arm groups, TCPs, grippers, home
//! configuration, acceleration limit, self-collision exceptions and default
//! workspace. The bundled robot is robots/nextage/robot.toml.

use super::arm::Arm;
use super::collision::RobotCollision;
use super::model::KinematicModel;
use crate::error::{Error, Result};
use crate::math::Pose;
use super::srdf::Description;
use super::workspace::Workspace;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    /// Default: the SRDF's robot name.
    #[serde(default)]
    name: Option<String>,
    /// Default with `srdf`: the SRDF's file name with .urdf.
    #[serde(default)]
    urdf: Option<String>,
    /// An SRDF instead of groups, tcp, grippers, home and self_collision.
    #[serde(default)]
    srdf: Option<String>,
    /// With `srdf`: kumitate's arm name -> SRDF group (default: the same name).
    #[serde(default)]
    arms: BTreeMap<String, String>,
    /// With `srdf`: the group_state(s) of the home configuration (default "home").
    #[serde(default)]
    home_state: Option<String>,
    #[serde(default)]
    groups: BTreeMap<String, Vec<String>>,
    #[serde(default)]
    tcp: BTreeMap<String, TcpSection>,
    #[serde(default)]
    grippers: BTreeMap<String, GripperSection>,
    #[serde(default)]
    home: BTreeMap<String, f64>,
    #[serde(default)]
    acceleration: Option<AccelerationSection>,
    #[serde(default)]
    self_collision: Option<SelfCollisionSection>,
    /// Parsed by [`super::workspace::from_robot_toml`].
    #[allow(dead_code)]
    #[serde(default)]
    workspace: Option<toml::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TcpSection {
    link: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GripperSection {
    joints: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AccelerationSection {
    default: f64,
    #[serde(default)]
    joints: BTreeMap<String, f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SelfCollisionSection {
    #[serde(default)]
    skip: Vec<[String; 2]>,
}

/// A loaded robot: model, groups, collision model and defaults. Immutable.
pub struct Robot {
    /// Name.
    pub name: String,
    /// The robot.toml it came from.
    pub path: PathBuf,
    /// The SRDF that robot.toml names, if any (groups, TCPs, hands, home and
    /// skipped pairs came from it).
    pub srdf: Option<PathBuf>,
    /// The kinematic model.
    pub model: KinematicModel,
    /// Arm groups by name, in name order.
    pub arms: Vec<Arm>,
    /// Gripper finger joints per group name.
    pub grippers: BTreeMap<String, Vec<String>>,
    /// Home configuration (all movable joints, model order).
    pub home: Vec<f64>,
    /// Acceleration limit per movable joint, rad/s^2 or m/s^2.
    pub acceleration: Vec<f64>,
    /// Self-collision model.
    pub collision: RobotCollision,
    /// Link pairs the self-collision check skips besides adjacent links (robot.toml).
    pub self_collision_skip: Vec<(String, String)>,
    /// The default workspace (robot base frame = world).
    pub workspace: Workspace,
}

/// Every joint of an arm group needs a positive velocity limit: timing a
/// move divides by it (a URDF may omit the limit of a continuous joint).
fn check_velocity_limits(model: &KinematicModel, arm: &Arm) -> Result<(), String> {
    for &j in &arm.joints {
        let joint = &model.joints[j];
        if !(joint.velocity > 0.0) {
            return Err(format!("joint \"{}\" needs a positive velocity limit (<limit velocity=\"...\"> in the URDF), got {}", joint.name, joint.velocity));
        }
    }
    Ok(())
}

/// The arm groups kumitate can drive: a dual-arm robot's left and right arms
/// (trajectory.csv's left_gripper and right_gripper columns, the simulated
/// hands), each hand a parallel-jaw gripper of two finger joints.
pub const ARM_NAMES: [&str; 2] = ["left", "right"];

/// Fingers per hand (a parallel-jaw gripper: one joint per finger).
pub const FINGERS_PER_HAND: usize = 2;

/// Checks the hands of a robot.toml's description (its arm names are checked
/// as it is read): (field, reason) on failure.
fn check_hands(d: &Description) -> std::result::Result<(), (String, String)> {
    for (name, joints) in &d.grippers {
        if !d.arms.contains_key(name) {
            return Err((format!("grippers.{name}"), format!("no arm group is called \"{name}\"")));
        }
        if joints.len() != FINGERS_PER_HAND {
            return Err((format!("grippers.{name}.joints"), format!("a parallel-jaw hand has {FINGERS_PER_HAND} finger joints, got {} ({})", joints.len(), joints.join(", "))));
        }
    }
    Ok(())
}

/// A robot.toml without `srdf`: its groups, TCPs, grippers, home and
/// self-collision exceptions.
fn toml_description(f: &RobotFile) -> std::result::Result<Description, (String, String)> {
    if let Some(field) = [("arms", !f.arms.is_empty()), ("home_state", f.home_state.is_some())].iter().find(|(_, given)| *given).map(|(n, _)| n) {
        return Err((field.to_string(), "only with srdf = \"...\" (it names SRDF groups and states)".into()));
    }
    if f.groups.is_empty() {
        return Err(("groups".into(), format!("missing: give the arm groups ({}) here or an SRDF (srdf = \"robot.srdf\")", ARM_NAMES.join(", "))));
    }
    let mut arms = BTreeMap::new();
    for (name, joints) in &f.groups {
        if !ARM_NAMES.contains(&name.as_str()) {
            return Err((format!("groups.{name}"), format!("kumitate drives dual-arm robots whose arm groups are called {}: rename the group", ARM_NAMES.join(" and "))));
        }
        let tcp = f.tcp.get(name).ok_or_else(|| (format!("tcp.{name}"), "every group needs a TCP".to_string()))?;
        arms.insert(name.clone(), (joints.clone(), tcp.link.clone()));
    }
    let skip = f.self_collision.as_ref().map(|s| s.skip.iter().map(|[a, b]| (a.clone(), b.clone())).collect()).unwrap_or_default();
    Ok(Description { arms, grippers: f.grippers.iter().map(|(k, v)| (k.clone(), v.joints.clone())).collect(), home: f.home.clone(), skip })
}

/// A robot.toml with `srdf`: the fields the SRDF replaces must be absent.
fn check_no_srdf_duplicates(f: &RobotFile) -> std::result::Result<(), (String, String)> {
    let given = [("groups", !f.groups.is_empty()), ("tcp", !f.tcp.is_empty()), ("grippers", !f.grippers.is_empty()), ("home", !f.home.is_empty()), ("self_collision", f.self_collision.is_some())];
    match given.iter().find(|(_, g)| *g) {
        Some((field, _)) => Err((field.to_string(), "the SRDF gives this (groups, end effectors, group_state, disable_collisions): remove it, or remove srdf".into())),
        None => Ok(()),
    }
}

/// The URDF model and the description of a robot.toml, from its own
/// sections or from its SRDF; also the robot's name.
fn read_description(path: &Path, f: &RobotFile) -> Result<(KinematicModel, Description, String)> {
    let err = |field: &str, reason: String| Error::input(path, field, reason);
    let folder = path.parent().unwrap_or(Path::new("."));
    let Some(srdf_name) = &f.srdf else {
        let urdf = f.urdf.as_ref().ok_or_else(|| err("urdf", "missing: the robot's URDF file".into()))?;
        let name = f.name.clone().ok_or_else(|| err("name", "missing: the robot's name".into()))?;
        let model = KinematicModel::from_urdf_file(&folder.join(urdf))?;
        let d = toml_description(f).map_err(|(field, r)| err(&field, r))?;
        check_hands(&d).map_err(|(field, r)| err(&field, r))?;
        return Ok((model, d, name));
    };
    check_no_srdf_duplicates(f).map_err(|(field, r)| err(&field, r))?;
    let srdf_path = folder.join(srdf_name);
    let urdf_path = match &f.urdf {
        Some(u) => folder.join(u),
        None => srdf_path.with_extension("urdf"),
    };
    let model = KinematicModel::from_urdf_file(&urdf_path)?;
    let text = super::bundled::read_robot_file(&srdf_path).map_err(|e| Error::io(&srdf_path, e))?;
    let srdf = super::srdf::parse(&text).map_err(|(element, r)| Error::input(&srdf_path, element, r))?;
    let mut arms: BTreeMap<String, String> = ARM_NAMES.iter().map(|a| (a.to_string(), a.to_string())).collect();
    for (arm, group) in &f.arms {
        if !ARM_NAMES.contains(&arm.as_str()) {
            return Err(err(&format!("arms.{arm}"), format!("kumitate's arms are called {}", ARM_NAMES.join(" and "))));
        }
        arms.insert(arm.clone(), group.clone());
    }
    for (arm, group) in &arms {
        if !srdf.groups.contains_key(group) {
            let field = if f.arms.contains_key(arm) { format!("arms.{arm}") } else { "srdf".to_string() };
            return Err(err(&field, format!("{} has no group \"{group}\": kumitate drives two arm groups, {} (name the SRDF groups so, or map them: arms = {{ left = \"left_arm\", right = \"right_arm\" }})", srdf_path.display(), ARM_NAMES.join(" and "))));
        }
    }
    let d = srdf.resolve(&model, &arms, f.home_state.as_deref().unwrap_or("home")).map_err(|(element, r)| Error::input(&srdf_path, element, r))?;
    Ok((model, d, f.name.clone().unwrap_or_else(|| srdf.robot_name.clone())))
}

/// The home configuration (every movable joint, model order; 0 where not given).
fn home_configuration(model: &KinematicModel, home: &BTreeMap<String, f64>) -> std::result::Result<Vec<f64>, String> {
    let mut q = vec![0.0; model.dof()];
    for (joint, value) in home {
        let j = model.joint(joint).ok_or_else(|| format!("joint \"{joint}\" does not exist"))?;
        let Some(i) = model.joints[j].q_index else { return Err(format!("joint \"{joint}\" is fixed")) };
        let (lo, hi) = (model.joints[j].lower, model.joints[j].upper);
        if !(value.is_finite() && *value >= lo - 1e-9 && *value <= hi + 1e-9) {
            return Err(format!("{joint} = {value} is outside its limits [{lo}, {hi}]"));
        }
        q[i] = *value;
    }
    for &j in &model.movable {
        let joint = &model.joints[j];
        let value = joint.q_index.map(|i| q[i]).unwrap_or(0.0);
        if !home.contains_key(&joint.name) && !(value >= joint.lower && value <= joint.upper) {
            return Err(format!("joint \"{}\" has no home value and 0 is outside its limits [{}, {}]", joint.name, joint.lower, joint.upper));
        }
    }
    Ok(q)
}

/// Acceleration limits per movable joint (default 3.0 rad/s^2 or m/s^2).
fn accelerations(model: &KinematicModel, a: Option<&AccelerationSection>) -> std::result::Result<Vec<f64>, (String, String)> {
    let Some(a) = a else { return Ok(vec![3.0; model.dof()]) };
    let mut v = vec![a.default; model.dof()];
    for (joint, value) in &a.joints {
        let j = model.joint(joint).and_then(|j| model.joints[j].q_index).ok_or_else(|| ("acceleration.joints".to_string(), format!("\"{joint}\" is not a movable joint")))?;
        v[j] = *value;
    }
    if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(("acceleration".into(), "limits must be positive".into()));
    }
    Ok(v)
}

impl Robot {
    /// The bundled dual-arm robot (robots/nextage/robot.toml, compiled in:
    /// a pseudo path that [`Robot::load`] reads from memory).
    pub fn bundled_path() -> PathBuf {
        super::bundled::bundled_robot_toml()
    }

    /// Loads a robot.toml, its URDF and, when it names one, its SRDF.
    pub fn load(path: &Path) -> Result<Robot> {
        let text = super::bundled::read_robot_file(path).map_err(|e| Error::io(path, e))?;
        let f: RobotFile = toml::from_str(&text).map_err(|e| Error::input(path, "robot.toml", e.message().trim()))?;
        let (model, d, name) = read_description(path, &f)?;
        // Errors about the SRDF's content name the SRDF; the rest name robot.toml.
        let source = f.srdf.as_ref().map(|s| path.parent().unwrap_or(Path::new(".")).join(s)).unwrap_or_else(|| path.to_path_buf());
        let err = |field: &str, reason: String| Error::input(&source, field, reason);
        let srdf = f.srdf.is_some();
        let mut arms = Vec::new();
        for (arm_name, (joints, tcp)) in &d.arms {
            let field = if srdf { format!("group of arm \"{arm_name}\"") } else { format!("groups.{arm_name}") };
            let arm = Arm::new(&model, arm_name, joints, tcp).map_err(|r| err(&field, r))?;
            check_velocity_limits(&model, &arm).map_err(|r| err(&field, r))?;
            arms.push(arm);
        }
        for (name, joints) in &d.grippers {
            if let Some(j) = joints.iter().find(|j| model.joint(j).is_none()) {
                let field = if srdf { format!("end_effector of arm \"{name}\"") } else { format!("grippers.{name}") };
                return Err(err(&field, format!("joint \"{j}\" does not exist")));
            }
        }
        let home = home_configuration(&model, &d.home).map_err(|r| err(if srdf { "group_state" } else { "home" }, r))?;
        let acceleration = accelerations(&model, f.acceleration.as_ref()).map_err(|(field, r)| Error::input(path, field, r))?;
        let collision = RobotCollision::new(&model, &d.skip).map_err(|r| err(if srdf { "disable_collisions" } else { "self_collision" }, r))?;
        let workspace = super::workspace::from_robot_toml(path).map_err(|r| Error::input(path, "workspace", r))?;
        let srdf = srdf.then(|| source.clone());
        Ok(Robot { name, path: path.to_path_buf(), srdf, model, arms, grippers: d.grippers, home, acceleration, collision, self_collision_skip: d.skip, workspace })
    }

    /// The arm called `name`.
    pub fn arm(&self, name: &str) -> Option<&Arm> {
        self.arms.iter().find(|a| a.name == name)
    }

    /// World poses of every link at `q` (base at `base`).
    pub fn link_poses(&self, base: &Pose, q: &[f64]) -> Vec<Pose> {
        let mut out = vec![Pose::identity(); self.model.links.len()];
        self.model.link_poses(q, &mut out);
        out.iter_mut().for_each(|p| *p = base * *p);
        out
    }
}
