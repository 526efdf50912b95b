//! The geometry the finder works on: rectangles of the complex plane and the nodes of a grid
//! map, with the point-by-point map every characteristic function can fall back on.

use ndarray::Array2;
use num_complex::Complex64;
use rayon::prelude::*;

/// A rectangle `[re_min, re_max] x [im_min, im_max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub re_min: f64,
    pub re_max: f64,
    pub im_min: f64,
    pub im_max: f64,
}

impl Rect {
    pub fn width(&self) -> f64 {
        self.re_max - self.re_min
    }

    pub fn height(&self) -> f64 {
        self.im_max - self.im_min
    }
}

/// The nodes `x0 + c step + i (y0 + r step)`, `r < ny`, `c < nx`, of a grid map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nodes {
    /// Real part of the first column.
    pub x0: f64,
    /// Imaginary part of the first row.
    pub y0: f64,
    /// The spacing.
    pub step: f64,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
}

impl Nodes {
    /// The node of row `r`, column `c`.
    pub fn at(&self, r: usize, c: usize) -> Complex64 {
        Complex64::new(
            self.x0 + c as f64 * self.step,
            self.y0 + r as f64 * self.step,
        )
    }
}

/// `(Re v, Im v)` of `v(s)` on the nodes, `ny x nx`: point by point, rows in parallel for large
/// grids (the same values for any thread count).
pub(crate) fn map_by<V: Fn(Complex64) -> Complex64 + Sync>(
    nodes: &Nodes,
    parallel: bool,
    v: V,
) -> (Array2<f64>, Array2<f64>) {
    let Nodes { nx, ny, .. } = *nodes;
    let row = |r: usize| -> Vec<Complex64> {
        // an interrupted map is left unfinished: the finder returns no result after it
        if crate::interrupt::requested() {
            return vec![Complex64::new(0.0, 0.0); nx];
        }
        (0..nx).map(|c| v(nodes.at(r, c))).collect()
    };
    let rows: Vec<Vec<Complex64>> = if parallel && nx * ny >= 1024 {
        (0..ny).into_par_iter().map(row).collect()
    } else {
        (0..ny).map(row).collect()
    };
    let re = Array2::from_shape_fn((ny, nx), |(r, c)| rows[r][c].re);
    let im = Array2::from_shape_fn((ny, nx), |(r, c)| rows[r][c].im);
    (re, im)
}
