//! Theorem 1 admissibility (6)/(8) and the paper's tuning algorithm (docs/theory.md section 4).
//!
//! ```
//! use analysis::design::{design, DesignInput};
//! use analysis::plant::Plant;
//! let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
//! let d = design(&plant, &DesignInput::new(0.012, 13.823)).unwrap();
//! assert!((d.g1 - 58.7060).abs() < 1e-4 && (d.g2 + 25.3719).abs() < 1e-4);
//! assert!(d.theorem_applies);
//! ```

use crate::boundary::{BoundaryError, BoundaryPoint, DrFamily};
use crate::check::{DAMPING, DELAY, FREQUENCY, ParameterError, within};
use crate::model::{ClosedLoop, ModelError, Structure};
use crate::plant::{DrLaw, Plant};
use crate::quasipoly::Quasipolynomial;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, SQRT_2};

/// `(sqrt(2) + 1)^2 = 3 + 2 sqrt(2)`, the constant of the second condition of (6).
pub const SILVER_SQUARED: f64 = 3.0 + 2.0 * SQRT_2;

/// Why a design request cannot be served.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A plant or design input broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The boundary's end frequency (7) could not be found.
    #[error(transparent)]
    Boundary(#[from] BoundaryError),
    /// `d = 2 zeta_bar < 1`: Theorem 1 needs `zeta_bar >= 0.5`.
    #[error(
        "d = 2 zeta_bar = {d} < 1: Theorem 1 needs zeta_bar >= 0.5; use kd >= {kd_min} N s/m (the minimal virtual damping), or allow designs outside the theorem"
    )]
    DampingBelowTheorem {
        /// `d = 2 zeta_bar`.
        d: f64,
        /// The minimal virtual damping `(1 - 2 zeta) m wn`.
        kd_min: f64,
    },
    /// `h` breaks a bound of (8).
    #[error(
        "h = {h} s is outside bound (8): h {which} = {bound} s; choose a smaller delay, or allow designs outside the theorem"
    )]
    DelayOutOfRange {
        /// The delay given.
        h: f64,
        /// The bound it broke, in s.
        bound: f64,
        /// Which bound, as a formula (`< d / ((sqrt(2)+1)^2 a)` or `<= 3 pi / (2 a d)`).
        which: &'static str,
    },
    /// `wd` is not inside `(0, w_hat)`.
    #[error("wd = {wd} rad/s is outside (0, w_hat) = (0, {w_hat}) rad/s")]
    FrequencyOutOfRange {
        /// The frequency asked for.
        wd: f64,
        /// The end frequency of the boundary.
        w_hat: f64,
    },
}

/// One condition of Theorem 1, (6): `value` against `bound`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// The condition as a formula, e.g. `d >= 1`.
    pub condition: String,
    /// Left-hand side (here always `d`).
    pub value: f64,
    /// Right-hand side.
    pub bound: f64,
    /// Signed margin: positive when the condition holds (`value - bound` for lower bounds,
    /// `bound - value` for upper bounds).
    pub margin: f64,
    /// Whether the condition holds.
    pub holds: bool,
}

/// The conditions of Theorem 1 for `(a, d, h)`, each with its margin, and the bounds (8) on `h`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Admissibility {
    /// `d >= 1`, `d <= 3 pi / (2 a h)`, `d > (sqrt(2)+1)^2 a h`, in this order.
    pub conditions: Vec<Condition>,
    /// The bounds of (8) on `h`: `[3 pi / (2 a d), d / ((sqrt(2)+1)^2 a)]`, in s.
    pub h_bounds: [f64; 2],
    /// Whether every condition holds, so that Theorem 1 applies.
    pub applies: bool,
}

/// Checks the conditions (6) of Theorem 1 for the family (5).
///
/// ```
/// let adm = analysis::design::theorem1(13.823171288870784, 1.0, 0.012);
/// assert!(adm.applies);
/// assert!((adm.h_bounds[1] - 0.012412).abs() < 1e-6);
/// ```
pub fn theorem1(a: f64, d: f64, h: f64) -> Admissibility {
    let upper = 3.0 * PI / (2.0 * a * h);
    let lower = SILVER_SQUARED * a * h;
    let conditions = vec![
        Condition {
            condition: "d >= 1".into(),
            value: d,
            bound: 1.0,
            margin: d - 1.0,
            holds: d >= 1.0,
        },
        Condition {
            condition: "d <= 3 pi / (2 a h)".into(),
            value: d,
            bound: upper,
            margin: upper - d,
            holds: d <= upper,
        },
        Condition {
            condition: "d > (sqrt(2)+1)^2 a h".into(),
            value: d,
            bound: lower,
            margin: d - lower,
            holds: d > lower,
        },
    ];
    let applies = conditions.iter().all(|c| c.holds);
    Admissibility {
        conditions,
        h_bounds: [3.0 * PI / (2.0 * a * d), d / (SILVER_SQUARED * a)],
        applies,
    }
}

/// How the undelayed virtual damping `kd` is chosen (section 4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VirtualDamping {
    /// The minimal `kd = max(0, (1 - 2 zeta) m wn)`, making `d = 1` for a lightly damped plant
    /// (the paper's choice).
    #[default]
    Minimal,
    /// A given `kd >= 0` in N s/m; `d = (c + kd) / (m wn)`.
    Given(f64),
}

/// The designer's choices: delay, frequency, virtual damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignInput {
    /// Delay `h` in s, > 0; Theorem 1 needs (8).
    pub h: f64,
    /// Desired frequency `wd` in rad/s, in `(0, w_hat)`.
    pub wd: f64,
    /// Virtual damping (default: minimal).
    pub virtual_damping: VirtualDamping,
    /// Design even where Theorem 1 does not apply (default: false). The gains still put `+-i wd`
    /// on the imaginary axis, but stability of the other roots is then not guaranteed.
    pub allow_outside_theorem: bool,
}

impl DesignInput {
    /// The paper's choices for delay `h` and frequency `wd`: minimal `kd`, within the theorem.
    pub fn new(h: f64, wd: f64) -> Self {
        Self {
            h,
            wd,
            virtual_damping: VirtualDamping::Minimal,
            allow_outside_theorem: false,
        }
    }

    /// Checks `h` in `[1e-6, 1e3]` s, `wd` in `[1e-9, 1e6]` rad/s, and `kd` in `[0, 1e9]` if given.
    pub fn validate(&self) -> Result<(), ParameterError> {
        within("h", self.h, DELAY)?;
        within("wd", self.wd, FREQUENCY)?;
        if let VirtualDamping::Given(kd) = self.virtual_damping {
            within("kd", kd, DAMPING)?;
        }
        Ok(())
    }
}

/// A DR design: every quantity of the tuning algorithm, in full precision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// The plant designed for.
    pub plant: Plant,
    /// Natural frequency `wn = sqrt(k/m)`, rad/s.
    pub wn: f64,
    /// Damping ratio `zeta = c / (2 m wn)`.
    pub zeta: f64,
    /// Virtual damping `kd`, N s/m.
    pub kd: f64,
    /// Closed-loop damping ratio `zeta_bar = zeta + kd / (2 m wn)`.
    pub zeta_bar: f64,
    /// `a = wn` of (5), rad/s.
    pub a: f64,
    /// `d = 2 zeta_bar` of (5).
    pub d: f64,
    /// Delay, s.
    pub h: f64,
    /// The bounds (8) on `h`: `[3 pi / (2 a d), d / ((sqrt(2)+1)^2 a)]`, s.
    pub h_bounds: [f64; 2],
    /// End frequency of the boundary curve (7), rad/s.
    pub w_hat: f64,
    /// The admissible design frequencies `(0, w_hat)`, rad/s.
    pub wd_interval: [f64; 2],
    /// Designed frequency, rad/s.
    pub wd: f64,
    /// `b1 = b1(wd)` (9), 1/s^2.
    pub b1: f64,
    /// `b2 = b2(wd)` (9), 1/s.
    pub b2: f64,
    /// Delayed position gain `g1 = m b1`, N/m.
    pub g1: f64,
    /// Delayed velocity gain `g2 = m b2`, N s/m.
    pub g2: f64,
    /// The ends of the boundary curve, `[b2(0), b2(w_hat)]`, 1/s.
    pub boundary_b2_ends: [f64; 2],
    /// Whether Theorem 1 applies (so the design is provably a DR).
    pub theorem_applies: bool,
    /// Each condition of Theorem 1 with its margin.
    pub admissibility: Admissibility,
}

impl Design {
    /// The normalised family (5) of this design.
    pub fn family(&self) -> DrFamily {
        DrFamily {
            a: self.a,
            d: self.d,
            h: self.h,
        }
    }

    /// The DR law with the designed gains.
    pub fn law(&self) -> DrLaw {
        DrLaw {
            g1: self.g1,
            g2: self.g2,
            kd: self.kd,
            h: self.h,
        }
    }

    /// The designed SDOF closed loop (experiment 1), ideal implementation: the object every
    /// analysis of this design takes.
    pub fn closed_loop(&self) -> ClosedLoop {
        ClosedLoop {
            structure: Structure::Sdof { plant: self.plant },
            law: self.law(),
        }
    }

    /// The design as an absorber on `primary` (experiment 2), ideal implementation.
    pub fn on_primary(&self, primary: Plant) -> Result<ClosedLoop, ModelError> {
        ClosedLoop::absorber(primary, self.plant, self.law())
    }

    /// The closed loop's quasipolynomial (5) with the designed `b1, b2`.
    pub fn quasipolynomial(&self) -> Quasipolynomial {
        self.family().quasipolynomial(BoundaryPoint {
            b1: self.b1,
            b2: self.b2,
        })
    }
}

/// The tuning algorithm of section 4: `a, d` from the plant (with virtual damping), `h` checked
/// against (8), `w_hat` from (7), `wd` checked against `(0, w_hat)`, then `b1, b2` from (9) and
/// `g = m b`.
///
/// Errors, each naming the parameter and its bound: invalid plant or input; `d < 1` or `h`
/// outside (8) (unless `allow_outside_theorem`); (7) without solution; `wd` outside `(0, w_hat)`.
pub fn design(plant: &Plant, input: &DesignInput) -> Result<Design, DesignError> {
    plant.validate()?;
    input.validate()?;
    let wn = plant.wn();
    let zeta = plant.zeta();
    let kd_min = minimal_kd(plant);
    let (kd, d) = damping(plant, input.virtual_damping);
    let (a, h) = (wn, input.h);
    let admissibility = theorem1(a, d, h);
    if !input.allow_outside_theorem {
        theorem_or_error(&admissibility, d, h, kd_min)?;
    }
    let family = DrFamily { a, d, h };
    let w_hat = family.end_frequency()?.w_hat;
    if input.wd >= w_hat {
        return Err(DesignError::FrequencyOutOfRange {
            wd: input.wd,
            w_hat,
        });
    }
    let BoundaryPoint { b1, b2 } = family.point(input.wd);
    Ok(Design {
        plant: *plant,
        wn,
        zeta,
        kd,
        zeta_bar: d / 2.0,
        a,
        d,
        h,
        h_bounds: admissibility.h_bounds,
        w_hat,
        wd_interval: [0.0, w_hat],
        wd: input.wd,
        b1,
        b2,
        g1: plant.m * b1,
        g2: plant.m * b2,
        boundary_b2_ends: [family.point(0.0).b2, family.point(w_hat).b2],
        theorem_applies: admissibility.applies,
        admissibility,
    })
}

/// The minimal virtual damping `max(0, (1 - 2 zeta) m wn)` (`docs/theory.md` (10)).
fn minimal_kd(plant: &Plant) -> f64 {
    ((1.0 - 2.0 * plant.zeta()) * plant.m * plant.wn()).max(0.0)
}

/// `(kd, d)` for a virtual-damping choice: the minimal one makes `zeta_bar = 1/2` exactly, so
/// `d = 1` without rounding (`docs/theory.md` section 4).
fn damping(plant: &Plant, vd: VirtualDamping) -> (f64, f64) {
    let kd_min = minimal_kd(plant);
    match vd {
        VirtualDamping::Minimal if kd_min > 0.0 => (kd_min, 1.0),
        VirtualDamping::Minimal => (0.0, 2.0 * plant.zeta()),
        VirtualDamping::Given(kd) => (kd, (plant.c + kd) / (plant.m * plant.wn())),
    }
}

/// The family (5) of a plant under delay `h` and virtual damping `vd`: `a = wn` and
/// `d = 2 zeta_bar` exactly as [`design`] computes them, without choosing a frequency (the
/// boundary of Gamma depends on nothing else). Theorem 1 is not checked.
///
/// ```
/// use analysis::design::{VirtualDamping, family};
/// use analysis::plant::Plant;
/// let f = family(&Plant::new(1.861, 2.495, 355.6).unwrap(), 0.012, VirtualDamping::Minimal).unwrap();
/// assert!((f.d - 1.0).abs() < 1e-15);
/// ```
pub fn family(plant: &Plant, h: f64, vd: VirtualDamping) -> Result<DrFamily, DesignError> {
    plant.validate()?;
    if let VirtualDamping::Given(kd) = vd {
        within("kd", kd, DAMPING)?;
    }
    within("h", h, DELAY)?;
    let (_, d) = damping(plant, vd);
    Ok(DrFamily::new(plant.wn(), d, h)?)
}

/// The first broken condition of Theorem 1 as an error, with `h` bounds in the form of (8).
fn theorem_or_error(adm: &Admissibility, d: f64, h: f64, kd_min: f64) -> Result<(), DesignError> {
    if !adm.conditions[0].holds {
        return Err(DesignError::DampingBelowTheorem { d, kd_min });
    }
    if !adm.conditions[2].holds {
        return Err(DesignError::DelayOutOfRange {
            h,
            bound: adm.h_bounds[1],
            which: "< d / ((sqrt(2)+1)^2 a)",
        });
    }
    if !adm.conditions[1].holds {
        return Err(DesignError::DelayOutOfRange {
            h,
            bound: adm.h_bounds[0],
            which: "<= 3 pi / (2 a d)",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table_one() -> Plant {
        Plant::new(1.861, 2.495, 355.6).unwrap()
    }

    #[test]
    fn minimal_virtual_damping_gives_d_one_exactly() {
        let d = design(&table_one(), &DesignInput::new(0.012, 13.823)).unwrap();
        assert!(d.d.to_bits() == 1.0f64.to_bits());
        assert!((d.kd - 23.229_921_768_588_532).abs() < 1e-12);
        // zeta_bar computed from kd agrees with d / 2
        assert!((d.zeta + d.kd / (2.0 * 1.861 * d.wn) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn well_damped_plant_needs_no_virtual_damping() {
        let plant = Plant::new(1.0, 3.0, 4.0).unwrap(); // zeta = 0.75
        let d = design(&plant, &DesignInput::new(0.05, 1.0)).unwrap();
        assert!(d.kd.abs() <= 0.0);
        assert!((d.d - 1.5).abs() < 1e-15);
    }

    #[test]
    fn each_bad_input_names_its_bound() {
        let p = table_one();
        let err = |input: DesignInput| design(&p, &input).unwrap_err();
        assert!(matches!(
            err(DesignInput::new(0.02, 13.8)),
            DesignError::DelayOutOfRange { which, .. } if which.starts_with("< d")
        ));
        assert!(matches!(
            err(DesignInput::new(-0.01, 13.8)),
            DesignError::Parameter(ParameterError::NotPositive { name: "h", .. })
        ));
        assert!(matches!(
            err(DesignInput::new(0.012, 0.0)),
            DesignError::Parameter(ParameterError::NotPositive { name: "wd", .. })
        ));
        assert!(matches!(
            err(DesignInput::new(0.012, f64::NAN)),
            DesignError::Parameter(ParameterError::NotFinite { name: "wd", .. })
        ));
        assert!(matches!(
            err(DesignInput::new(0.012, 140.0)),
            DesignError::FrequencyOutOfRange { .. }
        ));
        let weak = DesignInput {
            virtual_damping: VirtualDamping::Given(1.0),
            ..DesignInput::new(0.012, 13.8)
        };
        assert!(matches!(err(weak), DesignError::DampingBelowTheorem { .. }));
        let negative = DesignInput {
            virtual_damping: VirtualDamping::Given(-1.0),
            ..DesignInput::new(0.012, 13.8)
        };
        assert!(matches!(
            err(negative),
            DesignError::Parameter(ParameterError::Negative { name: "kd", .. })
        ));
    }

    #[test]
    fn outside_the_theorem_on_request() {
        let input = DesignInput {
            allow_outside_theorem: true,
            ..DesignInput::new(0.02, 13.823)
        };
        let d = design(&table_one(), &input).unwrap();
        assert!(!d.theorem_applies);
        assert!(!d.admissibility.conditions[2].holds);
        assert!(d.admissibility.conditions[2].margin < 0.0);
    }
}
