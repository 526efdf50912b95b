//! Delay margins and stability switches along one parameter (`docs/theory.md` section 15.3):
//! every crossing of the imaginary axis for `t` in `[lo, up_to]` with its frequency and
//! direction, the intervals between crossings with their certified right-half-plane counts,
//! and the first loss of stability from the nominal value.

use super::family::{Family, unit};
use super::line::{Line, difference_points, instance, instance_if, line_zeros, resolution};
use super::{ChartError, frequency_bound};
use crate::roots::{Characteristic, RootSettings, Status, rhp_count};
use num_complex::Complex64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of [`delay_margin`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MarginSettings {
    /// Lower end of the parameter range (0: the delay-free system).
    pub lo: f64,
    /// Upper end: crossings up to this value.
    pub up_to: f64,
    /// The nominal value the margin is measured from (in `[lo, up_to]`).
    pub nominal: f64,
    /// Largest crossing frequency searched, rad per time unit; `None`: the bound on `|s|` for
    /// `Re s >= 0` at both ends and the middle of the range (valid throughout for delays and
    /// for parameters that enter as plain values: the bound grows with their modulus).
    pub w_max: Option<f64>,
    /// Times the crossing grid is doubled when the counts disagree with the crossings.
    pub refinements: usize,
    /// Settings of the certified counts.
    pub roots: RootSettings,
}

impl Default for MarginSettings {
    fn default() -> Self {
        Self {
            lo: 0.0,
            up_to: 1.0,
            nominal: 0.0,
            w_max: None,
            refinements: 2,
            roots: RootSettings {
                parallel: false,
                ..RootSettings::default()
            },
        }
    }
}

/// Crossings at most this many (each gives an interval with its own certified count).
pub const MAX_CROSSINGS: usize = 10_000;

impl MarginSettings {
    /// Finite range `lo < up_to`, the nominal inside it, `w_max` positive where given, at most
    /// 6 refinements.
    pub fn validate(&self) -> Result<(), ChartError> {
        use crate::check::{at_most, finite, within};
        finite("lo", self.lo)?;
        finite("up_to", self.up_to)?;
        finite("nominal", self.nominal)?;
        if self.lo >= self.up_to {
            return Err(ChartError::EmptyRange {
                name: "up_to".into(),
                lo: self.lo,
                hi: self.up_to,
            });
        }
        if !(self.lo..=self.up_to).contains(&self.nominal) {
            return Err(ChartError::Outside {
                name: "nominal",
                value: self.nominal,
                lo: self.lo,
                hi: self.up_to,
            });
        }
        if let Some(w) = self.w_max {
            within("w_max", w, crate::check::FREQUENCY)?;
        }
        at_most("refinements", self.refinements, 6, "each doubles the grid")?;
        self.roots.validate()?;
        Ok(())
    }
}

/// How a root crosses the imaginary axis as the parameter grows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Into the right half-plane (`Re ds/dt > 0`).
    Destabilising,
    /// Into the left half-plane.
    Stabilising,
    /// Meets the axis and turns back: no change of the count.
    Touching,
}

impl Direction {
    /// `+1`, `-1` or `0`.
    pub fn sign(self) -> i64 {
        match self {
            Self::Destabilising => 1,
            Self::Stabilising => -1,
            Self::Touching => 0,
        }
    }
}

/// A root on the imaginary axis at one parameter value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// The parameter value (a delay, or the scale of every delay).
    pub delay: f64,
    /// The root `i w` (`w >= 0`; `0` for a real root crossing at `s = 0`).
    pub w: f64,
    /// `Re ds/dt` at the crossing, by implicit differentiation (`-f_t / f_s`); 0 where that
    /// could not be formed (the direction then comes from following the root).
    pub re_derivative: f64,
    /// The crossing's direction.
    pub direction: Direction,
    /// Roots that cross: 2 for the pair `+-i w`, 1 at `s = 0`.
    pub roots: usize,
}

/// An interval between consecutive crossings with its certified count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Roots in the open right half-plane at the midpoint (conjugates counted).
    pub rhp_count: usize,
    /// The count's status: only `verified` is a proof.
    pub status: Status,
    /// The count the crossings predict from the previous interval's (`None` for the first).
    pub predicted: Option<usize>,
    /// The counts at the range's ends `[lo, up_to]`, on the first and the last interval
    /// (where no crossing sits at the end); each must equal `rhp_count`.
    pub end_counts: [Option<EndCount>; 2],
}

/// A certified count at one end of the range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndCount {
    /// The parameter value (the range's end).
    pub at: f64,
    /// Roots in the open right half-plane there (conjugates counted).
    pub rhp_count: usize,
    /// The count's status.
    pub status: Status,
}

impl Interval {
    /// Whether the counts agree: with the prediction and with the counts at the range's ends.
    pub fn consistent(&self) -> bool {
        self.predicted.is_none_or(|p| p == self.rhp_count)
            && self
                .end_counts
                .iter()
                .flatten()
                .all(|e| e.rhp_count == self.rhp_count)
    }

    /// Whether every count on this interval is verified.
    pub fn verified(&self) -> bool {
        self.status == Status::Verified
            && self
                .end_counts
                .iter()
                .flatten()
                .all(|e| e.status == Status::Verified)
    }
}

/// Whether a margin is proved: the chart's status, with "crossings" for "curves".
pub type MarginStatus = super::ChartStatus;

/// Crossings, stability intervals and the margin along one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DelayMargin {
    /// The range searched.
    pub range: [f64; 2],
    /// The nominal value.
    pub nominal: f64,
    /// Every crossing in the range, ascending.
    pub crossings: Vec<Crossing>,
    /// The intervals between crossings, ascending, covering the range.
    pub intervals: Vec<Interval>,
    /// Right-half-plane roots at the nominal value (the interval holding it).
    pub nominal_count: usize,
    /// The first value above the nominal where stability is lost (`None` if the nominal is
    /// unstable, or stability holds up to the range's end).
    pub margin: Option<f64>,
    /// The frequency of the destabilising crossing at the margin.
    pub margin_frequency: Option<f64>,
    /// Whether the system is stable from the nominal value to the end of the range.
    pub stable_to_end: bool,
    /// Largest frequency searched.
    pub w_max: f64,
    /// The crossing grid, `[frequencies, parameter values]`.
    pub grid: [usize; 2],
    /// Instances evaluated.
    pub evaluations: usize,
    /// Whether the result is proved.
    pub status: MarginStatus,
}

/// Crossings, intervals and the margin of a one-parameter family along `[lo, up_to]`.
///
/// Tolerance: each crossing value and frequency is a Newton-converged zero of `f(i w; t)`
/// (relative residual <= 1e-10 of the terms' size, in practice the rounding level, so a
/// well-conditioned crossing is exact to ~1e-14 relative). The counts are the root finder's
/// certified argument-principle counts.
pub fn delay_margin<F: Family>(
    family: &F,
    settings: &MarginSettings,
) -> Result<DelayMargin, ChartError> {
    settings.validate()?;
    let line = Line {
        base: vec![settings.lo],
        axis: 0,
        lo: settings.lo,
        hi: settings.up_to,
    };
    let w_max = match settings.w_max {
        Some(w) => w,
        None => frequency_bound(
            family,
            &[
                vec![settings.lo],
                vec![0.5 * (settings.lo + settings.up_to)],
                vec![settings.up_to],
            ],
        )?,
    };
    let mut grid = resolution(family, &line, w_max)?;
    let mut evaluations = 0;
    let mut attempt = 0;
    loop {
        check_grid(grid)?;
        let zeros = line_zeros(family, &line, w_max, grid)?;
        evaluations += zeros.evaluations;
        let mut crossings: Vec<Crossing> = zeros
            .complex
            .par_iter()
            .map(|&[w, t]| crossing_at(family, &line, w, t, 2))
            .chain(
                zeros
                    .real
                    .par_iter()
                    .map(|&t| crossing_at(family, &line, 0.0, t, 1)),
            )
            .collect::<Result<_, _>>()?;
        crossings.sort_by(|a, b| a.delay.total_cmp(&b.delay).then(a.w.total_cmp(&b.w)));
        if crossings.len() > MAX_CROSSINGS {
            return Err(ChartError::TooLarge {
                what: "crossings in the range (lower up_to)",
                value: crossings.len() as f64,
                limit: MAX_CROSSINGS as f64,
            });
        }
        let intervals = intervals(family, &line, &crossings, &settings.roots)?;
        let consistent = intervals.iter().all(Interval::consistent);
        let verified = intervals.iter().all(Interval::verified);
        if verified && !consistent && attempt < settings.refinements {
            attempt += 1;
            grid = (2 * grid.0, 2 * grid.1);
            continue;
        }
        let status = MarginStatus::of(verified, consistent);
        let nominal = settings.nominal;
        let at = intervals
            .iter()
            .position(|i| nominal < i.hi || i.hi >= settings.up_to)
            .unwrap_or(intervals.len() - 1);
        let nominal_count = intervals[at].rhp_count;
        let lost = (nominal_count == 0)
            .then(|| intervals[at..].iter().position(|i| i.rhp_count > 0))
            .flatten()
            .map(|k| intervals[at + k].lo);
        // the crossings at the margin (the interval's end is one of them; crossings closer
        // than 1e-12 of the range share an end)
        let width = settings.up_to - settings.lo;
        let margin_frequency = lost.and_then(|m| {
            crossings
                .iter()
                .filter(|c| {
                    (c.delay - m).abs() <= 1e-12 * width && c.direction == Direction::Destabilising
                })
                .map(|c| c.w)
                .next()
        });
        return Ok(DelayMargin {
            range: [settings.lo, settings.up_to],
            nominal,
            stable_to_end: nominal_count == 0 && lost.is_none(),
            crossings,
            intervals,
            nominal_count,
            margin: lost,
            margin_frequency,
            w_max,
            grid: [grid.0, grid.1],
            evaluations,
            status,
        });
    }
}

/// Refuses grids beyond 2e7 nodes per line (minutes of evaluations).
pub(crate) fn check_grid((nw, nt): (usize, usize)) -> Result<(), ChartError> {
    const LIMIT: f64 = 2e7;
    let nodes = nw as f64 * nt as f64;
    if nodes > LIMIT {
        return Err(ChartError::TooLarge {
            what: "crossing grid nodes (a smaller range or w_max)",
            value: nodes,
            limit: LIMIT,
        });
    }
    Ok(())
}

/// `ds/dt = -f_t / f_s` at the root `i w` of the instance at `t`, both by central differences of
/// `f / term_scale` ([`unit`]: at a root its derivatives are `f`'s over the same positive scale,
/// so their ratio is `f`'s, while `f` itself may be given with its modulus moved into the
/// floating-point range, by a different factor at each instance); always finite (0 where
/// `f_s` vanishes).
pub(crate) fn root_derivative<F: Family>(
    family: &F,
    line: &Line,
    w: f64,
    t: f64,
) -> Result<Complex64, ChartError> {
    let s = Complex64::new(0.0, w);
    let h = 1e-6 * (line.hi - line.lo).max(t.abs() * 1e-3);
    let (a, b, delta) = difference_points(t, h, line.lo, line.hi);
    let f1 = unit(&instance(family, &line.at(b))?, s);
    let f0 = unit(&instance(family, &line.at(a))?, s);
    let system = instance(family, &line.at(t))?;
    let dw = 1e-7 * w.abs().max(1.0);
    let i = Complex64::new(0.0, 1.0);
    let fs = (unit(&system, s + i * dw) - unit(&system, s - i * dw)) / (i * (2.0 * dw));
    let ft = (f1 - f0) / delta;
    let d = -crate::roots::ratio(ft, fs);
    // still not finite: a multiple root on the axis, without a first-order motion (callers
    // decide its direction by following it)
    Ok(if d.is_finite() {
        d
    } else {
        Complex64::new(0.0, 0.0)
    })
}

/// The crossing at `(w, t)`: its derivative and direction; a derivative whose real part is
/// below 1e-6 of its size is decided by following the root to `t +- 1e-4 (hi - lo)`.
fn crossing_at<F: Family>(
    family: &F,
    line: &Line,
    w: f64,
    t: f64,
    roots: usize,
) -> Result<Crossing, ChartError> {
    let d = root_derivative(family, line, w, t)?;
    let direction = if d.re.abs() > 1e-6 * d.norm() {
        if d.re > 0.0 {
            Direction::Destabilising
        } else {
            Direction::Stabilising
        }
    } else {
        let step = 1e-4 * (line.hi - line.lo);
        let side = |dt: f64| -> Result<Option<f64>, ChartError> {
            let inside = (line.lo..=line.hi).contains(&(t + dt));
            let Some(system) = instance_if(family, &line.at(t + dt), inside)? else {
                return Ok(None);
            };
            let mut s = Complex64::new(0.0, w) + d * dt;
            for _ in 0..50 {
                match system.newton_step(s) {
                    Some(step) if step.norm() <= 1e-15 * s.norm().max(1.0) => break,
                    Some(step) => s -= step,
                    None => return Ok(None),
                }
            }
            Ok(Some(s.re))
        };
        match (side(-step)?, side(step)?) {
            (Some(a), Some(b)) if a < 0.0 && b > 0.0 => Direction::Destabilising,
            (Some(a), Some(b)) if a > 0.0 && b < 0.0 => Direction::Stabilising,
            _ => Direction::Touching,
        }
    };
    Ok(Crossing {
        delay: t,
        w,
        re_derivative: d.re,
        direction,
        roots,
    })
}

/// The intervals between the crossings with their certified counts at the midpoints and the
/// counts the crossings predict.
fn intervals<F: Family>(
    family: &F,
    line: &Line,
    crossings: &[Crossing],
    roots: &RootSettings,
) -> Result<Vec<Interval>, ChartError> {
    let range = line.hi - line.lo;
    let mut breaks: Vec<f64> = Vec::new();
    for c in crossings {
        if c.delay > line.lo && c.delay < line.hi {
            match breaks.last() {
                Some(&b) if c.delay - b <= 1e-12 * range => {}
                _ => breaks.push(c.delay),
            }
        }
    }
    let mut ends = vec![line.lo];
    ends.extend(&breaks);
    ends.push(line.hi);
    let counts: Vec<(usize, Status)> = ends
        .par_windows(2)
        .map(|e| {
            let system = instance(family, &line.at(0.5 * (e[0] + e[1])))?;
            Ok(rhp_count(&system, roots)?)
        })
        .collect::<Result<_, ChartError>>()?;
    // the range's ends, unless a crossing sits there: a crossing missed between an end and the
    // nearest midpoint changes no midpoint's count, but it changes the end's
    let at_end = |t: f64| -> Result<Option<EndCount>, ChartError> {
        if crossings
            .iter()
            .any(|c| (c.delay - t).abs() <= 1e-12 * range)
        {
            return Ok(None);
        }
        let (rhp_count, status) = rhp_count(&instance(family, &line.at(t))?, roots)?;
        Ok(Some(EndCount {
            at: t,
            rhp_count,
            status,
        }))
    };
    let (first_end, last_end) = (at_end(line.lo)?, at_end(line.hi)?);
    let mut out: Vec<Interval> = Vec::with_capacity(counts.len());
    for (k, (e, (rhp_count, status))) in ends.windows(2).zip(counts).enumerate() {
        let predicted = (k > 0).then(|| {
            let jump: i64 = crossings
                .iter()
                .filter(|c| (c.delay - e[0]).abs() <= 1e-12 * range)
                .map(|c| c.direction.sign() * c.roots as i64)
                .sum();
            (out[k - 1].rhp_count as i64 + jump).max(0) as usize
        });
        out.push(Interval {
            lo: e[0],
            hi: e[1],
            rhp_count,
            status,
            predicted,
            end_counts: [None, None],
        });
    }
    let last = out.len() - 1;
    out[0].end_counts[0] = first_end;
    out[last].end_counts[1] = last_end;
    Ok(out)
}
