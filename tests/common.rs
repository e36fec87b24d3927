//! Shared helpers: scratch folders, mesh builders and mesh file writers.

#![allow(dead_code)]

use kumitate::geometry::solid::box_mesh;
use kumitate::geometry::TriangleMesh;
use kumitate::math::{Point3, Vec3};
use parry3d_f64::bounding_volume::Aabb;
use std::path::{Path, PathBuf};

/// This test process's folder of scratch folders: `<temp>/kumitate-tests-<pid>`.
fn scratch_root() -> PathBuf {
    std::env::temp_dir().join(format!("kumitate-tests-{}", std::process::id()))
}

/// A scratch folder of one test, removed with everything in it when the guard
/// is dropped (at the end of the test, also when it fails); the process's
/// folder of scratch folders goes with the last one. Derefs to its `Path`.
#[derive(Debug)]
pub struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.dir
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.dir
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.dir.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
        // Fails while other tests' folders are still there, as it should.
        let _ = std::fs::remove_dir(scratch_root());
    }
}

/// A path `<temp>/kumitate-tests-<pid>/<name>-<n>` that does not exist (for
/// a command that creates its output folder), removed on drop. `n` counts the
/// calls, so that tests running at the same time with the same name do not
/// share (and remove) each other's folders.
pub fn scratch_path(name: &str) -> Scratch {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = scratch_root().join(format!("{name}-{n}"));
    let _ = std::fs::remove_dir_all(&dir);
    Scratch { dir }
}

/// A fresh, empty folder for one test: `<temp>/kumitate-tests-<pid>/<name>-<n>`
/// (see [`scratch_path`]), removed on drop.
pub fn scratch(name: &str) -> Scratch {
    let guard = scratch_path(name);
    // Another test's guard may remove the (then empty) process folder between
    // the creation of the process folder and of this one: try again.
    let mut created = std::fs::create_dir_all(&guard.dir);
    for _ in 0..5 {
        if created.is_ok() {
            break;
        }
        created = std::fs::create_dir_all(&guard.dir);
    }
    created.unwrap_or_else(|e| panic!("create scratch folder {}: {e}", guard.dir.display()));
    guard
}

/// The crate's root folder.
pub fn manifest_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A file under tests/fixtures/.
pub fn fixture(relative: &str) -> PathBuf {
    manifest_dir().join("tests").join("fixtures").join(relative)
}

/// Closed, outward-wound mesh of the box [min, max].
pub fn cuboid(min: [f64; 3], max: [f64; 3]) -> TriangleMesh {
    box_mesh(&Aabb::new(Point3::from(min), Point3::from(max)))
}

fn ring(radius: f64, z: f64, segments: usize) -> Vec<Point3> {
    (0..segments)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / segments as f64;
            Point3::new(radius * a.cos(), radius * a.sin(), z)
        })
        .collect()
}

/// Closed, outward-wound prism approximating a cylinder about the z axis:
/// radius `r` (to the polygon's corners), from z0 to z1, `segments` sides, the
/// first corner on +x.
pub fn cylinder(r: f64, z0: f64, z1: f64, segments: usize) -> TriangleMesh {
    let n = segments as u32;
    let mut vertices = ring(r, z0, segments);
    vertices.extend(ring(r, z1, segments));
    vertices.push(Point3::new(0.0, 0.0, z0));
    vertices.push(Point3::new(0.0, 0.0, z1));
    let (bottom_centre, top_centre) = (2 * n, 2 * n + 1);
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        let (b0, b1, t0, t1) = (i, j, n + i, n + j);
        triangles.push([b0, b1, t1]);
        triangles.push([b0, t1, t0]);
        triangles.push([top_centre, t0, t1]);
        triangles.push([bottom_centre, b1, b0]);
    }
    TriangleMesh { vertices, triangles }
}

/// Closed, outward-wound "cup": a prism of outer radius `outer` from z = 0 to
/// `height` with a blind round hole of radius `inner` from z = `floor` up to
/// the top. Same corner angles as [`cylinder`] with the same `segments`, so a
/// peg of radius `inner` has its facets in the planes of the hole's facets.
pub fn cup(inner: f64, outer: f64, floor: f64, height: f64, segments: usize) -> TriangleMesh {
    let n = segments as u32;
    let mut vertices = ring(outer, 0.0, segments); // o0: 0..n
    vertices.extend(ring(outer, height, segments)); // o1: n..2n
    vertices.extend(ring(inner, height, segments)); // i1: 2n..3n
    vertices.extend(ring(inner, floor, segments)); // i0: 3n..4n
    vertices.push(Point3::new(0.0, 0.0, 0.0)); // bottom centre 4n
    vertices.push(Point3::new(0.0, 0.0, floor)); // floor centre 4n+1
    let (bottom_centre, floor_centre) = (4 * n, 4 * n + 1);
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        let (o0i, o0j, o1i, o1j) = (i, j, n + i, n + j);
        let (i1i, i1j, i0i, i0j) = (2 * n + i, 2 * n + j, 3 * n + i, 3 * n + j);
        // Outer wall, outwards.
        triangles.push([o0i, o0j, o1j]);
        triangles.push([o0i, o1j, o1i]);
        // Bottom, -z.
        triangles.push([bottom_centre, o0j, o0i]);
        // Top annulus, +z.
        triangles.push([o1i, o1j, i1j]);
        triangles.push([o1i, i1j, i1i]);
        // Hole wall, facing the axis.
        triangles.push([i0i, i1j, i0j]);
        triangles.push([i0i, i1i, i1j]);
        // Hole floor, +z.
        triangles.push([floor_centre, i0i, i0j]);
    }
    TriangleMesh { vertices, triangles }
}

/// The mesh without triangles `drop` (to make an open mesh).
pub fn without_triangles(mesh: &TriangleMesh, drop: &[usize]) -> TriangleMesh {
    TriangleMesh {
        vertices: mesh.vertices.clone(),
        triangles: mesh.triangles.iter().enumerate().filter(|(i, _)| !drop.contains(i)).map(|(_, t)| *t).collect(),
    }
}

fn unit_normal(mesh: &TriangleMesh, t: usize) -> Vec3 {
    let n = mesh.area_normal(t);
    if n.norm() > 0.0 {
        n.normalize()
    } else {
        n
    }
}

/// The mesh as ASCII STL text.
pub fn ascii_stl(mesh: &TriangleMesh, name: &str) -> String {
    let mut s = format!("solid {name}\n");
    for t in 0..mesh.triangles.len() {
        let n = unit_normal(mesh, t);
        s += &format!("  facet normal {:e} {:e} {:e}\n    outer loop\n", n.x, n.y, n.z);
        for p in mesh.corners(t) {
            s += &format!("      vertex {:?} {:?} {:?}\n", p.x, p.y, p.z);
        }
        s += "    endloop\n  endfacet\n";
    }
    s += &format!("endsolid {name}\n");
    s
}

/// The mesh as binary STL bytes, written here independently of the library's
/// writer; `header` fills the start of the 80-byte header.
pub fn binary_stl(mesh: &TriangleMesh, header: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..header.len()].copy_from_slice(header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in 0..mesh.triangles.len() {
        let n = unit_normal(mesh, t);
        for c in [n.x, n.y, n.z] {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
        for p in mesh.corners(t) {
            for c in [p.x, p.y, p.z] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// The mesh as Wavefront OBJ text (1-based indices).
pub fn obj_text(mesh: &TriangleMesh) -> String {
    let mut s = String::from("# written by kumitate's tests\no part\n");
    for p in &mesh.vertices {
        s += &format!("v {:?} {:?} {:?}\n", p.x, p.y, p.z);
    }
    for t in &mesh.triangles {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

/// Writes `mesh` as OBJ to `dir/name` and returns the path.
pub fn write_obj(dir: &Path, name: &str, mesh: &TriangleMesh) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, obj_text(mesh)).expect("write OBJ");
    path
}

/// Triangles as coordinate triples, each rotated so that its smallest corner
/// comes first (winding kept), sorted: two meshes with the same soup have the
/// same triangles with the same orientation, however their vertices are indexed.
pub fn triangle_soup(mesh: &TriangleMesh) -> Vec<[[f64; 3]; 3]> {
    let mut soup: Vec<[[f64; 3]; 3]> = (0..mesh.triangles.len())
        .map(|t| {
            let c = mesh.corners(t).map(|p| [p.x, p.y, p.z]);
            let first = (0..3).min_by(|&a, &b| c[a].partial_cmp(&c[b]).unwrap()).unwrap();
            [c[first], c[(first + 1) % 3], c[(first + 2) % 3]]
        })
        .collect();
    soup.sort_by(|a, b| a.partial_cmp(b).unwrap());
    soup
}

/// Asserts |actual - expected| <= relative * |expected|.
#[track_caller]
pub fn assert_rel(actual: f64, expected: f64, relative: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= relative * expected.abs(),
        "{what}: got {actual:e}, expected {expected:e} (within {:.3}%)",
        relative * 100.0
    );
}

/// Asserts |actual - expected| <= absolute.
#[track_caller]
pub fn assert_abs(actual: f64, expected: f64, absolute: f64, what: &str) {
    assert!((actual - expected).abs() <= absolute, "{what}: got {actual:e}, expected {expected:e} (within {absolute:e})");
}

/// A scene (mm, mesh files in `dir`) of a round peg (`segments[1]` facets,
/// corner radius `peg_radius`, `lengths[1]` long) standing on the floor of a
/// cup (`segments[0]` facets, a 10 mm hole with a 5 mm floor, outer radius 20
/// mm, `lengths[0]` tall).
pub fn round_peg_scene(dir: &Path, segments: [usize; 2], peg_radius: f64, lengths: [f64; 2]) -> kumitate::scene::Scene {
    write_obj(dir, "cup.obj", &cup(10.0, 20.0, 5.0, lengths[0], segments[0]));
    write_obj(dir, "peg.obj", &cylinder(peg_radius, 0.0, lengths[1], segments[1]));
    let text = "schema = \"kumitate.scene/1\"\nname = \"round-peg\"\nunits = \"mm\"\n\
        [[part]]\nname = \"cup\"\nmesh = \"cup.obj\"\ndensity = 2700.0\n\
        [[part]]\nname = \"peg\"\nmesh = \"peg.obj\"\npose = { xyz = [0.0, 0.0, 5.0] }\ndensity = 7800.0\n";
    let path = dir.join("round_peg.toml");
    std::fs::write(&path, text).unwrap();
    kumitate::scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The default pipeline's motion for `scene` on the bundled robot (grasps,
/// the subset search, the step planner, the sampled trajectory), seed 0.
pub struct PlannedMotion {
    pub robot: std::sync::Arc<kumitate::robot::Robot>,
    pub motion: kumitate::motion::steps::MotionPlan,
    pub trajectory: kumitate::motion::trajectory::Trajectory,
    pub spans: Vec<Vec<(f64, f64)>>,
}

/// The scene planned end to end with the default options (both arms at once).
pub fn planned_motion(scene: &kumitate::scene::Scene) -> PlannedMotion {
    use kumitate::sequence::{self, Search, SequenceOptions};
    let robot = std::sync::Arc::new(kumitate::robot::Robot::load(&kumitate::robot::Robot::bundled_path()).expect("robot"));
    let sets = kumitate::grasp::plan_scene(scene, &kumitate::grasp::Gripper::bundled(), 0, false);
    let contacts = kumitate::scene::ContactGraph::build(scene);
    let seq = sequence::plan(scene, &contacts, &sets, SequenceOptions::default(), Search::Subsets, None).expect("sequence");
    let motion = kumitate::motion::steps::plan_steps(scene, robot.clone(), &sets, &seq, kumitate::motion::steps::StepOptions::default()).expect("motion");
    let (trajectory, spans) = kumitate::motion::timing::build_trajectory(&robot, &motion);
    PlannedMotion { robot, motion, trajectory, spans }
}

/// Every joint's velocity and acceleration (finite differences of the 100
/// Hz samples) within its limits, with 1 % and 5 % of slack for the
/// differences' own error.
pub fn assert_joint_limits(name: &str, robot: &kumitate::robot::Robot, trajectory: &kumitate::motion::trajectory::Trajectory) {
    let columns = kumitate::motion::timing::trajectory_joints(robot);
    let dt = 1.0 / kumitate::motion::timing::SAMPLE_RATE;
    for (c, &i) in columns.iter().enumerate() {
        let joint = &robot.model.joints[robot.model.movable[i]];
        let (vmax, amax) = (joint.velocity, robot.acceleration[i]);
        for k in 1..trajectory.samples.len() - 1 {
            let (a, b, e) = (trajectory.samples[k - 1][c], trajectory.samples[k][c], trajectory.samples[k + 1][c]);
            let v = (e - a) / (2.0 * dt);
            let acc = (e - 2.0 * b + a) / (dt * dt);
            assert!(v.abs() <= vmax * 1.01, "{name}: {} speed {v} > {vmax} at sample {k}", joint.name);
            assert!(acc.abs() <= amax * 1.05, "{name}: {} acceleration {acc} > {amax} at sample {k}", joint.name);
        }
    }
}
