//! Contacts in the assembled pose: table contacts, planar and curved part-part
//! contacts, edge-only touching, and the scene's contact graph.

use crate::common::*;
use crate::geometry::pocket_block;
use kumitate::geometry::contacts::{cluster_normals, mesh_contacts, table_contacts, ContactNormal};
use kumitate::geometry::TriangleMesh;
use kumitate::math::{Pose, Vec3};
use kumitate::scene::load;

const TOLERANCE: f64 = 0.0005;

/// Normals from `obstacle` into `part`, clustered.
fn normals(part: &TriangleMesh, obstacle: &TriangleMesh) -> Vec<ContactNormal> {
    cluster_normals(&mesh_contacts(part, obstacle, TOLERANCE))
}

fn describe(normals: &[ContactNormal]) -> String {
    normals.iter().map(|n| format!("({:+.3} {:+.3} {:+.3}) {:.3e} m2", n.normal.x, n.normal.y, n.normal.z, n.area)).collect::<Vec<_>>().join(", ")
}

/// The cluster whose normal is within 1e-6 of `direction`.
fn find<'a>(normals: &'a [ContactNormal], direction: Vec3) -> Option<&'a ContactNormal> {
    normals.iter().find(|n| (n.normal - direction).norm() < 1e-6)
}

#[track_caller]
fn assert_directions(normals: &[ContactNormal], expected: &[(Vec3, f64)]) {
    assert_eq!(normals.len(), expected.len(), "normals: {}", describe(normals));
    for (direction, area) in expected {
        let n = find(normals, *direction).unwrap_or_else(|| panic!("no normal {direction:?} among {}", describe(normals)));
        assert_rel(n.area, *area, 1e-6, &format!("area of normal {direction:?}"));
    }
}

#[test]
fn box_on_the_table_has_one_upward_normal() {
    let part = cuboid([0.1, -0.05, 0.0], [0.16, 0.05, 0.04]);
    let table = cluster_normals(&table_contacts(&part, 0.0, TOLERANCE));
    assert_directions(&table, &[(Vec3::z(), 0.06 * 0.1)]);
    // Contact points lie on the table, at the footprint's corners.
    assert!(table[0].points.iter().all(|p| p.z == 0.0 && p.x >= 0.1 - 1e-12 && p.x <= 0.16 + 1e-12));

    // Within the tolerance above the table still touches; beyond it does not.
    let hovering = part.transformed(&Pose::translation(0.0, 0.0, 0.0003));
    assert_eq!(cluster_normals(&table_contacts(&hovering, 0.0, TOLERANCE)).len(), 1);
    let lifted = part.transformed(&Pose::translation(0.0, 0.0, 0.002));
    assert!(table_contacts(&lifted, 0.0, TOLERANCE).is_empty());
    // A table at another height.
    let raised = part.transformed(&Pose::translation(0.0, 0.0, 0.75));
    assert_eq!(cluster_normals(&table_contacts(&raised, 0.75, TOLERANCE)).len(), 1);
    assert!(table_contacts(&raised, 0.0, TOLERANCE).is_empty());
}

#[test]
fn box_on_a_box_and_the_reverse() {
    let lower = cuboid([0.0, 0.0, 0.0], [0.1, 0.1, 0.05]);
    let upper = cuboid([0.02, 0.03, 0.05], [0.06, 0.08, 0.09]);
    assert_directions(&normals(&upper, &lower), &[(Vec3::z(), 0.04 * 0.05)]);
    assert_directions(&normals(&lower, &upper), &[(-Vec3::z(), 0.04 * 0.05)]);
}

#[test]
fn square_peg_in_a_square_blind_pocket() {
    let a = 0.02;
    let block = pocket_block(a); // pocket: [a, 2a] x [a, 2a] x [a, 2a]
    block.check_closed_manifold().expect("pocket block is closed");
    let peg = cuboid([a, a, a], [2.0 * a, 2.0 * a, 3.5 * a]); // sticks out of the pocket
    let found = normals(&peg, &block);
    let wall = a * a; // the pocket is a deep
    assert_directions(
        &found,
        &[(Vec3::z(), a * a), (Vec3::x(), wall), (-Vec3::x(), wall), (Vec3::y(), wall), (-Vec3::y(), wall)],
    );
    // The wall at x = a pushes the peg towards +x, and so on.
    let plus_x = find(&found, Vec3::x()).unwrap();
    assert!(plus_x.points.iter().all(|p| (p.x - a).abs() < 1e-12), "the +x normal comes from the wall at x = a");
    let floor = find(&found, Vec3::z()).unwrap();
    assert!(floor.points.iter().all(|p| (p.z - a).abs() < 1e-12), "the +z normal comes from the pocket floor");

    // Seen from the block, the same contacts point the other way.
    let reverse = normals(&block, &peg);
    assert_eq!(reverse.len(), 5, "{}", describe(&reverse));
    for n in &found {
        assert!(find(&reverse, -n.normal).is_some(), "missing reversed {:?}", n.normal);
    }

    // With 0.2 mm of clearance on every side the walls still touch (within the
    // 0.5 mm tolerance); with 1 mm they do not, leaving only the floor.
    let loose = cuboid([a + 0.0002, a + 0.0002, a], [2.0 * a - 0.0002, 2.0 * a - 0.0002, 3.5 * a]);
    assert_eq!(normals(&loose, &block).len(), 5);
    let looser = cuboid([a + 0.001, a + 0.001, a], [2.0 * a - 0.001, 2.0 * a - 0.001, 3.5 * a]);
    let only_floor = normals(&looser, &block);
    assert_eq!(only_floor.len(), 1, "{}", describe(&only_floor));
    assert!(find(&only_floor, Vec3::z()).is_some());
}

#[test]
fn round_peg_in_a_round_hole_gives_a_ring_of_radial_normals() {
    let segments = 32;
    let (r, floor, height) = (0.01, 0.005, 0.03);
    let hole = cup(r, 0.02, floor, height, segments);
    hole.check_closed_manifold().expect("the cup is a closed, consistently wound mesh");
    let peg = cylinder(r, floor, floor + 0.04, segments);
    let found = normals(&peg, &hole);

    let up: Vec<&ContactNormal> = found.iter().filter(|n| n.normal.z > 0.999).collect();
    let radial: Vec<&ContactNormal> = found.iter().filter(|n| n.normal.z.abs() < 1e-9).collect();
    assert_eq!(up.len(), 1, "one floor normal: {}", describe(&found));
    assert_eq!(radial.len(), segments, "one radial normal per facet: {}", describe(&found));
    assert_eq!(found.len(), segments + 1, "nothing else: {}", describe(&found));
    // The floor under the peg: the peg's whole bottom polygon.
    let polygon_area = 0.5 * segments as f64 * r * r * (2.0 * std::f64::consts::PI / segments as f64).sin();
    assert_rel(up[0].area, polygon_area, 1e-6, "floor contact area");

    // Facet k of the hole spans the angles [k, k+1] * 360/segments; its normal
    // points from the hole's wall towards the axis, at the facet's middle angle,
    // and the contact covers the whole facet over the depth of the hole.
    let step = 2.0 * std::f64::consts::PI / segments as f64;
    let facet_width = 2.0 * r * (step / 2.0).sin();
    for k in 0..segments {
        let middle = (k as f64 + 0.5) * step;
        let expected = -Vec3::new(middle.cos(), middle.sin(), 0.0);
        let n = find(&found, expected).unwrap_or_else(|| panic!("no normal for facet {k}: {}", describe(&found)));
        assert_rel(n.area, facet_width * (height - floor), 1e-6, "wall facet contact area");
        for p in &n.points {
            let angle = p.y.atan2(p.x).rem_euclid(2.0 * std::f64::consts::PI);
            let inside_facet = angle >= k as f64 * step - 1e-9 && angle <= (k + 1) as f64 * step + 1e-9 || (k + 1 == segments && angle < 1e-9);
            assert!(inside_facet, "facet {k}: contact point at angle {angle} is outside it");
            assert!(p.z >= floor - 1e-12 && p.z <= height + 1e-12, "facet {k}: contact point at z {}", p.z);
        }
    }
}

#[test]
fn boxes_side_by_side_give_one_lateral_normal_each_way() {
    let a = cuboid([0.0, 0.0, 0.0], [0.03, 0.03, 0.03]);
    let b = cuboid([0.03, 0.01, 0.0], [0.06, 0.05, 0.02]);
    let overlap = 0.02 * 0.02; // y in [0.01, 0.03], z in [0, 0.02]
    assert_directions(&normals(&a, &b), &[(-Vec3::x(), overlap)]);
    assert_directions(&normals(&b, &a), &[(Vec3::x(), overlap)]);
}

#[test]
fn boxes_touching_along_an_edge_or_a_corner_do_not_touch() {
    let a = cuboid([0.0, 0.0, 0.0], [0.03, 0.03, 0.03]);
    let edge = cuboid([0.03, 0.03, 0.0], [0.06, 0.06, 0.03]);
    assert!(mesh_contacts(&a, &edge, TOLERANCE).is_empty(), "{:?}", mesh_contacts(&a, &edge, TOLERANCE));
    assert!(mesh_contacts(&edge, &a, TOLERANCE).is_empty());
    let corner = cuboid([0.03, 0.03, 0.03], [0.06, 0.06, 0.06]);
    assert!(mesh_contacts(&a, &corner, TOLERANCE).is_empty());
    // An edge resting on a face (a box turned 45 degrees about x) has no area either.
    let turned = cuboid([-0.01, -0.01, -0.01], [0.01, 0.01, 0.01])
        .transformed(&Pose::from_parts(Vec3::new(0.015, 0.015, 0.03 + 0.01 * 2f64.sqrt()).into(), kumitate::math::rotation_from_rpy(std::f64::consts::FRAC_PI_4, 0.0, 0.0)));
    assert!(mesh_contacts(&turned, &a, TOLERANCE).is_empty());
    // Far apart: nothing.
    let far = cuboid([0.1, 0.0, 0.0], [0.13, 0.03, 0.03]);
    assert!(mesh_contacts(&a, &far, TOLERANCE).is_empty());
}

#[test]
fn soma3_contact_graph() {
    let scene = load(&manifest_dir().join("scenes/soma3.toml")).expect("soma3 loads");
    let graph = kumitate::scene::ContactGraph::build(&scene);
    let (t, tri, z) = (scene.part_index("T").unwrap(), scene.part_index("Tri").unwrap(), scene.part_index("Z").unwrap());
    let cube = 0.03 * 0.03;
    // T and Tri stand on the table with all four, resp. three, bottom cubes.
    assert_directions(graph.with_table(t), &[(Vec3::z(), 4.0 * cube)]);
    assert_directions(graph.with_table(tri), &[(Vec3::z(), 3.0 * cube)]);
    assert!(graph.with_table(z).is_empty(), "Z lies on the others, not on the table");
    // Z lies on three cubes of T, on one of Tri, and leans against Tri's upright cube.
    assert_directions(graph.between(z, t), &[(Vec3::z(), 3.0 * cube)]);
    assert_directions(graph.between(z, tri), &[(Vec3::z(), cube), (-Vec3::y(), cube)]);
    assert_directions(graph.between(tri, z), &[(-Vec3::z(), cube), (Vec3::y(), cube)]);
    // T and Tri touch side by side: Tri's cell (0,1) on T's (0,0) and (1,1), Tri's (1,2) on T's (1,1).
    assert_directions(graph.between(t, tri), &[(-Vec3::y(), 2.0 * cube), (Vec3::x(), cube)]);
    assert!(!graph.touches_nothing(z));
    // pairs() lists each contact once: two with the table, three between parts.
    let pairs = graph.pairs();
    assert_eq!(pairs.iter().filter(|p| p.other.is_none()).count(), 2);
    assert_eq!(pairs.iter().filter(|p| p.other.is_some()).count(), 3);
}

/// A scene (mm, mesh files in `dir`) of a peg of `peg_segments` facets and
/// corner radius `peg_radius` standing in a 5 mm-floored, 30 mm tall cup with a
/// 10 mm hole of `cup_segments` facets.
fn peg_in_cup_scene(dir: &std::path::Path, cup_segments: usize, peg_radius: f64, peg_segments: usize) -> kumitate::scene::Scene {
    round_peg_scene(dir, [cup_segments, peg_segments], peg_radius, [30.0, 40.0])
}

#[test]
fn round_peg_scene_from_mesh_files() {
    // The same peg and hole as mesh files in a scene, in millimetres: loading
    // accepts the exact fit (no interpenetration) and the contact graph has the ring.
    let dir = scratch("round_peg_scene");
    let segments = 32;
    let scene = peg_in_cup_scene(&dir, segments, 10.0, segments);
    let graph = kumitate::scene::ContactGraph::build(&scene);
    let peg = graph.between(1, 0);
    assert_eq!(peg.iter().filter(|n| n.normal.z.abs() < 1e-9).count(), segments, "{}", describe(peg));
    assert_eq!(peg.iter().filter(|n| n.normal.z > 0.999).count(), 1, "{}", describe(peg));
    assert_eq!(peg.len(), segments + 1);
    assert_directions(graph.with_table(0), &[(Vec3::z(), 0.5 * segments as f64 * 4e-4 * (2.0 * std::f64::consts::PI / segments as f64).sin())]);
    assert!(graph.with_table(1).is_empty());
}

#[test]
fn round_peg_of_24_facets_in_a_round_hole_of_32_facets_with_clearance() {
    use kumitate::sequence::assemblability::{classify, Case};
    // The hole's corners are 10 mm from the axis, the peg's 9.8 mm: the peg's corners
    // clear the hole's walls by 0.16 mm at least (at 15 deg: 10 cos(5.625) / cos(1.875) =
    // 9.957 mm), and the facing facets are 0.19 to 0.28 mm apart, within the 0.5 mm tolerance.
    let (hole_r, peg_r, floor, height) = (0.01, 0.0098, 0.005, 0.03);
    let hole = cup(hole_r, 0.02, floor, height, 32);
    let peg = cylinder(peg_r, floor, floor + 0.04, 24);
    let found = normals(&peg, &hole);
    let up: Vec<&ContactNormal> = found.iter().filter(|n| n.normal.z > 0.999).collect();
    let radial: Vec<&ContactNormal> = found.iter().filter(|n| n.normal.z.abs() < 1e-9).collect();
    assert_eq!(up.len(), 1, "one floor normal: {}", describe(&found));
    let polygon_area = 0.5 * 24.0 * peg_r * peg_r * (2.0 * std::f64::consts::PI / 24.0).sin();
    assert_rel(up[0].area, polygon_area, 1e-6, "floor contact: the peg's whole bottom");

    // Facets touch where they face each other (within 20 degrees) and are within the
    // tolerance: the peg's facets (normals at 7.5 + 15 k deg) each overlap two or three
    // of the hole's (5.625 + 11.25 m deg), all 0.16 to 0.3 mm away, so every peg facet
    // touches; each pair gives its bisector, pointing at the axis.
    assert_eq!(found.len(), radial.len() + 1, "nothing but the floor and the wall: {}", describe(&found));
    for k in 0..24 {
        let a = (7.5 + 15.0 * k as f64).to_radians();
        let facing = -Vec3::new(a.cos(), a.sin(), 0.0);
        assert!(radial.iter().any(|n| n.normal.dot(&facing) > (8f64).to_radians().cos()), "peg facet {k} touches the wall: {}", describe(&found));
    }
    let mut angles: Vec<f64> = radial.iter().map(|n| (-n.normal.y).atan2(-n.normal.x).rem_euclid(std::f64::consts::TAU)).collect();
    angles.sort_by(f64::total_cmp);
    let widest_gap = angles.windows(2).map(|w| w[1] - w[0]).chain([angles[0] + std::f64::consts::TAU - angles[angles.len() - 1]]).fold(0.0, f64::max);
    assert!(widest_gap < (20f64).to_radians(), "the ring closes: widest gap {} deg", widest_gap.to_degrees());
    for n in &radial {
        assert!(n.area > 0.0);
        for p in &n.points {
            let r = p.x.hypot(p.y);
            assert!(r > peg_r * (7.5f64).to_radians().cos() - 1e-9 && r < hole_r + 1e-9, "contact point {p:?} at radius {r}");
            assert!(p.z >= floor - 1e-12 && p.z <= height + 1e-12, "contact point at z {}", p.z);
        }
    }
    // The ring surrounds the axis, so with the floor this is
    // the paper's case h: a peg in a blind hole, n_o straight out of it.
    let all: Vec<Vec3> = found.iter().map(|n| n.normal).collect();
    let class = classify(&all);
    assert_eq!(class.case, Case::H, "{}", describe(&found));
    assert_eq!(class.candidates.len(), 1, "down is into the floor: {:?}", class.candidates);
    assert!((class.candidates[0] - Vec3::z()).norm() < 1e-9, "n_o {:?}", class.candidates[0]);

    // With 1 mm more clearance (corners at 8.8 mm) the walls are out of reach: only the
    // floor, and the peg lifts out as a part on a face (case a).
    let loose = cylinder(0.0088, floor, floor + 0.04, 24);
    let only_floor = normals(&loose, &hole);
    assert_eq!(only_floor.len(), 1, "{}", describe(&only_floor));
    assert_eq!(classify(&[only_floor[0].normal]).case, Case::A);

    // The same in a scene (mm, mesh files): the contact graph, with the scene's
    // contact tolerance, gives the planner the same normals and case h.
    let dir = scratch("round_peg_24_in_32");
    let scene = peg_in_cup_scene(&dir, 32, 9.8, 24);
    assert_eq!(scene.planner.contact_tolerance, TOLERANCE, "the default contact tolerance");
    let graph = kumitate::scene::ContactGraph::build(&scene);
    let (cup_i, peg_i) = (scene.part_index("cup").unwrap(), scene.part_index("peg").unwrap());
    let peg_normals = graph.between(peg_i, cup_i);
    let wall = peg_normals.iter().filter(|n| n.normal.z.abs() < 1e-9).count();
    assert!(wall >= 24, "every peg facet touches the wall: {}", describe(peg_normals));
    assert_eq!(peg_normals.iter().filter(|n| n.normal.z > 0.999).count(), 1, "{}", describe(peg_normals));
    assert_eq!(peg_normals.len(), wall + 1);
    assert!(graph.with_table(peg_i).is_empty());
    let normals: Vec<Vec3> = graph.with_table(peg_i).iter().chain(peg_normals).map(|n| n.normal).collect();
    let class = classify(&normals);
    assert_eq!(class.case, Case::H);
    assert!((class.candidates[0] - Vec3::z()).norm() < 1e-9);
}
