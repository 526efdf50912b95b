//! What a simulated oscillation does: envelope growth rate, frequency, amplitude.

use serde::{Deserialize, Serialize};

/// A fitted oscillation over a time window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Oscillation {
    /// Growth rate of the envelope, 1/s: least-squares slope of `ln(peak)` against time.
    pub growth_rate: f64,
    /// Angular frequency from the mean spacing of the peaks, rad/s.
    pub omega: f64,
    /// The last peak's height.
    pub amplitude: f64,
    /// Number of peaks used.
    pub peaks: usize,
}

/// Peaks of `x` (local maxima above 0, refined by a parabola through three samples) with
/// `from <= t <= to`, then the envelope's growth rate and the frequency. `None` with fewer than
/// three peaks.
pub fn oscillation(t: &[f64], x: &[f64], from: f64, to: f64) -> Option<Oscillation> {
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    for i in 1..x.len().saturating_sub(1) {
        if t[i] < from || t[i] > to {
            continue;
        }
        if x[i] > 0.0 && x[i] > x[i - 1] && x[i] >= x[i + 1] {
            // vertex of the parabola through the three samples (uniform spacing)
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let denom = a - 2.0 * b + c;
            let off = if denom < 0.0 {
                0.5 * (a - c) / denom
            } else {
                0.0
            };
            let dt = t[i + 1] - t[i];
            peaks.push((t[i] + off * dt, b - 0.25 * (a - c) * off));
        }
    }
    if peaks.len() < 3 {
        return None;
    }
    let n = peaks.len() as f64;
    let (st, sl) = peaks
        .iter()
        .fold((0.0, 0.0), |(st, sl), &(tp, xp)| (st + tp, sl + xp.ln()));
    let (mt, ml) = (st / n, sl / n);
    let (num, den) = peaks.iter().fold((0.0, 0.0), |(num, den), &(tp, xp)| {
        (
            num + (tp - mt) * (xp.ln() - ml),
            den + (tp - mt) * (tp - mt),
        )
    });
    let (first, last) = (peaks[0], peaks[peaks.len() - 1]);
    Some(Oscillation {
        growth_rate: num / den,
        omega: 2.0 * std::f64::consts::PI * (n - 1.0) / (last.0 - first.0),
        amplitude: last.1,
        peaks: peaks.len(),
    })
}

/// Half of `max - min` of `x` over `from <= t <= to` (the amplitude of a steady oscillation).
pub fn amplitude(t: &[f64], x: &[f64], from: f64, to: f64) -> f64 {
    let (lo, hi) = t
        .iter()
        .zip(x)
        .filter(|(tt, _)| **tt >= from && **tt <= to)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, &v)| {
            (lo.min(v), hi.max(v))
        });
    0.5 * (hi - lo)
}
