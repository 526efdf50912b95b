//! Rightmost roots: every root above a floor, with the region that provably holds them.

use super::function::Characteristic;
use super::{Region, Root, RootError, RootReport, RootSettings, Status, find_roots};
use crate::check::finite;
use crate::quasipoly::Kind;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// A region that provably holds every root of a retarded `q` (or a neutral one right of its
/// strip) with `Re s >= sigma`: `[sigma, R] x [0, R]` with `R = R(sigma)` the modulus bound of
/// the module `bound` (each root has `|s| <= R`, hence `Re s <= R`).
pub fn region_above<F: Characteristic + ?Sized>(q: &F, sigma: f64) -> Result<Region, RootError> {
    finite("sigma", sigma)?;
    let why = || match q.kind() {
        Kind::Advanced => "the quasipolynomial is of advanced type".to_string(),
        Kind::Retarded => format!(
            "the bound on |s| overflows: e^(-tau sigma) leaves the floating-point range for the longest delay {}; choose sigma >= {}",
            crate::check::Short(q.max_delay()),
            crate::check::Short(-700.0 / q.max_delay().max(1e-300))
        ),
        Kind::Neutral => format!(
            "a neutral quasipolynomial has infinitely many roots right of any sigma left of its strip {:?}",
            q.neutral_strip().unwrap_or([f64::NAN; 2])
        ),
    };
    let r = q
        .modulus_bound(sigma)
        .ok_or_else(|| RootError::Unbounded { sigma, why: why() })?;
    // a region with positive area even when no root can lie right of sigma
    let r = r.max(sigma.abs()).max(1.0);
    Region::new(sigma, r.max(sigma + 1.0), 0.0, r)
}

/// The rightmost roots with a certificate of completeness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rightmost {
    /// Largest real part of a root (spectral abscissa), when some root was found.
    pub abscissa: Option<f64>,
    /// Every root with `Re s >= sigma` (upper half and real), rightmost first.
    pub roots: Vec<Root>,
    /// The floor: all roots with `Re s >= sigma` are in `roots` when `status` is `Verified`.
    pub sigma: f64,
    /// The last computation (its status certifies the result).
    pub report: RootReport,
}

/// The roots of `q` with `Re s >= sigma`, for a `sigma` lowered from `sigma_start` until `accept`
/// is satisfied by the roots found or `sigma` reaches `sigma_min`. `|sigma|` doubles while
/// below `2 / tau_max`, then grows by `2 / tau_max` per stage.
/// Each stage maps the region of [`region_above`], which holds every root with `Re s >= sigma`,
/// so the result is complete when its report is `Verified`.
pub fn roots_above<F: Characteristic + ?Sized>(
    q: &F,
    sigma_start: f64,
    sigma_min: f64,
    settings: &RootSettings,
    accept: impl Fn(&[Root]) -> bool,
) -> Result<Rightmost, RootError> {
    finite("sigma_start", sigma_start)?;
    finite("sigma_min", sigma_min)?;
    let settings = RootSettings {
        conjugates: false,
        ..settings.clone()
    };
    let mut sigma = sigma_start;
    loop {
        // a neutral function has finitely many roots only right of its chains: the floor
        // stops just right of the lowest sigma with a bound on |s| (the last stage)
        let (region, last) = match region_above(q, sigma) {
            // a floor just right of a neutral function's chains asks for a huge region whose
            // contour passes among the chain's roots: keep neutral_floor's margin instead
            Ok(region) => match (q.kind() == Kind::Neutral)
                .then(|| near_chains(q, sigma))
                .flatten()
            {
                Some(floor) => {
                    sigma = floor.max(sigma);
                    (region_above(q, sigma)?, true)
                }
                None => (region, false),
            },
            Err(e) if q.kind() == Kind::Neutral => {
                let Some(floor) = neutral_floor(q, sigma) else {
                    return Err(e);
                };
                sigma = floor;
                (region_above(q, sigma)?, true)
            }
            Err(e) => return Err(e),
        };
        let report = find_roots(q, &region, &settings)?;
        let roots: Vec<Root> = report
            .roots
            .iter()
            .filter(|r| r.re >= sigma)
            .copied()
            .collect();
        let done = accept(&roots) || report.status != Status::Verified;
        if done || last || sigma <= sigma_min {
            return Ok(Rightmost {
                abscissa: roots.first().map(|r| r.re),
                roots,
                sigma,
                report,
            });
        }
        // R(sigma) grows like e^{tau_max |sigma|}: double |sigma| while that is cheap, then
        // step by 2 / tau_max, so the region grows by at most e^2 in size per stage
        let max_step = 2.0 / q.max_delay().max(f64::MIN_POSITIVE);
        sigma = (sigma - (sigma.abs() + 1.0).min(max_step)).max(sigma_min);
    }
}

/// For a neutral `q` with no bound on `|s|` above `below`: the lowest `sigma* > below` with one
/// (to 1e-9 relative, by bisection: the bound exists for every larger `sigma`), moved right by
/// `0.05 max(1, |sigma*|)` so that the region stays of moderate size (the bound grows like
/// `1 / (sigma - sigma*)`); `None` when no bound exists below `1e6`. For a scalar `q`, `sigma*`
/// is the right end of the strip, the strong abscissa of the difference operator.
fn neutral_floor<F: Characteristic + ?Sized>(q: &F, below: f64) -> Option<f64> {
    let bounded = |sigma: f64| q.modulus_bound(sigma).is_some();
    let (mut lo, mut hi) = (below, below);
    let mut step = 1.0;
    while !bounded(hi) {
        lo = hi;
        hi += step;
        step *= 2.0;
        if hi > 1e6 {
            return None;
        }
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if bounded(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-9 * hi.abs().max(1.0) {
            break;
        }
    }
    Some(hi + 0.05 * hi.abs().max(1.0))
}

/// For a neutral `q` bounded at `sigma` but not `0.05 max(1, |sigma|)` below it: the floor
/// [`neutral_floor`] keeps right of the chains there (`None` when they are farther).
fn near_chains<F: Characteristic + ?Sized>(q: &F, sigma: f64) -> Option<f64> {
    let below = sigma - 0.05 * sigma.abs().max(1.0);
    if q.modulus_bound(below).is_some() {
        return None;
    }
    neutral_floor(q, below)
}

/// The first floor of the rightmost-root searches: `-min(1, 1 / tau_max)`. The region above
/// `sigma` reaches `|s| ~ e^{-tau_max sigma}`, so a floor of `-1` with delays up to 40 asked
/// for a region of 2e16; `-1 / tau_max` keeps the first region of the size of the matrices'
/// norms, and the stages of [`roots_above`] lower it by at most `2 / tau_max` each.
fn first_floor<F: Characteristic + ?Sized>(q: &F) -> f64 {
    -(1.0f64).min(1.0 / q.max_delay().max(f64::MIN_POSITIVE))
}

/// The spectral abscissa (largest real part of a root) of a retarded `q`, with the rightmost
/// roots: `sigma` is lowered from `-min(1, 1 / tau_max)` until some root is found, down to
/// `sigma_min`. For a neutral `q` the floor stops right of its chains ([`neutral_floor`]): the
/// roots there, or none (`abscissa: None`) when the rightmost roots are the chains' own.
pub fn rightmost<F: Characteristic + ?Sized>(
    q: &F,
    sigma_min: f64,
    settings: &RootSettings,
) -> Result<Rightmost, RootError> {
    roots_above(q, first_floor(q), sigma_min, settings, |roots| {
        !roots.is_empty()
    })
}

/// The decay margin of a design with the pair `+-i wd` on the axis: the largest real part of
/// the other roots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecayMargin {
    /// The largest real part of the roots other than the designed pair (`None` if none was
    /// found above `sigma_min`).
    pub margin: Option<f64>,
    /// The root found at `i wd` (its real part shows how exactly the pair sits on the axis).
    pub designed: Option<Root>,
    /// The other roots with `Re s >= sigma`, rightmost first.
    pub others: Vec<Root>,
    /// The computation behind it (its status certifies completeness).
    pub rightmost: Rightmost,
}

/// The decay margin of `q` around the designed pair `+-i wd`: roots with `Re s >= sigma` for a
/// lowered `sigma` until a root other than `i wd` (farther than `1e-6 max(1, wd)`) is found.
pub fn decay_margin<F: Characteristic + ?Sized>(
    q: &F,
    wd: f64,
    sigma_min: f64,
    settings: &RootSettings,
) -> Result<DecayMargin, RootError> {
    finite("wd", wd)?;
    let target = Complex64::new(0.0, wd);
    let near = move |r: &Root| (r.s() - target).norm() <= 1e-6 * wd.abs().max(1.0);
    let rightmost = roots_above(q, first_floor(q), sigma_min, settings, |roots| {
        roots.iter().any(|r| !near(r))
    })?;
    let designed = rightmost.roots.iter().find(|r| near(r)).copied();
    let others: Vec<Root> = rightmost
        .roots
        .iter()
        .filter(|r| !near(r))
        .copied()
        .collect();
    Ok(DecayMargin {
        margin: others.first().map(|r| r.re),
        designed,
        others,
        rightmost,
    })
}
