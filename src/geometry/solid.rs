//! A part's geometry in its own frame: the surface, a point-query mesh, mass
//! properties at unit density, and disjoint boxes for collision (orthogonal
//! solids, where they are exact) and simulation.

use super::mass::{mass_properties, MassProperties};
use super::mesh::TriangleMesh;
use super::orthogonal::OrthogonalSolid;
use super::outside_cells::OutsideCells;
use crate::math::{Point3, Pose};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::shape::{SharedShape, TriMesh};

/// Default longest edge of the grid cells of inner boxes, m: the default contact
/// tolerance (0.5 mm) over sqrt(3), so that a cell's diagonal is within it.
pub const DEFAULT_PIECE_CELL: f64 = 0.0005 / 1.732_050_807_568_877_2;

/// How a solid was split into convex pieces.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Decomposition {
    /// Disjoint boxes that fill the solid exactly (orthogonal polyhedra).
    ExactBoxes,
    /// Disjoint boxes inside the solid (every other solid): exact on faces
    /// aligned with the part's axes, within one grid cell of curved and slanted
    /// faces, never outside the surface ([`super::inner_boxes`]).
    InnerBoxes,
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
    /// Disjoint convex pieces: exactly the solid ([`Decomposition::ExactBoxes`])
    /// or inside it ([`Decomposition::InnerBoxes`]).
    pub pieces: Vec<ConvexPiece>,
    /// How `pieces` were made.
    pub decomposition: Decomposition,
    /// Volume, centre of mass and inertia at density 1 kg/m^3.
    pub unit_mass: MassProperties,
    /// Bounding box of the surface.
    pub aabb: Aabb,
    /// Grid cells known to lie outside the solid (from the inner boxes' grid;
    /// none for exact boxes): point queries there need no mesh projection.
    pub(crate) outside: Option<OutsideCells>,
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
    /// exactly into boxes when all its faces are axis-aligned, into boxes inside
    /// it otherwise, with grid cells at most [`DEFAULT_PIECE_CELL`] long.
    pub fn from_mesh(surface: TriangleMesh) -> Result<Solid, String> {
        Solid::from_mesh_within(surface, DEFAULT_PIECE_CELL)
    }

    /// [`Solid::from_mesh`] with inner boxes on cells at most `cell` long, m
    /// (their distance from a curved face is at most the cell's diagonal).
    pub fn from_mesh_within(mut surface: TriangleMesh, cell: f64) -> Result<Solid, String> {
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
        let ((pieces, outside), decomposition) = match orthogonal {
            Some(o) => ((box_pieces(&o), None), Decomposition::ExactBoxes),
            None => (inner_pieces(&surface, &query_mesh, cell)?, Decomposition::InnerBoxes),
        };
        Ok(Solid { aabb: surface.aabb(), surface, query_mesh, pieces, decomposition, unit_mass, outside })
    }

    /// Builds a solid from an orthogonal solid (a polycube): its exact surface and boxes.
    pub fn from_orthogonal(solid: &OrthogonalSolid) -> Result<Solid, String> {
        let surface = solid.surface();
        surface.check_closed_manifold()?;
        let unit_mass = mass_properties(&surface, 1.0);
        let query_mesh = surface.to_parry()?;
        Ok(Solid { aabb: surface.aabb(), pieces: box_pieces(solid), surface, query_mesh, decomposition: Decomposition::ExactBoxes, unit_mass, outside: None })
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
    boxes_as_pieces(solid.boxes())
}

fn boxes_as_pieces(boxes: Vec<Aabb>) -> Vec<ConvexPiece> {
    boxes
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

/// Inner boxes on cells at most `cell` long, and the grid's outside cells; a
/// part too thin for that grid gets a finer one (up to 8 times finer).
fn inner_pieces(surface: &TriangleMesh, query_mesh: &TriMesh, cell: f64) -> Result<(Vec<ConvexPiece>, Option<OutsideCells>), String> {
    for refinement in [1.0, 2.0, 4.0, 8.0] {
        let (boxes, outside) = super::inner_boxes::inner_grid(surface, |p| contains(query_mesh, p), cell / refinement);
        let pieces = boxes_as_pieces(boxes.fewest_boxes());
        if !pieces.is_empty() {
            return Ok((pieces, Some(outside)));
        }
    }
    Err(format!("no box of a {:.3} mm physics grid lies inside the solid: it is thinner than that everywhere", cell * 1e3 / 8.0))
}

/// The closed mesh of an axis-aligned box.
pub fn box_mesh(b: &Aabb) -> TriangleMesh {
    OrthogonalSolid::single_box(b).surface()
}
