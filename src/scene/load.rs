//! Loading and validating a scene file. Every error names the file, the field
//! (a dotted path like `part[1].density`) and the reason.

use super::file::{PartSection, PoseSection, SceneFile, SCENE_SCHEMA};
use super::{layout, GripperChoice, Part, PartSource, PlannerParams, RobotRef, Scene, Table, Units};
use crate::robot::workspace;
use crate::error::{Error, Result};
use crate::geometry::interference::deepest_penetration;
use crate::geometry::io::read_mesh;
use crate::geometry::orthogonal::OrthogonalSolid;
use crate::geometry::Solid;
use crate::math::{na, pose_from_xyz_rpy, readable, Pose, Rotation};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Most cubes the bounding grid of a polycube's cells may hold: cells far
/// apart would otherwise allocate a grid of billions of cubes.
const MAX_POLYCUBE_GRID: u128 = 1_000_000;

/// Lightest part, kg (1 microgram), and smallest principal moment of inertia,
/// kg m^2 (twice MuJoCo's floor, mjMINVAL = 1e-15, which it refuses below;
/// a 0.5 mm plastic cube has 3.6e-15).
const MIN_PART_MASS: f64 = 1e-9;
const MIN_PART_INERTIA: f64 = 2e-15;

/// Densest part accepted, kg/m^3 (a mass for its volume that no material has).
const MAX_DENSITY: f64 = 1e5;

/// Largest magnitude of a polycube cell coordinate: the solid's arithmetic
/// (cell + 1, cell * cube) stays exact far inside i64 and f64.
const MAX_CELL_COORDINATE: i64 = 1_000_000;

/// Largest `planner.contact_tolerance`, m.
const MAX_CONTACT_TOLERANCE: f64 = 0.010;

/// Smallest and largest part (the longest side of its bounding box, m). A part
/// outside these is a unit mistake, not a part: an error. (Within them, parts
/// smaller than 2 mm or larger than 5 m only give a warning.)
const PART_SIZE_LIMITS: (f64, f64) = (1e-6, 1e3);

/// Most grasp samples per cm^2 of surface a scene may ask for.
const MAX_GRASP_SAMPLE_DENSITY: f64 = 100.0;

/// Default part colours (ColorBrewer Dark2), cycled in file order.
const PALETTE: [&str; 8] = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666"];

/// Largest scene file, bytes. Scenes are short TOML files (meshes are files
/// of their own): a larger file is not read, nor waited for.
pub const MAX_SCENE_BYTES: u64 = crate::output::limits::TEXT;

/// Loads and validates the scene file at `path`.
pub fn load(path: &Path) -> Result<Scene> {
    load_str(&read_scene_file(path)?, path)
}

/// The text of the scene file at `path`, unparsed: a regular file of at most
/// [`MAX_SCENE_BYTES`] bytes of UTF-8 text.
pub fn read_scene_file(path: &Path) -> Result<String> {
    let bytes = crate::output::read_at_most(path, MAX_SCENE_BYTES).map_err(|e| Error::io(path, e))?;
    let bytes = bytes.ok_or_else(|| Error::input(path, "file", format!("larger than {} MiB: not a scene file", MAX_SCENE_BYTES >> 20)))?;
    String::from_utf8(bytes).map_err(|_| Error::input(path, "file", "not UTF-8 text: not a scene file"))
}

/// Loads a scene from its text; `path` names the file in errors and anchors relative paths.
pub fn load_str(text: &str, path: &Path) -> Result<Scene> {
    load_str_for_robot(text, path, None)
}

/// [`load_str`] for the robot.toml `robot` instead of the scene's `[robot]
/// model` (its workspace gives the default table and assembly pose);
/// `None` is the scene's own.
pub fn load_str_for_robot(text: &str, path: &Path, robot: Option<&Path>) -> Result<Scene> {
    check_is_a_scene(text, path)?;
    let file: SceneFile = toml::from_str(text).map_err(|e| toml_error(path, text, &e))?;
    Loader { path, base: path.parent().unwrap_or(Path::new(".")).to_path_buf(), units: Units::M, robot: robot.map(Path::to_path_buf) }.scene(file)
}

/// Refuses a file that is not a scene before any error quotes it. The scene
/// file may be named by a hand-edited plan.json, so it can be any file on the
/// machine: until its `schema` says it is a scene, an error gives at most a
/// line number, never a line, key or value of it. A scene with a syntax
/// error (its schema line present) goes on, and its error quotes the line.
fn check_is_a_scene(text: &str, path: &Path) -> Result<()> {
    /// The one key looked at; every other key is ignored here.
    #[derive(serde::Deserialize)]
    struct Probe {
        schema: Option<toml::Value>,
    }
    let not_a_scene = |field: String, why: &str| Error::input(path, field, format!("not a kumitate scene: {why} (a scene starts with schema = \"{SCENE_SCHEMA}\")"));
    match toml::from_str::<Probe>(text) {
        Ok(Probe { schema: Some(toml::Value::String(s)) }) if s == SCENE_SCHEMA => Ok(()),
        // Another kumitate schema (a newer scene, a plan) is named: that is no secret.
        Ok(Probe { schema: Some(toml::Value::String(s)) }) if s.starts_with("kumitate.") && s.len() < 40 => Err(Error::input(path, "schema", format!("expected \"{SCENE_SCHEMA}\", got \"{s}\""))),
        Ok(Probe { schema: Some(_) }) => Err(not_a_scene("schema".into(), "its schema is another")),
        Ok(Probe { schema: None }) => Err(not_a_scene("schema".into(), "it has no schema key")),
        Err(_) if has_schema_line(text) => Ok(()),
        Err(e) => {
            let field = e.span().map(|s| format!("line {}", text[..s.start.min(text.len())].matches('\n').count() + 1)).unwrap_or_else(|| "file".into());
            Err(not_a_scene(field, "not TOML, and no schema line"))
        }
    }
}

/// Whether some line of `text` sets the scene schema (`schema = "kumitate.scene/1"`).
fn has_schema_line(text: &str) -> bool {
    text.lines().any(|line| {
        let line = line.trim_start();
        line.strip_prefix("schema").is_some_and(|rest| rest.trim_start().starts_with('=') && rest.contains(SCENE_SCHEMA))
    })
}

fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> Error {
    let field = match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            let source_line = text.lines().nth(line - 1).unwrap_or("").trim();
            format!("line {line} (`{source_line}`)")
        }
        None => "file".to_string(),
    };
    Error::input(path, field, e.message().trim())
}

struct Loader<'a> {
    path: &'a Path,
    base: PathBuf,
    units: Units,
    /// The robot.toml chosen instead of the scene's `[robot] model`.
    robot: Option<PathBuf>,
}

impl Loader<'_> {
    fn err(&self, field: impl Into<String>, reason: impl Into<String>) -> Error {
        Error::input(self.path, field, reason)
    }

    fn finite(&self, field: &str, values: &[f64]) -> Result<()> {
        match values.iter().find(|v| !v.is_finite()) {
            Some(v) => Err(self.err(field, format!("{v} is not a finite number"))),
            None => Ok(()),
        }
    }

    fn length(&self, field: &str, value: f64) -> Result<f64> {
        self.finite(field, &[value])?;
        Ok(value * self.units.to_metres())
    }

    fn positive(&self, field: &str, value: f64) -> Result<f64> {
        self.finite(field, &[value])?;
        if value <= 0.0 {
            return Err(self.err(field, format!("must be positive, got {}", readable(value))));
        }
        Ok(value)
    }

    fn pose(&self, field: &str, pose: &PoseSection) -> Result<Pose> {
        let xyz = pose.xyz.unwrap_or([0.0; 3]);
        self.finite(&format!("{field}.xyz"), &xyz)?;
        let xyz = xyz.map(|v| v * self.units.to_metres());
        let rotation = match (pose.rpy, pose.quat) {
            (Some(_), Some(_)) => return Err(self.err(field, "give either rpy or quat, not both")),
            (Some(rpy), None) => {
                self.finite(&format!("{field}.rpy"), &rpy)?;
                return Ok(pose_from_xyz_rpy(xyz, rpy.map(f64::to_radians)));
            }
            (None, Some(q)) => {
                self.finite(&format!("{field}.quat"), &q)?;
                let quaternion = na::Quaternion::new(q[0], q[1], q[2], q[3]);
                let norm = quaternion.norm();
                if (norm - 1.0).abs() > 1e-3 {
                    return Err(self.err(format!("{field}.quat"), format!("must be a unit quaternion [w, x, y, z], its norm is {norm}")));
                }
                Rotation::from_quaternion(quaternion)
            }
            (None, None) => Rotation::identity(),
        };
        Ok(Pose::from_parts(na::Translation3::new(xyz[0], xyz[1], xyz[2]), rotation))
    }

    fn scene(mut self, file: SceneFile) -> Result<Scene> {
        if file.schema != SCENE_SCHEMA {
            // Not reached through load_str (check_is_a_scene refuses it first).
            return Err(self.err("schema", format!("expected \"{SCENE_SCHEMA}\"")));
        }
        if !valid_name(&file.name) {
            return Err(self.err("name", format!("\"{}\" must be non-empty and use only A-Z a-z 0-9 _ -", file.name)));
        }
        self.units = match file.units.as_deref() {
            None | Some("m") => Units::M,
            Some("mm") => Units::Mm,
            Some("cm") => Units::Cm,
            Some(other) => return Err(self.err("units", format!("unknown unit \"{other}\": use \"m\", \"cm\" or \"mm\""))),
        };
        let planner = self.planner(&file)?;
        let robot = self.robot(&file)?;
        let mut warnings = Vec::new();
        let robot_toml = robot.model.clone().unwrap_or_else(crate::robot::bundled::bundled_robot_toml);
        let defaults = match workspace::from_robot_toml(&robot_toml) {
            Ok(w) => w,
            Err(reason) if robot.model.is_some() => return Err(self.err("robot.model", reason)),
            Err(reason) => {
                warnings.push(format!("the bundled robot's workspace is unavailable ({reason}); using the built-in workspace"));
                workspace::builtin()
            }
        };
        let table = self.table(&file, defaults.table)?;
        let assembly = match file.assembly.as_ref().and_then(|a| a.pose.as_ref()) {
            Some(p) => self.pose("assembly.pose", p)?,
            None => defaults.assembly,
        };
        if file.parts.is_empty() {
            return Err(self.err("part", "the scene has no [[part]]"));
        }
        let mut parts = Vec::new();
        let mut seen: HashMap<&str, usize> = HashMap::new();
        let mut solids: HashMap<String, Arc<Solid>> = HashMap::new();
        for (i, section) in file.parts.iter().enumerate() {
            if let Some(first) = seen.insert(section.name.as_str(), i) {
                return Err(self.err(format!("part[{i}].name"), format!("\"{}\" is also the name of part[{first}]", section.name)));
            }
            parts.push(self.part(i, section, &assembly, planner.contact_tolerance, &mut solids)?);
        }
        let mut scene = Scene {
            path: self.path.to_path_buf(),
            name: file.name,
            description: file.description.unwrap_or_default(),
            units: self.units,
            robot,
            table,
            assembly,
            parts,
            planner,
            warnings: Vec::new(),
            settled: Vec::new(),
        };
        self.check_interference(&scene)?;
        let mut unit_warnings = Vec::new();
        self.check_units(&scene, &mut unit_warnings);
        self.check_start_poses(&scene).map_err(|e| match e {
            // A part that cannot wait on the table is most often a unit mistake: say so.
            Error::Input { file, field, reason } if !unit_warnings.is_empty() => Error::Input { file, field, reason: format!("{reason} ({})", unit_warnings.join("; ")) },
            other => other,
        })?;
        warnings.extend(unit_warnings.iter().cloned());
        let graph = super::ContactGraph::build(&scene);
        self.check_fixed_parts(&scene, &graph)?;
        let limit = scene.planner.settle_limit;
        scene.settled = super::settle::settle(&mut scene, &graph, limit);
        for s in &scene.settled {
            let [x, y, z] = s.direction;
            warnings.push(format!(
                "part \"{}\" does not rest where the file puts it: it is moved {:.2} mm along ({x:.2}, {y:.2}, {z:.2}) onto {}, where it is stable, and planned there (planner.settle_limit, {:.2} mm, bounds the move; 0 turns it off)",
                s.part,
                s.distance * 1e3,
                s.onto.join(", "),
                scene.planner.settle_limit * 1e3
            ));
        }
        for (i, part) in scene.parts.iter().enumerate() {
            if graph.touches_nothing(i) {
                warnings.push(format!("part \"{}\" touches neither the table nor another part in the assembly", part.name));
            }
        }
        let layout_warnings = layout::assign_start_poses(&mut scene).map_err(|reason| {
            // A part too large for the table is most often a unit mistake: say so.
            let reason = if unit_warnings.is_empty() { reason } else { format!("{reason} ({})", unit_warnings.join("; ")) };
            self.err("part.start", reason)
        })?;
        warnings.extend(layout_warnings);
        scene.warnings = warnings;
        Ok(scene)
    }

    /// A given start pose must rest stably on the table, within its edges, clear
    /// of the assembly and of the other given start poses.
    fn check_start_poses(&self, scene: &Scene) -> Result<()> {
        let tolerance = scene.planner.contact_tolerance;
        let table = &scene.table;
        let placed: Vec<(usize, &Part)> = scene.parts.iter().enumerate().filter(|(_, p)| !p.start_is_auto && !p.fixed).collect();
        for &(i, part) in &placed {
            let field = format!("part[{i}].start");
            let world: Vec<_> = part.solid.surface.vertices.iter().map(|v| part.start * v).collect();
            let lowest = world.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
            let mm = |m: f64| m * 1e3;
            if lowest < table.height - tolerance {
                return Err(self.err(field, format!("part \"{}\" waits {:.2} mm inside the table (its lowest point at z = {:.2} mm, the table top at {:.2} mm)", part.name, mm(table.height - lowest), mm(lowest), mm(table.height))));
            }
            if lowest > table.height + tolerance {
                return Err(self.err(field, format!("part \"{}\" waits {:.2} mm above the table: a waiting part must rest on it", part.name, mm(lowest - table.height))));
            }
            let feet: Vec<[f64; 2]> = world.iter().filter(|v| v.z <= table.height + tolerance).map(|v| [v.x, v.y]).collect();
            let com = part.start * part.solid.unit_mass.center_of_mass;
            let hull = crate::geometry::planar::convex_hull_2d(&feet);
            if hull.len() < 3 || crate::geometry::planar::signed_distance_inside(&hull, &[com.x, com.y]) <= 0.0 {
                return Err(self.err(field, format!("part \"{}\" would tip over in its start pose: its centre of mass is not above the face it stands on", part.name)));
            }
            if !world.iter().all(|v| table.contains_xy(v.x, v.y, 0.0)) {
                return Err(self.err(field, format!("part \"{}\" waits beyond the table's edge", part.name)));
            }
            let spacing = |a: &Part, b: &Part| (tolerance * 4.0).max(a.solid.aabb.extents().min().min(b.solid.aabb.extents().min()) / 15.0);
            for other in &scene.parts {
                if let Some(p) = deepest_penetration(&part.solid, &part.start, &other.solid, &other.goal, spacing(part, other)).filter(|p| p.depth > tolerance) {
                    return Err(self.err(field, format!("part \"{}\" waits inside the assembly: it overlaps \"{}\" there by {:.2} mm", part.name, other.name, mm(p.depth))));
                }
            }
            for &(_, other) in placed.iter().filter(|(j, _)| *j > i) {
                if let Some(p) = deepest_penetration(&part.solid, &part.start, &other.solid, &other.start, spacing(part, other)).filter(|p| p.depth > tolerance) {
                    return Err(self.err(field, format!("the start poses of \"{}\" and \"{}\" overlap by {:.2} mm", part.name, other.name, mm(p.depth))));
                }
            }
        }
        Ok(())
    }

    /// A fixed part is held by a fixture on the table: it must touch the table
    /// at its goal (a contact in the contact graph), and some part must be
    /// left to assemble.
    fn check_fixed_parts(&self, scene: &Scene, graph: &super::ContactGraph) -> Result<()> {
        for (i, part) in scene.parts.iter().enumerate().filter(|(_, p)| p.fixed) {
            if graph.with_table(i).is_empty() {
                let lowest = part.solid.surface.vertices.iter().map(|v| (part.goal * v).z).fold(f64::INFINITY, f64::min);
                let reason = format!(
                    "part \"{}\" is fixed but does not rest on the table in the assembly (its lowest point is {:.2} mm above the table top): a fixture holds a fixed part on the table",
                    part.name,
                    (lowest - scene.table.height) * 1e3
                );
                return Err(self.err(format!("part[{i}].fixed"), reason));
            }
        }
        if scene.parts.iter().all(|p| p.fixed) {
            return Err(self.err("part", "every part is fixed: there is nothing to assemble (at least one part must not be fixed)"));
        }
        Ok(())
    }

    fn planner(&self, file: &SceneFile) -> Result<PlannerParams> {
        let d = PlannerParams::default();
        let Some(p) = &file.planner else { return Ok(d) };
        let rotations = p.grasp_rotations.unwrap_or(d.grasp_rotations as i64);
        if !(1..=64).contains(&rotations) {
            return Err(self.err("planner.grasp_rotations", format!("must be between 1 and 64, got {rotations}")));
        }
        let support_angle = p.support_angle.map(|a| self.positive("planner.support_angle", a)).transpose()?;
        if support_angle.is_some_and(|a| a >= 90.0) {
            return Err(self.err("planner.support_angle", "must be below 90 degrees"));
        }
        Ok(PlannerParams {
            friction: p.friction.map(|f| self.positive("planner.friction", f)).transpose()?.unwrap_or(d.friction),
            grasp_rotations: rotations as u32,
            starting_offset: match p.starting_offset {
                Some(v) => self.length("planner.starting_offset", self.positive("planner.starting_offset", v)?)?,
                None => d.starting_offset,
            },
            contact_tolerance: match p.contact_tolerance {
                Some(v) => {
                    let t = self.length("planner.contact_tolerance", self.positive("planner.contact_tolerance", v)?)?;
                    // Beyond this, parts a finger's width apart would count as touching.
                    if t > MAX_CONTACT_TOLERANCE {
                        return Err(self.err("planner.contact_tolerance", format!("{} mm is more than the {} mm that still separates touching from apart", readable(t * 1e3), MAX_CONTACT_TOLERANCE * 1e3)));
                    }
                    t
                }
                None => d.contact_tolerance,
            },
            grasp_sample_density: p.grasp_sample_density.map(|v| self.sample_density(v)).transpose()?.unwrap_or(d.grasp_sample_density),
            support_angle: support_angle.map(f64::to_radians).unwrap_or(d.support_angle),
            settle_limit: match p.settle_limit {
                Some(v) if v == 0.0 => 0.0,
                Some(v) => self.length("planner.settle_limit", self.positive("planner.settle_limit", v)?)?,
                None => d.settle_limit,
            },
        })
    }

    /// `planner.grasp_sample_density`: positive and at most [`MAX_GRASP_SAMPLE_DENSITY`].
    fn sample_density(&self, value: f64) -> Result<f64> {
        let field = "planner.grasp_sample_density";
        let value = self.positive(field, value)?;
        if value > MAX_GRASP_SAMPLE_DENSITY {
            return Err(self.err(field, format!("must be at most {MAX_GRASP_SAMPLE_DENSITY} samples per cm^2, got {}", readable(value))));
        }
        Ok(value)
    }

    fn robot(&self, file: &SceneFile) -> Result<RobotRef> {
        let Some(r) = &file.robot else { return Ok(RobotRef { model: self.robot.clone(), base: Pose::identity(), gripper: None }) };
        // A name without a path separator or extension is a bundled robot's.
        let model = match &r.model {
            Some(m) => {
                let resolved = crate::robot::bundled::resolve_robot(m, &self.base).map_err(|reason| self.err("robot.model", reason))?;
                if !crate::robot::bundled::is_robot_name(m) && !resolved.is_file() {
                    return Err(self.err("robot.model", format!("{} does not exist", resolved.display())));
                }
                Some(resolved)
            }
            None => None,
        };
        let base = r.pose.as_ref().map(|p| self.pose("robot.pose", p)).transpose()?.unwrap_or_else(Pose::identity);
        // A name without a path separator or extension is a bundled gripper's.
        let gripper = match &r.gripper {
            Some(g) if g.ends_with(".toml") || g.contains('/') => {
                let resolved = self.base.join(g);
                if !resolved.is_file() {
                    return Err(self.err("robot.gripper", format!("{} does not exist", resolved.display())));
                }
                Some(GripperChoice::File(resolved))
            }
            Some(g) => Some(GripperChoice::Bundled(g.clone())),
            None => None,
        };
        // A robot chosen for the run (`--robot`) replaces the scene's own.
        Ok(RobotRef { model: self.robot.clone().or(model), base, gripper })
    }

    fn table(&self, file: &SceneFile, default: Table) -> Result<Table> {
        let Some(t) = &file.table else { return Ok(default) };
        let mut table = default;
        if let Some(h) = t.height {
            table.height = self.length("table.height", h)?;
        }
        if let Some(c) = t.center {
            table.center = [self.length("table.center", c[0])?, self.length("table.center", c[1])?];
        }
        if let Some(s) = t.size {
            table.size = [
                self.length("table.size", self.positive("table.size", s[0])?)?,
                self.length("table.size", self.positive("table.size", s[1])?)?,
            ];
        }
        Ok(table)
    }

    fn part(&self, i: usize, s: &PartSection, assembly: &Pose, tolerance: f64, solids: &mut HashMap<String, Arc<Solid>>) -> Result<Part> {
        let field = |name: &str| format!("part[{i}].{name}");
        if !valid_name(&s.name) {
            return Err(self.err(field("name"), format!("\"{}\" must be non-empty and use only A-Z a-z 0-9 _ -", s.name)));
        }
        let (source, key) = match (&s.polycube, &s.mesh) {
            (Some(_), Some(_)) => return Err(self.err(field("mesh"), "a part is either a polycube or a mesh, not both")),
            (None, None) => return Err(self.err(format!("part[{i}]"), "needs a polycube or a mesh")),
            (Some(p), None) => {
                let cube = self.length(&field("polycube.cube"), self.positive(&field("polycube.cube"), p.cube)?)?;
                if p.cells.is_empty() {
                    return Err(self.err(field("polycube.cells"), "has no cells"));
                }
                if let Some((k, c)) = p.cells.iter().enumerate().find(|(_, c)| c.iter().any(|v| v.unsigned_abs() > MAX_CELL_COORDINATE as u64)) {
                    return Err(self.err(field(&format!("polycube.cells[{k}]")), format!("{c:?} is out of range: every coordinate must lie within -{MAX_CELL_COORDINATE}..{MAX_CELL_COORDINATE}")));
                }
                let grid = polycube_grid(&p.cells);
                if grid.iter().product::<u128>() > MAX_POLYCUBE_GRID {
                    let reason = format!("the cells span a grid of {} x {} x {} cubes; at most {MAX_POLYCUBE_GRID} are supported", grid[0], grid[1], grid[2]);
                    return Err(self.err(field("polycube.cells"), reason));
                }
                let size = cube * grid.iter().copied().max().unwrap_or(1) as f64;
                self.part_size(size).map_err(|r| self.err(field("polycube.cube"), r))?;
                (PartSource::Polycube { cube, cells: p.cells.clone() }, format!("polycube {cube} {:?}", p.cells))
            }
            (None, Some(m)) if m.trim().is_empty() => return Err(self.err(field("mesh"), "the mesh path is empty: give the file of the part's mesh (.stl or .obj), relative to the scene file")),
            (None, Some(m)) => (PartSource::Mesh { path: m.clone() }, format!("mesh {m} {:?}", self.units)),
        };
        let solid = match solids.get(&key) {
            Some(solid) => solid.clone(),
            None => {
                let solid = Arc::new(self.solid(i, &source, tolerance)?);
                solids.insert(key, solid.clone());
                solid
            }
        };
        let (density, mass) = self.density_and_mass(i, s, &solid)?;
        let local = s.pose.as_ref().map(|p| self.pose(&field("pose"), p)).transpose()?.unwrap_or_else(Pose::identity);
        let fixed = s.fixed.unwrap_or(false);
        if fixed && s.start.is_some() {
            return Err(self.err(field("start"), format!("part \"{}\" is fixed (held by a fixture at its goal on the table, never moved), so it has no start pose: remove `start` or `fixed`", s.name)));
        }
        let start = s.start.as_ref().map(|p| self.pose(&field("start"), p)).transpose()?;
        let color = match &s.color {
            Some(c) if is_hex_color(c) => c.clone(),
            Some(c) => return Err(self.err(field("color"), format!("\"{c}\" is not a colour of the form \"#rrggbb\""))),
            None => PALETTE[i % PALETTE.len()].to_string(),
        };
        let goal = assembly * local;
        Ok(Part {
            name: s.name.clone(),
            solid,
            source,
            goal,
            // A fixed part waits nowhere: it is at its goal from the start.
            start_is_auto: start.is_none() && !fixed,
            start: if fixed { goal } else { start.unwrap_or_else(Pose::identity) },
            fixed,
            density,
            mass,
            color,
        })
    }

    /// The part's solid; physics boxes of a mesh stay within `tolerance` of its surface.
    fn solid(&self, i: usize, source: &PartSource, tolerance: f64) -> Result<Solid> {
        match source {
            PartSource::Polycube { cube, cells } => {
                let orthogonal = OrthogonalSolid::from_cells(*cube, cells);
                if !orthogonal.is_face_connected() {
                    return Err(self.err(format!("part[{i}].polycube.cells"), "the cells are not face-connected"));
                }
                Solid::from_orthogonal(&orthogonal).map_err(|r| self.err(format!("part[{i}].polycube"), r))
            }
            PartSource::Mesh { path } => {
                let resolved = self.base.join(path);
                let bad = |reason: String| Error::input(&resolved, format!("part[{i}].mesh"), reason);
                let mesh = read_mesh(&resolved).map_err(|e| bad(e.0))?.scaled(self.units.to_metres());
                self.part_size(mesh.aabb().extents().max()).map_err(bad)?;
                Solid::from_mesh_within(mesh, tolerance / 3f64.sqrt()).map_err(bad)
            }
        }
    }

    fn check_interference(&self, scene: &Scene) -> Result<()> {
        let tolerance = scene.planner.contact_tolerance;
        let t = &scene.table;
        for (i, a) in scene.parts.iter().enumerate() {
            // The product is built at the table: a part farther from it than
            // ten times its size was placed (pose, cells or mesh coordinates)
            // or scaled (units) wrongly. (Nearer ones may overhang it: the
            // sequence planner does not mind.)
            let b = a.solid.aabb.transform_by(&a.goal);
            let reach = 10.0 * t.size[0].max(t.size[1]);
            let off = |k: usize| b.mins[k] > t.center[k] + 0.5 * t.size[k] + reach || b.maxs[k] < t.center[k] - 0.5 * t.size[k] - reach;
            if off(0) || off(1) {
                let c = b.center();
                return Err(self.err(
                    format!("part[{i}].pose"),
                    format!(
                        "part \"{}\" lies far beyond the table in the assembly: its centre at ({}, {}) mm, the table spans x {:.0}..{:.0} mm, y {:.0}..{:.0} mm; check its pose, its cells or mesh coordinates and the units",
                        a.name,
                        readable(c.x * 1e3),
                        readable(c.y * 1e3),
                        (t.center[0] - 0.5 * t.size[0]) * 1e3,
                        (t.center[0] + 0.5 * t.size[0]) * 1e3,
                        (t.center[1] - 0.5 * t.size[1]) * 1e3,
                        (t.center[1] + 0.5 * t.size[1]) * 1e3
                    ),
                ));
            }
            let lowest = a.solid.surface.vertices.iter().map(|p| (a.goal * p).z).fold(f64::INFINITY, f64::min);
            if lowest < scene.table.height - tolerance {
                return Err(self.err(
                    format!("part[{i}].pose"),
                    format!("part \"{}\" reaches {:.2} mm below the table surface", a.name, (scene.table.height - lowest) * 1e3),
                ));
            }
        }
        // Only parts whose boxes overlap can interpenetrate.
        let boxes: Vec<_> = scene.parts.iter().map(|p| p.solid.aabb.transform_by(&p.goal)).collect();
        for (i, j) in crate::geometry::broad_phase::overlapping_pairs(&boxes, 0.0) {
            let (a, b) = (&scene.parts[i], &scene.parts[j]);
            let spacing = (tolerance * 4.0).max(a.solid.aabb.extents().min().min(b.solid.aabb.extents().min()) / 15.0);
            if let Some(p) = deepest_penetration(&a.solid, &a.goal, &b.solid, &b.goal, spacing) {
                if p.depth > tolerance {
                    return Err(self.err(
                        format!("part[{j}].pose"),
                        format!(
                            "parts \"{}\" and \"{}\" interpenetrate by {:.2} mm at ({:.1}, {:.1}, {:.1}) mm (contact_tolerance is {:.2} mm)",
                            a.name, b.name, p.depth * 1e3, p.point.x * 1e3, p.point.y * 1e3, p.point.z * 1e3, tolerance * 1e3
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The units as written in the file.
    fn units_name(&self) -> &'static str {
        match self.units {
            Units::M => "m",
            Units::Mm => "mm",
            Units::Cm => "cm",
        }
    }

    /// Checks a part's size (m) against [`PART_SIZE_LIMITS`]; the reason otherwise.
    /// Part `i`'s density (kg/m^3) and mass (kg), from whichever of the two
    /// it gives, within what the simulation accepts.
    fn density_and_mass(&self, i: usize, s: &PartSection, solid: &Solid) -> Result<(f64, f64)> {
        let field = |name: &str| format!("part[{i}].{name}");
        let volume = solid.unit_mass.volume;
        let (density, mass) = match (s.density, s.mass) {
            (Some(_), Some(_)) => return Err(self.err(field("mass"), "give either density or mass, not both")),
            (None, None) => return Err(self.err(format!("part[{i}]"), "needs a density (kg/m^3) or a mass (kg)")),
            (Some(d), None) => {
                let d = self.positive(&field("density"), d)?;
                (d, d * volume)
            }
            (None, Some(m)) => {
                let m = self.positive(&field("mass"), m)?;
                (m / volume, m)
            }
        };
        let key = if s.mass.is_some() { "mass" } else { "density" };
        if !(density.is_normal() && mass.is_normal()) {
            return Err(self.err(field(key), format!("gives a density of {} kg/m^3 and a mass of {} kg for {} m^3: out of range", readable(density), readable(mass), readable(volume))));
        }
        if density > MAX_DENSITY {
            return Err(self.err(field(key), format!("gives a density of {} kg/m^3: no material is denser than about 22600 kg/m^3 (osmium); at most {MAX_DENSITY} is accepted", readable(density))));
        }
        // MuJoCo refuses bodies lighter than its mjMINVAL (1e-15) in mass or
        // inertia; a floor far above it keeps its solver well conditioned.
        let smallest_inertia = (solid.unit_mass.inertia * density).symmetric_eigen().eigenvalues.min();
        if mass < MIN_PART_MASS || !(smallest_inertia >= MIN_PART_INERTIA) {
            let reason = format!("gives a mass of {mass:.3e} kg (smallest principal inertia {smallest_inertia:.3e} kg m^2): the simulation needs at least {} kg and {} kg m^2", readable(MIN_PART_MASS), readable(MIN_PART_INERTIA));
            return Err(self.err(field(key), reason));
        }
        Ok((density, mass))
    }

    fn part_size(&self, size: f64) -> Result<(), String> {
        let (smallest, largest) = PART_SIZE_LIMITS;
        if size >= smallest && size <= largest {
            return Ok(());
        }
        Err(format!("the part is {} m large, parts must be between {smallest} m and {largest} m: are the units (\"{}\") right?", readable(size), self.units_name()))
    }

    fn check_units(&self, scene: &Scene, warnings: &mut Vec<String>) {
        let units = self.units_name();
        for p in &scene.parts {
            let size = p.solid.aabb.extents().max();
            if size > 5.0 {
                warnings.push(format!("part \"{}\" is {size:.1} m large: are the units (\"{units}\") right?", p.name));
            } else if size < 0.002 {
                warnings.push(format!("part \"{}\" is {:.3} mm large: are the units (\"{units}\") right?", p.name, size * 1e3));
            }
        }
    }
}

/// The number of cubes along each axis of the bounding grid of `cells`
/// (computed in 128 bits: any i64 cells fit).
fn polycube_grid(cells: &[[i64; 3]]) -> [u128; 3] {
    [0, 1, 2].map(|a| {
        let lo = cells.iter().map(|c| c[a]).min().unwrap_or(0) as i128;
        let hi = cells.iter().map(|c| c[a]).max().unwrap_or(0) as i128;
        (hi - lo + 1) as u128
    })
}

fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn is_hex_color(c: &str) -> bool {
    c.len() == 7 && c.starts_with('#') && c[1..].chars().all(|h| h.is_ascii_hexdigit())
}
