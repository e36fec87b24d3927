//! Indexed triangle meshes: the one surface representation of every part.

use crate::math::{Point3, Pose, Vec3};
use parry3d_f64::bounding_volume::Aabb;
use std::collections::HashMap;

/// A triangle mesh with counter-clockwise (outward) winding, metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub vertices: Vec<Point3>,
    /// Vertex indices of each triangle, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// A closed cylinder standing on the origin (radius `r`, height `h`, m) of `segments` x `rings` side
    /// quads split in two, plus two fans: 2 * segments * (rings + 1) triangles.
    pub fn cylinder(r: f64, h: f64, segments: usize, rings: usize) -> TriangleMesh {
        let mut mesh = TriangleMesh::default();
        for j in 0..=rings {
            for i in 0..segments {
                let a = std::f64::consts::TAU * i as f64 / segments as f64;
                mesh.vertices.push(Point3::new(r * a.cos(), r * a.sin(), h * j as f64 / rings as f64));
            }
        }
        let ring = |i: usize, j: usize| (j * segments + i % segments) as u32;
        for j in 0..rings {
            for i in 0..segments {
                mesh.triangles.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                mesh.triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        let bottom = mesh.vertices.len() as u32;
        mesh.vertices.push(Point3::new(0.0, 0.0, 0.0));
        mesh.vertices.push(Point3::new(0.0, 0.0, h));
        for i in 0..segments {
            mesh.triangles.push([bottom, ring(i + 1, 0), ring(i, 0)]);
            mesh.triangles.push([bottom + 1, ring(i, rings), ring(i + 1, rings)]);
        }
        mesh
    }

    /// The three corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    /// Twice the area times the unit normal of triangle `t` (zero for a degenerate one).
    pub fn area_normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.corners(t);
        (b - a).cross(&(c - a))
    }

    /// Area of triangle `t`.
    pub fn area(&self, t: usize) -> f64 {
        0.5 * self.area_normal(t).norm()
    }

    /// Total surface area.
    pub fn surface_area(&self) -> f64 {
        (0..self.triangles.len()).map(|t| self.area(t)).sum()
    }

    /// The axis-aligned bounding box of the vertices (an invalid box, minimum
    /// +inf and maximum -inf, when there are none).
    pub fn aabb(&self) -> Aabb {
        if self.vertices.is_empty() {
            return Aabb::new_invalid();
        }
        Aabb::from_points(self.vertices.iter().copied())
    }

    /// The mesh with every vertex mapped by `pose`.
    pub fn transformed(&self, pose: &Pose) -> TriangleMesh {
        TriangleMesh { vertices: self.vertices.iter().map(|p| pose * p).collect(), triangles: self.triangles.clone() }
    }

    /// The mesh with every coordinate multiplied by `factor` (unit conversion).
    pub fn scaled(&self, factor: f64) -> TriangleMesh {
        TriangleMesh { vertices: self.vertices.iter().map(|p| p * factor).collect(), triangles: self.triangles.clone() }
    }

    /// Merges vertices closer than `epsilon` (STL files repeat every vertex per
    /// triangle) and drops triangles that become degenerate. Returns how many were dropped.
    pub fn weld(&mut self, epsilon: f64) -> usize {
        let key = |p: &Point3| ((p.x / epsilon).round() as i64, (p.y / epsilon).round() as i64, (p.z / epsilon).round() as i64);
        let mut index_of: HashMap<(i64, i64, i64), u32> = HashMap::new();
        let mut vertices = Vec::new();
        let remap: Vec<u32> = self
            .vertices
            .iter()
            .map(|p| {
                *index_of.entry(key(p)).or_insert_with(|| {
                    vertices.push(*p);
                    (vertices.len() - 1) as u32
                })
            })
            .collect();
        let before = self.triangles.len();
        self.triangles = self
            .triangles
            .iter()
            .map(|t| [remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]])
            .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
            .collect();
        self.vertices = vertices;
        before - self.triangles.len()
    }

    /// Checks that the mesh bounds a solid: every edge is used by exactly two
    /// triangles, in opposite directions. Returns a readable reason otherwise.
    pub fn check_closed_manifold(&self) -> Result<(), String> {
        if self.triangles.is_empty() {
            return Err("the mesh has no triangles".into());
        }
        let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                *directed.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        let describe = |a: u32, b: u32| format!("{}-{}", Self::describe_point(&self.vertices[a as usize]), Self::describe_point(&self.vertices[b as usize]));
        let mut edges: Vec<_> = directed.iter().collect();
        edges.sort();
        for (&(a, b), &count) in edges {
            if count > 1 {
                return Err(format!(
                    "non-manifold or inconsistently wound: edge {} is used {count} times in the same direction",
                    describe(a, b)
                ));
            }
            match directed.get(&(b, a)) {
                None => return Err(format!("the mesh is open: edge {} borders only one triangle", describe(a, b))),
                Some(&back) if back != 1 => {
                    return Err(format!("non-manifold: edge {} borders more than two triangles", describe(a, b)))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The first triangle of zero area (corners collinear, up to 1e-12 of the
    /// mesh's size squared): it has no normal, and no solid needs it.
    pub fn find_degenerate_triangle(&self) -> Option<usize> {
        let scale = self.aabb().extents().max();
        (0..self.triangles.len()).find(|&t| !(self.area_normal(t).norm() > 1e-12 * scale * scale))
    }

    /// A point as "(x, y, z)" with micrometre digits, for messages.
    pub fn describe_point(p: &Point3) -> String {
        format!("({:.6}, {:.6}, {:.6})", p.x, p.y, p.z)
    }

    /// Converts to parry's triangle mesh with pseudo-normals, so that point
    /// queries can tell inside from outside.
    pub fn to_parry(&self) -> Result<parry3d_f64::shape::TriMesh, String> {
        use parry3d_f64::shape::{TriMesh, TriMeshFlags};
        TriMesh::with_flags(self.vertices.clone(), self.triangles.clone(), TriMeshFlags::ORIENTED)
            .map_err(|e| format!("parry rejected the mesh: {e}"))
    }
}
