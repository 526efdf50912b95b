//! Linear time-delay systems in state space,
//! `x' + sum_k H_k x'(t - g_k) = A0 x + sum_j A_j x(t - tau_j) + b f(t)` (`docs/theory.md` (18)):
//! the time-domain form of every closed loop and of the matrix systems users give.

use crate::plant::Plant;
use ndarray::{Array1, Array2, array};

/// `x'(t) + sum_k H_k x'(t - g_k) = A0 x(t) + sum_j A_j x(t - tau_j) + b f(t)` (retarded when
/// `neutral` is empty; TDS-CONTROL's sign for the neutral terms).
#[derive(Debug, Clone, PartialEq)]
pub struct Tds {
    /// `A0`, the undelayed part.
    pub a0: Array2<f64>,
    /// `(tau_j, A_j)`, delays in s (positive).
    pub delayed: Vec<(f64, Array2<f64>)>,
    /// `(g_k, H_k)`: the delayed derivative terms of a neutral system, delays positive.
    pub neutral: Vec<(f64, Array2<f64>)>,
    /// The input vector of the external force `f`.
    pub b: Array1<f64>,
}

impl Tds {
    /// The mass-spring-damper (1) alone, state `(x, v)`, force input:
    /// `A0 = [[0, 1], [-k/m, -c/m]]`, `b = (0, 1/m)`, no delay.
    pub fn plant(p: &Plant) -> Self {
        let Plant { m, c, k } = *p;
        Self {
            a0: array![[0.0, 1.0], [-k / m, -c / m]],
            delayed: Vec::new(),
            neutral: Vec::new(),
            b: array![0.0, 1.0 / m],
        }
    }

    /// The state dimension.
    pub fn dimension(&self) -> usize {
        self.a0.nrows()
    }

    /// The rows (`rows`) or columns of the state that some delayed or neutral term touches
    /// (has a nonzero entry in), ascending: the size of the delayed block.
    pub fn delayed_support(&self, rows: bool) -> Vec<usize> {
        (0..self.dimension())
            .filter(|&i| {
                self.delayed.iter().chain(&self.neutral).any(|(_, m)| {
                    let line = if rows { m.row(i) } else { m.column(i) };
                    line.iter().any(|&x| x != 0.0)
                })
            })
            .collect()
    }
}
