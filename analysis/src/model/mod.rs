//! The closed loop as data: one object that every analysis consumes (`docs/theory.md` section 1).
//!
//! A design gives a [`ClosedLoop`]: a mechanical [`Structure`] (the single mass of experiment 1,
//! or the absorber on a primary of experiment 2) and the DR law with its gains, delay and virtual
//! damping, implemented exactly. (The sampled controller is a discrete loop of its own,
//! [`crate::sampled::SampledLoop`] beside the design: its analyses take the pair.) From it
//! come, without any re-derivation:
//! - its characteristic quasipolynomial ([`ClosedLoop::characteristic`]), for roots, maps and
//!   sensitivity;
//! - its time-domain model as a linear time-delay system ([`Tds`]: `x' = A0 x + sum_j A_j x(t -
//!   tau_j) + b f`), passive or with the law, for simulation.
//!
//! Matrix time-delay systems and multi-DOF structures are further [`Tds`] values: the same
//! state-space form, so they need no second hierarchy.

mod coupled;
mod descriptor;
mod system;
mod tds;

pub use coupled::coupled_quasipolynomial;
pub use descriptor::{
    Descriptor, DescriptorError, Expansion, MAX_DESCRIPTOR_DELAYS, MAX_DESCRIPTOR_STATES,
};
pub(crate) use system::matrix as system_matrix;
pub use system::{
    DelayedForce, Feedback, MAX_DOFS, MAX_STATES, MAX_TERMS, Rows, SecondOrderSystem, SystemError,
    SystemSpec,
};
pub use tds::Tds;

use crate::check::ParameterError;
use crate::plant::{DrLaw, Plant};
use crate::quasipoly::{QuasipolyError, Quasipolynomial};
use ndarray::{Array1, Array2, array};
use serde::{Deserialize, Serialize};

/// Why a closed loop cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A plant or law parameter broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The characteristic quasipolynomial has a coefficient that is not finite.
    #[error(transparent)]
    Quasipoly(#[from] QuasipolyError),
}

/// The mechanics the DR acts on; the law acts on the DR's own mass in both.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Structure {
    /// Experiment 1: the plant alone, `m x'' + c x' + k x = u + f` (`docs/theory.md` (1)).
    Sdof {
        /// The plant the DR is.
        plant: Plant,
    },
    /// Experiment 2: the absorber `(ma, ca, ka)` on a primary `(mp, cp, kp)` that the force
    /// drives (`docs/theory.md` (11)); state `(xp, vp, xa, va)`.
    Absorber {
        /// The primary structure (Table II).
        primary: Plant,
        /// The absorber, the DR's own mass-spring-damper (Table I).
        absorber: Plant,
    },
}

/// A DR closed loop: structure and law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoop {
    /// The mechanics.
    pub structure: Structure,
    /// The DR law `u = -g1 x(t-h) - g2 x'(t-h) - kd x'(t)` on the DR's own coordinate.
    pub law: DrLaw,
}

impl ClosedLoop {
    /// The SDOF loop of experiment 1, validated.
    ///
    /// ```
    /// use analysis::model::ClosedLoop;
    /// use analysis::plant::{DrLaw, Plant};
    /// let p = Plant::new(1.861, 2.495, 355.6).unwrap();
    /// let law = DrLaw { g1: 58.706, g2: -25.372, kd: 23.23, h: 0.012 };
    /// let cl = ClosedLoop::sdof(p, law).unwrap();
    /// assert_eq!(cl.tds().dimension(), 2);
    /// ```
    pub fn sdof(plant: Plant, law: DrLaw) -> Result<Self, ModelError> {
        let cl = Self {
            structure: Structure::Sdof { plant },
            law,
        };
        cl.validate()?;
        Ok(cl)
    }

    /// The absorber loop of experiment 2, validated: `absorber` carries the law, `primary` the
    /// force.
    pub fn absorber(primary: Plant, absorber: Plant, law: DrLaw) -> Result<Self, ModelError> {
        let cl = Self {
            structure: Structure::Absorber { primary, absorber },
            law,
        };
        cl.validate()?;
        Ok(cl)
    }

    /// Checks every plant, the law and that the characteristic coefficients are finite.
    pub fn validate(&self) -> Result<(), ModelError> {
        match &self.structure {
            Structure::Sdof { plant } => plant.validate()?,
            Structure::Absorber { primary, absorber } => {
                primary.validate()?;
                absorber.validate()?;
            }
        }
        self.law.validate()?;
        self.characteristic()?;
        Ok(())
    }

    /// The plant that carries the DR law (the SDOF plant, or the absorber).
    pub fn dr_plant(&self) -> Plant {
        self.structure.dr_plant()
    }

    /// The index of the DR's displacement in the state (its velocity follows it).
    pub fn dr_coordinate(&self) -> usize {
        self.structure.dr_coordinate()
    }

    /// The characteristic quasipolynomial of the ideal loop: for the SDOF loop (4) divided by
    /// `m`, `s^2 + (c + kd)/m s + k/m + (g1 + g2 s)/m e^{-h s}` (`docs/theory.md` (4)); for
    /// the absorber the coupled one of `docs/theory.md` (12).
    pub fn characteristic(&self) -> Result<Quasipolynomial, QuasipolyError> {
        let law = &self.law;
        match &self.structure {
            Structure::Sdof { plant } => {
                let m = plant.m;
                Quasipolynomial::new(
                    vec![0.0, law.h],
                    vec![
                        vec![plant.k / m, (plant.c + law.kd) / m, 1.0],
                        vec![law.g1 / m, law.g2 / m],
                    ],
                )
            }
            Structure::Absorber { primary, absorber } => {
                coupled_quasipolynomial(primary, absorber, law)
            }
        }
    }

    /// The time-domain model with the law switched on: `A0` with the virtual damping, one
    /// delayed matrix at `h`, the force input `b`.
    pub fn tds(&self) -> Tds {
        let mut t = self.passive_tds();
        let n = t.dimension();
        let i = self.dr_coordinate();
        let Plant { m, c, .. } = self.dr_plant();
        // -(c + kd)/m in one rounding, as the characteristic function has it
        t.a0[[i + 1, i + 1]] = -(c + self.law.kd) / m;
        let mut lag = Array2::zeros((n, n));
        lag[[i + 1, i]] = -self.law.g1 / m;
        lag[[i + 1, i + 1]] = -self.law.g2 / m;
        t.delayed.push((self.law.h, lag));
        t
    }

    /// The time-domain model with the law off (`u = 0`): the passive structure.
    pub fn passive_tds(&self) -> Tds {
        self.structure.passive_tds()
    }

    /// The control force `u = -g1 x(t-h) - g2 v(t-h) - kd v(t)` from the DR's displacement and
    /// velocity now (`x`, `v`) and one delay ago (`xd`, `vd`).
    pub fn control(&self, v: f64, xd: f64, vd: f64) -> f64 {
        -self.law.g1 * xd - self.law.g2 * vd - self.law.kd * v
    }
}

impl Structure {
    /// The plant that carries the DR law (the SDOF plant, or the absorber).
    pub fn dr_plant(&self) -> Plant {
        match *self {
            Structure::Sdof { plant } => plant,
            Structure::Absorber { absorber, .. } => absorber,
        }
    }

    /// The index of the DR's displacement in the state (its velocity follows it).
    pub fn dr_coordinate(&self) -> usize {
        match self {
            Structure::Sdof { .. } => 0,
            Structure::Absorber { .. } => 2,
        }
    }

    /// The structure alone in state space (`u = 0`), the force on the SDOF plant or the
    /// primary.
    pub fn passive_tds(&self) -> Tds {
        match *self {
            Structure::Sdof { plant } => Tds::plant(&plant),
            Structure::Absorber { primary, absorber } => {
                let Plant {
                    m: mp,
                    c: cp,
                    k: kp,
                } = primary;
                let Plant {
                    m: ma,
                    c: ca,
                    k: ka,
                } = absorber;
                Tds {
                    a0: array![
                        [0.0, 1.0, 0.0, 0.0],
                        [-(kp + ka) / mp, -cp / mp, ka / mp, 0.0],
                        [0.0, 0.0, 0.0, 1.0],
                        [ka / ma, 0.0, -ka / ma, -ca / ma]
                    ],
                    delayed: Vec::new(),
                    neutral: Vec::new(),
                    b: Array1::from(vec![0.0, 1.0 / mp, 0.0, 0.0]),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> DrLaw {
        DrLaw {
            g1: 58.7,
            g2: -25.4,
            kd: 40.0,
            h: 0.012,
        }
    }

    #[test]
    fn the_time_domain_model_has_the_characteristic_function() {
        // det(s I - A0 - A1 e^{-s h}) times m equals m q(s) for the SDOF loop
        let p = Plant::new(1.861, 2.495, 355.6).unwrap();
        let cl = ClosedLoop::sdof(p, law()).unwrap();
        let t = cl.tds();
        let q = cl.characteristic().unwrap();
        let s = crate::Complex64::new(-0.3, 7.0);
        let e = (-s * 0.012).exp();
        let a = |i: usize, j: usize| t.a0[[i, j]] + t.delayed[0].1[[i, j]] * e;
        let det = (s - a(0, 0)) * (s - a(1, 1)) - a(0, 1) * a(1, 0);
        assert!((det - q.eval(s)).norm() < 1e-12 * det.norm());
    }

    #[test]
    fn the_absorber_model_has_the_coupled_function() {
        let primary = Plant::new(2.793, 4.325, 763.8).unwrap();
        let absorber = Plant::new(1.861, 2.495, 355.6).unwrap();
        let cl = ClosedLoop::absorber(primary, absorber, law()).unwrap();
        let t = cl.tds();
        let q = cl.characteristic().unwrap();
        let s = crate::Complex64::new(-0.2, 11.0);
        // det(s I - A(s)) of the 4x4 by cofactor-free elimination: mp ma det = q
        let e = (-s * 0.012).exp();
        let m = |i: usize, j: usize| {
            let d = if i == j { s } else { 0.0.into() };
            d - t.a0[[i, j]] - t.delayed[0].1[[i, j]] * e
        };
        let det = det4(&m);
        assert!((det * 2.793 * 1.861 - q.eval(s)).norm() < 1e-9 * q.eval(s).norm());
    }

    fn det4(m: &dyn Fn(usize, usize) -> crate::Complex64) -> crate::Complex64 {
        let mut a = [[crate::Complex64::new(0.0, 0.0); 4]; 4];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = m(i, j);
            }
        }
        let mut det = crate::Complex64::new(1.0, 0.0);
        for k in 0..4 {
            let p = (k..4)
                .max_by(|&x, &y| a[x][k].norm().total_cmp(&a[y][k].norm()))
                .unwrap();
            if p != k {
                a.swap(p, k);
                det = -det;
            }
            det *= a[k][k];
            let pivot = a[k];
            for row in a.iter_mut().skip(k + 1) {
                let f = row[k] / pivot[k];
                for (x, p) in row.iter_mut().zip(pivot).skip(k) {
                    *x -= f * p;
                }
            }
        }
        det
    }
}
