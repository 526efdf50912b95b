//! Sensitivity of a DR design to parameter errors: how the designed root `s* = i wd` moves.
//!
//! The design fixes the gains; the true loop's characteristic function
//! `Q(s) = m s^2 + (c + kd) s + k + (g1 + g2 s) e^{-h s}` (4) has its root `s*` move, to first
//! order, by `ds*/dp = -(dQ/dp) / (dQ/ds)` at `s*`, for each parameter `p` in
//! `{m, c, k, h, g1, g2, kd}`. `d(Re s*)/dp` is the growth rate per unit error,
//! `d(Im s*)/dp` the frequency shift.

use crate::design::Design;
use crate::plant::{DrLaw, Plant};
use crate::roots::{Region, RootSettings, Status, find_roots_near};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// The parameters a DR design depends on.
pub const PARAMETERS: [&str; 7] = ["m", "c", "k", "h", "g1", "g2", "kd"];

/// First-order motion of the designed root for one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RootSensitivity {
    /// `m`, `c`, `k`, `h`, `g1`, `g2` or `kd`.
    pub parameter: String,
    /// Its nominal value (SI units).
    pub value: f64,
    /// `d(Re s*)/dp`: growth rate per unit of the parameter, 1/s per unit.
    pub d_re: f64,
    /// `d(Im s*)/dp`: frequency shift per unit, rad/s per unit.
    pub d_im: f64,
    /// Growth rate for a +1 % error, 1/s.
    pub d_re_per_percent: f64,
    /// Frequency shift for a +1 % error, rad/s.
    pub d_im_per_percent: f64,
}

/// The plant and law of a design with one parameter replaced.
fn with_parameter(design: &Design, name: &str, value: f64) -> (Plant, DrLaw) {
    let mut plant = design.plant;
    let mut law = design.law();
    match name {
        "m" => plant.m = value,
        "c" => plant.c = value,
        "k" => plant.k = value,
        "h" => law.h = value,
        "g1" => law.g1 = value,
        "g2" => law.g2 = value,
        "kd" => law.kd = value,
        _ => unreachable!("one of PARAMETERS"),
    }
    (plant, law)
}

fn nominal(design: &Design, name: &str) -> f64 {
    match name {
        "m" => design.plant.m,
        "c" => design.plant.c,
        "k" => design.plant.k,
        "h" => design.h,
        "g1" => design.g1,
        "g2" => design.g2,
        "kd" => design.kd,
        _ => unreachable!("one of PARAMETERS"),
    }
}

/// `ds*/dp` for every parameter, at `s* = i wd` (exact: no finite differences).
///
/// ```
/// use analysis::design::{design, DesignInput};
/// use analysis::plant::Plant;
/// let d = design(&Plant::new(1.861, 2.495, 355.6).unwrap(), &DesignInput::new(0.012, 13.823)).unwrap();
/// let s = analysis::sensitivity::root_sensitivities(&d);
/// assert_eq!(s.len(), 7);
/// ```
pub fn root_sensitivities(design: &Design) -> Vec<RootSensitivity> {
    let s = Complex64::new(0.0, design.wd);
    let Plant { m, c, k: _ } = design.plant;
    let DrLaw { g1, g2, kd, h } = design.law();
    let e = (-h * s).exp();
    let dq_ds = 2.0 * m * s + c + kd + (g2 - h * (g1 + g2 * s)) * e;
    PARAMETERS
        .iter()
        .map(|&name| {
            let dq_dp = match name {
                "m" => s * s,
                "c" | "kd" => s,
                "k" => Complex64::new(1.0, 0.0),
                "h" => -s * (g1 + g2 * s) * e,
                "g1" => e,
                "g2" => s * e,
                _ => unreachable!(),
            };
            let ds = -dq_dp / dq_ds;
            let value = nominal(design, name);
            RootSensitivity {
                parameter: name.to_string(),
                value,
                d_re: ds.re,
                d_im: ds.im,
                d_re_per_percent: ds.re * 0.01 * value,
                d_im_per_percent: ds.im * 0.01 * value,
            }
        })
        .collect()
}

/// The root near `i wd` of the loop with `parameter` set to `value` (design gains otherwise),
/// re-solved and certified in a box around the designed root; `None` unless exactly one root
/// is verified there.
pub fn perturbed_root(
    design: &Design,
    parameter: &str,
    value: f64,
    settings: &RootSettings,
) -> Result<Option<Complex64>, crate::Error> {
    let (plant, law) = with_parameter(design, parameter, value);
    let q = plant.closed_loop(&law)?;
    let wd = design.wd;
    let region = Region::new(-0.05 * wd, 0.05 * wd, 0.9 * wd, 1.1 * wd)?;
    let settings = RootSettings {
        conjugates: false,
        ..settings.clone()
    };
    let report = find_roots_near(&q, &region, &settings, &[Complex64::new(0.0, wd)])?;
    Ok(match (&report.status, report.roots.as_slice()) {
        (Status::Verified, [r]) => Some(r.s()),
        _ => None,
    })
}
