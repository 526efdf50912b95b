//! Controllers as parameters: static output feedback `u(t) = K y(t)` around an input-output
//! plant and, through the augmented plant, dynamic controllers of order `nc`
//! (`docs/theory.md` 18.4). The closed loop is a time-delay system whose spectral abscissa
//! the optimiser minimises over `K`'s entries, as TDS-CONTROL's `tds_stabopt` and tdcpy's
//! `minimize_spectral_abscissa` do.

use super::{OptimiseError, OptimiseSettings, Optimum, Parameter};
use crate::check::Short;
use crate::hinf::IoSystem;
use crate::model::{MAX_STATES, Tds};
use crate::roots::Determinant;
use ndarray::{Array1, Array2, s};
use serde::{Deserialize, Serialize};

/// The highest controller order.
pub const MAX_ORDER: usize = 50;

/// A controller structure around a strictly proper plant: `K` is `(m + nc) x (p + nc)`,
/// `K = [[Dc, Cc], [Bc, Ac]]` for the controller `xc' = Ac xc + Bc y`, `u = Cc xc + Dc y`.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    /// The plant with the controller's states appended (`A` padded with zeros, `B`, `C` with
    /// the identity of the controller's inputs and outputs at delay 0).
    augmented: IoSystem,
    /// The controller order `nc`.
    pub order: usize,
}

/// Why a plant cannot be closed by a controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// A feedthrough `D` makes `u = K (C x + D u)` an algebraic loop.
    #[error("the plant has a feedthrough D: the controller needs a strictly proper plant (D = 0)")]
    Feedthrough,
    /// The plant has no states to feed back.
    #[error("the plant has no states (A is empty)")]
    NoStates,
    /// The order or the closed loop's size is beyond its limit.
    #[error(
        "order = {order}: must be at most {limit} (the closed loop has at most {MAX_STATES} states)"
    )]
    Order {
        /// The order asked for.
        order: usize,
        /// The largest order this plant allows.
        limit: usize,
    },
    /// A parameter that is not an entry of `K`.
    #[error(
        "{name}: not an entry of the {rows} x {columns} controller (K[i,j], i < {rows}, j < {columns})"
    )]
    UnknownEntry {
        /// The parameter's name.
        name: String,
        /// Rows of `K`.
        rows: usize,
        /// Columns of `K`.
        columns: usize,
    },
    /// A gain range without 0, where every free entry starts.
    #[error("gain range [{lo}, {hi}]: must contain 0 (every entry starts at 0)", lo = Short(*lo), hi = Short(*hi))]
    GainRange {
        /// Its lower end.
        lo: f64,
        /// Its upper end.
        hi: f64,
    },
    /// `K` of the wrong length.
    #[error("the controller has {expected} entries, {got} given")]
    Entries {
        /// `(m + nc) (p + nc)`.
        expected: usize,
        /// The length given.
        got: usize,
    },
}

impl Controller {
    /// The controller of order `order` around `plant`, checked: no feedthrough, at most
    /// [`MAX_ORDER`] and [`MAX_STATES`] closed-loop states.
    pub fn new(plant: &IoSystem, order: usize) -> Result<Self, ControllerError> {
        if plant.n == 0 {
            return Err(ControllerError::NoStates);
        }
        if plant
            .d
            .terms
            .iter()
            .any(|(_, d)| d.iter().any(|&x| x != 0.0))
        {
            return Err(ControllerError::Feedthrough);
        }
        let limit = MAX_ORDER.min(MAX_STATES.saturating_sub(plant.n));
        if order > limit {
            return Err(ControllerError::Order { order, limit });
        }
        let (n, m, p, nc) = (plant.n, plant.m, plant.p, order);
        let pad = |rows: usize, cols: usize, x: &Array2<f64>| {
            let mut out = Array2::zeros((rows, cols));
            out.slice_mut(s![..x.nrows(), ..x.ncols()]).assign(x);
            out
        };
        let identity = |rows: usize, cols: usize, at: (usize, usize)| {
            let mut out = Array2::zeros((rows, cols));
            for i in 0..nc {
                out[[at.0 + i, at.1 + i]] = 1.0;
            }
            out
        };
        let a: Vec<_> = plant
            .a
            .terms
            .iter()
            .map(|(h, x)| (*h, pad(n + nc, n + nc, x)))
            .collect();
        let mut b: Vec<_> = plant
            .b
            .terms
            .iter()
            .map(|(h, x)| (*h, pad(n + nc, m + nc, x)))
            .collect();
        let mut c: Vec<_> = plant
            .c
            .terms
            .iter()
            .map(|(h, x)| (*h, pad(p + nc, n + nc, x)))
            .collect();
        if nc > 0 {
            b.push((0.0, identity(n + nc, m + nc, (n, m))));
            c.push((0.0, identity(p + nc, n + nc, (p, n))));
        }
        let augmented = IoSystem {
            n: n + nc,
            m: m + nc,
            p: p + nc,
            e: None,
            h: crate::hinf::Delayed::new(Vec::new()),
            a: crate::hinf::Delayed::new(a),
            b: crate::hinf::Delayed::new(b),
            c: crate::hinf::Delayed::new(c),
            d: crate::hinf::Delayed::new(Vec::new()),
        };
        Ok(Self { augmented, order })
    }

    /// Rows of `K`: the plant's inputs, then the controller's state derivatives.
    pub fn rows(&self) -> usize {
        self.augmented.m
    }

    /// Columns of `K`: the plant's outputs, then the controller's states.
    pub fn columns(&self) -> usize {
        self.augmented.p
    }

    /// The entries' names, row by row: `K[i,j]`.
    pub fn names(&self) -> Vec<String> {
        (0..self.rows())
            .flat_map(|i| (0..self.columns()).map(move |j| format!("K[{i},{j}]")))
            .collect()
    }

    /// The closed loop `x' = sum A_i x(t - hA_i) + sum_{j,k} B_j K C_k x(t - hB_j - hC_k)`
    /// for `K` given row by row; terms of equal delay are summed.
    pub fn closed_loop(&self, k: &[f64]) -> Result<Tds, ControllerError> {
        let (rows, cols) = (self.rows(), self.columns());
        if k.len() != rows * cols {
            return Err(ControllerError::Entries {
                expected: rows * cols,
                got: k.len(),
            });
        }
        let k = Array2::from_shape_fn((rows, cols), |(i, j)| k[i * cols + j]);
        let n = self.augmented.n;
        let mut a0 = Array2::zeros((n, n));
        let mut delayed: Vec<(f64, Array2<f64>)> = Vec::new();
        let mut add = |h: f64, x: Array2<f64>| {
            if h == 0.0 {
                a0 += &x;
            } else if let Some(t) = delayed.iter_mut().find(|t| t.0.to_bits() == h.to_bits()) {
                t.1 += &x;
            } else {
                delayed.push((h, x));
            }
        };
        for (h, x) in &self.augmented.a.terms {
            add(*h, x.clone());
        }
        for (hb, b) in &self.augmented.b.terms {
            let bk = b.dot(&k);
            for (hc, c) in &self.augmented.c.terms {
                add(hb + hc, bk.dot(c));
            }
        }
        delayed.sort_by(|x, y| x.0.total_cmp(&y.0));
        Ok(Tds {
            a0,
            delayed,
            neutral: Vec::new(),
            b: Array1::zeros(n),
        })
    }
}

/// A designed controller: its order, `K = [[Dc, Cc], [Bc, Ac]]` row by row and the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerOptimum {
    /// The controller order.
    pub order: usize,
    /// `K` at the optimum, row by row (the entries not searched are 0).
    #[serde(rename = "K")]
    pub k: Vec<Vec<f64>>,
    /// The search over the free entries.
    #[serde(flatten)]
    pub optimum: Optimum,
}

/// The controller of order `order` around `plant` that minimises the closed loop's spectral
/// abscissa, each iterate's spectrum verified down to at most `sigma_min` (in `[-1e9, 0)`):
/// over the entries `params` names (`K[i,j]`, the others held at 0) or, with `params` empty,
/// over every entry in `gain_range` from 0.
pub fn optimise_controller(
    plant: &IoSystem,
    order: usize,
    params: &[Parameter],
    gain_range: [f64; 2],
    settings: &OptimiseSettings,
    sigma_min: f64,
) -> Result<ControllerOptimum, OptimiseError> {
    let shape = Controller::new(plant, order)?;
    let entries = shape.names();
    let params: Vec<Parameter> = if params.is_empty() {
        let [lo, hi] = gain_range;
        Parameter::new("gain range", lo, hi, None).validate()?;
        if !(lo..=hi).contains(&0.0) {
            return Err(ControllerError::GainRange { lo, hi }.into());
        }
        entries
            .iter()
            .map(|n| Parameter::new(n, lo, hi, Some(0.0)))
            .collect()
    } else {
        params.to_vec()
    };
    let mut slots = Vec::with_capacity(params.len());
    for p in &params {
        let slot = entries.iter().position(|n| *n == p.name).ok_or_else(|| {
            ControllerError::UnknownEntry {
                name: p.name.clone(),
                rows: shape.rows(),
                columns: shape.columns(),
            }
        })?;
        slots.push(slot);
    }
    let full = |p: &[f64]| {
        let mut k = vec![0.0; entries.len()];
        for (&slot, &v) in slots.iter().zip(p) {
            k[slot] = v;
        }
        k
    };
    let family = |p: &[f64]| -> Result<Determinant, String> {
        let tds = shape.closed_loop(&full(p)).map_err(|e| e.to_string())?;
        Ok(Determinant::new(&tds))
    };
    let optimum = super::optimise_spectrum(&family, &params, None, settings, sigma_min)?;
    let k = full(&optimum.parameters)
        .chunks(shape.columns())
        .map(<[f64]>::to_vec)
        .collect();
    Ok(ControllerOptimum { order, k, optimum })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hinf::IoSpec;

    /// `x' = -x + u(t - 1)`, `y = x`, a first-order controller: the closed loop's matrices
    /// written out by hand.
    #[test]
    fn a_first_order_controller_closes_the_loop_as_written() {
        let plant = IoSpec {
            a: vec![vec![vec![-1.0]]],
            b: vec![vec![vec![1.0]]],
            hb: Some(vec![1.0]),
            c: vec![vec![vec![1.0]]],
            ..IoSpec::default()
        }
        .to_system()
        .unwrap();
        let c = Controller::new(&plant, 1).unwrap();
        assert_eq!(c.names(), ["K[0,0]", "K[0,1]", "K[1,0]", "K[1,1]"]);
        // K = [[Dc, Cc], [Bc, Ac]] = [[2, 3], [5, 7]]
        let tds = c.closed_loop(&[2.0, 3.0, 5.0, 7.0]).unwrap();
        // x' = -x + 2 x(t-1) + 3 xc(t-1), xc' = 5 x + 7 xc
        assert_eq!(tds.a0, ndarray::array![[-1.0, 0.0], [5.0, 7.0]]);
        assert_eq!(tds.delayed.len(), 1);
        assert_eq!(tds.delayed[0].0.to_bits(), 1f64.to_bits());
        assert_eq!(tds.delayed[0].1, ndarray::array![[2.0, 3.0], [0.0, 0.0]]);
        assert_eq!(
            c.closed_loop(&[1.0]),
            Err(ControllerError::Entries {
                expected: 4,
                got: 1
            })
        );
    }
}
