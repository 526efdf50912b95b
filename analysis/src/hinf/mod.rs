//! Robustness beyond roots (`docs/theory.md` section 17): systems with inputs and outputs,
//! their H-infinity norm with a certificate that no higher peak exists, the strong norm for
//! delayed feedthrough, and the distance to instability.

mod maximise;
mod norm;
mod pencil;
mod pseudospectrum;
mod receptance;
mod sigma_min;
mod system;

pub use maximise::{MaxStatus, Maximum, Sample, maximise};
pub use norm::{
    Distance, HinfError, HinfNorm, HinfSettings, HinfStatus, Stability, distance_to_instability,
    hinf_norm,
};
pub use pencil::{HighFrequency, Structure, Tail};
pub use pseudospectrum::{PseudospectralAbscissa, pseudospectral_abscissa};
pub use receptance::{
    Curve, MAX_FREQUENCIES, Peak, Receptance, receptance_curves, receptances, structure_receptances,
};
pub use system::{Delayed, Evaluation, IoSpec, IoSystem, MAX_CHANNELS, sigma_max};
