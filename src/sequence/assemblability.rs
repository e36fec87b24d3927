//! Assemblability: the contact normals of the part against the table and the
//! placed parts (from the obstacle into the part), classified by the convex
//! hull of {origin} and the normals and the origin's place in it (the paper's
//! cases a..i), the insertion direction n_o and its value.
//!
//! The hull's dimension is the rank of the normals. The face of the hull that
//! holds the origin is spanned by the normals that take part in a positive
//! linear dependency (those n_i with -n_i in the cone of all normals): its
//! dimension is their rank, 0 when the origin is a vertex.

use crate::math::{any_perpendicular, na, Vec3};

/// Two normals closer than this angle (radians) are one: 2 degrees.
const SAME_NORMAL_ANGLE: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// Numerical tolerance of the linear algebra on unit normals.
const EPS: f64 = 1e-6;

/// The paper's cases (Fig. 7 a..i).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// One normal (or all equal): the hull is a vector.
    A,
    /// Two opposite normals: a line through the origin.
    B,
    /// Coplanar normals, origin a vertex of the polygon.
    C,
    /// Coplanar, origin on an edge.
    D,
    /// Coplanar, origin inside.
    E,
    /// 3-D hull, origin a vertex.
    F,
    /// 3-D hull, origin on an edge.
    G,
    /// 3-D hull, origin inside a face.
    H,
    /// 3-D hull, origin inside: no way to assemble.
    I,
}

impl Case {
    /// The letter, as in SPEC's `assemblability_case`.
    pub fn letter(self) -> &'static str {
        ["a", "b", "c", "d", "e", "f", "g", "h", "i"][self as usize]
    }

    /// The paper's value: a, c, f "infinite" (scored 100); b 10; d, g 3; e 2; h 1; i 0.
    pub fn value(self) -> f64 {
        match self {
            Case::A | Case::C | Case::F => 100.0,
            Case::B => 10.0,
            Case::D | Case::G => 3.0,
            Case::E => 2.0,
            Case::H => 1.0,
            Case::I => 0.0,
        }
    }
}

/// A classified set of normals and the candidate insertion directions, best first.
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// The case.
    pub case: Case,
    /// The directions n_o the paper's rule allows, in the order they are tried by
    /// the swept-volume check (the first clear one wins); every one is free
    /// (n_o . n_i >= 0 for all normals). One for a, c, d, f, g (the paper's
    /// formula); several for b and e, where the paper picks at random; none for i.
    pub candidates: Vec<Vec3>,
}

/// Merges normals within [`SAME_NORMAL_ANGLE`] (first one kept), keeping order.
pub fn distinct_normals(normals: &[Vec3]) -> Vec<Vec3> {
    let min_cos = SAME_NORMAL_ANGLE.cos();
    let mut out: Vec<Vec3> = Vec::new();
    for n in normals {
        let n = n.normalize();
        if !out.iter().any(|m| m.dot(&n) >= min_cos) {
            out.push(n);
        }
    }
    out
}

fn rank(vectors: &[Vec3]) -> usize {
    if vectors.is_empty() {
        return 0;
    }
    let m = na::DMatrix::from_fn(3, vectors.len(), |r, c| vectors[c][r]);
    m.svd(false, false).singular_values.iter().filter(|s| **s > 1e-4).count()
}

/// Generators of the cone of free directions {c : c . n >= 0 for every normal}
/// (the dual cone), in 3-D: its extreme rays are perpendicular to two normals
/// (n_i x n_j), to a normal and the normals' orthogonal complement, or are the
/// complement itself or a normal. Candidates from all of these that are free
/// form a generating set (extra members inside the cone do no harm). O(n^3).
fn free_cone_generators(normals: &[Vec3]) -> Vec<Vec3> {
    let complement = orthogonal_complement(normals);
    let mut candidates: Vec<Vec3> = normals.to_vec();
    for p in &complement {
        candidates.extend([*p, -*p]);
        for n in normals {
            let c = n.cross(p);
            if c.norm() > 1e-9 {
                candidates.extend([c.normalize(), -c.normalize()]);
            }
        }
    }
    for (i, a) in normals.iter().enumerate() {
        for b in &normals[i + 1..] {
            let c = a.cross(b);
            if c.norm() > 1e-6 {
                candidates.extend([c.normalize(), -c.normalize()]);
            }
        }
    }
    candidates.retain(|c| normals.iter().all(|n| n.dot(c) >= -EPS));
    candidates
}

/// The eigen-decomposition of sum v v^T: its eigenvalue along a unit direction
/// is the sum of the vectors' squared components along it.
fn scatter(vectors: &[Vec3]) -> na::SymmetricEigen<f64, na::U3> {
    vectors.iter().fold(crate::math::Mat3::zeros(), |m, v| m + v * v.transpose()).symmetric_eigen()
}

/// An orthonormal basis of the directions perpendicular to every vector given.
fn orthogonal_complement(vectors: &[Vec3]) -> Vec<Vec3> {
    let eigen = scatter(vectors);
    (0..3).filter(|&k| eigen.eigenvalues[k] <= 1e-8 * vectors.len().max(1) as f64).map(|k| eigen.eigenvectors.column(k).into_owned().normalize()).collect()
}

/// The axis of a cylindrical contact: when three or more unit normals are
/// (nearly) coplanar, the normal of their plane (the least eigenvector of
/// sum n n^T, its eigenvalue at most 0.02 per normal), signed up, else
/// towards +x, then +y.
pub fn cylinder_axis(normals: &[Vec3]) -> Option<Vec3> {
    if normals.len() < 3 {
        return None;
    }
    let eigen = scatter(normals);
    let k = eigen.eigenvalues.imin();
    if eigen.eigenvalues[k] > 0.02 * normals.len() as f64 {
        return None;
    }
    let axis: Vec3 = eigen.eigenvectors.column(k).into_owned().normalize();
    let sign = if axis.z.abs() > 1e-9 { axis.z.signum() } else if axis.x.abs() > 1e-9 { axis.x.signum() } else { axis.y.signum() };
    Some(axis * sign)
}

/// Classifies distinct unit normals into the paper's cases and lists the
/// candidate directions n_o (see the module docs and docs/sequence.md for each rule).
pub fn classify(normals: &[Vec3]) -> Classification {
    let n = distinct_normals(normals);
    if n.is_empty() {
        // Nothing touches the part: every direction is free; straight up is the natural one.
        return Classification { case: Case::A, candidates: vec![Vec3::z()] };
    }
    // n_i takes part in a positive dependency (-n_i in the cone of the normals)
    // exactly when no free direction has a positive component along it.
    let free = free_cone_generators(&n);
    let dependent: Vec<Vec3> = n.iter().filter(|m| free.iter().all(|c| c.dot(m) <= EPS)).copied().collect();
    let hull_dim = rank(&n);
    let face_dim = rank(&dependent);
    let case = match (hull_dim, face_dim) {
        (1, 0) => Case::A,
        (1, _) => Case::B,
        (2, 0) => Case::C,
        (2, 1) => Case::D,
        (2, _) => Case::E,
        (_, 0) => Case::F,
        (_, 1) => Case::G,
        (_, 2) => Case::H,
        _ => Case::I,
    };
    let sum: Vec3 = n.iter().sum();
    // The paper's own direction where it gives one, and the alternatives where
    // it picks at random (b, the sign in e) or where its direction is not free.
    let (paper, alternatives): (Option<Vec3>, Vec<Vec3>) = match case {
        Case::A | Case::C | Case::F => (Some(sum.normalize()), Vec::new()),
        Case::B => (None, perpendicular_ring(&n[0], 16)),
        Case::D | Case::G => {
            let axis = dependent[0];
            let others: Vec3 = n.iter().filter(|m| m.dot(&axis).abs() < 1.0 - EPS).sum();
            let projected = others - axis * others.dot(&axis);
            ((projected.norm() > EPS).then(|| projected.normalize()), perpendicular_ring(&axis, 72))
        }
        Case::E => {
            let axis = plane_normal(&n);
            (None, vec![axis, -axis])
        }
        Case::H => {
            let axis = plane_normal(&dependent);
            (None, vec![axis, -axis])
        }
        Case::I => (None, Vec::new()),
    };
    let is_free = |c: &Vec3| n.iter().all(|m| m.dot(c) >= -EPS);
    if let Some(direction) = paper.filter(is_free) {
        return Classification { case, candidates: vec![direction] };
    }
    // Deterministic rule where the paper picks at random (or its direction is not
    // free): the most upward first (ties: larger x, then larger y).
    let mut candidates: Vec<Vec3> = alternatives.into_iter().filter(is_free).collect();
    candidates.sort_by(|a, b| b.z.total_cmp(&a.z).then(b.x.total_cmp(&a.x)).then(b.y.total_cmp(&a.y)));
    Classification { case, candidates }
}

/// `count` unit directions perpendicular to `axis`, starting from the most upward one.
fn perpendicular_ring(axis: &Vec3, count: usize) -> Vec<Vec3> {
    let up = Vec3::z() - axis * axis.z;
    let u = if up.norm() > EPS { up.normalize() } else { any_perpendicular(axis) };
    let v = axis.cross(&u);
    (0..count)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * k as f64 / count as f64;
            u * t.cos() + v * t.sin()
        })
        .collect()
}

/// The unit normal of the plane that coplanar vectors span.
fn plane_normal(vectors: &[Vec3]) -> Vec3 {
    let mut best = Vec3::zeros();
    for i in 0..vectors.len() {
        for j in i + 1..vectors.len() {
            let c = vectors[i].cross(&vectors[j]);
            if c.norm() > best.norm() {
                best = c;
            }
        }
    }
    if best.norm() > 0.0 {
        best.normalize()
    } else {
        Vec3::z()
    }
}
