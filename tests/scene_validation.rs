//! Scene loading: every kind of bad input is an `Error::Input` whose message
//! names the file, the field and the reason; warnings; the seed scenes.

use crate::common::*;
use kumitate::scene::{load, load_str, Scene, Units};
use kumitate::Error;
use std::path::{Path, PathBuf};

/// The first lines of every test scene: schema, name, millimetres.
pub const HEADER: &str = "schema = \"kumitate.scene/1\"\nname = \"test\"\nunits = \"mm\"\n";

/// One 30 mm cube standing on the table at the assembly origin.
pub const CUBE: &str = "
[[part]]
name = \"a\"
polycube = { cube = 30.0, cells = [[0, 0, 0]] }
density = 700.0
";

/// A scene file: the header and `parts`.
pub fn scene_text(parts: &str) -> String {
    format!("{HEADER}{parts}")
}

/// Loads `text` as if it were the file `dir/name`.
fn load_text(dir: &Path, name: &str, text: &str) -> kumitate::Result<Scene> {
    load_str(text, &dir.join(name))
}

/// Asserts that `result` is an `Error::Input` whose message contains every one
/// of `needles`, and that it maps to exit status 2. Returns the message.
#[track_caller]
fn expect_input_error(result: kumitate::Result<Scene>, needles: &[&str]) -> String {
    let e = match result {
        Ok(scene) => panic!("expected an input error, the scene loaded with {} parts", scene.parts.len()),
        Err(e) => e,
    };
    let message = format!("{e}");
    assert!(matches!(e, Error::Input { .. }), "expected Error::Input, got {e:?}");
    for needle in needles {
        assert!(message.contains(needle), "the message should contain {needle:?}: {message}");
    }
    assert_eq!(e.exit_status(), 2, "bad input exits with 2");
    message
}

fn no_dir() -> PathBuf {
    std::env::temp_dir().join("kumitate-tests-no-files")
}

#[test]
fn the_base_scene_loads() {
    let scene = load_text(&no_dir(), "base.toml", &scene_text(CUBE)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.parts.len(), 1);
    assert_eq!(scene.units, Units::Mm);
    let part = &scene.parts[0];
    assert_rel(part.solid.unit_mass.volume, 2.7e-5, 1e-12, "volume in m^3");
    assert_rel(part.mass, 2.7e-5 * 700.0, 1e-12, "mass");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
}

#[test]
fn unknown_key() {
    let text = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\ncolour = \"#ff0000\""));
    let message = expect_input_error(load_text(&no_dir(), "colour.toml", &text), &["colour.toml", "colour", "unknown field"]);
    assert!(message.contains("line 9"), "the line of the key: {message}");
    // An unknown top-level key too.
    let text = format!("{HEADER}tolerance = 1.0\n{CUBE}");
    expect_input_error(load_text(&no_dir(), "top.toml", &text), &["top.toml", "line 4", "tolerance", "unknown field"]);
    // And in [planner].
    let text = format!("{HEADER}[planner]\nfrction = 0.3\n{CUBE}");
    expect_input_error(load_text(&no_dir(), "planner.toml", &text), &["planner.toml", "frction", "unknown field"]);
}

#[test]
fn toml_syntax_error_names_the_line() {
    let text = format!("{HEADER}[[part]]\nname = \"a\"\ndensity = = 3\n");
    expect_input_error(load_text(&no_dir(), "syntax.toml", &text), &["syntax.toml", "line 6"]);
}

#[test]
fn wrong_schema_and_bad_names() {
    let text = scene_text(CUBE).replace("kumitate.scene/1", "kumitate.scene/0");
    expect_input_error(load_text(&no_dir(), "schema.toml", &text), &["schema.toml", "schema", "kumitate.scene/1"]);
    let text = scene_text(CUBE).replace("name = \"a\"", "name = \"a b\"");
    expect_input_error(load_text(&no_dir(), "name.toml", &text), &["name.toml", "part[0].name", "a b"]);
}

#[test]
fn missing_mesh_file() {
    let dir = scratch("missing_mesh");
    let text = scene_text(&CUBE.replace("polycube = { cube = 30.0, cells = [[0, 0, 0]] }", "mesh = \"meshes/absent.stl\""));
    expect_input_error(load_text(&dir, "scene.toml", &text), &["absent.stl", "part[0].mesh", "cannot read"]);
}

/// [`CUBE`] made of the mesh file `file` instead of a polycube.
pub fn mesh_part(file: &str) -> String {
    CUBE.replace("polycube = { cube = 30.0, cells = [[0, 0, 0]] }", &format!("mesh = \"{file}\""))
}

#[test]
fn garbage_mesh_bytes() {
    let dir = scratch("garbage_mesh");
    let garbage: Vec<u8> = (0..300u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect();
    std::fs::write(dir.join("garbage.stl"), &garbage).unwrap();
    std::fs::write(dir.join("garbage.obj"), &garbage).unwrap();
    std::fs::write(dir.join("words.obj"), "this is not a mesh\n").unwrap();
    expect_input_error(load_text(&dir, "scene.toml", &scene_text(&mesh_part("garbage.stl"))), &["garbage.stl", "part[0].mesh", "binary STL"]);
    expect_input_error(load_text(&dir, "scene.toml", &scene_text(&mesh_part("garbage.obj"))), &["garbage.obj", "part[0].mesh"]);
    expect_input_error(load_text(&dir, "scene.toml", &scene_text(&mesh_part("words.obj"))), &["words.obj", "part[0].mesh", "no faces"]);
    std::fs::write(dir.join("part.step"), "ISO-10303-21;").unwrap();
    expect_input_error(load_text(&dir, "scene.toml", &scene_text(&mesh_part("part.step"))), &["part.step", "part[0].mesh", "unsupported"]);
}

#[test]
fn a_valid_mesh_part_loads_in_millimetres() {
    let dir = scratch("valid_mesh");
    std::fs::write(dir.join("box.stl"), binary_stl(&cuboid([0.0; 3], [30.0, 20.0, 10.0]), b"")).unwrap();
    let scene = load_text(&dir, "scene.toml", &scene_text(&mesh_part("box.stl"))).unwrap_or_else(|e| panic!("{e}"));
    assert_rel(scene.parts[0].solid.unit_mass.volume, 6e-6, 1e-9, "30 x 20 x 10 mm in m^3");
    assert_rel(scene.parts[0].solid.aabb.extents().x, 0.03, 1e-9, "converted to metres");
}

#[test]
fn open_mesh() {
    let dir = scratch("open_mesh");
    let open = without_triangles(&cuboid([0.0; 3], [30.0, 30.0, 30.0]), &[0, 1]); // one face off
    std::fs::write(dir.join("open.stl"), ascii_stl(&open, "open")).unwrap();
    expect_input_error(load_text(&dir, "scene.toml", &scene_text(&mesh_part("open.stl"))), &["open.stl", "part[0].mesh", "open"]);
}

#[test]
fn zero_volume_mesh() {
    // A double-sided square: closed and consistently wound, but flat.
    let dir = scratch("zero_volume");
    let text = "v 0 0 0\nv 30 0 0\nv 30 30 0\nv 0 30 0\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";
    std::fs::write(dir.join("flat.obj"), text).unwrap();
    expect_input_error(load_text(&dir, "scene.toml", &scene_text(&mesh_part("flat.obj"))), &["flat.obj", "part[0].mesh", "zero volume"]);
    // And a polycube with a zero cube edge.
    let text = scene_text(&CUBE.replace("cube = 30.0", "cube = 0.0"));
    expect_input_error(load_text(&no_dir(), "zero_cube.toml", &text), &["zero_cube.toml", "part[0].polycube.cube", "positive"]);
}

#[test]
fn inverted_mesh() {
    let dir = scratch("inverted_mesh");
    let mut mesh = cuboid([0.0; 3], [30.0, 30.0, 30.0]);
    for t in &mut mesh.triangles {
        t.swap(1, 2);
    }
    write_obj(&dir, "inside_out.obj", &mesh);
    expect_input_error(load_text(&dir, "scene.toml", &scene_text(&mesh_part("inside_out.obj"))), &["inside_out.obj", "part[0].mesh", "inwards"]);
}

#[test]
fn negative_density_and_mass() {
    let text = scene_text(&CUBE.replace("density = 700.0", "density = -700.0"));
    expect_input_error(load_text(&no_dir(), "density.toml", &text), &["density.toml", "part[0].density", "must be positive", "-700"]);
    let text = scene_text(&CUBE.replace("density = 700.0", "mass = -0.2"));
    expect_input_error(load_text(&no_dir(), "mass.toml", &text), &["mass.toml", "part[0].mass", "must be positive", "-0.2"]);
    let text = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\nmass = 0.2"));
    expect_input_error(load_text(&no_dir(), "both.toml", &text), &["both.toml", "part[0].mass", "either"]);
    let text = scene_text(&CUBE.replace("density = 700.0\n", ""));
    expect_input_error(load_text(&no_dir(), "neither.toml", &text), &["neither.toml", "part[0]", "density"]);
}

#[test]
fn mass_gives_the_density() {
    let text = scene_text(&CUBE.replace("density = 700.0", "mass = 0.054"));
    let scene = load_text(&no_dir(), "mass.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    assert_rel(scene.parts[0].density, 2000.0, 1e-9, "0.054 kg in 27 cm^3");
}

#[test]
fn nan_and_infinite_numbers() {
    let text = scene_text(&CUBE.replace("density = 700.0", "density = nan"));
    expect_input_error(load_text(&no_dir(), "nan.toml", &text), &["nan.toml", "part[0].density", "NaN", "not a finite number"]);
    let text = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\npose = { xyz = [0.0, inf, 0.0] }"));
    expect_input_error(load_text(&no_dir(), "inf.toml", &text), &["inf.toml", "part[0].pose.xyz", "inf", "not a finite number"]);
    let text = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\npose = { rpy = [0.0, -inf, 0.0] }"));
    expect_input_error(load_text(&no_dir(), "rpy.toml", &text), &["rpy.toml", "part[0].pose.rpy", "not a finite number"]);
    let text = scene_text(&CUBE.replace("density = 700.0", "mass = inf"));
    expect_input_error(load_text(&no_dir(), "mass_inf.toml", &text), &["mass_inf.toml", "part[0].mass", "not a finite number"]);
    let text = scene_text(&CUBE.replace("cube = 30.0", "cube = nan"));
    expect_input_error(load_text(&no_dir(), "cube_nan.toml", &text), &["cube_nan.toml", "part[0].polycube.cube", "not a finite number"]);
    let text = format!("{HEADER}[table]\nheight = nan\n{CUBE}");
    expect_input_error(load_text(&no_dir(), "table_nan.toml", &text), &["table_nan.toml", "table.height", "not a finite number"]);
    let text = format!("{HEADER}[planner]\ncontact_tolerance = inf\n{CUBE}");
    expect_input_error(load_text(&no_dir(), "tol_inf.toml", &text), &["tol_inf.toml", "planner.contact_tolerance", "not a finite number"]);
}

#[test]
fn unknown_units() {
    let text = scene_text(CUBE).replace("units = \"mm\"", "units = \"km\"");
    expect_input_error(load_text(&no_dir(), "units.toml", &text), &["units.toml", "units", "\"km\""]);
}

#[test]
fn duplicate_part_names() {
    let second = CUBE.replace("[[0, 0, 0]]", "[[1, 0, 0]]");
    let text = scene_text(&format!("{CUBE}{second}"));
    expect_input_error(load_text(&no_dir(), "dup.toml", &text), &["dup.toml", "part[1].name", "\"a\"", "part[0]"]);
}

#[test]
fn polycube_cells_not_face_connected() {
    let text = scene_text(&CUBE.replace("[[0, 0, 0]]", "[[0, 0, 0], [1, 1, 0]]"));
    expect_input_error(load_text(&no_dir(), "cells.toml", &text), &["cells.toml", "part[0].polycube.cells", "not face-connected"]);
    let text = scene_text(&CUBE.replace("[[0, 0, 0]]", "[]"));
    expect_input_error(load_text(&no_dir(), "empty.toml", &text), &["empty.toml", "part[0].polycube.cells", "no cells"]);
}

#[test]
fn no_parts() {
    expect_input_error(load_text(&no_dir(), "empty.toml", HEADER), &["empty.toml", "part", "no [[part]]"]);
}

#[test]
fn interpenetrating_parts() {
    // b overlaps a by 5 mm along x (default contact_tolerance 0.5 mm).
    let b = CUBE.replace("name = \"a\"", "name = \"b\"").replace("density = 700.0", "density = 700.0\npose = { xyz = [25.0, 0.0, 0.0] }");
    let text = scene_text(&format!("{CUBE}{b}"));
    let message = expect_input_error(load_text(&no_dir(), "overlap.toml", &text), &["overlap.toml", "\"a\"", "\"b\"", "interpenetrate", "5.00 mm"]);
    assert!(message.contains("part"), "{message}");

    // Overlapping by 0.3 mm (less than the tolerance) is touching, not interpenetrating.
    let b = CUBE.replace("name = \"a\"", "name = \"b\"").replace("density = 700.0", "density = 700.0\npose = { xyz = [29.7, 0.0, 0.0] }");
    let scene = load_text(&no_dir(), "touching.toml", &scene_text(&format!("{CUBE}{b}"))).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.parts.len(), 2);
    // A part duplicated at the same pose (a copy-paste slip) shares its whole
    // surface with the original, and fills it completely.
    let twin = CUBE.replace("name = \"a\"", "name = \"twin\"");
    let message = expect_input_error(load_text(&no_dir(), "twin.toml", &scene_text(&format!("{CUBE}{twin}"))), &["twin.toml", "\"a\"", "\"twin\"", "interpenetrate"]);
    assert!(depth_mm(&message) >= 10.0, "fully overlapping 30 mm cubes: {message}");
    // One cube inside a larger one.
    let inner = CUBE.replace("name = \"a\"", "name = \"inner\"").replace("cube = 30.0", "cube = 10.0").replace("density = 700.0", "density = 700.0\npose = { xyz = [10.0, 10.0, 10.0] }");
    let message = expect_input_error(load_text(&no_dir(), "inner.toml", &scene_text(&format!("{CUBE}{inner}"))), &["inner.toml", "\"a\"", "\"inner\"", "interpenetrate"]);
    assert!(depth_mm(&message) >= 5.0, "a 10 mm cube 10 mm deep inside: {message}");
    // But not with a tighter tolerance of 0.1 mm.
    let text = format!("{HEADER}[planner]\ncontact_tolerance = 0.1\n{CUBE}{b}");
    expect_input_error(load_text(&no_dir(), "tight.toml", &text), &["tight.toml", "\"a\"", "\"b\"", "0.30 mm"]);

    // A peg 2 mm too wide for its hole (mesh parts, curved faces).
    let dir = scratch("interpenetrating_mesh");
    write_obj(&dir, "cup.obj", &cup(10.0, 20.0, 5.0, 30.0, 32));
    write_obj(&dir, "peg.obj", &cylinder(12.0, 0.0, 40.0, 32));
    let text = format!(
        "{HEADER}[[part]]\nname = \"cup\"\nmesh = \"cup.obj\"\ndensity = 1000.0\n\n[[part]]\nname = \"peg\"\nmesh = \"peg.obj\"\npose = {{ xyz = [0.0, 0.0, 5.0] }}\ndensity = 1000.0\n"
    );
    let message = expect_input_error(load_text(&dir, "scene.toml", &text), &["scene.toml", "\"cup\"", "\"peg\"", "interpenetrate"]);
    let depth = depth_mm(&message);
    assert!(depth > 1.5 && depth < 2.5, "about 2 mm deep: {message}");
}

/// The depth "<x> mm" after "interpenetrate by".
fn depth_mm(message: &str) -> f64 {
    let rest = message.split("interpenetrate by ").nth(1).unwrap_or_else(|| panic!("no depth in {message}"));
    rest.split(" mm").next().unwrap().parse().unwrap_or_else(|_| panic!("no depth in {message}"))
}

#[test]
fn part_below_the_table() {
    let text = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\npose = { xyz = [0.0, 0.0, -2.0] }"));
    expect_input_error(load_text(&no_dir(), "below.toml", &text), &["below.toml", "part[0].pose", "below the table", "2.00 mm"]);
}

#[test]
fn quaternion_not_unit() {
    let text = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\npose = { xyz = [0.0, 0.0, 0.0], quat = [1.0, 1.0, 0.0, 0.0] }"));
    expect_input_error(load_text(&no_dir(), "quat.toml", &text), &["quat.toml", "part[0].pose.quat", "unit quaternion", "1.414"]);
    let text = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\npose = { quat = [1.0, 0.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.0] }"));
    expect_input_error(load_text(&no_dir(), "both.toml", &text), &["both.toml", "part[0].pose", "either rpy or quat"]);
    // A unit quaternion is accepted: 90 degrees about z, w first.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let text = scene_text(&CUBE.replace("density = 700.0", &format!("density = 700.0\npose = {{ xyz = [30.0, 0.0, 0.0], quat = [{h}, 0.0, 0.0, {h}] }}")));
    let scene = load_text(&no_dir(), "unit.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    let turned = scene.parts[0].goal.rotation * kumitate::math::Vec3::x();
    assert!((turned - kumitate::math::Vec3::y()).norm() < 1e-9, "quat is [w, x, y, z]: x turned to {turned:?}");
}

#[test]
fn rpy_poses_are_degrees_in_the_assembly_frame() {
    let text = format!(
        "{HEADER}[table]\nheight = 0.0\n[assembly]\npose = {{ xyz = [400.0, 0.0, 0.0], rpy = [0.0, 0.0, 90.0] }}\n{}",
        CUBE.replace("density = 700.0", "density = 700.0\npose = { xyz = [10.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.0] }")
    );
    let scene = load_text(&no_dir(), "frames.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    let goal = scene.parts[0].goal.translation.vector;
    assert!((goal - kumitate::math::Vec3::new(0.4, 0.01, 0.0)).norm() < 1e-12, "assembly * part pose, in metres: {goal:?}");
}

#[test]
fn missing_scene_file_is_an_io_error() {
    let path = no_dir().join("does-not-exist.toml");
    let e = load(&path).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(format!("{e}").contains("does-not-exist.toml"), "{e}");
    assert_eq!(e.exit_status(), 2);
}

#[test]
fn exit_status_mapping() {
    assert_eq!(Error::input("a.toml", "part[0].density", "must be positive").exit_status(), 2);
    assert_eq!(Error::io("a.toml", std::io::Error::from(std::io::ErrorKind::NotFound)).exit_status(), 2);
    assert_eq!(Error::Usage("bad flag".into()).exit_status(), 2);
    assert_eq!(Error::Infeasible("no order".into()).exit_status(), 1);
    assert_eq!(format!("{}", Error::input("dir/a.toml", "part[0].density", "must be positive")), "dir/a.toml: part[0].density: must be positive");
}

#[test]
fn warning_for_a_part_touching_nothing() {
    let floating = CUBE.replace("name = \"a\"", "name = \"floater\"").replace("density = 700.0", "density = 700.0\npose = { xyz = [0.0, 0.0, 100.0] }");
    let scene = load_text(&no_dir(), "float.toml", &scene_text(&floating)).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        scene.warnings.iter().any(|w| w.contains("\"floater\"") && w.contains("touches neither")),
        "warnings: {:?}",
        scene.warnings
    );
    // A part resting on another one touches something: no warning.
    let stacked = CUBE.replace("name = \"a\"", "name = \"top\"").replace("density = 700.0", "density = 700.0\npose = { xyz = [0.0, 0.0, 30.0] }");
    let scene = load_text(&no_dir(), "stack.toml", &scene_text(&format!("{CUBE}{stacked}"))).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.warnings.is_empty(), "warnings: {:?}", scene.warnings);
}

#[test]
fn warning_for_metres_that_look_like_millimetres() {
    // Written in millimetres but declared as metres: a 300 m cube.
    let huge = "
[[part]]
name = \"big\"
polycube = { cube = 300.0, cells = [[0, 0, 0]] }
density = 700.0
start = { xyz = [0.0, 2000.0, 0.0] }
";
    // A table the waiting part fits on.
    let table = "[table]\nheight = 0.0\ncenter = [0.0, 2000.0]\nsize = [1000.0, 1000.0]\n";
    let text = format!("schema = \"kumitate.scene/1\"\nname = \"huge\"\nunits = \"m\"\n{table}{huge}");
    let scene = load_text(&no_dir(), "huge.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        scene.warnings.iter().any(|w| w.contains("\"big\"") && w.contains("300.0 m") && w.contains("units (\"m\")")),
        "warnings: {:?}",
        scene.warnings
    );
}

#[test]
fn metres_that_look_like_millimetres_without_a_start_pose() {
    // Without a start pose the part cannot be laid out on the table. Either the
    // scene loads with the units warning, or the error says what is wrong with
    // the units: the user must learn that the units are the problem.
    let text = "schema = \"kumitate.scene/1\"\nname = \"huge\"\nunits = \"m\"\n[[part]]\nname = \"big\"\npolycube = { cube = 300.0, cells = [[0, 0, 0]] }\ndensity = 700.0\n";
    match load_text(&no_dir(), "huge_auto.toml", text) {
        Ok(scene) => assert!(scene.warnings.iter().any(|w| w.contains("units")), "warnings: {:?}", scene.warnings),
        Err(e) => {
            let message = format!("{e}");
            assert!(matches!(e, Error::Input { .. }), "{e:?}");
            assert!(message.contains("huge_auto.toml") && message.contains("units"), "the error should point at the units: {message}");
        }
    }
}

#[test]
fn warning_for_millimetres_that_look_like_metres() {
    let tiny = CUBE.replace("cube = 30.0", "cube = 0.5");
    let scene = load_text(&no_dir(), "tiny.toml", &scene_text(&tiny)).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.warnings.iter().any(|w| w.contains("\"a\"") && w.contains("0.500 mm") && w.contains("units (\"mm\")")), "warnings: {:?}", scene.warnings);
}

#[test]
fn auto_start_poses_rest_on_the_table() {
    // A 40 x 30 x 20 mm box whose mesh is tilted by 30 degrees about x in its own
    // file, turned flat by its assembly pose. Its waiting pose must stand on the
    // table, not hover above it (nor sink into it).
    let dir = scratch("tilted_start");
    let tilt = kumitate::math::Pose::from_parts(Default::default(), kumitate::math::rotation_from_rpy(30f64.to_radians(), 0.0, 0.0));
    write_obj(&dir, "tilted.obj", &cuboid([-20.0, -15.0, -10.0], [20.0, 15.0, 10.0]).transformed(&tilt));
    let text = scene_text(
        "[[part]]\nname = \"tilted\"\nmesh = \"tilted.obj\"\npose = { xyz = [0.0, 0.0, 10.0], rpy = [-30.0, 0.0, 0.0] }\ndensity = 700.0\n",
    );
    let scene = load_text(&dir, "scene.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.warnings.is_empty(), "flat on the table in the assembly: {:?}", scene.warnings);
    let part = &scene.parts[0];
    assert!(part.start_is_auto);
    let lowest = part.solid.surface.vertices.iter().map(|p| (part.start * p).z).fold(f64::INFINITY, f64::min);
    assert_abs(lowest, scene.table.height, 1e-9, "lowest point of the waiting part");
    // It rests on a face: its lowest face is horizontal and at table height.
    let world = part.solid.surface.transformed(&part.start);
    let on_table = kumitate::geometry::contacts::table_contacts(&world, scene.table.height, 1e-6);
    let area: f64 = on_table.iter().map(|c| c.area).sum();
    assert!(area >= 0.02 * 0.03 * 0.999, "resting face area {area} m^2");
}

#[test]
fn every_seed_scene_loads() {
    let dir = manifest_dir().join("scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("scenes/") {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let scene = load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!scene.parts.is_empty(), "{}", path.display());
        for part in &scene.parts {
            assert!(part.mass > 0.0 && part.mass.is_finite(), "{}: {}", path.display(), part.name);
            // Auto start poses rest on the table.
            let lowest = part.solid.surface.vertices.iter().map(|p| (part.start * p).z).fold(f64::INFINITY, f64::min);
            assert!((lowest - scene.table.height).abs() < 1e-9 || !part.start_is_auto, "{}: {} waits at z = {lowest}", path.display(), part.name);
        }
        count += 1;
    }
    assert!(count >= 1, "scenes/ has no scene");
}

#[test]
fn soma3_is_what_its_file_says() {
    let scene = load(&manifest_dir().join("scenes/soma3.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.name, "soma3");
    assert_eq!(scene.units, Units::Mm);
    let names: Vec<&str> = scene.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["T", "Tri", "Z"]);
    for part in &scene.parts {
        assert_rel(part.solid.unit_mass.volume, 4.0 * 2.7e-5, 1e-9, "four 30 mm cubes");
        assert_rel(part.mass, 4.0 * 2.7e-5 * 700.0, 1e-9, "mass");
        assert!(part.start_is_auto);
    }
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    // Waiting parts do not overlap each other or the assembly.
    let boxes: Vec<_> = scene.parts.iter().map(|p| p.solid.world_aabb(&p.start)).collect();
    use parry3d_f64::bounding_volume::BoundingVolume;
    let assembly = scene.parts.iter().map(|p| p.solid.world_aabb(&p.goal)).reduce(|a, b| a.merged(&b)).unwrap();
    for (i, a) in boxes.iter().enumerate() {
        assert!(!a.intersects(&assembly), "part {i} waits on the assembly");
        for b in &boxes[i + 1..] {
            assert!(!a.intersects(b), "waiting parts overlap");
        }
    }
}
