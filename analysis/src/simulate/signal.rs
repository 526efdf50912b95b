//! External input signals: zero, constant, sine, and the tapered linear sweep of the
//! identification experiments.

use serde::{Deserialize, Serialize};

/// An external input signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Signal {
    /// `f(t) = 0`.
    Zero,
    /// `f(t) = value`.
    Constant {
        /// The value.
        value: f64,
    },
    /// `f(t) = amplitude sin(omega t)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency, rad/s.
        omega: f64,
    },
    /// A linear sine sweep from `f0_hz` to `f1_hz` over `[0, duration]`, zero after it:
    /// `amplitude w(t) sin(2 pi (f0 t + (f1 - f0) t^2 / (2 duration)))`, where `w` rises and
    /// falls as `sin^2` over `ramp` seconds at both ends (`ramp = 0`: no taper), so that the
    /// input starts and ends smoothly.
    Chirp {
        /// Amplitude.
        amplitude: f64,
        /// Start frequency, Hz.
        f0_hz: f64,
        /// End frequency, Hz.
        f1_hz: f64,
        /// Sweep duration, s.
        duration: f64,
        /// Taper length at each end, s.
        ramp: f64,
    },
}

/// A chirp's value and derivative at `t` (both 0 outside `[0, duration]`).
fn chirp(amplitude: f64, f0: f64, f1: f64, d: f64, ramp: f64, t: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    if !(0.0..=d).contains(&t) {
        return (0.0, 0.0);
    }
    let phase = 2.0 * PI * (f0 * t + (f1 - f0) * t * t / (2.0 * d));
    let rate = 2.0 * PI * (f0 + (f1 - f0) * t / d);
    let edge = t.min(d - t);
    // the sin^2 envelope over the ramps and its derivative
    let (w, dw) = if ramp > 0.0 && edge < ramp {
        let a = PI / 2.0 * edge / ramp;
        let sign = if t < d - t { 1.0 } else { -1.0 };
        (a.sin().powi(2), sign * PI / ramp * a.sin() * a.cos())
    } else {
        (1.0, 0.0)
    };
    (
        amplitude * w * phase.sin(),
        amplitude * (dw * phase.sin() + w * rate * phase.cos()),
    )
}

impl Signal {
    /// Checks the signal's numbers: amplitudes (and a constant) within `+-1e9`
    /// ([`crate::check::FORCE`]), frequencies in [`crate::check::FREQUENCY`] (Hz for a chirp,
    /// which may start at 0), a chirp's duration in `(0, 1e6]` s and its ramp in
    /// `[0, duration / 2]`.
    pub fn validate(&self) -> Result<(), crate::check::ParameterError> {
        use crate::check::{FORCE, FREQUENCY, Range, magnitude_within, within};
        // frequencies may be 0 (a chirp from rest, a constant as a sine)
        let frequency = Range {
            lo: 0.0,
            ..FREQUENCY
        };
        match *self {
            Signal::Zero => {}
            Signal::Constant { value } => {
                magnitude_within("force", value, FORCE)?;
            }
            Signal::Sine { amplitude, omega } => {
                magnitude_within("amplitude", amplitude, FORCE)?;
                magnitude_within("omega", omega, frequency)?;
            }
            Signal::Chirp {
                amplitude,
                f0_hz,
                f1_hz,
                duration,
                ramp,
            } => {
                magnitude_within("amplitude", amplitude, FORCE)?;
                within("f0_hz", f0_hz, frequency)?;
                within("f1_hz", f1_hz, frequency)?;
                within("duration", duration, Range { lo: 1e-9, hi: 1e6 })?;
                within(
                    "ramp",
                    ramp,
                    Range {
                        lo: 0.0,
                        hi: duration / 2.0,
                    },
                )?;
            }
        }
        Ok(())
    }

    /// `f(t)`.
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Signal::Zero => 0.0,
            Signal::Constant { value } => value,
            Signal::Sine { amplitude, omega } => amplitude * (omega * t).sin(),
            Signal::Chirp {
                amplitude,
                f0_hz,
                f1_hz,
                duration,
                ramp,
            } => chirp(amplitude, f0_hz, f1_hz, duration, ramp, t).0,
        }
    }

    /// `f'(t)`.
    pub fn derivative_at(&self, t: f64) -> f64 {
        match *self {
            Signal::Zero | Signal::Constant { .. } => 0.0,
            Signal::Sine { amplitude, omega } => amplitude * omega * (omega * t).cos(),
            Signal::Chirp {
                amplitude,
                f0_hz,
                f1_hz,
                duration,
                ramp,
            } => chirp(amplitude, f0_hz, f1_hz, duration, ramp, t).1,
        }
    }
}
