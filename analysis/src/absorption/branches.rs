//! The design on a structure (`docs/theory.md` section 13.3): every gain and delay branch that
//! realises the absorption identity, each closed loop's certified rightmost roots, and the
//! choice of the smallest stable delay.

use super::{LawKind, MdofStructure, required_feedback, response};
use crate::Complex64;
use crate::model::{Feedback, SystemError};
use crate::record::{RecordStatus, Verdict};
use crate::roots::{Determinant, Root, RootError, RootSettings, Status, roots_above};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Delay branches per sign of the gain computed by default.
pub const DEFAULT_BRANCHES: usize = 5;

/// The most delay branches per sign accepted.
pub const MAX_BRANCHES: usize = 100;

/// The law and its given parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum LawChoice {
    /// `u = g y(t - tau)`, `branches` delays per sign of `g`.
    Position {
        /// Branches per sign (1 to [`MAX_BRANCHES`]).
        branches: usize,
    },
    /// `u = -(g1 y(t - h) + g2 y'(t - h)) - kd y'(t)`.
    PositionVelocity {
        /// Delay, s (1e-6 to 1e3).
        h: f64,
        /// Virtual damping, N s/m (0 to 1e9).
        kd: f64,
    },
    /// `u = g y''(t - tau)`, `branches` delays per sign of `g` (a neutral loop).
    Acceleration {
        /// Branches per sign (1 to [`MAX_BRANCHES`]).
        branches: usize,
    },
    /// `u = (g / T)(y'(t - tau) - y'(t - tau - T))`, `branches` delays per sign of `g`.
    Distributed {
        /// Branches per sign (1 to [`MAX_BRANCHES`]).
        branches: usize,
        /// The window `T`, s (1e-6 to 1e3).
        window: f64,
    },
}

impl LawChoice {
    /// The kind of law.
    pub fn kind(&self) -> LawKind {
        match self {
            Self::Position { .. } => LawKind::Position,
            Self::PositionVelocity { .. } => LawKind::PositionVelocity,
            Self::Distributed { .. } => LawKind::Distributed,
            Self::Acceleration { .. } => LawKind::Acceleration,
        }
    }
}

/// Why a structure design cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AbsorptionError {
    /// A design parameter out of its bound.
    #[error("{name} = {value}: {bound}")]
    Parameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The bound.
        bound: &'static str,
    },
    /// `Z(i w)` singular or the identity's denominator zero.
    #[error(
        "no finite feedback holds coordinate {target} still at w = {w}: the structure has an undamped mode there, or the actuator cannot reach the target through the sensor at this frequency"
    )]
    NoFeedback {
        /// The target.
        target: usize,
        /// The frequency.
        w: f64,
    },
    /// The target does not move at `w` without control.
    #[error("coordinate {target} is already at rest at w = {w} without control (zero gain)")]
    AlreadyAtRest {
        /// The target.
        target: usize,
        /// The frequency.
        w: f64,
    },
    /// The closed loop could not be built.
    #[error(transparent)]
    System(#[from] SystemError),
    /// The root computation could not start.
    #[error(transparent)]
    Roots(#[from] RootError),
    /// The simulation could not run.
    #[error(transparent)]
    Simulation(#[from] crate::simulate::SimulateError),
}

/// One realisation of the identity: gains, delay and the certified stability of its loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// The position law's gain (N/m), when that is the law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
    /// The delay, s (`h` for the position-velocity law).
    pub tau: f64,
    /// The branch number `k` in `tau_0 + 2 pi k / w` (0 for the position-velocity law).
    pub k: usize,
    /// Delayed position gain of the position-velocity law, N/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g1: Option<f64>,
    /// Delayed velocity gain, N s/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g2: Option<f64>,
    /// Virtual damping, N s/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd: Option<f64>,
    /// The distributed law's window, s (its gain is `g`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<f64>,
    /// The acceleration law's branch (its gain `g` in kg, a neutral loop).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub acceleration: bool,
    /// Every root of the closed loop in the open left half-plane, certified (status verified).
    pub stable: bool,
    /// The largest real part of a root (`None`: none found above the floor `sigma`).
    pub spectral_abscissa: Option<f64>,
    /// `-spectral_abscissa`: the slowest decay rate, 1/s (positive when stable).
    pub decay_margin: Option<f64>,
    /// Every root with `Re s >= sigma` is in `rightmost` when `status` is verified.
    pub sigma: f64,
    /// The root computation's status (`verified`, `count_mismatch`, ...), or why the branch
    /// was not certified.
    pub status: RecordStatus,
    /// The rightmost roots (upper half-plane and real), rightmost first.
    #[serde(skip)]
    pub rightmost: Vec<Root>,
}

impl Branch {
    /// A branch with delay `tau`, number `k` and no gains yet, not certified (its law's
    /// fields are set by the caller).
    pub fn blank(tau: f64, k: usize) -> Self {
        Self {
            g: None,
            tau,
            k,
            g1: None,
            g2: None,
            kd: None,
            window: None,
            acceleration: false,
            stable: false,
            spectral_abscissa: None,
            decay_margin: None,
            sigma: 0.0,
            status: RecordStatus::new(Verdict::NotCertified),
            rightmost: Vec::new(),
        }
    }

    /// The law `u = G(s) y` at `s`: `g e^{-s tau}`, `-(g1 + g2 s) e^{-s h} - kd s`, or
    /// `g s (1 - e^{-s T}) / T e^{-s tau}`.
    pub fn feedback(&self, s: Complex64) -> Complex64 {
        let e = (-s * self.tau).exp();
        if let (Some(window), Some(g)) = (self.window, self.g) {
            return g * crate::laws::LawSpec::Distributed { window }.kernel(s) * e;
        }
        if let (true, Some(g)) = (self.acceleration, self.g) {
            return g * s * s * e;
        }
        match (self.g, self.g1, self.g2, self.kd) {
            (Some(g), ..) => g * e,
            (None, Some(g1), Some(g2), Some(kd)) => -(g1 + g2 * s) * e - kd * s,
            _ => unreachable!("a branch has one law's gains"),
        }
    }

    /// The feedback terms of the law in the mechanical form `-(P q(t - tau) + V q'(t - tau))`.
    pub fn terms(&self, st: &MdofStructure) -> Vec<Feedback> {
        if let (true, Some(g)) = (self.acceleration, self.g) {
            // u = g y''(t - tau) = -(A q''(t - tau)), A = -g b c^T
            return vec![Feedback {
                delay: self.tau,
                position: None,
                velocity: None,
                acceleration: Some(st.loop_matrix(-g)),
            }];
        }
        if let (Some(window), Some(g)) = (self.window, self.g) {
            // u = (g/T) y'(t - tau) - (g/T) y'(t - tau - T) = -(V1 q'(t - tau) + V2 q'(..))
            return vec![
                Feedback {
                    delay: self.tau,
                    position: None,
                    velocity: Some(st.loop_matrix(-g / window)),
                    acceleration: None,
                },
                Feedback {
                    delay: self.tau + window,
                    position: None,
                    velocity: Some(st.loop_matrix(g / window)),
                    acceleration: None,
                },
            ];
        }
        match (self.g, self.g1, self.g2, self.kd) {
            (Some(g), ..) => vec![Feedback {
                delay: self.tau,
                position: Some(st.loop_matrix(-g)),
                velocity: None,
                acceleration: None,
            }],
            (None, Some(g1), Some(g2), Some(kd)) => vec![
                Feedback {
                    delay: 0.0,
                    position: None,
                    velocity: Some(st.loop_matrix(kd)),
                    acceleration: None,
                },
                Feedback {
                    delay: self.tau,
                    position: Some(st.loop_matrix(g1)),
                    velocity: Some(st.loop_matrix(g2)),
                    acceleration: None,
                },
            ],
            _ => unreachable!("a branch has one law's gains"),
        }
    }
}

/// The overall outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignStatus {
    /// A branch is certified stable; it is the design.
    Verified,
    /// Every branch's roots were certified and none is stable.
    NoStableBranch,
    /// No branch is certified stable and some root computation was not verified.
    NotCertified,
    /// The feedback the identity asks for does not still the target: the actuator cannot
    /// reach it at this frequency (its residual is not below `1e-6` of its passive amplitude).
    Unreachable,
}

/// A DR design on a structure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StructureDesign {
    /// The frequency absorbed, rad/s.
    pub w: f64,
    /// The law.
    pub law: LawKind,
    /// The target coordinate.
    pub target: usize,
    /// The coordinate the DR hangs on (chain form).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub host: Option<usize>,
    /// `G(i w)` that the identity requires, `[re, im]`.
    pub required_feedback: [f64; 2],
    /// The chosen branch's gain (position law).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
    /// The chosen branch's delay (position law), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// Position-velocity law: delayed position gain, N/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g1: Option<f64>,
    /// Position-velocity law: delayed velocity gain, N s/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub g2: Option<f64>,
    /// Position-velocity law: virtual damping, N s/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd: Option<f64>,
    /// Position-velocity law: delay, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h: Option<f64>,
    /// Distributed law: the window, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<f64>,
    /// Index of the chosen branch in `branches` (the smallest stable delay; without one, the
    /// smallest delay, reported with the status `no_stable_branch`).
    pub chosen: usize,
    /// Every branch, by increasing delay.
    pub branches: Vec<Branch>,
    /// The chosen loop's spectral abscissa.
    pub spectral_abscissa: Option<f64>,
    /// The chosen loop's decay margin `-spectral_abscissa`.
    pub decay_margin: Option<f64>,
    /// The chosen loop's rightmost roots.
    pub rightmost: Vec<Root>,
    /// Every coordinate's amplitude at `w` with the design (m, for the disturbance amplitude).
    pub residual_amplitudes: Vec<f64>,
    /// Every coordinate's amplitude at `w` without control.
    pub passive_amplitudes: Vec<f64>,
    /// The disturbance amplitude, N.
    pub amplitude: f64,
    /// The outcome.
    pub status: DesignStatus,
}

impl DesignStatus {
    /// The status as written in the output (`verified`, `no_stable_branch`, `not_certified`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Verified => "verified",
            Self::NoStableBranch => "no_stable_branch",
            Self::NotCertified => "not_certified",
            Self::Unreachable => "unreachable",
        }
    }
}

impl StructureDesign {
    /// The chosen branch.
    pub fn design(&self) -> &Branch {
        &self.branches[self.chosen]
    }
}

fn bounded(
    name: &'static str,
    x: f64,
    lo: f64,
    hi: f64,
    bound: &'static str,
) -> Result<f64, AbsorptionError> {
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(AbsorptionError::Parameter {
            name,
            value: x,
            bound,
        })
    }
}

/// Every branch that realises the loop gain `g_req` at `w` with `law`, by increasing delay,
/// before certification (`stable` false, no roots): position law `g = +-|G|` with
/// `w tau = -arg G` or `pi - arg G` (mod `2 pi`) plus `2 pi k`; position-velocity law the one
/// `(g1, g2)` of `-(g1 + i w g2) e^{-i w h} - i w kd = G` (`docs/theory.md` (34), (35)).
pub fn realisations(g_req: Complex64, w: f64, law: LawChoice) -> Vec<Branch> {
    let blank = Branch::blank;
    match law {
        LawChoice::Position { branches } => {
            // g e^{-i w tau} = |G| e^{i phi}: g = |G| with w tau = -phi (mod 2 pi), or
            // g = -|G| with w tau = pi - phi (mod 2 pi)
            let (r, phi) = g_req.to_polar();
            let mut out = Vec::with_capacity(2 * branches);
            for (sign, phase) in [(1.0, -phi), (-1.0, PI - phi)] {
                let tau0 = phase.rem_euclid(2.0 * PI) / w;
                for k in 0..branches {
                    let mut b = blank(tau0 + 2.0 * PI * k as f64 / w, k);
                    b.g = Some(sign * r);
                    out.push(b);
                }
            }
            out.sort_by(|a, b| a.tau.total_cmp(&b.tau));
            out
        }
        LawChoice::Acceleration { branches } => {
            // g (i w)^2 e^{-i w tau} = G: the position law's branches for G / (-w^2)
            let mut out = realisations(-g_req / (w * w), w, LawChoice::Position { branches });
            for b in &mut out {
                b.acceleration = true;
            }
            out
        }
        LawChoice::Distributed { branches, window } => {
            // g K(i w) e^{-i w tau} = G: the position law's branches for G / K(i w)
            let s = Complex64::new(0.0, w);
            let kernel = crate::laws::LawSpec::Distributed { window }.kernel(s);
            let mut out = realisations(g_req / kernel, w, LawChoice::Position { branches });
            for b in &mut out {
                b.window = Some(window);
            }
            out
        }
        LawChoice::PositionVelocity { h, kd } => {
            // -(g1 + i w g2) e^{-i w h} - i w kd = G
            let s = Complex64::new(0.0, w);
            let x = -(g_req + s * kd) * (s * h).exp();
            let mut b = blank(h, 0);
            b.g1 = Some(x.re);
            b.g2 = Some(x.im / w);
            b.kd = Some(kd);
            vec![b]
        }
    }
}

/// The structure's own roots lie right of `-(2 w_max + tr(M^-1 C)) - 1`, `w_max^2 <= tr(M^-1
/// K)`: below that floor only the delay's chains remain, and for a short delay they are far left
/// and far apart, expensive to reach and of no interest here.
fn structure_floor(st: &MdofStructure) -> Result<f64, AbsorptionError> {
    let passive = st.tds(Vec::new())?;
    let n = st.coordinates();
    let trace = |offset: usize| -> f64 { (0..n).map(|i| -passive.a0[[n + i, i + offset]]).sum() };
    Ok(-(2.0 * trace(0).max(0.0).sqrt() + trace(n).max(0.0)) - 1.0)
}

/// Certifies one branch: the rightmost roots of its closed loop, lowering the floor `sigma`
/// until at least three roots (upper half-plane) are found or `sigma` passes `floor`
/// ([`structure_floor`]); every root right of `sigma` is then in `rightmost`.
fn certify(
    st: &MdofStructure,
    mut b: Branch,
    floor: f64,
    settings: &RootSettings,
) -> Result<Branch, AbsorptionError> {
    let tds = st.tds(b.terms(st))?;
    let det = Determinant::new(&tds);
    let mut sigma_min = floor.max(-1000.0 / b.tau.max(1e-3));
    let mut start: f64 = -1.0;
    if !tds.neutral.is_empty() {
        // a neutral loop: its difference operator's chains must lie left of the axis (strong
        // stability), and the search right of them (a bound on their real parts)
        match det.strong_abscissa_bound() {
            Some(c) if c < 0.0 => {
                sigma_min = sigma_min.max(0.5 * c);
                start = start.max(sigma_min);
            }
            bound => {
                b.stable = false;
                b.status = RecordStatus::with_reason(
                    Verdict::NotStronglyStable,
                    format!(
                        "the difference operator's chains may reach Re s = {} (|g| too large)",
                        bound.map_or("inf".into(), |c| crate::check::Short(c).to_string())
                    ),
                );
                b.sigma = 0.0;
                return Ok(b);
            }
        }
    }
    let r = match roots_above(&det, start, sigma_min, settings, |roots| roots.len() >= 3) {
        Ok(r) => r,
        // a long delay's region right of -1 can need more grid nodes than allowed, or bounds
        // beyond the representable range (its chains crowd the axis, and the bound on |s|
        // grows like e^{tau}): that branch is not certified, the others still are (the
        // settings were checked before; these regions are derived, not given)
        Err(e) if e.is_unmappable_region() => {
            b.stable = false;
            b.status = RecordStatus::with_reason(Verdict::NotCertified, e);
            b.sigma = -1.0; // the floor it could not reach
            return Ok(b);
        }
        Err(e) => return Err(e.into()),
    };
    b.spectral_abscissa = r.abscissa;
    b.decay_margin = r.abscissa.map(|a| -a);
    b.sigma = r.sigma;
    // a root within ON_AXIS of the axis is on it (as the right-half-plane counts take it):
    // such a loop oscillates undamped and is not stable
    b.stable = r.report.status == Status::Verified
        && r.roots
            .iter()
            .all(|x| x.re < -crate::roots::ON_AXIS * x.s().norm().max(1.0));
    b.status = RecordStatus::from(&r.report.status);
    b.rightmost = r.roots;
    Ok(b)
}

/// Designs the DR on `st` for the frequency `w` (rad/s, `0 < w <= 1e6`) with the law `law`:
/// the feedback the identity requires, every branch (position law: `branches` delays per sign
/// of the gain, `tau` from 0 up), each closed loop's certified rightmost roots (the
/// determinant root finder with `settings`), the chosen branch and the residual amplitudes
/// for a disturbance of amplitude `amplitude` (N, `0 < amplitude <= 1e12`).
pub fn design_structure(
    st: &MdofStructure,
    w: f64,
    law: LawChoice,
    amplitude: f64,
    settings: &RootSettings,
) -> Result<StructureDesign, AbsorptionError> {
    bounded(
        "w",
        w,
        f64::MIN_POSITIVE,
        1e6,
        "must be finite, 0 < w <= 1e6 rad/s",
    )?;
    bounded(
        "amplitude",
        amplitude,
        f64::MIN_POSITIVE,
        1e12,
        "must be finite, 0 < amplitude <= 1e12 N",
    )?;
    match law {
        LawChoice::Position { branches } | LawChoice::Acceleration { branches } => {
            if !(1..=MAX_BRANCHES).contains(&branches) {
                return Err(AbsorptionError::Parameter {
                    name: "branches",
                    value: branches as f64,
                    bound: "must be 1 to 100",
                });
            }
        }
        LawChoice::PositionVelocity { h, kd } => {
            bounded("h", h, 1e-6, 1e3, "must be finite, 1e-6 <= h <= 1e3 s")?;
            bounded("kd", kd, 0.0, 1e9, "must be finite, 0 <= kd <= 1e9 N s/m")?;
        }
        LawChoice::Distributed { branches, window } => {
            if !(1..=MAX_BRANCHES).contains(&branches) {
                return Err(AbsorptionError::Parameter {
                    name: "branches",
                    value: branches as f64,
                    bound: "must be 1 to 100",
                });
            }
            bounded(
                "window",
                window,
                1e-6,
                1e3,
                "must be finite, 1e-6 <= window <= 1e3 s",
            )?;
            // the kernel vanishes where the window holds whole periods: no gain acts there
            let k = crate::laws::LawSpec::Distributed { window }.kernel(Complex64::new(0.0, w));
            if k.norm() <= 4.0 * f64::EPSILON * w * w {
                return Err(AbsorptionError::Parameter {
                    name: "window",
                    value: window,
                    bound: "holds a whole number of periods of w (w T = 2 pi j): the distributed law cannot act there",
                });
            }
        }
    }
    settings.validate()?;
    let no_feedback = AbsorptionError::NoFeedback {
        target: st.target,
        w,
    };
    let g_req = required_feedback(st, w).ok_or(no_feedback.clone())?;
    if g_req.norm() == 0.0 {
        return Err(AbsorptionError::AlreadyAtRest {
            target: st.target,
            w,
        });
    }
    let floor = structure_floor(st)?;
    let branches = realisations(g_req, w, law)
        .into_par_iter()
        .map(|b| certify(st, b, floor, settings))
        .collect::<Result<Vec<_>, _>>()?;
    // the smallest positive delay: a tau = 0 branch is undelayed feedback, not a resonator
    let stable = branches.iter().position(|b| b.stable && b.tau > 0.0);
    let status = match stable {
        Some(_) => DesignStatus::Verified,
        None if branches.iter().all(|b| b.status.is(Verdict::Verified)) => {
            DesignStatus::NoStableBranch
        }
        None => DesignStatus::NotCertified,
    };
    let chosen = stable.unwrap_or(0);
    let b = &branches[chosen];
    let s = Complex64::new(0.0, w);
    let amplitudes = |g: Complex64| -> Result<Vec<f64>, AbsorptionError> {
        let x = response(st, s, g).ok_or(no_feedback.clone())?;
        Ok(x.iter().map(|v| v.norm() * amplitude).collect())
    };
    let residual_amplitudes = amplitudes(b.feedback(s))?;
    let passive_amplitudes = amplitudes(Complex64::new(0.0, 0.0))?;
    // the identity's promise, checked: the target at rest (to rounding, ~cond(Z) eps)
    let (rest, passive) = (
        residual_amplitudes[st.target],
        passive_amplitudes[st.target],
    );
    let status = if rest > 1e-6 * passive {
        DesignStatus::Unreachable
    } else {
        status
    };
    let pv = matches!(law, LawChoice::PositionVelocity { .. });
    Ok(StructureDesign {
        w,
        law: law.kind(),
        target: st.target,
        host: st.host,
        required_feedback: [g_req.re, g_req.im],
        g: b.g,
        tau: (!pv).then_some(b.tau),
        g1: b.g1,
        g2: b.g2,
        kd: b.kd,
        window: b.window,
        h: pv.then_some(b.tau),
        chosen,
        spectral_abscissa: b.spectral_abscissa,
        decay_margin: b.decay_margin,
        rightmost: b.rightmost.clone(),
        residual_amplitudes,
        passive_amplitudes,
        amplitude,
        status,
        branches,
    })
}

/// The frequency response of `d` on `points` (at least 2) equally spaced frequencies of `[lo,
/// hi]` and at `d.w` itself: per frequency every coordinate's passive amplitude and the one with
/// the chosen design ((32), m per N times the disturbance amplitude). Frequencies where the
/// structure or the loop has a pole on the axis are left out.
pub fn frequency_response(
    st: &MdofStructure,
    d: &StructureDesign,
    (lo, hi): (f64, f64),
    points: usize,
) -> Vec<(f64, Vec<f64>, Vec<f64>)> {
    let b = d.design();
    let points = points.max(2);
    let mut grid: Vec<f64> = (0..points)
        .map(|i| lo + (hi - lo) * i as f64 / (points - 1) as f64)
        .collect();
    // the absorbed frequency itself, where the target's curve is exactly zero
    if (lo..=hi).contains(&d.w) {
        grid.push(d.w);
        grid.sort_by(f64::total_cmp);
        grid.dedup();
    }
    grid.into_iter()
        .filter_map(|w| {
            let s = Complex64::new(0.0, w);
            let passive = response(st, s, Complex64::new(0.0, 0.0))?;
            let dr = response(st, s, b.feedback(s))?;
            let amp = |x: Vec<Complex64>| x.iter().map(|v| v.norm() * d.amplitude).collect();
            Some((w, amp(passive), amp(dr)))
        })
        .collect()
}
