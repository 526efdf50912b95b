//! Linear time-delay systems in state space, `x' = A0 x + sum_j A_j x(t - tau_j) + b f(t)`
//! (`docs/theory.md` (18)): the time-domain form of every closed loop.

use ndarray::{Array1, Array2};

/// `x'(t) = A0 x(t) + sum_j A_j x(t - tau_j) + b f(t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Tds {
    /// `A0`, the undelayed part.
    pub a0: Array2<f64>,
    /// `(tau_j, A_j)`, delays in s.
    pub delayed: Vec<(f64, Array2<f64>)>,
    /// The input vector of the external force `f`.
    pub b: Array1<f64>,
}

impl Tds {
    /// The state dimension.
    pub fn dimension(&self) -> usize {
        self.a0.nrows()
    }
}
