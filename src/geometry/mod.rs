//! Geometry of parts: meshes and their files, polycubes and other orthogonal
//! solids, mass properties, convex decomposition, contacts, interpenetration
//! and swept-volume checks. Everything here is in metres.

pub mod broad_phase;
pub mod clearing;
pub mod contacts;
pub(crate) mod inner_boxes;
pub mod interference;
pub mod io;
pub mod mass;
pub mod mesh;
pub mod orthogonal;
pub(crate) mod outside_cells;
pub mod piece_quality;
pub(crate) mod planar;
pub(crate) mod proximity;
pub mod self_intersection;
pub mod solid;
pub mod stability;
pub mod sweep;

pub use mesh::TriangleMesh;
pub use solid::{ConvexPiece, Decomposition, Solid};
