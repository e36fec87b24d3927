//! A part's geometry in its own frame: the surface, a point-query mesh, mass
//! properties at unit density, and a convex decomposition for collision and
//! simulation.

use super::mass::{mass_properties, MassProperties};
use super::mesh::TriangleMesh;
use super::orthogonal::OrthogonalSolid;
use crate::math::{Point3, Pose};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::shape::{SharedShape, TriMesh};
use parry3d_f64::transformation::vhacd::{VHACDParameters, VHACD};

/// How a solid was split into convex pieces.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Decomposition {
    /// Disjoint boxes that fill the solid exactly (orthogonal polyhedra).
    ExactBoxes,
    /// VHACD convex hulls (approximate: their union may exceed the solid).
    Vhacd,
}

/// One convex piece of a solid.
#[derive(Clone)]
pub struct ConvexPiece {
    /// The convex shape (a cuboid or a convex polyhedron).
    pub shape: SharedShape,
    /// Pose of the shape in the solid's frame.
    pub local: Pose,
    /// Bounding box in the solid's frame.
    pub aabb: Aabb,
    /// The piece's hull as a closed mesh in the solid's frame (for MJCF and pictures).
    pub hull: TriangleMesh,
}

/// A part's geometry, immutable once built. All lengths in metres, part frame.
#[derive(Clone)]
pub struct Solid {
    /// Closed, outward-wound surface.
    pub surface: TriangleMesh,
    /// The surface as parry's mesh, with pseudo-normals for inside/outside tests.
    pub query_mesh: TriMesh,
    /// Convex pieces covering the solid.
    pub pieces: Vec<ConvexPiece>,
    /// How `pieces` were made.
    pub decomposition: Decomposition,
    /// Volume, centre of mass and inertia at density 1 kg/m^3.
    pub unit_mass: MassProperties,
    /// Bounding box of the surface.
    pub aabb: Aabb,
}

impl std::fmt::Debug for Solid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid")
            .field("triangles", &self.surface.triangles.len())
            .field("pieces", &self.pieces.len())
            .field("decomposition", &self.decomposition)
            .finish()
    }
}

impl Solid {
    /// Builds a solid from a closed, outward-wound mesh (checked), decomposing it
    /// exactly into boxes when all its faces are axis-aligned, with VHACD otherwise.
    pub fn from_mesh(mut surface: TriangleMesh) -> Result<Solid, String> {
        let extent = surface.aabb().extents().max();
        if !(extent > 0.0) {
            return Err("the mesh has zero size".into());
        }
        // STL repeats vertices per triangle: weld them so that edges can be matched.
        surface.weld(extent * 1e-9);
        surface.check_closed_manifold()?;
        check_bounds_a_solid(&surface)?;
        let unit_mass = mass_properties(&surface, 1.0);
        if !(unit_mass.volume > extent.powi(3) * 1e-9) {
            return Err(if unit_mass.volume < 0.0 {
                format!("negative volume ({:.3e} m^3): the triangles are wound inwards", unit_mass.volume)
            } else {
                format!("zero volume ({:.3e} m^3)", unit_mass.volume)
            });
        }
        let query_mesh = surface.to_parry()?;
        let orthogonal = OrthogonalSolid::from_mesh(&surface, |p| contains(&query_mesh, p))
            .filter(|o| (o.volume() - unit_mass.volume).abs() <= 1e-6 * unit_mass.volume);
        let (pieces, decomposition) = match orthogonal {
            Some(o) => (box_pieces(&o), Decomposition::ExactBoxes),
            None => (vhacd_pieces(&surface)?, Decomposition::Vhacd),
        };
        Ok(Solid { aabb: surface.aabb(), surface, query_mesh, pieces, decomposition, unit_mass })
    }

    /// Builds a solid from an orthogonal solid (a polycube): its exact surface and boxes.
    pub fn from_orthogonal(solid: &OrthogonalSolid) -> Result<Solid, String> {
        let surface = solid.surface();
        surface.check_closed_manifold()?;
        let unit_mass = mass_properties(&surface, 1.0);
        let query_mesh = surface.to_parry()?;
        Ok(Solid { aabb: surface.aabb(), pieces: box_pieces(solid), surface, query_mesh, decomposition: Decomposition::ExactBoxes, unit_mass })
    }

    /// Whether a point given in the solid's frame lies inside it.
    pub fn contains_local(&self, p: &Point3) -> bool {
        contains(&self.query_mesh, p)
    }

    /// The bounding box of the solid at `pose`.
    pub fn world_aabb(&self, pose: &Pose) -> Aabb {
        self.aabb.transform_by(pose)
    }
}

/// Rejects what a closed manifold mesh may still have that no solid has: a
/// zero-area triangle (no normal) or a part of the surface passing through another.
fn check_bounds_a_solid(surface: &TriangleMesh) -> Result<(), String> {
    if let Some(t) = surface.find_degenerate_triangle() {
        let corners = surface.corners(t).map(|p| TriangleMesh::describe_point(&p)).join(", ");
        return Err(format!("a triangle has zero area (its corners {corners} are collinear): remove it or re-export the mesh"));
    }
    if let Some(c) = super::self_intersection::self_intersection(surface) {
        let [p, q] = c.edge.map(|v| TriangleMesh::describe_point(&surface.vertices[v as usize]));
        let triangle = surface.corners(c.triangle).map(|p| TriangleMesh::describe_point(&p)).join(", ");
        return Err(format!(
            "the mesh intersects itself: edge {p}-{q} passes through the triangle {triangle} at {} (overlapping pieces bound no single solid: merge them)",
            TriangleMesh::describe_point(&c.point)
        ));
    }
    Ok(())
}

fn contains(mesh: &TriMesh, p: &Point3) -> bool {
    use parry3d_f64::query::PointQuery;
    // Not `project_local_point(p, true).is_inside`: for a TriMesh that ignores the
    // pseudo-normals and is true only on the surface. This query uses them.
    mesh.contains_local_point(p)
}

fn box_pieces(solid: &OrthogonalSolid) -> Vec<ConvexPiece> {
    solid
        .boxes()
        .into_iter()
        .map(|b| {
            let half = b.half_extents();
            let centre = b.center();
            ConvexPiece {
                shape: SharedShape::cuboid(half.x, half.y, half.z),
                local: Pose::translation(centre.x, centre.y, centre.z),
                hull: box_mesh(&b),
                aabb: b,
            }
        })
        .collect()
}

/// The closed mesh of an axis-aligned box.
pub fn box_mesh(b: &Aabb) -> TriangleMesh {
    OrthogonalSolid::single_box(b).surface()
}

fn vhacd_pieces(surface: &TriangleMesh) -> Result<Vec<ConvexPiece>, String> {
    let params = VHACDParameters { resolution: 64, concavity: 0.0025, ..Default::default() };
    let decomposition = VHACD::decompose(&params, &surface.vertices, &surface.triangles, true);
    let mut pieces = Vec::new();
    for (vertices, indices) in decomposition.compute_exact_convex_hulls(&surface.vertices, &surface.triangles) {
        let hull = TriangleMesh { vertices: vertices.clone(), triangles: indices.clone() };
        if let Some(shape) = SharedShape::convex_mesh(vertices, &indices) {
            pieces.push(ConvexPiece { aabb: hull.aabb(), shape, local: Pose::identity(), hull });
        }
    }
    if pieces.is_empty() {
        return Err("the convex decomposition (VHACD) produced no piece".into());
    }
    Ok(pieces)
}
