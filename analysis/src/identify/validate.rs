//! How well a model reproduces a measurement.

use super::{IdentifyError, Record};
use crate::plant::Plant;
use serde::{Deserialize, Serialize};

/// How well a model reproduces a measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// `100 (1 - |x - x_model| / |x - mean x|)`, %.
    pub fit_percent: f64,
    /// The model's response at the record's samples, m.
    pub simulated: Vec<f64>,
}

/// Simulates `plant` from rest under the record's input (linear between samples: exact
/// first-order-hold discretisation per step) and compares with the measured displacement.
pub fn validate(plant: &Plant, r: &Record) -> Result<Validation, IdentifyError> {
    use ndarray::{Array2, array};
    plant.validate()?;
    let Plant { m, c, k } = *plant;
    let mut cache: Option<(f64, Array2<f64>)> = None;
    let mut z = [0.0f64; 2];
    let mut sim = Vec::with_capacity(r.t.len());
    sim.push(0.0);
    for i in 0..r.t.len() - 1 {
        let dt = r.t[i + 1] - r.t[i];
        let e = match &cache {
            Some((h, e)) if (*h - dt).abs() <= 1e-12 * dt => e.clone(),
            _ => {
                // exp of [[A, B, 0], [0, 0, 1/T], [0, 0, 0]] T: Phi, Gamma0 and Gamma1 blocks
                let big = array![
                    [0.0, dt, 0.0, 0.0],
                    [-k / m * dt, -c / m * dt, dt / m, 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                    [0.0, 0.0, 0.0, 0.0]
                ];
                let e = crate::linalg::expm(&big);
                cache = Some((dt, e.clone()));
                e
            }
        };
        let (u0, du) = (r.u[i], r.u[i + 1] - r.u[i]);
        let next = [
            e[[0, 0]] * z[0] + e[[0, 1]] * z[1] + e[[0, 2]] * u0 + e[[0, 3]] * du,
            e[[1, 0]] * z[0] + e[[1, 1]] * z[1] + e[[1, 2]] * u0 + e[[1, 3]] * du,
        ];
        z = next;
        sim.push(z[0]);
    }
    let mean = r.x.iter().sum::<f64>() / r.x.len() as f64;
    let err: f64 = r.x.iter().zip(&sim).map(|(a, b)| (a - b).powi(2)).sum();
    let var: f64 = r.x.iter().map(|a| (a - mean).powi(2)).sum();
    Ok(Validation {
        fit_percent: 100.0 * (1.0 - (err / var).sqrt()),
        simulated: sim,
    })
}

/// Simulates `plant` under the record's input as the rig applied it (`hold`, the exact sampled
/// plant of section 11.2) from the record's first displacement at rest, and compares with the
/// measured displacement. A record that is not uniformly sampled falls back to [`validate`]
/// (linear between samples).
pub fn validate_held(
    plant: &Plant,
    r: &Record,
    hold: super::InputHold,
) -> Result<Validation, IdentifyError> {
    plant.validate()?;
    let Ok(period) = super::sampling_period(r) else {
        return validate(plant, r);
    };
    let s = super::time_domain::sampled(plant, period, hold);
    let mut sim = Vec::with_capacity(r.x.len());
    super::time_domain::response(&s, &r.u, r.x[0], 0.0, &mut sim);
    let mean = r.x.iter().sum::<f64>() / r.x.len() as f64;
    let err: f64 = r.x.iter().zip(&sim).map(|(a, b)| (a - b).powi(2)).sum();
    let var: f64 = r.x.iter().map(|a| (a - mean).powi(2)).sum();
    Ok(Validation {
        fit_percent: 100.0 * (1.0 - (err / var.max(f64::MIN_POSITIVE)).sqrt()),
        simulated: sim,
    })
}
