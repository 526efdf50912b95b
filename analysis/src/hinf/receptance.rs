//! The worst-case receptances of a DR loop (`docs/theory.md` 17.5): for each mass of the
//! structure, the H-infinity norm of the transfer from the force to its displacement, with the
//! law on (the designed loop) and off (the passive structure), and the frequency of each peak.
//! The DR zeroes the target's response at `wd`; these say what it does at every other frequency.

use super::norm::{HinfError, HinfSettings, HinfStatus, hinf_norm};
use super::system::IoSystem;
use crate::absorption::{MdofStructure, StructureDesign};
use crate::model::{ClosedLoop, Structure, Tds};
use serde::{Deserialize, Serialize};

/// One peak: `sup_w |X(i w) / F(i w)|` and where it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// The norm, m/N (`inf` for an unstable loop).
    pub norm: f64,
    /// Its frequency, rad/s (`None` when unstable).
    pub frequency: Option<f64>,
    /// A proved lower bound of the norm.
    pub lower: f64,
    /// A proved upper bound of the norm.
    pub upper: f64,
    /// What is proved.
    pub status: HinfStatus,
}

/// The receptance of one mass, with the law on and off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Receptance {
    /// Which mass: `mass` (the SDOF plant), `primary` (the host and target of experiment 2)
    /// or `absorber` (the DR's own mass); for a structure `target` or `host`.
    pub mass: String,
    /// The designed loop.
    pub law_on: Peak,
    /// The passive structure (`u = 0`).
    pub law_off: Peak,
}

/// The masses of a loop and their displacement's state index: where the paper's experiments
/// apply the force and what they measure.
fn masses(cl: &ClosedLoop) -> &'static [(&'static str, usize)] {
    match cl.structure {
        Structure::Sdof { .. } => &[("mass", 0)],
        Structure::Absorber { .. } => &[("primary", 0), ("absorber", 2)],
    }
}

/// The receptances of every mass of `cl` (the force acts where the paper's experiments apply
/// it: on the SDOF plant, or on the primary), each norm certified as [`hinf_norm`] certifies
/// it. The limits are those of [`HinfSettings::validate`].
pub fn receptances(cl: &ClosedLoop, settings: &HinfSettings) -> Result<Vec<Receptance>, HinfError> {
    let (on, off) = (cl.tds(), cl.passive_tds());
    masses(cl)
        .iter()
        .map(|&(mass, k)| {
            Ok(Receptance {
                mass: mass.to_string(),
                law_on: peak(&on, k, settings)?,
                law_off: peak(&off, k, settings)?,
            })
        })
        .collect()
}

/// The certified peak of the receptance from `tds`'s force input to its state `k`.
fn peak(tds: &Tds, k: usize, settings: &HinfSettings) -> Result<Peak, HinfError> {
    let n = hinf_norm(&IoSystem::from_tds(tds, &[k])?, settings)?;
    Ok(Peak {
        norm: n.norm,
        frequency: n.frequency,
        lower: n.lower,
        upper: n.upper,
        status: n.status,
    })
}

/// The worst-case receptances of a structure design (`design --structure`): from the
/// disturbance force to the displacement of the `target` and, in the chain form, of the `host`
/// the DR rides on, with the design's law on and off (`docs/theory.md` 17.5), each norm
/// certified as [`hinf_norm`] certifies it.
pub fn structure_receptances(
    st: &MdofStructure,
    d: &StructureDesign,
    settings: &HinfSettings,
) -> Result<Vec<Receptance>, HinfError> {
    let on = st.tds(d.design().terms(st))?;
    let off = st.tds(Vec::new())?;
    let mut masses = vec![("target", st.target)];
    if let Some(h) = st.host.filter(|&h| h != st.target) {
        masses.push(("host", h));
    }
    masses
        .into_iter()
        .map(|(mass, k)| {
            Ok(Receptance {
                mass: mass.to_string(),
                law_on: peak(&on, k, settings)?,
                law_off: peak(&off, k, settings)?,
            })
        })
        .collect()
}

/// The most frequencies of one [`receptance_curves`] call.
pub const MAX_FREQUENCIES: usize = 1_000_000;

/// One mass's receptance magnitude along a frequency grid, law on and off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Which mass (as in [`Receptance::mass`]).
    pub mass: String,
    /// `|X(i w) / F(i w)|` of the designed loop, m/N, at each frequency.
    pub law_on: Vec<f64>,
    /// The same for the passive structure.
    pub law_off: Vec<f64>,
}

/// The receptance magnitudes of every mass of `cl` at `frequencies` (rad/s, each finite, in
/// `[0, 1e9]`, at most [`MAX_FREQUENCIES`]), law on and off, in the order of
/// [`receptances`]: what the norms are the suprema of, for figures. Each value is the sampled
/// `|G(i w)|` of [`IoSystem::eval`] (within its stated `g_error`; an unstable loop's curve is
/// still its frequency response).
pub fn receptance_curves(cl: &ClosedLoop, frequencies: &[f64]) -> Result<Vec<Curve>, HinfError> {
    use crate::check::{ParameterError, at_most};
    at_most(
        "frequencies",
        frequencies.len(),
        MAX_FREQUENCIES,
        "frequencies",
    )?;
    if let Some(&w) = frequencies
        .iter()
        .find(|w| !(w.is_finite() && (0.0..=1e9).contains(*w)))
    {
        return Err(ParameterError::OutOfRange {
            name: "frequency",
            value: w,
            lo: 0.0,
            hi: 1e9,
        }
        .into());
    }
    let (on, off) = (cl.tds(), cl.passive_tds());
    masses(cl)
        .iter()
        .map(|&(mass, k)| {
            let curve = |tds: &Tds| -> Result<Vec<f64>, HinfError> {
                let sys = IoSystem::from_tds(tds, &[k])?;
                Ok(frequencies
                    .iter()
                    .map(|&w| sys.eval(w).g[(0, 0)].norm())
                    .collect())
            };
            Ok(Curve {
                mass: mass.to_string(),
                law_on: curve(&on)?,
                law_off: curve(&off)?,
            })
        })
        .collect()
}
