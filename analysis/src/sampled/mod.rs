//! The experiment as implemented: the controller at a sampling period `T` with a zero-order
//! hold, velocity estimated from the measured position, the delay as `N = h / T` samples
//! (`docs/theory.md` section 9 and the paper's 1 kHz set-up). The spectral analysis of the
//! discrete loop lives here; [`crate::simulate`] keeps the integration of the delay equations.
//!
//! ```text
//! xm_k = q round(x_k / q)                                   (optional encoder quantisation)
//! vf_k = alpha vf_{k-1} + (1 - alpha) (xm_k - xm_{k-1}) / T,  alpha = tau / (tau + T),
//!        tau = 1 / (2 pi fc)                                (or alpha = 0, or vf_k = v_k)
//! u_k  = -g1 xm_{k-N} - g2 vf_{k-N} - kd vf_k               (optionally applied one sample later)
//! z_{k+1} = Phi z_k + Gamma (u_k + f_k)                     (exact discretisation, ZOH)
//! ```
//!
//! Without quantisation the loop is linear: its discrete-time eigenvalues `z` (faer) give an
//! equivalent continuous growth rate `sigma = ln|z| / T` and frequency `arg(z) / T`, so the
//! detuning of the DR by the implementation shows at once.

mod compensation;
mod controller;
mod encoder;
mod equivalent;
mod map;
mod polynomial;
mod simulation;
mod transition;

pub use compensation::{Compensated, CompensationStatus, compensate};
pub use controller::{MAX_LOOP_DIMENSION, SampledLoop, VelocityEstimate};
pub use encoder::{EncoderSpread, EncoderStudy, MAX_ENCODER_SAMPLES, encoder_spread};
pub use equivalent::{EquivalentDelay, EquivalentLoop, equivalent_loop};
pub use map::{SampledLimits, SampledPoint, SampledSpec, evaluate_sampled, sampled_limits};
pub use polynomial::{Factored, characteristic_z, compensate_z, newton_z};
pub use simulation::{sampled_experiment, simulate_sampled};
pub use transition::{SampledPair, designed_eigenvalue, sampled_pair, transition_matrix};
