//! The closed-form tuning of the acceleration and distributed laws (`docs/theory.md` (41)).

use super::{Law, LawError, LawSpec};
use crate::Complex64;
use crate::check::{FREQUENCY, at_most, positive, within};
use crate::plant::Plant;
use std::f64::consts::PI;

/// The most delay branches tuned and certified.
pub const MAX_LAW_BRANCHES: usize = 100;

/// The first `branches` laws that put the pair `+-i wd` on the imaginary axis, by increasing
/// delay: `g K(i wd) e^{-i wd tau} = m (i wd)^2 + c i wd + k`, so with `Z = P(i wd) / K(i wd)`
/// the gain `g = |Z| > 0` and `wd tau_l = (-arg Z mod 2 pi) + 2 pi l`, `l = 0, 1, ...`
/// (acceleration: `g = |m wd^2 - k - i c wd| / wd^2`). Exact to rounding: one complex division
/// and one `atan2`.
///
/// ```
/// use analysis::laws::{LawSpec, tune};
/// use analysis::plant::Plant;
/// let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
/// let laws = tune(&plant, LawSpec::Acceleration, 16.537, 2).unwrap();
/// assert!((laws[0].g - 0.5806).abs() < 1e-4);
/// assert!((laws[1].tau - laws[0].tau - 2.0 * std::f64::consts::PI / 16.537).abs() < 1e-12);
/// ```
pub fn tune(plant: &Plant, spec: LawSpec, wd: f64, branches: usize) -> Result<Vec<Law>, LawError> {
    plant.validate()?;
    spec.validate()?;
    positive("wd", wd)?;
    within("wd", wd, FREQUENCY)?;
    positive("branches", branches as f64)?;
    at_most(
        "branches",
        branches,
        MAX_LAW_BRANCHES,
        "delay branches, each certified by its roots",
    )?;
    let s = Complex64::new(0.0, wd);
    let own = (plant.m * s + plant.c) * s + plant.k;
    if own.norm() == 0.0 {
        return Err(LawError::AlreadyResonant);
    }
    let kernel = spec.kernel(s);
    // the window's kernel is 2 |sin(wd T / 2)| wd / T: zero to rounding means no gain exists
    if kernel.norm() <= 4.0 * f64::EPSILON * wd * wd {
        let LawSpec::Distributed { window } = spec else {
            unreachable!("s^2 vanishes only at s = 0, and wd > 0");
        };
        return Err(LawError::KernelVanishes { wd, window });
    }
    let z = own / kernel;
    let (g, phase) = z.to_polar();
    let tau0 = (-phase).rem_euclid(2.0 * PI) / wd;
    let laws: Vec<Law> = (0..branches)
        .map(|l| Law {
            spec,
            g,
            tau: tau0 + 2.0 * PI * l as f64 / wd,
        })
        .collect();
    for law in &laws {
        law.validate()?;
    }
    Ok(laws)
}
