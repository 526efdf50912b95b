//! Numerics of drtk: the delayed resonator (DR) with delayed position and velocity feedback.
//!
//! The mathematics is stated in the repository's `docs/theory.md`; equation and section
//! numbers in these docs refer to it. A mass-spring-damper `m x'' + c x' + k x = u` (1) under the DR law
//! `u(t) = -g1 x(t-h) - g2 x'(t-h) - kd x'(t)` (2) has the characteristic quasipolynomial
//!
//! ```text
//! q(s) = s^2 + d a s + a^2 + (b1 + b2 s) e^{-h s}        (5)
//! ```
//!
//! with `a = wn`, `d = 2 zeta_bar`, `b1 = g1/m`, `b2 = g2/m`. The DR is tuned so that `q` has
//! the simple pair `+-i wd` on the imaginary axis and every other root in the left half-plane.
//!
//! Modules, each named after its mathematics:
//! - [`quasipoly`]: general quasipolynomials `sum_j P_j(s) e^{-tau_j s}`, their validation,
//!   classification (retarded / neutral) and exact evaluation with the analytic derivative.
//! - [`plant`]: the mass-spring-damper and its closed loop under the DR law.
//! - [`boundary`]: the boundary curve of the stability region Gamma, `(b1(w), b2(w))` (9), and
//!   its end frequency `w_hat` (7).
//! - [`design`]: Theorem 1 admissibility (6)/(8) and the paper's tuning algorithm (section 4).
//! - [`laws`]: the acceleration and distributed-delay resonators, tuned and certified branch by
//!   branch (section 14).
//! - [`absorption`]: a DR on a multi-DOF structure, collocated or not: the absorption
//!   identity, every gain and delay branch, certified stability, frequency responses.
//! - [`admissible`]: maps of the admissible design space: Theorem 1 against the computed
//!   roots at every point of a `(h, zeta_bar, wd)` grid.
//! - [`roots`]: characteristic roots in a region (QPmR-style grid mapping, Newton refinement,
//!   argument-principle verification), rightmost roots and the decay margin of a design.
//! - [`sensitivity`]: how the designed root moves with parameter errors (first order, exact).
//! - [`simulate`]: time-domain simulation of the delay equations (method of steps, RK4 with
//!   Hermite interpolation), with the paper's experiments as models.
//! - [`sampled`]: the controller as the 1 kHz experiment implements it: the discrete loop's
//!   transition matrix and polynomial, its roots with enclosures, compensated gains, the sampled
//!   admissible map, the encoder study and the sampled simulation (section 9).
//! - [`aberth`]: every root of a polynomial with inclusion discs (the sampled loop's
//!   spectrum, the chains of commensurate neutral delays).
//! - [`hinf`]: input-output systems, H-infinity norms, strong norms and the distance to
//!   instability, certified (section 17).
//! - [`interval`]: discs and directed rounding: the enclosures every certificate is computed
//!   with (section 16).
//! - [`optimise`]: design by optimisation: the spectral abscissa or the decay margin minimised
//!   over named parameters, every iterate certified (section 18).
//! - [`tolerance`]: the one tolerance type used by every iterative routine.
//! - [`interrupt`]: a request from outside (the Python package's Ctrl-C) to stop a long run.
//!
//! No printing and no file I/O happen here: inputs and results are plain `serde` types.

pub mod aberth;
pub mod absorption;
pub mod admissible;
pub mod boundary;
pub mod chart;
pub mod check;
pub mod design;
pub mod hinf;
pub mod identify;
pub mod interrupt;
pub mod interval;
pub mod laws;
pub mod linalg;
pub mod model;
pub mod optimise;
pub mod parameter;
pub mod plant;
pub mod quasipoly;
pub mod record;
pub mod roots;
pub mod sampled;
mod scalar;
pub mod sensitivity;
pub mod simulate;
pub mod tolerance;

pub use num_complex::Complex64;
