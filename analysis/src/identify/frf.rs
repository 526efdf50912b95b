//! The frequency response of a sine-sweep record, and the paper's peak picking on it.

use super::{IdentifyError, Record};
use crate::check::positive;
use crate::plant::Plant;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Settings of [`frequency_response`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrfSettings {
    /// The band evaluated, Hz (the paper's sweep: 0.1 to 6 Hz).
    pub band_hz: [f64; 2],
    /// Frequencies, equally spaced over the band.
    pub points: usize,
}

/// The most frequencies of one response: each transforms every sample of every record, so a
/// 90 s sweep at 1 kHz takes about 2 s per 1000 frequencies on two cores (1e5 took 186 s).
pub const MAX_FRF_POINTS: usize = 10_000;

impl FrfSettings {
    /// Checks the band (`0 < band_hz[0] < band_hz[1]`, finite) and `points` in
    /// [3, [`MAX_FRF_POINTS`]]; the band's top against each record's Nyquist frequency is
    /// checked with the records.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        let [lo, hi] = self.band_hz;
        positive("band_hz[0]", lo)?;
        positive("band_hz[1] - band_hz[0]", hi - lo)?;
        if self.points < 3 {
            return Err(IdentifyError::TooFew {
                what: "frequencies",
                need: 3,
                got: self.points,
            });
        }
        // each frequency is a transform of every sample: bound the work, not only the count
        crate::check::at_most(
            "points",
            self.points,
            MAX_FRF_POINTS,
            "frequencies of the response; each one transforms every sample",
        )?;
        Ok(())
    }
}

impl Default for FrfSettings {
    fn default() -> Self {
        Self {
            band_hz: [0.1, 6.0],
            points: 600,
        }
    }
}

/// One frequency of a measured frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrfPoint {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `H(i omega) = X / U`, m/N (with several records the H1 estimate
    /// `sum X conj(U) / sum |U|^2`).
    pub h: Complex64,
    /// The ordinary coherence `|sum X conj(U)|^2 / (sum |U|^2 sum |X|^2)` over the records, in
    /// `[0, 1]`: 1 where every record agrees on `H`, lower where noise or a nonlinearity
    /// differs between them. `None` with one record (identically 1 there, so no information).
    pub coherence: Option<f64>,
}

/// The Fourier transform `sum_n w_n y_n e^{-i omega t_n}` (trapezoid weights `w_n`).
fn transform(t: &[f64], y: &[f64], omega: f64) -> Complex64 {
    let n = t.len();
    let weight = |i: usize| match i {
        0 => 0.5 * (t[1] - t[0]),
        _ if i == n - 1 => 0.5 * (t[n - 1] - t[n - 2]),
        _ => 0.5 * (t[i + 1] - t[i - 1]),
    };
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let uniform = t
        .windows(2)
        .all(|p| ((p[1] - p[0]) - dt).abs() <= 1e-9 * dt);
    let mut sum = Complex64::new(0.0, 0.0);
    if uniform {
        // e^{-i omega t_n} by rotation, renormalised every 1024 steps against drift
        let step = Complex64::from_polar(1.0, -omega * dt);
        let mut z = Complex64::from_polar(1.0, -omega * t[0]);
        for (i, &yi) in y.iter().enumerate() {
            if i % 1024 == 0 {
                z = Complex64::from_polar(1.0, -omega * t[i]);
            }
            sum += weight(i) * yi * z;
            z *= step;
        }
    } else {
        for (i, (&ti, &yi)) in t.iter().zip(y).enumerate() {
            sum += weight(i) * yi * Complex64::from_polar(1.0, -omega * ti);
        }
    }
    sum
}

/// The frequency response of a sine-sweep record, `H(i w) = X(w) / U(w)` with the Fourier
/// transforms of the whole record. Exact (to the quadrature of the transforms, spectrally
/// accurate for smooth signals) when the record starts and ends at rest, as a tapered sweep
/// followed by a few decay times of rest gives; a record cut while the plant still moves biases
/// the estimate, most at the band's ends (the time-domain fit is exact there, section 11.2).
pub fn frequency_response(
    r: &Record,
    settings: &FrfSettings,
) -> Result<Vec<FrfPoint>, IdentifyError> {
    frequency_response_of(std::slice::from_ref(r), settings)
}

/// The frequency response of several sweep records of one plant: the H1 estimate
/// `sum_r X_r conj(U_r) / sum_r |U_r|^2` (least squares in `H` over the records, so noise on
/// the output averages out) and the coherence between input and output across the records.
/// The band must lie below every record's Nyquist frequency.
pub fn frequency_response_of(
    records: &[Record],
    settings: &FrfSettings,
) -> Result<Vec<FrfPoint>, IdentifyError> {
    settings.validate()?;
    let [lo, hi] = settings.band_hz;
    if records.is_empty() {
        return Err(IdentifyError::TooFew {
            what: "sweep records",
            need: 1,
            got: 0,
        });
    }
    // above the Nyquist frequency of a record the transform aliases: no response there
    for r in records {
        let n = r.t.len();
        let nyquist = 0.5 * (n - 1) as f64 / (r.t[n - 1] - r.t[0]);
        crate::check::within(
            "band_hz[1] (the record's Nyquist frequency bounds it)",
            hi,
            crate::check::Range { lo, hi: nyquist },
        )?;
    }
    use rayon::prelude::*;
    Ok((0..settings.points)
        .into_par_iter()
        .map(|i| {
            let f = lo + (hi - lo) * i as f64 / (settings.points - 1) as f64;
            let omega = 2.0 * std::f64::consts::PI * f;
            let (mut xu, mut uu, mut xx) = (Complex64::new(0.0, 0.0), 0.0, 0.0);
            for r in records {
                let (x, u) = (transform(&r.t, &r.x, omega), transform(&r.t, &r.u, omega));
                xu += x * u.conj();
                uu += u.norm_sqr();
                xx += x.norm_sqr();
            }
            FrfPoint {
                omega,
                h: xu / uu,
                coherence: (records.len() > 1).then(|| (xu.norm_sqr() / (uu * xx)).min(1.0)),
            }
        })
        .collect())
}

/// The paper's peak picking.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeakPick {
    /// Frequency of the largest `|H|` (parabola through three points), rad/s.
    pub omega_peak: f64,
    /// `|H|` there, m/N.
    pub peak: f64,
    /// The half-power frequencies (`|H| = peak / sqrt 2`, linear interpolation), rad/s.
    pub half_power: [f64; 2],
    /// `zeta = (w2 - w1) / (2 w_peak)`.
    pub zeta: f64,
    /// `wn = w_peak / sqrt(1 - 2 zeta^2)` (the displacement response peaks below `wn`), rad/s.
    pub wn: f64,
    /// The plant with the given `k`: `m = k / wn^2`, `c = 2 zeta m wn`.
    pub plant: Plant,
}

/// Peak picking on a measured frequency response, with `k` from the step tests.
pub fn peak_pick(frf: &[FrfPoint], k: f64) -> Result<PeakPick, IdentifyError> {
    positive("k", k)?;
    if frf.len() < 3 {
        return Err(IdentifyError::TooFew {
            what: "frequencies",
            need: 3,
            got: frf.len(),
        });
    }
    let mag: Vec<f64> = frf.iter().map(|p| p.h.norm()).collect();
    let w: Vec<f64> = frf.iter().map(|p| p.omega).collect();
    let i = mag
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
        .expect("non-empty");
    if i == 0 || i == mag.len() - 1 {
        return Err(IdentifyError::Peak(format!(
            "the largest |H| is at the band's edge ({:.4} rad/s): widen the band",
            w[i]
        )));
    }
    // vertex of the parabola through the three points around the largest sample
    let (x0, x1, x2) = (w[i - 1], w[i], w[i + 1]);
    let (y0, y1, y2) = (mag[i - 1], mag[i], mag[i + 1]);
    let d0 = (y1 - y0) / (x1 - x0);
    let d1 = (y2 - y1) / (x2 - x1);
    let a = (d1 - d0) / (x2 - x0);
    // Newton form y = y0 + d0 (x - x0) + a (x - x0)(x - x1): vertex where y' = 0
    let omega_peak = if a < 0.0 {
        (0.5 * (x0 + x1) - d0 / (2.0 * a)).clamp(x0, x2)
    } else {
        x1
    };
    let peak = y0 + d0 * (omega_peak - x0) + a * (omega_peak - x0) * (omega_peak - x1);
    let level = peak / std::f64::consts::SQRT_2;
    let cross = |range: &mut dyn Iterator<Item = usize>| -> Option<f64> {
        for j in range {
            let (ja, jb) = (j, j + 1);
            let (ma, mb) = (mag[ja], mag[jb]);
            if (ma - level) * (mb - level) <= 0.0 && (mb - ma).abs() > 0.0 {
                return Some(w[ja] + (level - ma) * (w[jb] - w[ja]) / (mb - ma));
            }
        }
        None
    };
    let left = cross(&mut (0..i).rev()).ok_or_else(|| {
        IdentifyError::Peak("the lower half-power point is below the band".into())
    })?;
    let right = cross(&mut (i..mag.len() - 1)).ok_or_else(|| {
        IdentifyError::Peak("the upper half-power point is above the band".into())
    })?;
    let zeta = (right - left) / (2.0 * omega_peak);
    let wn = omega_peak / (1.0 - 2.0 * zeta * zeta).max(f64::MIN_POSITIVE).sqrt();
    let m = k / (wn * wn);
    Ok(PeakPick {
        omega_peak,
        peak,
        half_power: [left, right],
        zeta,
        wn,
        plant: Plant {
            m,
            c: 2.0 * zeta * m * wn,
            k,
        },
    })
}
