//! A catalogue of bad inputs (issue #9): every one is exit status 2 or an
//! `Error::Input` naming the file, the field and the reason, never a panic.
//! Scene keys and values, mesh files, sizes, robot models and hand-edited
//! plans for `kumitate simulate`. What scene_validation.rs and cli.rs already
//! cover is not repeated here.

use crate::cli::{assert_bad_input, assert_no_panic, kumitate, text};
use crate::common::*;
use crate::scene_validation::{mesh_part, scene_text, CUBE, HEADER};
use kumitate::robot::Robot;
use kumitate::scene::load_str;
use kumitate::Error;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Asserts that `result` is an `Error::Input` (exit status 2) whose message
/// contains every one of `needles`. Returns the message.
#[track_caller]
pub fn expect_input<T>(result: kumitate::Result<T>, needles: &[&str]) -> String {
    let e = match result {
        Ok(_) => panic!("expected an input error, got Ok (needles {needles:?})"),
        Err(e) => e,
    };
    let message = format!("{e}");
    assert!(matches!(e, Error::Input { .. }), "expected Error::Input, got {e:?}");
    assert_eq!(e.exit_status(), 2, "bad input exits with 2");
    for needle in needles {
        assert!(message.contains(needle), "the message should contain {needle:?}: {message}");
    }
    message
}

/// Loads `text` as the scene file `dir/name`.
fn load_as(dir: &Path, name: &str, text: &str) -> kumitate::Result<kumitate::scene::Scene> {
    load_str(text, &dir.join(name))
}

/// A folder that holds no files: for scenes that reference none.
fn nowhere() -> PathBuf {
    std::env::temp_dir().join("kumitate-tests-no-files")
}

/// The message of a scene whose `CUBE` part has `from` replaced by `to`.
#[track_caller]
fn cube_error(name: &str, from: &str, to: &str, needles: &[&str]) -> String {
    assert!(CUBE.contains(from), "{from:?} is not in the base part");
    let text = scene_text(&CUBE.replace(from, to));
    let mut all = vec![name];
    all.extend_from_slice(needles);
    expect_input(load_as(&nowhere(), name, &text), &all)
}

// ---------------------------------------------------------------- TOML

#[test]
fn malformed_toml_names_the_line() {
    let cases: [(&str, &str, &str); 6] = [
        ("unclosed_string.toml", "name = \"a\"", "name = \"a"),
        ("unclosed_array.toml", "cells = [[0, 0, 0]] }", "cells = [[0, 0, 0] }"),
        ("duplicate_key.toml", "density = 700.0", "density = 700.0\ndensity = 800.0"),
        ("bare_value.toml", "density = 700.0", "density = 700.0\n700.0"),
        ("bad_escape.toml", "name = \"a\"", "name = \"\\q\""),
        ("no_equals.toml", "density = 700.0", "density 700.0"),
    ];
    for (name, from, to) in cases {
        cube_error(name, from, to, &["line "]);
    }
    // A table given twice.
    let text = format!("{HEADER}[table]\nheight = 0.0\n[table]\nheight = 1.0\n{CUBE}");
    expect_input(load_as(&nowhere(), "two_tables.toml", &text), &["two_tables.toml", "line ", "table"]);
}

#[test]
fn wrong_value_types_name_the_key() {
    // (file, replaced, replacement, the key named on the reported line)
    let cases: [(&str, &str, &str, &str); 9] = [
        ("density_string.toml", "density = 700.0", "density = \"heavy\"", "density"),
        ("cells_integer.toml", "cells = [[0, 0, 0]]", "cells = 3", "cells"),
        ("cube_string.toml", "cube = 30.0", "cube = \"30\"", "cube"),
        ("cells_float.toml", "cells = [[0, 0, 0]]", "cells = [[0.5, 0, 0]]", "cells"),
        ("cells_short.toml", "cells = [[0, 0, 0]]", "cells = [[0, 0]]", "cells"),
        ("cells_too_large.toml", "cells = [[0, 0, 0]]", "cells = [[99999999999999999999, 0, 0]]", "cells"),
        ("name_bool.toml", "name = \"a\"", "name = true", "name"),
        ("pose_string.toml", "density = 700.0", "density = 700.0\npose = \"origin\"", "pose"),
        ("xyz_short.toml", "density = 700.0", "density = 700.0\npose = { xyz = [1.0, 2.0] }", "xyz"),
    ];
    for (name, from, to, key) in cases {
        let message = cube_error(name, from, to, &["line ", key]);
        assert!(message.contains("invalid") || message.contains("expected") || message.contains("too large"), "{name}: the reason: {message}");
    }
    let top_level = [
        ("units_number.toml", HEADER.replace("units = \"mm\"", "units = 1000"), "units"),
        ("height_bool.toml", format!("{HEADER}[table]\nheight = true\n"), "height"),
        ("rotations_float.toml", format!("{HEADER}[planner]\ngrasp_rotations = 2.5\n"), "grasp_rotations"),
        ("part_integer.toml", format!("{HEADER}part = 3\n"), "part"),
    ];
    for (name, text, key) in top_level {
        let text = if name == "part_integer.toml" { text } else { format!("{text}{CUBE}") };
        expect_input(load_as(&nowhere(), name, &text), &[name, "line ", key, "invalid"]);
    }
}

#[test]
fn huge_polycube_cell_indices_are_an_error_not_an_allocation() {
    // Cells far apart would need a grid of billions of cubes (or overflow i64).
    for (name, cells) in [
        ("far.toml", "[[0, 0, 0], [1000000, 1000000, 1000000]]"),
        ("i64_max.toml", "[[0, 0, 0], [9223372036854775807, 0, 0]]"),
        ("i64_span.toml", "[[-9223372036854775808, 0, 0], [9223372036854775807, 0, 0]]"),
    ] {
        // Out of range (i64's ends) or, within range, a grid too large.
        let message = cube_error(name, "[[0, 0, 0]]", cells, &["part[0].polycube.cells"]);
        assert!(message.contains("grid") || message.contains("out of range"), "{message}");
    }
    // A long but connected bar is fine.
    let bar: Vec<String> = (0..500).map(|i| format!("[{i}, 0, 0]")).collect();
    let text = scene_text(&CUBE.replace("[[0, 0, 0]]", &format!("[{}]", bar.join(", "))).replace("cube = 30.0", "cube = 1.0"));
    let scene = load_as(&nowhere(), "bar.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    assert_rel(scene.parts[0].solid.unit_mass.volume, 500.0 * 1e-9, 1e-9, "500 cubes of 1 mm");
}

// ---------------------------------------------------------------- STL

fn box_30mm() -> kumitate::geometry::TriangleMesh {
    cuboid([0.0; 3], [30.0, 30.0, 30.0])
}

#[test]
fn a_binary_stl_whose_triangle_count_disagrees_with_its_length() {
    let dir = scratch("bad_binary_stl");
    let whole = binary_stl(&box_30mm(), b"kumitate test");
    // Truncated by 10 bytes, padded by 7, and a count of u32::MAX; also with a
    // header that starts with "solid" as some exporters write.
    let mut huge_count = whole.clone();
    huge_count[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    let mut solid_header = binary_stl(&box_30mm(), b"solid exported");
    solid_header.truncate(solid_header.len() - 50);
    let cases: [(&str, Vec<u8>, &str); 4] = [
        ("truncated.stl", whole[..whole.len() - 10].to_vec(), "announces 12 triangles (684 bytes) but the file has 674 bytes"),
        ("padded.stl", [whole.clone(), vec![0; 7]].concat(), "but the file has 691 bytes"),
        ("huge_count.stl", huge_count, "announces 4294967295 triangles"),
        ("solid_header.stl", solid_header, "announces 12 triangles"),
    ];
    for (name, bytes, reason) in cases {
        std::fs::write(dir.join(name), bytes).unwrap();
        expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part(name))), &[name, "part[0].mesh", reason]);
    }
    // Shorter than a binary header.
    std::fs::write(dir.join("short.stl"), &whole[..40]).unwrap();
    expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part("short.stl"))), &["short.stl", "part[0].mesh", "not an STL file (40 bytes"]);
}

#[test]
fn ascii_stl_defects_name_the_line() {
    let dir = scratch("bad_ascii_stl");
    let good = ascii_stl(&box_30mm(), "box");
    let first_vertex = good.lines().position(|l| l.trim_start().starts_with("vertex")).unwrap() + 1;
    let cases: [(&str, String, String); 5] = [
        ("no_endsolid.stl", good.replace("endsolid box\n", ""), "truncated: no 'endsolid'".into()),
        ("two_vertices.stl", good.replacen("      vertex 30.0 30.0 30.0\n", "", 1), "vertices, expected 3".into()),
        ("nan_vertex.stl", good.replacen("vertex 0.0 0.0 0.0", "vertex nan 0.0 0.0", 1), "three finite numbers".into()),
        ("word_vertex.stl", replace_line(&good, first_vertex, "      vertex 0.0 zero 0.0"), format!("line {first_vertex}: a vertex needs three finite numbers")),
        ("stray_word.stl", good.replacen("outer loop", "outer loop\n    colour red", 1), "unexpected 'colour'".into()),
    ];
    for (name, text, reason) in cases {
        std::fs::write(dir.join(name), text).unwrap();
        expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part(name))), &[name, "part[0].mesh", &reason]);
    }
}

/// `text` with its line `line` (1-based) replaced.
fn replace_line(text: &str, line: usize, with: &str) -> String {
    text.lines().enumerate().map(|(i, l)| if i + 1 == line { with.to_string() } else { l.to_string() } + "\n").collect()
}

// ---------------------------------------------------------------- OBJ

#[test]
fn obj_face_indices_out_of_range_zero_or_too_negative() {
    let dir = scratch("bad_obj_faces");
    let good = obj_text(&box_30mm());
    let cases: [(&str, &str, &str); 6] = [
        ("past_the_end.obj", "f 1 2 99", "face index 99 is out of range (the file has 8 vertices)"),
        ("zero.obj", "f 0 1 2", "face index 0 is out of range"),
        ("too_negative.obj", "f -9 1 2", "face index -9 is out of range"),
        ("two_corners.obj", "f 1 2", "a face needs at least 3 vertices"),
        ("word.obj", "f 1 two 3", "bad face index 'two'"),
        ("huge.obj", "f 1 2 99999999999999999999", "bad face index"),
    ];
    for (name, face, reason) in cases {
        std::fs::write(dir.join(name), format!("{good}{face}\n")).unwrap();
        let message = expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part(name))), &[name, "part[0].mesh", reason]);
        assert!(message.contains("line 23"), "the face's line: {message}");
    }
}

#[test]
fn obj_negative_indices_count_back_from_the_last_vertex() {
    // The same box with every face written relative to the vertices read so far.
    let dir = scratch("relative_obj");
    let mesh = box_30mm();
    let n = mesh.vertices.len() as i64;
    let mut text: String = mesh.vertices.iter().map(|p| format!("v {} {} {}\n", p.x, p.y, p.z)).collect();
    for t in &mesh.triangles {
        text += &format!("f {} {} {}\n", t[0] as i64 - n, t[1] as i64 - n, t[2] as i64 - n);
    }
    std::fs::write(dir.join("relative.obj"), text).unwrap();
    let scene = load_as(&dir, "scene.toml", &scene_text(&mesh_part("relative.obj"))).unwrap_or_else(|e| panic!("{e}"));
    assert_rel(scene.parts[0].solid.unit_mass.volume, 2.7e-5, 1e-9, "30 mm cube");
}

#[test]
fn obj_vertices_must_be_three_finite_numbers() {
    let dir = scratch("bad_obj_vertices");
    let good = obj_text(&box_30mm());
    let origin = "v 0.0 0.0 0.0";
    let line = format!("line {}", good.lines().position(|l| l == origin).expect("the box has a corner at the origin") + 1);
    let cases: [(&str, &str, &str); 5] = [
        ("word.obj", "v 30.0 thirty 0.0", "a vertex needs three finite numbers, found 'v 30.0 thirty 0.0'"),
        ("two.obj", "v 30.0 0.0", "a vertex needs three finite numbers"),
        ("nan.obj", "v nan 0.0 0.0", "found 'v nan 0.0 0.0'"),
        ("overflow.obj", "v 1e999 0.0 0.0", "three finite numbers"),
        ("empty.obj", "v", "three finite numbers"),
    ];
    for (name, vertex, reason) in cases {
        let text = good.replacen(origin, vertex, 1);
        std::fs::write(dir.join(name), text).unwrap();
        expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part(name))), &[name, "part[0].mesh", &line, reason]);
    }
    std::fs::write(dir.join("latin1.obj"), [good.as_bytes(), b"# caf\xe9\n"].concat()).unwrap();
    expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part("latin1.obj"))), &["latin1.obj", "part[0].mesh", "not UTF-8"]);
}

// ---------------------------------------------------------------- degenerate and self-intersecting meshes

#[test]
fn a_triangle_with_a_repeated_corner_is_dropped() {
    // Zero area because two corners coincide: welding removes it, the box stays closed.
    let dir = scratch("repeated_corner");
    let mut mesh = box_30mm();
    mesh.triangles.push([0, 0, 1]);
    std::fs::write(dir.join("box.stl"), ascii_stl(&mesh, "box")).unwrap();
    let scene = load_as(&dir, "scene.toml", &scene_text(&mesh_part("box.stl"))).unwrap_or_else(|e| panic!("{e}"));
    assert_rel(scene.parts[0].solid.unit_mass.volume, 2.7e-5, 1e-9, "the box's volume");
    assert_eq!(scene.parts[0].solid.surface.triangles.len(), 12, "the degenerate triangle is gone");
}

/// The 30 mm box with the edge (0,0,30)-(30,0,30) split at its middle on the
/// front face only, and the T-junction on the top face closed by a zero-area
/// sliver (three collinear corners): closed, consistently wound, degenerate.
fn box_with_a_sliver() -> String {
    let v = "v 0 0 0\nv 30 0 0\nv 30 30 0\nv 0 30 0\nv 0 0 30\nv 30 0 30\nv 30 30 30\nv 0 30 30\nv 15 0 30\n";
    // Bottom, back, left, right as usual; front (y = 0) fanned from the midpoint 9;
    // top (z = 30) without the midpoint; the sliver 5-6-9 closes the edge.
    let f = "f 1 3 2\nf 1 4 3\nf 4 8 7\nf 4 7 3\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n\
             f 1 2 9\nf 2 6 9\nf 1 9 5\n\
             f 5 6 7\nf 5 7 8\n\
             f 5 9 6\n";
    format!("{v}{f}")
}

#[test]
fn a_zero_area_sliver_is_an_error_naming_the_triangle() {
    let dir = scratch("sliver");
    std::fs::write(dir.join("sliver.obj"), box_with_a_sliver()).unwrap();
    expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part("sliver.obj"))), &["sliver.obj", "part[0].mesh", "zero area"]);
}

/// Two boxes in one mesh file, each closed, the second poking through the first.
fn overlapping_boxes() -> String {
    let a = cuboid([0.0; 3], [30.0, 30.0, 30.0]);
    let b = cuboid([15.0, 5.0, 5.0], [45.0, 25.0, 25.0]);
    let mut text = obj_text(&a);
    for p in &b.vertices {
        text += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &b.triangles {
        text += &format!("f {} {} {}\n", t[0] + 9, t[1] + 9, t[2] + 9);
    }
    text
}

#[test]
fn a_self_intersecting_mesh_is_an_error() {
    // Closed and consistently wound, but its volume would count the overlap twice.
    let dir = scratch("self_intersecting");
    std::fs::write(dir.join("overlap.obj"), overlapping_boxes()).unwrap();
    expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part("overlap.obj"))), &["overlap.obj", "part[0].mesh", "intersects itself"]);
    // Through the command line too.
    std::fs::write(dir.join("scene.toml"), scene_text(&mesh_part("overlap.obj"))).unwrap();
    let output = kumitate(&["check", dir.join("scene.toml").to_str().unwrap()]);
    assert_bad_input(&output, "overlap.obj", &["part[0].mesh", "intersects itself"]);
}

#[test]
fn a_finely_tessellated_cylinder_does_not_intersect_itself() {
    // 4,096 triangles, the caps fans of slivers 0.35 degrees wide around one
    // corner: thin, but neither degenerate nor crossing.
    let mesh = cylinder(0.01, 0.0, 0.02, 1024);
    let started = std::time::Instant::now();
    assert_eq!(kumitate::geometry::self_intersection::self_intersection(&mesh), None);
    eprintln!("self-intersection check of {} triangles: {:.3} s", mesh.triangles.len(), started.elapsed().as_secs_f64());
    assert_eq!(mesh.find_degenerate_triangle(), None);
}

#[test]
fn a_triangle_piercing_a_neighbour_it_shares_a_corner_with() {
    // Two triangles meeting at the origin; the second's far edge passes
    // vertically through the first at (0.5, 0.5, 0).
    use kumitate::math::Point3;
    let mesh = kumitate::geometry::TriangleMesh {
        vertices: vec![Point3::origin(), Point3::new(2.0, 0.0, 0.0), Point3::new(0.0, 2.0, 0.0), Point3::new(0.5, 0.5, -1.0), Point3::new(0.5, 0.5, 1.0)],
        triangles: vec![[0, 1, 2], [0, 3, 4]],
    };
    let crossing = kumitate::geometry::self_intersection::self_intersection(&mesh).expect("a crossing");
    assert_eq!((crossing.edge, crossing.triangle), ([3, 4], 0));
    assert!((crossing.point - Point3::new(0.5, 0.5, 0.0)).norm() < 1e-12, "{:?}", crossing.point);
}

#[test]
fn two_boxes_sharing_an_edge_are_non_manifold() {
    let dir = scratch("shared_edge");
    let a = cuboid([0.0; 3], [30.0, 30.0, 30.0]);
    let b = cuboid([30.0, 30.0, 0.0], [60.0, 60.0, 30.0]);
    let mut mesh = a.clone();
    mesh.vertices.extend(b.vertices.iter().copied());
    mesh.triangles.extend(b.triangles.iter().map(|t| t.map(|i| i + 8)));
    std::fs::write(dir.join("bowtie.stl"), ascii_stl(&mesh, "bowtie")).unwrap();
    expect_input(load_as(&dir, "scene.toml", &scene_text(&mesh_part("bowtie.stl"))), &["bowtie.stl", "part[0].mesh", "non-manifold"]);
}

// ---------------------------------------------------------------- numbers

#[test]
fn nan_and_infinity_in_every_kind_of_number() {
    let with_part = |section: &str| format!("{HEADER}{section}\n{CUBE}");
    let in_part = |key: &str| scene_text(&CUBE.replace("density = 700.0", &format!("density = 700.0\n{key}")));
    let cases: Vec<(&str, String, &str)> = vec![
        ("quat.toml", in_part("pose = { quat = [nan, 0.0, 0.0, 0.0] }"), "part[0].pose.quat"),
        ("start_xyz.toml", in_part("start = { xyz = [400.0, inf, 0.0] }"), "part[0].start.xyz"),
        ("start_rpy.toml", in_part("start = { rpy = [0.0, 0.0, nan] }"), "part[0].start.rpy"),
        ("start_quat.toml", in_part("start = { quat = [-inf, 0.0, 0.0, 0.0] }"), "part[0].start.quat"),
        ("center.toml", with_part("[table]\ncenter = [nan, 0.0]"), "table.center"),
        ("size.toml", with_part("[table]\nsize = [800.0, inf]"), "table.size"),
        ("assembly.toml", with_part("[assembly]\npose = { xyz = [450.0, 0.0, nan] }"), "assembly.pose.xyz"),
        ("robot_pose.toml", with_part("[robot]\npose = { rpy = [0.0, -inf, 0.0] }"), "robot.pose.rpy"),
        ("friction.toml", with_part("[planner]\nfriction = nan"), "planner.friction"),
        ("offset.toml", with_part("[planner]\nstarting_offset = inf"), "planner.starting_offset"),
        ("samples.toml", with_part("[planner]\ngrasp_sample_density = nan"), "planner.grasp_sample_density"),
        ("support.toml", with_part("[planner]\nsupport_angle = -nan"), "planner.support_angle"),
    ];
    for (name, text, field) in cases {
        expect_input(load_as(&nowhere(), name, &text), &[name, field, "not a finite number"]);
    }
    // A literal too large for a double is infinite (or refused by the TOML reader).
    let message = cube_error("overflow.toml", "density = 700.0", "density = 1e999", &[]);
    assert!(message.contains("density") || message.contains("line 8"), "{message}");
}

#[test]
fn grasp_sample_density_has_an_upper_bound() {
    // 1e12 samples per cm^2 would be trillions of rays (and memory) per part.
    let text = format!("{HEADER}[planner]\ngrasp_sample_density = 1e12\n{CUBE}");
    expect_input(load_as(&nowhere(), "samples.toml", &text), &["samples.toml", "planner.grasp_sample_density", "at most"]);
}

// ---------------------------------------------------------------- sizes

/// A one-cube scene in metres with edge `cube` (m) and the given start pose.
fn cube_in_metres(cube: &str, start: &str) -> String {
    format!(
        "schema = \"kumitate.scene/1\"\nname = \"size\"\nunits = \"m\"\n[[part]]\nname = \"a\"\npolycube = {{ cube = {cube}, cells = [[0, 0, 0]] }}\ndensity = 700.0\n{start}"
    )
}

#[test]
fn a_part_a_million_metres_large_is_an_error_about_the_units() {
    let text = cube_in_metres("1e6", "start = { xyz = [0.0, 3e6, 0.0] }\n");
    expect_input(load_as(&nowhere(), "huge.toml", &text), &["huge.toml", "part[0]", "1e6 m large", "units"]);
    // A mesh part too.
    let dir = scratch("huge_mesh");
    write_obj(&dir, "big.obj", &cuboid([0.0; 3], [1e6, 1e6, 1e6]));
    let text = mesh_part("big.obj") + "start = { xyz = [0.0, 3e9, 0.0] }\n";
    let text = scene_text(&text).replace("units = \"mm\"", "units = \"m\"");
    expect_input(load_as(&dir, "scene.toml", &text), &["big.obj", "part[0].mesh", "units"]);
}

#[test]
fn a_part_a_nanometre_large_is_an_error_about_the_units() {
    let text = cube_in_metres("1e-9", "");
    expect_input(load_as(&nowhere(), "tiny.toml", &text), &["tiny.toml", "part[0]", "units"]);
    let text = scene_text(&CUBE.replace("cube = 30.0", "cube = 1e-300"));
    expect_input(load_as(&nowhere(), "denormal.toml", &text), &["denormal.toml", "part[0]", "units"]);
}

/// The sequence of a scene: its optimal orders, the best score and the
/// insertion direction of the best order's first step.
fn single_order(scene: &kumitate::scene::Scene) -> (Vec<Vec<usize>>, f64, kumitate::math::Vec3) {
    let contacts = kumitate::scene::ContactGraph::build(scene);
    let gripper = kumitate::grasp::Gripper::for_scene(scene).unwrap_or_else(|e| panic!("{e}"));
    let sets = kumitate::grasp::plan_scene(scene, &gripper, 0, false);
    let found = kumitate::sequence::plan(scene, &contacts, &sets, Default::default(), kumitate::sequence::Search::Subsets, None).unwrap_or_else(|e| panic!("{e}"));
    let direction = found.orders[0].steps[0].direction;
    (found.optimal, found.best, direction)
}

#[test]
fn huge_lengths_elsewhere_are_errors_or_harmless() {
    // A part or the assembly placed 1e300 mm away, a contact tolerance of
    // 1e300 mm: errors naming the field.
    let far_part = scene_text(&CUBE.replace("density = 700.0", "density = 700.0\npose = { xyz = [1e300, 0.0, 0.0] }"));
    expect_input(load_as(&nowhere(), "far_part.toml", &far_part), &["far_part.toml", "part[0].pose", "far beyond the table"]);
    let far_assembly = format!("{HEADER}[assembly]\npose = {{ xyz = [1e300, 0.0, 0.0] }}\n{CUBE}");
    expect_input(load_as(&nowhere(), "far_assembly.toml", &far_assembly), &["far_assembly.toml", "part[0].pose", "far beyond the table"]);
    let tolerance = format!("{HEADER}[planner]\ncontact_tolerance = 1e300\n{CUBE}");
    expect_input(load_as(&nowhere(), "tolerance.toml", &tolerance), &["tolerance.toml", "planner.contact_tolerance", "more than the 10 mm"]);
    // The default scene, for comparison: the cube is lifted straight up.
    let reference = load_as(&nowhere(), "reference.toml", &scene_text(CUBE)).unwrap_or_else(|e| panic!("{e}"));
    let (orders, best, direction) = single_order(&reference);
    assert_eq!((orders, direction), (vec![vec![0]], kumitate::math::Vec3::z()));
    // A table a thousand kilometres wide is kept as given; a starting offset of
    // 1e300 mm only lengthens the sweep, which nothing is in the way of: the
    // same order, direction and score.
    let table = load_as(&nowhere(), "table.toml", &format!("{HEADER}[table]\nsize = [1e9, 1e9]\n{CUBE}")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(table.table.size, [1e6, 1e6], "metres");
    assert!(table.warnings.is_empty(), "{:?}", table.warnings);
    let offset = load_as(&nowhere(), "offset.toml", &format!("{HEADER}[planner]\nstarting_offset = 1e300\n{CUBE}")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(offset.planner.starting_offset, 1e297, "metres");
    for scene in [&table, &offset] {
        assert_eq!(scene.parts.len(), 1);
        assert_eq!(scene.parts[0].goal, reference.parts[0].goal, "{}: the cube stands where it does by default", scene.path.display());
        assert_eq!(single_order(scene), (vec![vec![0]], best, kumitate::math::Vec3::z()), "{}", scene.path.display());
    }
}

// ---------------------------------------------------------------- a part in the air

#[test]
fn a_floating_part_is_a_warning_and_no_feasible_order() {
    let dir = scratch("floating");
    let floater = CUBE.replace("density = 700.0", "density = 700.0\npose = { xyz = [0.0, 0.0, 100.0] }");
    let scene = dir.join("float.toml");
    std::fs::write(&scene, scene_text(&floater)).unwrap();
    let output = kumitate(&["check", scene.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output.stderr));
    assert!(text(&output.stdout).contains("warning: part \"a\" touches neither the table nor another part"), "{}", text(&output.stdout));
    let output = kumitate(&["sequence", scene.to_str().unwrap(), "--no-cache"]);
    assert_eq!(output.status.code(), Some(1), "no solution: {}", text(&output.stderr));
    assert_no_panic(&text(&output.stderr));
    let stdout = text(&output.stdout);
    assert!(stdout.contains("nothing supports it from below") && stdout.contains("no feasible order"), "{stdout}");
}

// ---------------------------------------------------------------- robot models

/// The bundled robot.toml with its URDF replaced by `urdf`, written into `dir`.
fn robot_toml_with_urdf(dir: &Path, urdf: &str) -> PathBuf {
    let bundled = std::fs::read_to_string(manifest_dir().join("robots/nextage/robot.toml")).unwrap();
    assert!(bundled.contains("urdf = \"nextage.urdf\""));
    let path = dir.join("robot.toml");
    std::fs::write(&path, bundled.replace("urdf = \"nextage.urdf\"", &format!("urdf = \"{urdf}\""))).unwrap();
    path
}

#[test]
fn a_scene_naming_a_missing_or_broken_robot_toml() {
    let dir = scratch("missing_robot");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, format!("{HEADER}[robot]\nmodel = \"missing.toml\"\n{CUBE}")).unwrap();
    assert_bad_input(&kumitate(&["check", scene.to_str().unwrap()]), "missing.toml", &["robot.model", "does not exist"]);
    std::fs::write(dir.join("garbage.toml"), "this is [not toml").unwrap();
    std::fs::write(&scene, format!("{HEADER}[robot]\nmodel = \"garbage.toml\"\n{CUBE}")).unwrap();
    assert_bad_input(&kumitate(&["check", scene.to_str().unwrap()]), "garbage.toml", &["robot.model"]);
}

#[test]
fn a_robot_toml_pointing_to_a_garbage_urdf() {
    let dir = scratch("garbage_urdf");
    std::fs::write(dir.join("garbage.urdf"), "<robot name=\"r\"><link name=").unwrap();
    let robot = robot_toml_with_urdf(&dir, "garbage.urdf");
    assert_bad_input(&kumitate(&["robot", robot.to_str().unwrap()]), "garbage.urdf", &["not a valid URDF"]);
    // `plan` stops at the robot, before planning anything.
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, format!("{HEADER}[robot]\nmodel = \"robot.toml\"\n{CUBE}")).unwrap();
    let out = dir.join("out");
    assert_bad_input(&kumitate(&["plan", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet", "--no-cache"]), "garbage.urdf", &["not a valid URDF"]);
    // And a URDF that is not there.
    let robot = robot_toml_with_urdf(&dir, "absent.urdf");
    assert_bad_input(&kumitate(&["robot", robot.to_str().unwrap()]), "absent.urdf", &[]);
}

#[test]
fn urdf_numbers_must_be_finite() {
    let joint = |origin: &str, limit: &str| {
        format!(
            "<robot name=\"r\"><link name=\"base\"/><link name=\"arm\"/>\
             <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>\
             <origin {origin}/><axis xyz=\"0 0 1\"/><limit {limit} effort=\"1\"/></joint></robot>"
        )
    };
    let path = Path::new("bad.urdf");
    let good = joint("xyz=\"0 0 0.1\" rpy=\"0 0 0\"", "lower=\"-1\" upper=\"1\" velocity=\"1\"");
    kumitate::robot::KinematicModel::from_urdf_str(&good, path).unwrap_or_else(|e| panic!("{e}"));
    for (origin, limit, reason) in [
        ("xyz=\"0 nan 0.1\" rpy=\"0 0 0\"", "lower=\"-1\" upper=\"1\" velocity=\"1\"", "origin"),
        ("xyz=\"0 0 0.1\" rpy=\"inf 0 0\"", "lower=\"-1\" upper=\"1\" velocity=\"1\"", "origin"),
        ("xyz=\"0 0 0.1\" rpy=\"0 0 0\"", "lower=\"-1\" upper=\"nan\" velocity=\"1\"", "limits"),
        ("xyz=\"0 0 0.1\" rpy=\"0 0 0\"", "lower=\"-1\" upper=\"1\" velocity=\"nan\"", "velocity"),
        ("xyz=\"0 0 0.1\" rpy=\"0 0 0\"", "lower=\"-1\" upper=\"1\" velocity=\"-1\"", "velocity"),
    ] {
        expect_input(kumitate::robot::KinematicModel::from_urdf_str(&joint(origin, limit), path), &["bad.urdf", "joint j", reason]);
    }
}

#[test]
fn an_arm_joint_without_a_velocity_limit() {
    // Timing a move of that joint would take forever (distance / 0).
    let dir = scratch("zero_velocity");
    let urdf = std::fs::read_to_string(manifest_dir().join("robots/nextage/nextage.urdf")).unwrap();
    // LARM_JOINT0's velocity limit set to 0.
    let joint = urdf.find("<joint name=\"LARM_JOINT0\"").expect("LARM_JOINT0");
    let value = joint + urdf[joint..].find("velocity=\"").expect("its velocity") + "velocity=\"".len();
    let end = value + urdf[value..].find('"').unwrap();
    std::fs::write(dir.join("slow.urdf"), format!("{}0{}", &urdf[..value], &urdf[end..])).unwrap();
    let robot = robot_toml_with_urdf(&dir, "slow.urdf");
    expect_input(Robot::load(&robot), &["robot.toml", "groups.left", "LARM_JOINT0", "velocity"]);
}

// ---------------------------------------------------------------- plan.json for `kumitate simulate`

/// A minimal plan that `kumitate simulate` accepts: the one-cube scene, the
/// bundled robot, one step and a short trajectory that holds the robot at home.
/// It records no `scene_sha256` or `trajectory_sha256`, as plans written
/// before kumitate recorded them: the replay accepts it and says what it
/// could not check (tests/replay.rs adds the digests).
pub struct PlanFixture {
    /// The folder of plan.json, trajectory.csv and scene.toml (removed with the fixture).
    pub dir: Scratch,
    /// plan.json's document.
    pub doc: Value,
    /// trajectory.csv's text.
    pub csv: String,
}

impl PlanFixture {
    /// The fixture in a fresh scratch folder `name` (nothing written yet).
    pub fn new(name: &str) -> PlanFixture {
        let dir = scratch(name);
        let scene = dir.join("scene.toml");
        std::fs::write(&scene, scene_text(CUBE)).unwrap();
        let robot = Robot::load(&Robot::bundled_path()).unwrap_or_else(|e| panic!("{e}"));
        let segment = |kind: &str, k: usize| json!({ "kind": kind, "start_s": k as f64 * 0.01, "end_s": (k + 1) as f64 * 0.01 });
        let doc = json!({
            "schema": "kumitate.plan/1",
            "scene_file": scene.display().to_string(),
            "robot_file": Robot::bundled_path().display().to_string(),
            "steps": [{ "part": "a", "arm": "left", "segments": [segment("preshape", 0), segment("transit", 1), segment("grasp", 2), segment("transfer", 3), segment("release", 4), segment("retreat", 5), segment("transit", 6)] }],
        });
        PlanFixture { dir, doc, csv: home_trajectory(&robot, 8) }
    }

    /// plan.json's path.
    pub fn plan(&self) -> PathBuf {
        self.dir.join("plan.json")
    }

    /// Writes plan.json and trajectory.csv.
    pub fn write(&self) -> &Self {
        std::fs::write(self.plan(), serde_json::to_string_pretty(&self.doc).unwrap()).unwrap();
        std::fs::write(self.dir.join("trajectory.csv"), &self.csv).unwrap();
        self
    }

    /// `kumitate simulate` through the library: the verdict.
    pub fn simulate(&self) -> kumitate::Result<kumitate::sim::execute::SimulationReport> {
        self.replay().map(|r| r.report)
    }

    /// `kumitate simulate` through the library: the verdict and what it could not check.
    pub fn replay(&self) -> kumitate::Result<kumitate::pipeline::Replayed> {
        let options = kumitate::pipeline::ReplayOptions { render: false, time_limit: kumitate::progress::TimeLimit::none() };
        kumitate::pipeline::simulate(&self.plan(), &options)
    }
}

/// trajectory.csv with `rows` samples 10 ms apart, every joint at home, hands open.
pub fn home_trajectory(robot: &Robot, rows: usize) -> String {
    let columns = kumitate::motion::timing::trajectory_joints(robot);
    let names: Vec<&str> = columns.iter().map(|&i| robot.model.joints[robot.model.movable[i]].name.as_str()).collect();
    let mut csv = format!("t,{},left_gripper,right_gripper\n", names.join(","));
    for k in 0..rows {
        let values: Vec<String> = columns.iter().map(|&i| robot.home[i].to_string()).collect();
        csv += &format!("{},{},0.085,0.085\n", k as f64 * 0.01, values.join(","));
    }
    csv
}

#[test]
fn the_plan_fixture_is_accepted() {
    let fixture = PlanFixture::new("plan_fixture");
    let report = fixture.write().simulate().unwrap_or_else(|e| panic!("{e}"));
    // One step simulated. It fails: the robot stays at home with its hands
    // open, so the cube is never carried to its goal (it stays where it waits).
    assert_eq!(report.steps.len(), 1);
    let step = &report.steps[0];
    assert_eq!(step.part, "a");
    assert!(!step.success && !report.success, "{step:?}");
    assert!(step.position_error_mm > 50.0, "the cube is far from its goal: {step:?}");
    assert!(step.stable_after_release && step.disturbed.is_empty(), "and undisturbed: {step:?}");
}

#[test]
fn simulate_rejects_plans_that_are_not_json_or_not_a_plan() {
    let fixture = PlanFixture::new("plan_not_json");
    fixture.write();
    let whole = std::fs::read_to_string(fixture.plan()).unwrap();
    for (bytes, needles) in [
        (whole[..whole.len() / 2].to_string(), vec!["not JSON"]),
        ("".to_string(), vec!["not JSON"]),
        (whole.replacen("0.01", "0.01.5", 1), vec!["not JSON"]),
        (whole.replacen("0.01", "NaN", 1), vec!["not JSON"]),
        (whole.replacen("0.01", "1e999", 1), vec!["not JSON"]),
        ("[1, 2, 3]".to_string(), vec!["schema"]),
        (whole.replace("kumitate.plan/1", "kumitate.plan/2"), vec!["schema", "kumitate.plan/1"]),
    ] {
        std::fs::write(fixture.plan(), &bytes).unwrap();
        let mut all = vec!["plan.json"];
        all.extend(needles);
        expect_input(fixture.simulate(), &all);
    }
    // Through the command line.
    std::fs::write(fixture.plan(), &whole[..whole.len() / 3]).unwrap();
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "plan.json", &["not JSON"]);
}

/// A field path in the fixture's document and what to put there (None: remove it).
type Edit = (&'static str, Option<Value>, &'static str);

/// Sets (or removes) the value at a path like `steps.0.segments.1.start_s`.
fn edit(doc: &mut Value, path: &str, value: Option<Value>) {
    let (parent, last) = path.rsplit_once('.').map(|(p, l)| (Some(p), l)).unwrap_or((None, path));
    let mut node = doc;
    for key in parent.map(|p| p.split('.').collect::<Vec<_>>()).unwrap_or_default() {
        node = match key.parse::<usize>() {
            Ok(i) => &mut node[i],
            Err(_) => &mut node[key],
        };
    }
    match (value, last.parse::<usize>()) {
        (Some(v), Ok(i)) => node[i] = v,
        (Some(v), Err(_)) => node[last] = v,
        (None, Ok(i)) => {
            node.as_array_mut().unwrap().remove(i);
        }
        (None, Err(_)) => {
            node.as_object_mut().unwrap().remove(last);
        }
    }
}

#[test]
fn simulate_names_the_missing_or_mistyped_field() {
    let edits: Vec<Edit> = vec![
        ("schema", None, "schema"),
        ("schema", Some(json!(1)), "schema"),
        ("scene_file", None, "scene_file"),
        ("robot_file", Some(json!(["robot.toml"])), "robot_file"),
        ("steps", None, "steps"),
        ("steps", Some(json!({ "part": "a" })), "steps"),
        ("steps.0.part", None, "steps[0].part"),
        ("steps.0.part", Some(json!(3)), "steps[0].part"),
        ("steps.0.part", Some(json!("nonexistent")), "the scene has no part \"nonexistent\""),
        ("steps.0.arm", Some(json!("middle")), "steps[0].arm"),
        ("steps.0.segments", Some(json!("transit")), "steps[0].segments"),
        ("steps.0.segments.3", None, "no transfer segment"),
        ("steps.0.segments.2", None, "no grasp segment"),
        ("steps.0.segments.4.kind", Some(json!("Release")), "no release segment"),
        ("steps.0.segments.5.kind", Some(json!("Retreat")), "no retreat segment"),
        ("steps.0.segments.3.start_s", Some(json!("NaN")), "transfer.start_s is missing or not a time"),
        ("steps.0.segments.3.end_s", Some(json!("Infinity")), "transfer.end_s"),
        ("steps.0.segments.5.end_s", Some(json!(-1.0)), "retreat.end_s"),
        ("steps.0.segments.6.end_s", Some(json!(null)), "transit.end_s"),
        ("steps.0.segments.3.start_s", None, "transfer.start_s"),
        ("steps", Some(json!([])), "the plan has no steps"),
        ("steps.0.segments.3.end_s", Some(json!(0.025)), "transfer ends (0.025 s) before it starts"),
        ("steps.0.segments.6.end_s", Some(json!(9.0)), "end within the trajectory"),
    ];
    let base = PlanFixture::new("plan_fields");
    base.write();
    for (path, value, needle) in edits {
        let mut doc = base.doc.clone();
        edit(&mut doc, path, value.clone());
        std::fs::write(base.plan(), doc.to_string()).unwrap();
        let message = expect_input(base.simulate(), &["plan.json", needle]);
        assert!(!message.is_empty(), "{path} = {value:?}");
    }
}

#[test]
fn simulate_with_a_missing_scene_or_robot_file_exits_2() {
    let mut fixture = PlanFixture::new("plan_missing_files");
    fixture.doc["scene_file"] = json!(fixture.dir.join("gone.toml").display().to_string());
    fixture.write();
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "gone.toml", &[]);
    let mut fixture = PlanFixture::new("plan_missing_robot");
    fixture.doc["robot_file"] = json!(fixture.dir.join("robot-gone.toml").display().to_string());
    fixture.write();
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "robot-gone.toml", &[]);
}

#[test]
fn simulate_rejects_a_broken_trajectory_csv() {
    let fixture = PlanFixture::new("plan_csv");
    let rows: Vec<&str> = fixture.csv.lines().collect();
    let header = rows[0];
    let columns = header.split(',').count();
    let row = |k: usize| rows[k].to_string();
    let with_row = |k: usize, replacement: &str| {
        let mut r: Vec<String> = rows.iter().map(|s| s.to_string()).collect();
        r[k] = replacement.to_string();
        r.join("\n") + "\n"
    };
    let short = row(2).rsplit_once(',').unwrap().0.to_string();
    let word = row(2).replacen(",0.085", ",open", 1);
    let nan = { let mut c: Vec<&str> = rows[2].split(',').collect(); c[3] = "NaN"; c.join(",") };
    let stuck = { let mut c: Vec<&str> = rows[3].split(',').collect(); c[0] = "0.01"; c.join(",") };
    let backwards = { let mut c: Vec<&str> = rows[3].split(',').collect(); c[0] = "-0.5"; c.join(",") };
    let cases: Vec<(String, Vec<String>)> = vec![
        (with_row(2, &short), vec!["line 3".into(), format!("expected {columns} finite numbers")]),
        (with_row(2, &(row(2) + ",0.0")), vec!["line 3".into(), format!("expected {columns} finite numbers")]),
        (with_row(2, &word), vec!["line 3".into(), "not a number".into()]),
        (with_row(2, &nan), vec!["line 3".into(), "finite".into()]),
        (with_row(2, ""), vec!["line 3".into()]),
        (with_row(3, &stuck), vec!["line 4".into(), "increase".into()]),
        (with_row(3, &backwards), vec!["line 4".into(), "increase".into()]),
        (format!("{header}\n{}\n", row(1)), vec!["fewer than two samples".into()]),
        (String::new(), vec!["header".into()]),
        (fixture.csv.replacen("left_gripper", "left_hand", 1), vec!["header".into()]),
        (with_row(2, &(short.clone() + ",0.2")), vec!["line 3".into(), "gripper opening 0.2 m is outside".into()]),
        (with_row(2, &(short.clone() + ",-0.001")), vec!["line 3".into(), "outside".into()]),
        (fixture.csv.replacen("LARM_JOINT0", "LARM_JOINT9", 1), vec!["header".into(), "do not match".into()]),
    ];
    fixture.write();
    for (csv, needles) in cases {
        std::fs::write(fixture.dir.join("trajectory.csv"), &csv).unwrap();
        let mut all = vec!["trajectory.csv"];
        all.extend(needles.iter().map(String::as_str));
        expect_input(fixture.simulate(), &all);
    }
    // A missing trajectory.csv, through the command line.
    std::fs::remove_file(fixture.dir.join("trajectory.csv")).unwrap();
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "trajectory.csv", &[]);
    // A non-numeric cell, through the command line.
    std::fs::write(fixture.dir.join("trajectory.csv"), with_row(2, &word)).unwrap();
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "trajectory.csv", &["line 3", "not a number"]);
}

// ---------------------------------------------------------------- start poses

/// Two 30 mm cubes of the assembly's row, the first waiting at `start_a`
/// (and the second at `start_b` when given), on the bundled table (top at 800 mm).
fn waiting(start_a: &str, start_b: Option<&str>) -> String {
    let b = start_b.map(|s| format!("start = {{ xyz = {s} }}\n")).unwrap_or_default();
    scene_text(&format!(
        "\n[[part]]\nname = \"a\"\npolycube = {{ cube = 30.0, cells = [[0, 0, 0]] }}\ndensity = 700.0\nstart = {start_a}\n\
         \n[[part]]\nname = \"b\"\npolycube = {{ cube = 30.0, cells = [[1, 0, 0]] }}\ndensity = 700.0\n{b}"
    ))
}

#[test]
fn start_poses_must_rest_on_the_table_clear_of_everything() {
    let dir = scratch("start_poses");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("floating.toml", waiting("{ xyz = [450.0, -250.0, 900.0] }", None), vec!["part[0].start", "100.00 mm above the table"]),
        ("sunk.toml", waiting("{ xyz = [450.0, -250.0, 780.0] }", None), vec!["part[0].start", "20.00 mm inside the table"]),
        ("tipping.toml", waiting("{ xyz = [450.0, -250.0, 800.0], rpy = [0.0, 30.0, 0.0] }", None), vec!["part[0].start"]),
        ("off_the_edge.toml", waiting("{ xyz = [450.0, -610.0, 800.0] }", None), vec!["part[0].start", "beyond the table's edge"]),
        ("in_the_assembly.toml", waiting("{ xyz = [400.0, 0.0, 800.0] }", None), vec!["part[0].start", "waits inside the assembly", "\"a\""]),
        ("overlapping.toml", waiting("{ xyz = [450.0, -250.0, 800.0] }", Some("[425.0, -250.0, 800.0]")), vec!["part[0].start", "overlap by 10.00 mm"]),
    ];
    for (name, text, needles) in cases {
        let mut all = vec![name];
        all.extend(needles);
        expect_input(load_as(&dir, name, &text), &all);
    }
    // Resting on the table, clear of the assembly and of each other: fine.
    load_as(&dir, "fine.toml", &waiting("{ xyz = [450.0, -250.0, 800.0] }", Some("[450.0, 250.0, 800.0]"))).unwrap_or_else(|e| panic!("{e}"));
}

// ---------------------------------------------------------------- fixed parts

#[test]
fn fixed_parts_must_rest_on_the_table_have_no_start_and_be_booleans() {
    let dir = scratch("fixed_parts");
    // The cube `a` fixed, plus `extra` (TOML lines of part a), plus parts after it.
    let fixed = |extra: &str, after: &str| scene_text(&format!("{}fixed = true\n{extra}{after}", CUBE));
    let on_a = "\n[[part]]\nname = \"b\"\npolycube = { cube = 30.0, cells = [[0, 0, 1]] }\ndensity = 700.0\n";
    let floating = CUBE.replace("density = 700.0", "pose = { xyz = [0.0, 0.0, 5.0] }\ndensity = 700.0");
    let on_top = format!("{CUBE}\n[[part]]\nname = \"top\"\npolycube = {{ cube = 30.0, cells = [[0, 0, 1]] }}\ndensity = 700.0\nfixed = true\n");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("fixed_with_start.toml", fixed("start = { xyz = [450.0, -250.0, 800.0] }\n", on_a), vec!["part[0].start", "\"a\" is fixed", "no start pose"]),
        ("fixed_floating.toml", scene_text(&format!("{floating}fixed = true\n")), vec!["part[0].fixed", "\"a\" is fixed but does not rest on the table", "5.00 mm above", "fixture"]),
        ("fixed_on_a_part.toml", scene_text(&on_top), vec!["part[1].fixed", "\"top\"", "30.00 mm above"]),
        ("fixed_yes.toml", scene_text(&format!("{CUBE}fixed = \"yes\"\n{on_a}")), vec!["line ", "fixed = \"yes\"", "expected a boolean"]),
        ("all_fixed.toml", fixed("", ""), vec!["part", "every part is fixed", "nothing to assemble"]),
    ];
    for (name, text, needles) in cases {
        let mut all = vec![name];
        all.extend(needles.iter().copied());
        expect_input(load_as(&dir, name, &text), &all);
        // The command line: exit 2, the file and the reason, no panic.
        std::fs::write(dir.join(name), &text).unwrap();
        assert_bad_input(&kumitate(&["check", dir.join(name).to_str().unwrap()]), name, &needles[..1]);
    }
    // A fixed cube on the table with a cube on it: fine.
    let scene = load_as(&dir, "fine.toml", &fixed("", on_a)).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.parts[0].fixed && !scene.parts[1].fixed);
}

#[test]
fn a_robot_whose_arms_or_hands_kumitate_cannot_drive_is_refused_at_load() {
    // kumitate drives a left and a right arm, each with a two-finger hand
    // (trajectory.csv's gripper columns, the simulated hands): other group
    // names or finger counts are an error naming the field, not a wrong plan.
    let dir = scratch("arm_names");
    std::fs::copy(manifest_dir().join("robots/nextage/nextage.urdf"), dir.join("nextage.urdf")).unwrap();
    let bundled = std::fs::read_to_string(manifest_dir().join("robots/nextage/robot.toml")).unwrap();
    let cases = [
        ("left = [\"CHEST_JOINT0\", \"LARM", "port = [\"CHEST_JOINT0\", \"LARM", vec!["groups.port", "left and right"]),
        ("[grippers.right]", "[grippers.starboard]", vec!["grippers.starboard", "no arm group"]),
        ("joints = [\"l_finger_left_joint\", \"l_finger_right_joint\"]", "joints = [\"l_finger_left_joint\"]", vec!["grippers.left.joints", "2 finger joints, got 1"]),
    ];
    for (from, to, needles) in cases {
        assert!(bundled.contains(from), "{from}");
        let path = dir.join("robot.toml");
        std::fs::write(&path, bundled.replacen(from, to, 1)).unwrap();
        let mut all = vec!["robot.toml"];
        all.extend(needles);
        expect_input(Robot::load(&path), &all);
    }
}

#[test]
fn polycube_cells_far_out_are_refused_before_any_arithmetic() {
    // A single cell at i64::MAX used to overflow `max + 1` in the solid and
    // loop forever; every coordinate is range-checked first.
    for cell in ["[9223372036854775807, 0, 0]", "[0, -9223372036854775808, 0]", "[0, 0, 1000001]"] {
        cube_error("far_cell", "cells = [[0, 0, 0]]", &format!("cells = [{cell}]"), &["part[0].polycube.cells[0]", "out of range", "1000000"]);
    }
    // Within range, far from the origin, is a valid (if distant) part.
    let text = scene_text(&CUBE.replace("cells = [[0, 0, 0]]", "cells = [[2, 0, 0]]"));
    assert!(load_as(&nowhere(), "near.toml", &text).is_ok());
}

#[test]
fn input_files_must_be_regular_files_within_their_size_limit() {
    // A FIFO would block forever when read, a huge file would be read whole:
    // both are refused before anything is read, naming the file.
    let dir = scratch("not_regular");
    let fifo = dir.join("pipe.stl");
    assert!(Command::new("mkfifo").arg(&fifo).status().expect("mkfifo").success());
    let text = scene_text(&mesh_part("pipe.stl"));
    expect_input(load_as(&dir, "fifo_mesh.toml", &text), &["pipe.stl", "part[0].mesh", "not a regular file"]);
    // A sparse 300 MiB mesh (no disk space used) is over the 256 MiB limit.
    std::fs::File::create(dir.join("huge.stl")).unwrap().set_len(300 << 20).unwrap();
    let text = scene_text(&mesh_part("huge.stl"));
    expect_input(load_as(&dir, "huge_mesh.toml", &text), &["huge.stl", "part[0].mesh", "314572800 bytes", "limit"]);
    // The scene file itself, and a robot's URDF.
    std::fs::File::create(dir.join("huge.toml")).unwrap().set_len(17 << 20).unwrap();
    let scene_fifo = dir.join("scene_pipe.toml");
    assert!(Command::new("mkfifo").arg(&scene_fifo).status().unwrap().success());
    let urdf_fifo = dir.join("robot.urdf");
    assert!(Command::new("mkfifo").arg(&urdf_fifo).status().unwrap().success());
    let unreadable: [(kumitate::Result<()>, [&str; 2]); 3] = [
        (kumitate::scene::load(&dir.join("huge.toml")).map(|_| ()), ["huge.toml", "16 MiB"]),
        (kumitate::scene::load(&scene_fifo).map(|_| ()), ["scene_pipe.toml", "not a regular file"]),
        (Robot::load(&robot_toml_with_urdf(&dir, "robot.urdf")).map(|_| ()), ["robot.urdf", "not a regular file"]),
    ];
    for (result, needles) in unreadable {
        let error = result.expect_err("refused");
        assert_eq!(error.exit_status(), 2, "{error}");
        let message = error.to_string();
        assert!(needles.iter().all(|n| message.contains(n)), "{message}");
    }
}

#[test]
fn a_part_too_light_for_the_simulation_is_refused_at_load() {
    // 1e-12 kg used to pass `check` and then make MuJoCo refuse the model (exit 3).
    cube_error("light_mass", "density = 700.0", "mass = 1e-12", &["part[0].mass", "1.000e-12 kg", "at least 1e-9 kg"]);
    cube_error("light_density", "density = 700.0", "density = 0.00000001", &["part[0].density", "at least"]);
    // A 30 mm cube of 1 g is fine.
    assert!(load_as(&nowhere(), "gram.toml", &scene_text(&CUBE.replace("density = 700.0", "mass = 0.001"))).is_ok());
}

#[test]
fn messages_name_the_scene_and_print_numbers_readably() {
    // An empty mesh path names the scene file and the field.
    cube_error("empty_mesh", "polycube = { cube = 30.0, cells = [[0, 0, 0]] }", "mesh = \"\"", &["part[0].mesh", "empty"]);
    // Absurd numbers are shown in exponent form, not as hundreds of digits.
    for (from, to, needles) in [
        ("density = 700.0", "density = 1e300", vec!["part[0].density", "1e300 kg/m^3"]),
        ("cube = 30.0", "cube = 1e300", vec!["part[0].polycube.cube", "1e297 m large"]),
    ] {
        let message = cube_error("absurd", from, to, &needles);
        assert!(message.len() < 400, "{message}");
    }
}

#[test]
fn a_part_far_from_the_table_is_blamed_on_its_placement_not_on_its_density_or_start() {
    // One cell 30 km out, or a pose 1e300 mm away: the part misses the table.
    for (from, to) in [("cells = [[0, 0, 0]]", "cells = [[999999, 0, 0]]"), ("density = 700.0", "density = 700.0\npose = { xyz = [1e300, 0.0, 0.0] }")] {
        let message = cube_error("far", from, to, &["part[0].pose", "far beyond the table", "units"]);
        assert!(!message.contains("density") && !message.contains("start") && message.len() < 400, "{message}");
    }
}
