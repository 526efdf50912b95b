//! The H-infinity norm `sup_w sigma_max(G(i w))` of a stable input-output system, its strong
//! variant for delayed feedthrough, and the distance to instability (`docs/theory.md` 17).

use super::maximise::{MaxStatus, Maximum, Sample, curvature_bound, lipschitz_bound, maximise};
use super::pencil::{HighFrequency, Tail, inf_sigma_min};
use super::system::{IoSystem, sigma_max};
use crate::interval::rounding::{add_up, mul_up, up};
use crate::model::Descriptor;
use crate::record::{RecordStatus, Verdict};
use crate::roots::{Determinant, MatrixSystem, RootSettings, rightmost};
use faer::Mat;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Settings of [`hinf_norm`] and [`distance_to_instability`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HinfSettings {
    /// Relative tolerance of the certificate: verified when the proved upper bound is within
    /// `rtol` of the value found.
    pub rtol: f64,
    /// Samples allowed per maximisation.
    pub max_evaluations: usize,
    /// The lowest floor of the stability check (its rightmost roots).
    pub sigma_min: f64,
    /// Settings of the stability check's root finder.
    pub roots: RootSettings,
}

impl Default for HinfSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            max_evaluations: 2_000_000,
            sigma_min: -1e3,
            roots: RootSettings::default(),
        }
    }
}

impl HinfSettings {
    /// `rtol` in `[1e-14, 0.1]`, `max_evaluations` in `[100, 1e8]`, `sigma_min` finite and
    /// negative, the root settings valid.
    pub fn validate(&self) -> Result<(), HinfError> {
        use crate::check::{ParameterError, at_most};
        if !(self.rtol.is_finite() && (1e-14..=0.1).contains(&self.rtol)) {
            return Err(ParameterError::OutOfRange {
                name: "rtol",
                value: self.rtol,
                lo: 1e-14,
                hi: 0.1,
            }
            .into());
        }
        at_most(
            "max_evaluations",
            self.max_evaluations,
            100_000_000,
            "samples",
        )?;
        if self.max_evaluations < 100 {
            return Err(ParameterError::OutOfRange {
                name: "max_evaluations",
                value: self.max_evaluations as f64,
                lo: 100.0,
                hi: 1e8,
            }
            .into());
        }
        if !(self.sigma_min.is_finite() && self.sigma_min < 0.0) {
            return Err(ParameterError::OutOfRange {
                name: "sigma_min",
                value: self.sigma_min,
                lo: -1e9,
                hi: 0.0,
            }
            .into());
        }
        Ok(self.roots.validate()?)
    }
}

/// What the norm's certificate established.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HinfStatus {
    /// Stable (certified) and the upper bound within `rtol` of the norm.
    Verified,
    /// Stable, but the bound is wider than `rtol` (evaluation budget, or feedthrough whose
    /// delays have no common base): both ends are still proved.
    Bounded,
    /// A root in the closed right half-plane (certified): the norm is infinite.
    Unstable,
    /// The stability check was not verified: the frequency sweep alone is not a norm.
    NotCertified,
}

impl HinfStatus {
    /// The record name (as serialised).
    pub fn name(self) -> &'static str {
        match self {
            Self::Verified => "verified",
            Self::Bounded => "bounded",
            Self::Unstable => "unstable",
            Self::NotCertified => "not_certified",
        }
    }
}

/// The stability check behind a norm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stability {
    /// The spectral abscissa (`None`: no root above `floor`, or no state).
    pub spectral_abscissa: Option<f64>,
    /// Every root with `Re s >= floor` was found.
    pub floor: f64,
    /// The root finder's status.
    pub status: RecordStatus,
}

/// The H-infinity norm of a system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HinfNorm {
    /// `||G||_inf` (the largest value found; `inf` when unstable).
    pub norm: f64,
    /// Where it was found, rad per time unit (`None` when unstable, or when the supremum is
    /// the feedthrough's, approached as `w -> inf`).
    pub frequency: Option<f64>,
    /// A proved lower bound of the norm.
    pub lower: f64,
    /// A proved upper bound of the norm.
    pub upper: f64,
    /// The strong norm `max(||G||_inf, sup_theta sigma_max(sum_l D_l e^{i theta_l}))`
    /// (Gumussoy and Michiels 2011): what small changes of the delays can reach.
    pub strong: f64,
    /// A proved upper bound of the strong norm.
    pub strong_upper: f64,
    /// What the gain approaches at high frequency (a proved lower bound of its supremum): the
    /// feedthrough's `sup sigma_max(D(i w))`, or with a singular `E` the algebraic part's
    /// `sup sigma_max(G_a(i w))` (`docs/theory.md` 17.9).
    pub feedthrough: f64,
    /// The stability check.
    pub stability: Stability,
    /// Frequencies sampled.
    pub evaluations: usize,
    /// What is proved.
    pub status: HinfStatus,
}

/// Why a norm cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HinfError {
    /// A setting broke its bound.
    #[error(transparent)]
    Parameter(#[from] crate::check::ParameterError),
    /// The stability check failed.
    #[error(transparent)]
    Roots(#[from] crate::roots::RootError),
    /// Weights of the distance to instability: one per `A` term, each `>= 0`, some positive.
    #[error("weights: {0}")]
    Weights(String),
    /// The system could not be formed (a loop's model as an input-output system).
    #[error(transparent)]
    System(#[from] crate::model::SystemError),
    /// The gain beyond the sampled frequencies cannot be bounded (`E + H(i w)` or the
    /// algebraic block not proved invertible at every frequency).
    #[error("no bound of the gain at high frequency: {0}")]
    Asymptote(String),
    /// An analysis written for `x' = A(s) x` given a system with `E` or `H`.
    #[error("{0} is for retarded systems without E (the file has E or H)")]
    NotRetarded(&'static str),
}

/// `Ok` for a retarded system with `E = I`, else the error naming the analysis.
pub(super) fn retarded_only(sys: &IoSystem, what: &'static str) -> Result<(), HinfError> {
    if sys.is_retarded() {
        Ok(())
    } else {
        Err(HinfError::NotRetarded(what))
    }
}

pub(super) fn stability(sys: &IoSystem, settings: &HinfSettings) -> Result<Stability, HinfError> {
    if sys.n == 0 {
        return Ok(Stability {
            spectral_abscissa: None,
            floor: f64::NEG_INFINITY,
            status: RecordStatus::new(Verdict::Verified),
        });
    }
    let tds = sys.tds();
    let r = match &sys.e {
        None => rightmost(&Determinant::new(&tds), settings.sigma_min, &settings.roots)?,
        Some(e) => {
            let d = Descriptor {
                e: e.clone(),
                terms: tds,
            };
            let m = MatrixSystem::from_descriptor(&d)?;
            rightmost(&m, settings.sigma_min, &settings.roots)?
        }
    };
    Ok(Stability {
        spectral_abscissa: r.abscissa,
        floor: r.sigma,
        status: RecordStatus::from(&r.report.status),
    })
}

/// A sample of `sigma_max(G(i w))`, and the variation bound on `[w - h, w + h]`: the
/// resolvent norm `rho = 1 / sigma_min` at `w` grows at most to `rho / (1 - rho ||M'|| h)`,
/// and `||G'|| <=` [`IoSystem::slope`] of it.
fn gain_sample(sys: &IoSystem, w: f64) -> Sample {
    let e = sys.eval(w);
    let (value, err) = sigma_max(&e.g);
    Sample {
        value,
        error: add_up(err, e.g_error),
        aux: e.sigma_min,
    }
}

/// The bound beyond each frequency of a system with `E` or `H`, for [`gain_bound`]: the
/// asymptote's supremum `sup` plus the tail's gap, and a proved lower bound `floor` of the
/// norm the samples are raised to (the algebraic asymptote's supremum, approached only as
/// `w -> inf`; `-inf` otherwise).
#[derive(Debug, Clone, Copy)]
struct Beyond {
    tail: Tail,
    sup: f64,
    floor: f64,
}

/// A proved upper bound of `sigma_max(G)` on the piece between two samples: the smallest of
/// the curvature bound, Piyavskii's, and `sup ||D|| + ||C|| rho ||B||` (`feedthrough` the
/// bound of `||D(i v)||` for every `v`; it wins at high frequencies, where `rho` falls like
/// `1 / w`), and with `beyond` the asymptote's bound past the piece's start. `rho` bounds the
/// resolvent on the piece from either end: `||R(v)|| <= rho_e / (1 - rho_e ||M'|| |v - e|)`,
/// `rho_e = 1 / sigma_min(M(e))` (`docs/theory.md` 17.3).
fn gain_bound(
    sys: &IoSystem,
    a: &(f64, Sample),
    b: &(f64, Sample),
    feedthrough: f64,
    beyond: Option<&Beyond>,
) -> Option<f64> {
    let width = up(b.0 - a.0);
    let v = a.0.abs().max(b.0.abs());
    let m1 = sys.resolvent_slope(v);
    let rho = [a, b]
        .iter()
        .filter(|e| e.1.aux > 0.0)
        .filter_map(|e| {
            let r = up(1.0 / e.1.aux);
            let shrink = 1.0 - mul_up(mul_up(r, m1), width);
            (shrink > 0.0).then(|| up(r / shrink))
        })
        .fold(f64::INFINITY, f64::min);
    let far = beyond.and_then(|x| {
        let lo = a.0.abs().min(b.0.abs());
        x.tail.gap(lo).map(|g| add_up(x.sup, g).max(x.floor))
    });
    if !rho.is_finite() {
        return far;
    }
    let floor = beyond.map_or(f64::NEG_INFINITY, |x| x.floor);
    let direct = add_up(feedthrough, mul_up(mul_up(sys.c.norm, rho), sys.b.norm)).max(floor);
    let bound = curvature_bound(a, b, sys.curvature(rho, v))
        .min(lipschitz_bound(a, b, sys.slope(rho, v)))
        .min(direct);
    Some(far.map_or(bound, |f| bound.min(f)))
}

/// `sigma_max(D(i w))` with its error.
fn feedthrough_sample(sys: &IoSystem, w: f64) -> Sample {
    let (g, err) = sys.d.at(w, sys.p, sys.m);
    let (v, e) = sigma_max(&g);
    Sample {
        value: v,
        error: add_up(e, err),
        aux: 0.0,
    }
}

/// The maximum of `sigma_max(D(i w))` over one period `2 pi / base`.
fn feedthrough_period(sys: &IoSystem, base: f64, settings: &HinfSettings) -> Maximum {
    maximise(
        0.0,
        2.0 * std::f64::consts::PI / base,
        64,
        settings.rtol,
        0.0,
        settings.max_evaluations,
        &|w| feedthrough_sample(sys, w),
        &|a, b| {
            Some(curvature_bound(a, b, sys.d.curvature).min(lipschitz_bound(a, b, sys.d.slope)))
        },
    )
}

/// The supremum of the feedthrough `sigma_max(D(i w))` over all `w`.
struct Feedthrough {
    /// A proved lower bound.
    lower: f64,
    /// A proved upper bound.
    upper: f64,
    /// Where one period's maximum is (periodic feedthrough only).
    at: Option<f64>,
    /// Samples taken.
    evaluations: usize,
}

/// The largest `sigma_max(D(i w))` over all `w` (its proved bounds), when every delay of `D`
/// is a multiple of one base (then `D(i w)` is periodic: one period is maximised); else the
/// bounds `sigma_max(D(0))` and `sum_l ||D_l||`.
fn feedthrough(sys: &IoSystem, settings: &HinfSettings) -> Feedthrough {
    let at_zero = |upper: Option<f64>| {
        let s = feedthrough_sample(sys, 0.0);
        Feedthrough {
            lower: s.value - s.error,
            upper: upper.unwrap_or(s.value + s.error),
            at: None,
            evaluations: 1,
        }
    };
    if sys.d.terms.is_empty() {
        return Feedthrough {
            lower: 0.0,
            upper: 0.0,
            at: None,
            evaluations: 0,
        };
    }
    if !sys.d.is_delayed() {
        return at_zero(None);
    }
    let delays: Vec<f64> = sys.d.terms.iter().map(|t| t.0).collect();
    match crate::roots::commensurate::common_base(&delays) {
        Some((base, _)) => {
            let m = feedthrough_period(sys, base, settings);
            Feedthrough {
                lower: m.lower,
                upper: m.upper,
                at: Some(m.at),
                evaluations: m.evaluations,
            }
        }
        None => at_zero(Some(sys.d.norm)),
    }
}

/// `sup_theta sigma_max(D_0 + sum_l D_l e^{i theta_l})` over independent phases, the
/// delayed terms grouped by delay: exactly `sum |d_l|` for one input and one output; for one
/// delayed group a maximisation over its phase; else the bounds of the sampled phases 0 and
/// `sum ||D_l||`. Returns proved `(lower, upper)`.
fn strong_feedthrough(sys: &IoSystem, settings: &HinfSettings) -> (f64, f64) {
    let (p, m) = (sys.p, sys.m);
    let mut groups: Vec<(f64, Mat<Complex64>)> = Vec::new();
    for (h, x) in &sys.d.terms {
        let mat = Mat::<Complex64>::from_fn(p, m, |i, j| Complex64::new(x[[i, j]], 0.0));
        match groups.iter_mut().find(|g| g.0.to_bits() == h.to_bits()) {
            Some(g) => g.1 = &g.1 + &mat,
            None => groups.push((*h, mat)),
        }
    }
    if groups.is_empty() {
        return (0.0, 0.0);
    }
    let delayed: Vec<&Mat<Complex64>> = groups.iter().filter(|g| g.0 > 0.0).map(|g| &g.1).collect();
    let undelayed = groups.iter().find(|g| g.0 == 0.0).map(|g| &g.1);
    let norm = |x: &Mat<Complex64>| sigma_max(x);
    if p == 1 && m == 1 {
        let total: f64 = groups.iter().map(|g| g.1[(0, 0)].norm()).sum();
        let err = mul_up(4.0 * groups.len() as f64 * f64::EPSILON, total);
        return (total - err, add_up(total, err));
    }
    let upper_all = groups.iter().fold(0.0, |acc, g| {
        let (v, e) = norm(&g.1);
        add_up(acc, add_up(v, e))
    });
    if delayed.len() == 1 {
        let d1 = delayed[0];
        let (n1, e1) = norm(d1);
        let at = |theta: f64| {
            let e = Complex64::from_polar(1.0, theta);
            let mut x = Mat::<Complex64>::from_fn(p, m, |i, j| d1[(i, j)] * e);
            if let Some(d0) = undelayed {
                x = &x + d0;
            }
            let (v, err) = norm(&x);
            Sample {
                value: v,
                error: add_up(err, mul_up(8.0 * f64::EPSILON, upper_all)),
                aux: 0.0,
            }
        };
        let r = maximise(
            0.0,
            2.0 * std::f64::consts::PI,
            64,
            settings.rtol,
            0.0,
            settings.max_evaluations,
            &at,
            &|a, b| {
                let n = add_up(n1, e1);
                Some(curvature_bound(a, b, n).min(lipschitz_bound(a, b, n)))
            },
        );
        return (r.lower, r.upper);
    }
    let mut x = Mat::<Complex64>::zeros(p, m);
    for g in &groups {
        x = &x + &g.1;
    }
    let (v, e) = norm(&x);
    (v - e, upper_all)
}

/// The supremum of `sigma_max(G_a(i w))` over all `w` of the algebraic asymptote `G_a` (a
/// system whose `E` is zero, `docs/theory.md` 17.9): over one period when its delays are
/// multiples of one base, the value at 0 when nothing is delayed, else the value at 0 and the
/// bound `sup ||D|| + ||C2|| ||B2|| / inf sigma_min(A22)`.
fn asymptote_sup(ga: &IoSystem, settings: &HinfSettings) -> Feedthrough {
    let delays: Vec<f64> = [&ga.a, &ga.b, &ga.c, &ga.d]
        .iter()
        .flat_map(|x| x.terms.iter().map(|t| t.0))
        .filter(|&h| h > 0.0)
        .collect();
    let at_zero = |upper: f64| {
        let s = gain_sample(ga, 0.0);
        Feedthrough {
            lower: s.value - s.error,
            upper: if s.aux > 0.0 {
                upper.max(add_up(s.value, s.error))
            } else {
                f64::INFINITY
            },
            at: None,
            evaluations: 1,
        }
    };
    if delays.is_empty() {
        return at_zero(f64::NEG_INFINITY);
    }
    match crate::roots::commensurate::common_base(&delays) {
        Some((base, _)) => {
            let m = maximise(
                0.0,
                2.0 * std::f64::consts::PI / base,
                64,
                0.25 * settings.rtol,
                0.0,
                settings.max_evaluations,
                &|w| gain_sample(ga, w),
                &|a, b| gain_bound(ga, a, b, ga.d.norm, None),
            );
            Feedthrough {
                lower: m.lower,
                upper: m.upper,
                at: Some(m.at),
                evaluations: m.evaluations,
            }
        }
        None => {
            let delta = inf_sigma_min(&ga.a, ga.n);
            let upper = if delta > 0.0 {
                add_up(ga.d.norm, up(mul_up(ga.c.norm, ga.b.norm) / delta))
            } else {
                f64::INFINITY
            };
            at_zero(upper)
        }
    }
}

/// What `G` approaches at high frequency: the proved bounds of its supremum, the bound on the
/// gap beyond each frequency, whether the supremum is only approached (the algebraic
/// asymptote: samples are raised to its lower bound), the strong norm's contribution, and the
/// samples taken.
struct Asymptote {
    lower: f64,
    upper: f64,
    tail: Tail,
    algebraic: bool,
    strong: (f64, f64),
    evaluations: usize,
}

fn asymptote(
    sys: &IoSystem,
    feed: &Feedthrough,
    strong: (f64, f64),
    settings: &HinfSettings,
) -> Result<Asymptote, HinfError> {
    match sys.high_frequency().map_err(HinfError::Asymptote)? {
        HighFrequency::Proper {
            tail,
            strongly_stable,
        } => Ok(Asymptote {
            lower: feed.lower,
            upper: feed.upper,
            tail,
            algebraic: false,
            strong: if strongly_stable {
                strong
            } else {
                (strong.0, f64::INFINITY)
            },
            evaluations: 0,
        }),
        HighFrequency::Algebraic {
            asymptote,
            tail,
            strong_delta,
        } => {
            let a = asymptote_sup(&asymptote, settings);
            // every phase of the delays: sup ||C2 (-A22)^{-1} B2 + D|| over independent phases
            let strong_upper = if strong_delta > 0.0 {
                let cb = mul_up(asymptote.c.norm, asymptote.b.norm);
                add_up(sys.d.norm, up(cb / strong_delta)).max(strong.1)
            } else {
                f64::INFINITY
            };
            Ok(Asymptote {
                lower: a.lower,
                upper: a.upper,
                tail,
                algebraic: true,
                strong: (strong.0.max(a.lower), strong_upper.max(a.upper)),
                evaluations: a.evaluations,
            })
        }
    }
}

/// The H-infinity norm of `sys` (`docs/theory.md` 17.3, 17.9): stability first (the
/// rightmost roots of the state equation, certified; an unstable system has an infinite norm),
/// then `sup_w sigma_max(G(i w))` over `[0, W]` by certified branch and bound, and beyond `W`
/// the asymptote's supremum plus the tail's gap (retarded: `sup ||D|| + ||C|| ||B|| / (W -
/// ||A||)`), `W` chosen so that the gap is within `rtol / 4` of the norm.
///
/// Tolerance: `upper - lower <= rtol lower` when `verified`; `frequency` is the sample
/// where the value was found (within about `sqrt(rtol)` relative of the peak).
pub fn hinf_norm(sys: &IoSystem, settings: &HinfSettings) -> Result<HinfNorm, HinfError> {
    settings.validate()?;
    let stab = stability(sys, settings)?;
    let verified = stab.status.is(Verdict::Verified);
    if verified && stab.spectral_abscissa.is_some_and(|a| a >= 0.0) {
        return Ok(HinfNorm {
            norm: f64::INFINITY,
            frequency: None,
            lower: f64::INFINITY,
            upper: f64::INFINITY,
            strong: f64::INFINITY,
            strong_upper: f64::INFINITY,
            feedthrough: f64::NAN,
            stability: stab,
            evaluations: 0,
            status: HinfStatus::Unstable,
        });
    }
    let strong = strong_feedthrough(sys, settings);
    let feed = feedthrough(sys, settings);
    let mut evaluations = feed.evaluations;
    let (result, tail_upper, f_lo, (s_lo, s_hi), algebraic) = if sys.n == 0 {
        (None, feed.upper, feed.lower, strong, false)
    } else {
        let asym = asymptote(sys, &feed, strong, settings)?;
        evaluations += asym.evaluations;
        let (best, tail_upper) = peak(sys, &asym, feed.upper, settings);
        evaluations += best.evaluations;
        (
            Some(best),
            tail_upper,
            asym.lower,
            asym.strong,
            asym.algebraic,
        )
    };
    let (value, frequency, lower, upper) = match result {
        Some(m) if m.value > f_lo || (!algebraic && m.value >= f_lo) => (
            m.value,
            Some(m.at),
            m.lower.max(f_lo),
            m.upper.max(tail_upper),
        ),
        Some(m) => (
            f_lo.max(m.value),
            None,
            m.lower.max(f_lo),
            m.upper.max(tail_upper),
        ),
        None => (f_lo, None, f_lo, feed.upper),
    };
    // a pure feedthrough: its peak frequency from the periodic maximisation
    let frequency = if sys.n == 0 { feed.at } else { frequency };
    let value = value.max(lower);
    let status = if !verified {
        HinfStatus::NotCertified
    } else if upper <= lower + settings.rtol * lower.abs() + f64::MIN_POSITIVE {
        HinfStatus::Verified
    } else {
        HinfStatus::Bounded
    };
    Ok(HinfNorm {
        norm: value,
        frequency,
        lower,
        upper,
        strong: value.max(s_lo),
        strong_upper: upper.max(s_hi),
        feedthrough: f_lo,
        stability: stab,
        evaluations,
        status,
    })
}

/// The maximisation of `sigma_max(G(i w))` over `[0, W]` and the bound beyond `W`.
fn peak(
    sys: &IoSystem,
    asym: &Asymptote,
    feed_upper: f64,
    settings: &HinfSettings,
) -> (Maximum, f64) {
    let floor = if asym.algebraic {
        asym.lower
    } else {
        f64::NEG_INFINITY
    };
    let sample = |w: f64| {
        let s = gain_sample(sys, w);
        Sample {
            value: s.value.max(floor),
            ..s
        }
    };
    // a first look at the gain's size, to choose W
    let probe = (0..=16)
        .map(|k| sample(k as f64 * (1.0 + sys.a.norm) / 4.0).value)
        .fold(asym.lower.max(0.0), f64::max);
    let reference = probe.max(f64::MIN_POSITIVE);
    let w_max = asym.tail.beyond(0.25 * settings.rtol * reference).min(1e12);
    let tail = asym
        .tail
        .gap(w_max)
        .map_or(f64::INFINITY, |g| add_up(asym.upper, g));
    // pieces of a quarter of the shortest delay's period near the origin
    let longest = [&sys.a, &sys.b, &sys.c, &sys.d, &sys.h]
        .iter()
        .flat_map(|x| x.terms.iter().map(|t| t.0))
        .fold(0.0, f64::max);
    let span = if sys.is_retarded() {
        (sys.a.norm + 1.0) * 4.0
    } else {
        up(4.0 * add_up(asym.tail.offset, 1.0) / asym.tail.growth)
    };
    let beyond = (!sys.is_retarded()).then_some(Beyond {
        tail: asym.tail,
        sup: asym.upper,
        floor,
    });
    let bound =
        |a: &(f64, Sample), b: &(f64, Sample)| gain_bound(sys, a, b, feed_upper, beyond.as_ref());
    let pieces = ((span * longest / 0.5).ceil() as usize).clamp(64, 100_000);
    let inner = maximise(
        0.0,
        span.min(w_max),
        pieces,
        0.25 * settings.rtol,
        0.0,
        settings.max_evaluations,
        &sample,
        &bound,
    );
    let best = if w_max > span {
        // beyond the span only what exceeds the inner maximum matters: the samples are raised
        // to it (a lower bound of the norm), so pieces below it are done
        let reached = inner.value;
        let raised = |w: f64| {
            let s = sample(w);
            Sample {
                value: s.value.max(reached),
                ..s
            }
        };
        let outer = maximise(
            span,
            w_max,
            256,
            0.25 * settings.rtol,
            0.0,
            settings.max_evaluations,
            &raised,
            &|a, b| bound(a, b).map(|u| u.max(reached)),
        );
        inner.combined(outer)
    } else {
        inner
    };
    (best, tail)
}

/// The distance to instability of a stable system (Michiels, Green and Wagenknecht):
/// `min_w sigma_min(i w I - A(i w)) / sum_i weights_i`, the smallest weighted perturbation
/// `||dA_i|| <= weights_i eps` of the `A_i` that puts a root on the imaginary axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Distance {
    /// The distance (the smallest value found; 0 when unstable).
    pub distance: f64,
    /// Where the minimum is, rad per time unit.
    pub frequency: Option<f64>,
    /// A proved lower bound.
    pub lower: f64,
    /// A proved upper bound.
    pub upper: f64,
    /// The stability check.
    pub stability: Stability,
    /// Frequencies sampled.
    pub evaluations: usize,
    /// What is proved (`verified`, `bounded`, `unstable`, `not_certified`).
    pub status: HinfStatus,
}

/// The weights on the `A_i` (one per term, `None`: all 1), each finite and `>= 0`, some
/// positive.
pub(super) fn check_weights(
    sys: &IoSystem,
    weights: Option<&[f64]>,
) -> Result<Vec<f64>, HinfError> {
    let weights: Vec<f64> = match weights {
        Some(w) => w.to_vec(),
        None => vec![1.0; sys.a.terms.len()],
    };
    if weights.len() != sys.a.terms.len() {
        return Err(HinfError::Weights(format!(
            "{} given for {} A terms",
            weights.len(),
            sys.a.terms.len()
        )));
    }
    if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) || weights.iter().all(|&w| w <= 0.0) {
        return Err(HinfError::Weights(
            "each must be finite and >= 0, some positive".into(),
        ));
    }
    Ok(weights)
}

/// [`Distance`] for weights on the `A_i` (one per term of the file, `None`: all 1).
/// `sigma_min(M(i w))` changes at most `||M'|| |dw|`, and for `w >= ||A|| + d` it is at least
/// `d`: the minimum over `[0, ||A|| + d]` by certified branch and bound (`docs/theory.md`
/// 17.4). Tolerance: `upper - lower <= rtol upper` when verified.
pub fn distance_to_instability(
    sys: &IoSystem,
    weights: Option<&[f64]>,
    settings: &HinfSettings,
) -> Result<Distance, HinfError> {
    settings.validate()?;
    if sys.n == 0 {
        return Err(HinfError::Weights(
            "a system without states (no A) has no distance to instability".into(),
        ));
    }
    retarded_only(sys, "the distance to instability")?;
    let weights = check_weights(sys, weights)?;
    let total: f64 = weights.iter().sum();
    let stab = stability(sys, settings)?;
    let verified = stab.status.is(Verdict::Verified);
    if verified && stab.spectral_abscissa.is_some_and(|a| a >= 0.0) {
        return Ok(Distance {
            distance: 0.0,
            frequency: None,
            lower: 0.0,
            upper: 0.0,
            stability: stab,
            evaluations: 0,
            status: HinfStatus::Unstable,
        });
    }
    // the minimum along the imaginary axis, as the pseudospectral abscissa takes it on
    // every vertical line
    let m = super::sigma_min::min_sigma(sys, 0.0, settings.rtol, settings.max_evaluations);
    let (lo, hi) = (-m.upper / total, -m.lower / total);
    let status = if !verified {
        HinfStatus::NotCertified
    } else if m.status == MaxStatus::Verified {
        HinfStatus::Verified
    } else {
        HinfStatus::Bounded
    };
    Ok(Distance {
        distance: -m.value / total,
        frequency: Some(m.at),
        lower: lo.max(0.0),
        upper: hi,
        stability: stab,
        evaluations: m.evaluations,
        status,
    })
}
