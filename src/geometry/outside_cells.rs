//! Cells of a solid's grid known to lie wholly outside it: a cheap, exact
//! answer to "is this point outside?" for most points near a part that are
//! not near its surface.
//!
//! The grid is the one the inner boxes are built on (src/geometry/inner_boxes.rs):
//! a cell that no triangle crosses (tested against the cell shrunk by a hair)
//! is wholly inside or wholly outside the solid, and which is decided by its
//! centre. A point that lies in an outside cell, at least two hairs from its
//! walls, is at least a hair from every triangle and outside the solid: its
//! depth inside is 0, as the mesh's own point query would say. Any other point
//! gets no answer here (the caller asks the mesh).

use crate::math::Point3;

/// The outside cells of a rectilinear grid in a solid's frame.
#[derive(Debug, Clone)]
pub struct OutsideCells {
    planes: [Vec<f64>; 3],
    /// One bit per cell, index `i + nx * (j + ny * k)`: the cell is uncrossed and outside.
    outside: Vec<u64>,
    /// How far from its cell's walls a point must lie to be answered, m.
    guard: f64,
}

impl OutsideCells {
    /// The grid `planes` (strictly increasing per axis), its `crossed` cells
    /// (a triangle reaches into the cell shrunk by `hair`) and its `filled`
    /// ones (uncrossed, centre inside), index `i + nx * (j + ny * k)`.
    pub fn new(planes: [Vec<f64>; 3], crossed: &[bool], filled: &[bool], hair: f64) -> OutsideCells {
        let mut outside = vec![0u64; crossed.len().div_ceil(64)];
        for (c, (&x, &f)) in crossed.iter().zip(filled).enumerate() {
            if !x && !f {
                outside[c / 64] |= 1 << (c % 64);
            }
        }
        OutsideCells { planes, outside, guard: 2.0 * hair }
    }

    /// Whether `p` (solid frame) is known to lie outside the solid, at least a
    /// hair from its surface. False means "not known", not "inside".
    pub fn contains(&self, p: &Point3) -> bool {
        let mut index = [0usize; 3];
        for a in 0..3 {
            let planes = &self.planes[a];
            let x = p[a];
            let upper = planes.partition_point(|&q| q <= x);
            if upper == 0 || upper == planes.len() {
                return false; // beyond the grid: the caller's bounding box answers
            }
            let (lo, hi) = (planes[upper - 1], planes[upper]);
            if x - lo < self.guard || hi - x < self.guard {
                return false;
            }
            index[a] = upper - 1;
        }
        let nx = self.planes[0].len() - 1;
        let ny = self.planes[1].len() - 1;
        let c = index[0] + nx * (index[1] + ny * index[2]);
        self.outside[c / 64] >> (c % 64) & 1 == 1
    }
}
