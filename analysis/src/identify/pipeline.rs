//! The identification pipeline (`docs/theory.md` section 11) of `drtk identify` and of
//! `drtk paper`'s identification step: step records give the static stiffness; sweep records
//! give the frequency response, the paper's peak picking (with the steps' `k`) and the
//! least-squares fit of `1/H`, each validated on the records, and, for data whose force was
//! held over each sample, the time-domain fit on the exact sampled plant that then is the
//! identified plant, validated on the step records too.

use super::{
    Fit, FitSettings, FrfPoint, FrfSettings, IdentifyError, InputHold, PeakPick, Record, Stiffness,
    TimeDomainFit, TimeDomainSettings, fit, frequency_response_of, peak_pick, static_stiffness,
    time_domain_fit_of, validate, validate_held,
};
use crate::plant::Plant;
use serde::{Deserialize, Serialize};

/// How records are identified.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifySettings {
    /// The band and resolution of the frequency response.
    pub frf: FrfSettings,
    /// The fraction of each step record, at its end, that is steady.
    pub settle: f64,
    /// Whether the least-squares fit keeps `k` at the steps' value (needs step records).
    pub fix_k: bool,
    /// How the force was applied between samples: `Continuous` stops at the frequency-domain
    /// fit, a hold adds the time-domain fit under it.
    pub hold: InputHold,
}

/// What the sweep records give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepIdentification {
    /// The frequency response (H1 estimate over the records).
    pub frf: Vec<FrfPoint>,
    /// The paper's peak picking, with `k` from the steps (else from the fit).
    pub peak_picking: PeakPick,
    /// The least-squares fit of `1/H`.
    pub fit: Fit,
    /// The worst validation fit (%) over the sweep records of the fit's plant.
    pub fit_validation: f64,
    /// The same for the peak-picked plant.
    pub peak_validation: f64,
    /// The coherence's lowest and mean value over the band (several records only).
    pub coherence: Option<[f64; 2]>,
    /// The time-domain fit under the hold, with its worst record's fit (%).
    pub time_domain: Option<(TimeDomainFit, f64)>,
    /// The identified plant: the time-domain fit's when there is one, else the least-squares
    /// fit's.
    pub plant: Plant,
    /// The identified plant's validation fit (%) on each step record, from rest (under the
    /// hold when there is one).
    pub step_validation: Vec<f64>,
}

/// What the records give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identification {
    /// The static stiffness (step records given).
    pub stiffness: Option<Stiffness>,
    /// The frequency-domain and time-domain identification (sweep records given).
    pub sweep: Option<SweepIdentification>,
}

/// Identifies the plant from `steps` and `sweeps` (either may be empty, not both); each step's
/// tolerance and status are those of the routine it calls.
pub fn identify(
    steps: &[Record],
    sweeps: &[Record],
    settings: &IdentifySettings,
) -> Result<Identification, IdentifyError> {
    if steps.is_empty() && sweeps.is_empty() {
        return Err(IdentifyError::TooFew {
            what: "step or sweep records",
            need: 1,
            got: 0,
        });
    }
    if settings.fix_k && steps.is_empty() {
        return Err(IdentifyError::TooFew {
            what: "step records for a fixed k",
            need: 1,
            got: 0,
        });
    }
    let stiffness = if steps.is_empty() {
        None
    } else {
        Some(static_stiffness(steps, settings.settle)?)
    };
    let sweep = if sweeps.is_empty() {
        None
    } else {
        Some(identify_sweeps(
            steps,
            sweeps,
            stiffness.as_ref(),
            settings,
        )?)
    };
    Ok(Identification { stiffness, sweep })
}

fn identify_sweeps(
    steps: &[Record],
    sweeps: &[Record],
    stiffness: Option<&Stiffness>,
    settings: &IdentifySettings,
) -> Result<SweepIdentification, IdentifyError> {
    let frf = frequency_response_of(sweeps, &settings.frf)?;
    let f = fit(
        &frf,
        &FitSettings {
            fixed_k: stiffness.filter(|_| settings.fix_k).map(|s| s.k),
            ..FitSettings::default()
        },
    )?;
    let pk = peak_pick(&frf, stiffness.map_or(f.plant.k, |s| s.k))?;
    // from rest, linear between samples; the worst record is the summary
    let worst = |p: &Plant| -> Result<f64, IdentifyError> {
        sweeps
            .iter()
            .try_fold(f64::INFINITY, |w, r| Ok(w.min(validate(p, r)?.fit_percent)))
    };
    let (fit_validation, peak_validation) = (worst(&f.plant)?, worst(&pk.plant)?);
    let coherence: Vec<f64> = frf.iter().filter_map(|p| p.coherence).collect();
    let coherence = (!coherence.is_empty()).then(|| {
        [
            coherence.iter().copied().fold(f64::INFINITY, f64::min),
            coherence.iter().sum::<f64>() / coherence.len() as f64,
        ]
    });
    let time_domain = if settings.hold == InputHold::Continuous {
        None
    } else {
        let td = time_domain_fit_of(
            sweeps,
            &f.plant,
            &TimeDomainSettings {
                hold: settings.hold,
                ..TimeDomainSettings::default()
            },
        )?;
        let w = td
            .records
            .iter()
            .map(|r| r.fit_percent)
            .fold(f64::INFINITY, f64::min);
        Some((td, w))
    };
    let plant = time_domain.as_ref().map_or(f.plant, |(td, _)| td.plant);
    let step_validation = steps
        .iter()
        .map(|r| {
            Ok(if settings.hold == InputHold::Continuous {
                validate(&plant, r)?
            } else {
                validate_held(&plant, r, settings.hold)?
            }
            .fit_percent)
        })
        .collect::<Result<_, IdentifyError>>()?;
    Ok(SweepIdentification {
        frf,
        peak_picking: pk,
        fit: f,
        fit_validation,
        peak_validation,
        coherence,
        time_domain,
        plant,
        step_validation,
    })
}
