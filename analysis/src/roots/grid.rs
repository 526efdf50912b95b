//! Grid mapping (QPmR): `q` on a rectangular grid, the zero-level curves of `Re q` by marching
//! squares, and the points on them where `Im q` changes sign, as root estimates.
//!
//! On a grid `s = x_c + i y_r` the whole map separates. Each term is
//! `P_j(x + i y) e^{-tau_j x} e^{-i tau_j y}`, and `P_j(x + i y) = sum_m d_jm(y) x^m` (a Taylor
//! shift of `P_j` by `i y`), so
//!
//! ```text
//! q(x_c + i y_r) = sum_k D[r, k] F[k, c],   k = (j, m),
//! D[r, k] = e^{-i tau_j y_r} d_jm(y_r),     F[k, c] = x_c^m e^{-tau_j x_c}
//! ```
//!
//! a product of a complex `rows x K` matrix and a real `K x columns` matrix, with `K` the number
//! of coefficients. No exponential is computed per node, and the product runs as two real
//! matrix multiplications (ndarray's GEMM) over blocks of rows, in parallel (rayon) for large
//! grids. The blocks are fixed, so every node's value is the same whatever the thread count.
//! The re-expansion loses at most a factor `2^{n/2}` (degree `n`) in relative accuracy against
//! direct evaluation; the map only locates estimates, which Newton then refines on `q` itself.

use super::function::Characteristic;
use super::geometry::Nodes;
use super::geometry::Rect;
use crate::quasipoly::Quasipolynomial;
use ndarray::linalg::general_mat_mul;
use ndarray::{Array2, Axis, s};
use num_complex::Complex64;
use rayon::prelude::*;

/// Rows per block of the matrix product; blocks are computed in parallel when there are many.
const BLOCK_ROWS: usize = 32;

/// Below this many nodes a grid is evaluated on the calling thread.
const PARALLEL_NODES: usize = 1 << 13;

/// `q` on the nodes `x0 + c step`, `y0 + r step`.
pub(crate) struct Grid {
    pub x0: f64,
    pub y0: f64,
    pub step: f64,
    /// `re[[r, c]] = Re q(x0 + c step + i (y0 + r step))`.
    pub re: Array2<f64>,
    /// `Im q` at the same nodes.
    pub im: Array2<f64>,
}

/// A quasipolynomial on the nodes as two real matrix products (see the module docs):
/// `(Re q, Im q)`, `ny x nx`.
pub(crate) fn map_terms(
    q: &Quasipolynomial,
    nodes: &Nodes,
    parallel: bool,
) -> (Array2<f64>, Array2<f64>) {
    let Nodes {
        x0,
        y0,
        step,
        nx,
        ny,
    } = *nodes;
    let terms = q.terms();
    let k_total: usize = terms.iter().map(|t| t.coefs.len()).sum();
    // F[k, c] = x_c^m e^{-tau_j x_c}
    let mut f = Array2::<f64>::zeros((k_total, nx));
    for c in 0..nx {
        let x = x0 + c as f64 * step;
        let mut k = 0;
        for t in terms {
            let mut p = if t.delay == 0.0 {
                1.0
            } else {
                (-t.delay * x).exp()
            };
            for _ in 0..t.coefs.len() {
                f[[k, c]] = p;
                p *= x;
                k += 1;
            }
        }
    }
    // D[r, k] = e^{-i tau_j y_r} d_jm(y_r), d_jm the Taylor shift of P_j by i y_r
    let mut dre = Array2::<f64>::zeros((ny, k_total));
    let mut dim = Array2::<f64>::zeros((ny, k_total));
    let mut shifted: Vec<Complex64> = Vec::new();
    for r in 0..ny {
        let y = y0 + r as f64 * step;
        let iy = Complex64::new(0.0, y);
        let mut k = 0;
        for t in terms {
            let n = t.coefs.len() - 1;
            shifted.clear();
            shifted.extend(t.coefs.iter().map(|&c| Complex64::new(c, 0.0)));
            for i in 0..n {
                for j in (i..n).rev() {
                    let next = shifted[j + 1];
                    shifted[j] += iy * next;
                }
            }
            let rot = if t.delay == 0.0 {
                Complex64::new(1.0, 0.0)
            } else {
                Complex64::from_polar(1.0, -t.delay * y)
            };
            for d in &shifted {
                let v = rot * d;
                dre[[r, k]] = v.re;
                dim[[r, k]] = v.im;
                k += 1;
            }
        }
    }
    let mut re = Array2::<f64>::zeros((ny, nx));
    let mut im = Array2::<f64>::zeros((ny, nx));
    let product = |(b, (mut out_re, mut out_im)): (
        usize,
        (ndarray::ArrayViewMut2<f64>, ndarray::ArrayViewMut2<f64>),
    )| {
        let rows = b * BLOCK_ROWS..(b * BLOCK_ROWS + out_re.nrows());
        general_mat_mul(1.0, &dre.slice(s![rows.clone(), ..]), &f, 0.0, &mut out_re);
        general_mat_mul(1.0, &dim.slice(s![rows, ..]), &f, 0.0, &mut out_im);
    };
    let blocks = re
        .axis_chunks_iter_mut(Axis(0), BLOCK_ROWS)
        .zip(im.axis_chunks_iter_mut(Axis(0), BLOCK_ROWS));
    if parallel && nx * ny >= PARALLEL_NODES {
        blocks
            .collect::<Vec<_>>()
            .into_par_iter()
            .enumerate()
            .for_each(product);
    } else {
        blocks.enumerate().for_each(product);
    }
    (re, im)
}

impl Grid {
    /// Maps `q` over `rect` enlarged by one step on each side
    /// ([`Characteristic::map_grid`]).
    pub fn map<F: Characteristic + ?Sized>(q: &F, rect: &Rect, step: f64, parallel: bool) -> Self {
        let x0 = rect.re_min - step;
        let y0 = rect.im_min - step;
        let nx = ((rect.width() / step).ceil() as usize) + 3;
        let ny = ((rect.height() / step).ceil() as usize) + 3;
        let (re, im) = q.map_grid(
            &Nodes {
                x0,
                y0,
                step,
                nx,
                ny,
            },
            parallel,
        );
        Self {
            x0,
            y0,
            step,
            re,
            im,
        }
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.re.len()
    }

    /// Root estimates: where `Im q` changes sign along the segments of the zero-level curves of
    /// `Re q` (marching squares with linear interpolation; saddle cells are resolved by the
    /// value at the cell centre). In row-major cell order, so deterministic.
    pub fn estimates(&self, parallel: bool) -> Vec<Complex64> {
        let ny = self.re.nrows();
        let rows = |block: std::ops::Range<usize>| {
            let mut out = Vec::new();
            for r in block {
                self.row_estimates(r, &mut out);
            }
            out
        };
        if parallel && self.nodes() >= PARALLEL_NODES {
            // blocks of cell rows in parallel, concatenated in order: deterministic
            let blocks: Vec<_> = (0..ny - 1)
                .step_by(BLOCK_ROWS)
                .map(|r| r..(r + BLOCK_ROWS).min(ny - 1))
                .collect();
            blocks.into_par_iter().map(rows).flatten_iter().collect()
        } else {
            rows(0..ny - 1)
        }
    }

    /// Estimates of the cells between node rows `r` and `r + 1`.
    fn row_estimates(&self, r: usize, out: &mut Vec<Complex64>) {
        let nx = self.re.ncols();
        let re = self.re.as_slice().expect("standard layout");
        let im = self.im.as_slice().expect("standard layout");
        let (lo, hi) = (r * nx, (r + 1) * nx);
        let (bottom, top) = (&re[lo..lo + nx], &re[hi..hi + nx]);
        // signs of the left edge carried along the row
        let (mut b0, mut t0) = (bottom[0] >= 0.0, top[0] >= 0.0);
        for c in 0..nx - 1 {
            let (b1, t1) = (bottom[c + 1] >= 0.0, top[c + 1] >= 0.0);
            if !(b0 == b1 && b1 == t1 && t1 == t0) {
                // corners counter-clockwise: (r,c) (r,c+1) (r+1,c+1) (r+1,c)
                let idx = [lo + c, lo + c + 1, hi + c + 1, hi + c];
                self.cell_estimates(r, c, idx.map(|i| (re[i], im[i])), [b0, b1, t1, t0], out);
            }
            (b0, t0) = (b1, t1);
        }
    }

    /// The estimates of one cell whose corners do not all have the same sign of `Re q`.
    fn cell_estimates(
        &self,
        r: usize,
        c: usize,
        v: [(f64, f64); 4],
        positive: [bool; 4],
        out: &mut Vec<Complex64>,
    ) {
        const CORNER: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        // crossings of Re q = 0 on the edges (edge e joins corners e and e+1), interpolated:
        // (x, y) in cell units and Im q there
        let mut crossing = [(0.0, 0.0, 0.0); 4];
        for e in 0..4 {
            let f = (e + 1) % 4;
            if positive[e] != positive[f] {
                let t = v[e].0 / (v[e].0 - v[f].0);
                crossing[e] = (
                    CORNER[e].0 + t * (CORNER[f].0 - CORNER[e].0),
                    CORNER[e].1 + t * (CORNER[f].1 - CORNER[e].1),
                    v[e].1 + t * (v[f].1 - v[e].1),
                );
            }
        }
        let mut crossed = [0usize; 4];
        let mut n = 0;
        for e in 0..4 {
            if positive[e] != positive[(e + 1) % 4] {
                crossed[n] = e;
                n += 1;
            }
        }
        let pairs: [(usize, usize); 2];
        let segments: &[(usize, usize)] = if n == 4 {
            // saddle: the centre's sign decides which corners are cut off
            let centre = v.iter().map(|k| k.0).sum::<f64>() >= 0.0;
            pairs = if centre == positive[0] {
                [(0, 1), (2, 3)]
            } else {
                [(3, 0), (1, 2)]
            };
            &pairs
        } else {
            pairs = [(crossed[0], crossed[1]), (0, 0)];
            &pairs[..1]
        };
        for &(i, j) in segments {
            let (x1, y1, i1) = crossing[i];
            let (x2, y2, i2) = crossing[j];
            if (i1 >= 0.0) != (i2 >= 0.0) {
                let t = i1 / (i1 - i2);
                out.push(Complex64::new(
                    self.x0 + (c as f64 + x1 + t * (x2 - x1)) * self.step,
                    self.y0 + (r as f64 + y1 + t * (y2 - y1)) * self.step,
                ));
            }
        }
    }
}

impl Grid {
    /// The zero-level curves of `Re q` and of `Im q` as line segments `[x0, y0, x1, y1]`
    /// (marching squares, linear interpolation on the edges, saddles resolved by the mean of
    /// the corners), in row-major cell order.
    pub fn zero_segments(&self) -> (Vec<[f64; 4]>, Vec<[f64; 4]>) {
        (self.segments(&self.re), self.segments(&self.im))
    }

    fn segments(&self, f: &Array2<f64>) -> Vec<[f64; 4]> {
        let (ny, nx) = f.dim();
        let mut out = Vec::new();
        for r in 0..ny.saturating_sub(1) {
            for c in 0..nx.saturating_sub(1) {
                // corners counter-clockwise from (r, c)
                let v = [f[[r, c]], f[[r, c + 1]], f[[r + 1, c + 1]], f[[r + 1, c]]];
                let corner = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
                let mut cuts: Vec<(usize, f64, f64)> = Vec::with_capacity(4);
                for e in 0..4 {
                    let g = (e + 1) % 4;
                    if (v[e] >= 0.0) != (v[g] >= 0.0) {
                        let t = v[e] / (v[e] - v[g]);
                        let (a, b) = (corner[e], corner[g]);
                        cuts.push((e, a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                    }
                }
                let to = |p: (f64, f64)| {
                    (
                        self.x0 + (c as f64 + p.0) * self.step,
                        self.y0 + (r as f64 + p.1) * self.step,
                    )
                };
                let mut push = |a: (usize, f64, f64), b: (usize, f64, f64)| {
                    let (p, q) = (to((a.1, a.2)), to((b.1, b.2)));
                    out.push([p.0, p.1, q.0, q.1]);
                };
                match cuts.len() {
                    2 => push(cuts[0], cuts[1]),
                    4 => {
                        // a saddle: corner 0's sign continues to the centre or not
                        let centre = v.iter().sum::<f64>() / 4.0;
                        if (centre >= 0.0) == (v[0] >= 0.0) {
                            push(cuts[0], cuts[1]);
                            push(cuts[2], cuts[3]);
                        } else {
                            push(cuts[0], cuts[3]);
                            push(cuts[1], cuts[2]);
                        }
                    }
                    _ => {}
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_values_equal_direct_evaluation() {
        let q = Quasipolynomial::new(
            vec![0.0, 0.7, 2.3],
            vec![vec![1.0, -2.0, 1.0], vec![0.5, 3.0], vec![-1.5]],
        )
        .unwrap();
        let rect = Rect {
            re_min: -3.0,
            re_max: 1.0,
            im_min: 0.0,
            im_max: 7.0,
        };
        let g = Grid::map(&q, &rect, 0.25, false);
        for ((r, c), re) in g.re.indexed_iter() {
            let s = Complex64::new(g.x0 + c as f64 * g.step, g.y0 + r as f64 * g.step);
            let v = Complex64::new(*re, g.im[[r, c]]);
            assert!(
                (v - q.eval(s)).norm() <= 1e-13 * q.term_scale(s),
                "{v} at {s}"
            );
        }
    }

    #[test]
    fn estimates_lie_near_polynomial_roots() {
        // (s - (1 + 2i))(s - (1 - 2i))(s + 0.5) = s^3 - 1.5 s^2 + 4 s + 2.5
        let q = Quasipolynomial::new(vec![0.0], vec![vec![2.5, 4.0, -1.5, 1.0]]).unwrap();
        let rect = Rect {
            re_min: -2.0,
            re_max: 3.0,
            im_min: -0.3,
            im_max: 3.0,
        };
        let est = Grid::map(&q, &rect, 0.1, false).estimates(false);
        for root in [Complex64::new(1.0, 2.0), Complex64::new(-0.5, 0.0)] {
            assert!(
                est.iter().any(|e| (e - root).norm() < 0.1),
                "{root} not in {est:?}"
            );
        }
    }
}
