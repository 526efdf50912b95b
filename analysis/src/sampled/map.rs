//! One point of the admissible map as the sampled controller implements it (`docs/theory.md`
//! 9.5): the designed pair's root of the loop's characteristic polynomial (factored form,
//! Newton from `e^{i wd T}`), the polynomial's other roots (Aberth-Ehrlich with Gerschgorin
//! enclosures, 9.6), and whether compensated gains make the implementation a resonator.

use super::controller::{SampledLoop, VelocityEstimate};
use super::polynomial::{Factored, compensate_from};
use crate::Complex64;
use crate::aberth::{AberthStatus, MonicPolynomial, aberth, circle_start};
use crate::design::Design;
use crate::record::{RecordStatus, Verdict};
use serde::{Deserialize, Serialize};

/// How the map's points are implemented: `fs` Hz, the velocity estimate, latency samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampledSpec {
    /// Sampling rate, Hz.
    pub fs: f64,
    /// Velocity estimate (the paper's: a 100 Hz filter after the backward difference).
    pub velocity: VelocityEstimate,
    /// Extra samples of computation latency.
    pub latency: usize,
}

impl SampledSpec {
    /// Checks what holds for every design: `fs` in `[1, 1e7]` Hz (the period's bounds, as
    /// [`SampledLoop::validate`]), a filter cut-off in `[1e-3, 1e9]` Hz, latency at most
    /// [`super::MAX_LOOP_DIMENSION`] samples. Whether `h` is a whole number of samples
    /// depends on the design and is each point's own verdict.
    pub fn validate(&self) -> Result<(), crate::simulate::SimulateError> {
        use crate::check::{Range, at_most, within};
        within("fs", self.fs, Range { lo: 1.0, hi: 1e7 })?;
        if let VelocityEstimate::Filtered { cutoff_hz } = self.velocity {
            within("cutoff_hz", cutoff_hz, Range { lo: 1e-3, hi: 1e9 })?;
        }
        at_most(
            "latency",
            self.latency,
            super::MAX_LOOP_DIMENSION,
            "samples of computation latency",
        )?;
        Ok(())
    }
}

/// The sampled implementation's verdict on one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampledPoint {
    /// The designed pair's `ln|z| / T` with the nominal gains, 1/s.
    pub sampled_growth_rate: Option<f64>,
    /// Its `arg z / T`, rad/s.
    pub sampled_frequency: Option<f64>,
    /// The largest `ln|z| / T` of the polynomial's other roots (nominal gains), 1/s.
    pub sampled_decay_margin: Option<f64>,
    /// Roots outside the unit circle besides the designed pair (nominal gains), certified by
    /// their enclosures (9.6).
    pub sampled_outside_count: Option<usize>,
    /// A resonator with the nominal gains: `|growth| <= 1e-9` per s, every other root inside
    /// the unit circle.
    pub sampled_is_dr: bool,
    /// Compensated gains (Newton on the polynomial) put the pair on the circle (`|growth| <=
    /// 1e-10` per s) with every other root inside it.
    pub compensable: bool,
    /// `ok` (every number certified); `uncertain: <why>` (an enclosure of a root other than the
    /// pair crosses the unit circle, so its side is not known: `sampled_outside_count` is empty,
    /// `sampled_is_dr` or `compensable` false); or `invalid: <why>` (no design, `h` not a whole
    /// number of samples, a loop too large, the root iteration did not settle).
    pub sampled_status: RecordStatus,
}

impl SampledPoint {
    /// The column names of these fields, in order, as the map and the sweep write them.
    pub const COLUMNS: [&'static str; 7] = [
        "sampled_growth_rate",
        "sampled_frequency",
        "sampled_decay_margin",
        "sampled_outside_count",
        "sampled_is_dr",
        "compensable",
        "sampled_status",
    ];

    /// A point that could not be evaluated.
    pub fn invalid(why: impl std::fmt::Display) -> Self {
        Self {
            sampled_growth_rate: None,
            sampled_frequency: None,
            sampled_decay_margin: None,
            sampled_outside_count: None,
            sampled_is_dr: false,
            compensable: false,
            sampled_status: RecordStatus::invalid(why),
        }
    }
}

/// The sampled loop's roots other than the designed pair, enclosed (9.6).
#[derive(Debug, Clone)]
struct Others {
    /// The largest `ln|z| / T` of the other roots.
    margin: f64,
    /// How many of them lie outside the unit circle; `None` when an enclosure crosses it.
    outside: Option<usize>,
    /// All roots' approximations (the next iteration's start).
    roots: Vec<Complex64>,
}

/// Every root of `f` by the Aberth-Ehrlich iteration from `start` with Gerschgorin discs
/// ([`aberth`]), the designed pair `pair` (Newton's root on the factored form) and its
/// conjugate set aside: each must be alone in its disc's component.
fn others(
    f: &impl MonicPolynomial,
    start: &[Complex64],
    pair: Complex64,
    t: f64,
) -> Result<Others, String> {
    let found = aberth(f, start);
    if found.status != AberthStatus::Enclosed {
        return Err(format!(
            "the root iteration did not settle in {} sweeps",
            found.iterations
        ));
    }
    let nearest = |target: Complex64, skip: Option<usize>| {
        (0..found.discs.len())
            .filter(|&i| Some(i) != skip)
            .min_by(|&a, &b| {
                (found.discs[a].z - target)
                    .norm()
                    .total_cmp(&(found.discs[b].z - target).norm())
            })
    };
    let i = nearest(pair, None);
    let (Some(i), Some(j)) = (i, nearest(pair.conj(), i)) else {
        return Err("the polynomial has fewer than two roots".into());
    };
    for k in [i, j] {
        let d = found.discs[k];
        if d.cluster != 1 || (d.z - pair).norm().min((d.z - pair.conj()).norm()) > d.radius + 1e-12
        {
            return Err(format!(
                "the designed pair is not isolated (enclosure radius {:e}, {} roots in its cluster)",
                d.radius, d.cluster
            ));
        }
    }
    let mut margin = f64::NEG_INFINITY;
    let mut outside = Some(0);
    for (k, d) in found.discs.iter().enumerate() {
        if k == i || k == j {
            continue;
        }
        margin = margin.max(d.z.norm().ln() / t);
        let r = d.z.norm();
        if r - d.radius > 1.0 {
            outside = outside.map(|o| o + 1);
        } else if r + d.radius >= 1.0 {
            outside = None;
        }
    }
    Ok(Others {
        margin,
        outside,
        roots: found.discs.iter().map(|d| d.z).collect(),
    })
}

/// The sampled verdict on `design` implemented as `spec`. Accuracy: the pair's root to the
/// rounding of the factored polynomial (growth rates to about 1e-12 per s at 1 kHz); the other
/// roots enclosed in Gerschgorin discs (9.6), so the count outside the unit circle is certified
/// (`uncertain` when an enclosure crosses the circle) and the decay margin is within the
/// enclosures' radii (below 1e-12 in `|z|` in the tests).
pub fn evaluate_sampled(design: &Design, spec: &SampledSpec) -> SampledPoint {
    if !(spec.fs.is_finite() && spec.fs > 0.0) {
        return SampledPoint::invalid(format!("fs = {}: must be finite and > 0", spec.fs));
    }
    let lp = match SampledLoop::for_design(design, 1.0 / spec.fs, spec.velocity) {
        Ok(lp) => SampledLoop {
            latency: spec.latency,
            ..lp
        },
        Err(e) => return SampledPoint::invalid(e),
    };
    if let Err(e) = lp.validate() {
        return SampledPoint::invalid(e);
    }
    let t = lp.period;
    let target = Complex64::from_polar(1.0, design.wd * t);
    let Ok(f) = Factored::new(design, &lp) else {
        return SampledPoint::invalid("the sampled loop could not be formed");
    };
    let Some(z) = f.root_near(target) else {
        return SampledPoint::invalid("Newton on the characteristic polynomial did not converge");
    };
    let growth = z.norm().ln() / t;
    let nominal = match others(&f, &circle_start(f.degree(), 1.0), z, t) {
        Ok(x) => x,
        Err(e) => return SampledPoint::invalid(e),
    };
    let mut uncertain = nominal.outside.is_none().then_some(
        "a root other than the pair is within its enclosure of the unit circle (nominal gains)",
    );
    let compensated = compensate_from(&f, z, design, t).and_then(|(g1, g2, zc, _)| {
        let g = zc.norm().ln() / t;
        (g.abs() <= 1e-10).then(|| others(&f.with_gains(g1, g2), &nominal.roots, zc, t))
    });
    let compensable = match compensated {
        Some(Ok(Others {
            outside: Some(out), ..
        })) => out == 0,
        Some(Ok(_)) => {
            uncertain.get_or_insert(
                "a root other than the pair is within its enclosure of the unit circle (compensated gains)",
            );
            false
        }
        Some(Err(_)) => {
            uncertain.get_or_insert("the compensated loop's roots could not be enclosed");
            false
        }
        None => false,
    };
    SampledPoint {
        sampled_growth_rate: Some(growth),
        sampled_frequency: Some(z.arg().abs() / t),
        sampled_decay_margin: Some(nominal.margin),
        sampled_outside_count: nominal.outside,
        sampled_is_dr: growth.abs() <= 1e-9 && nominal.outside == Some(0),
        compensable,
        sampled_status: uncertain.map_or_else(
            || RecordStatus::new(Verdict::Ok),
            |why| RecordStatus::with_reason(Verdict::Uncertain, why),
        ),
    }
}

/// Where an implementation of a design stops being compensable (`docs/theory.md` 9.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampledLimits {
    /// The fewest samples per delay `N = h fs` (up to `max_samples`) at which the design is
    /// compensable without latency, and that rate `N / h` in Hz.
    pub min_samples: Option<usize>,
    /// `min_samples / h`, Hz.
    pub min_rate_hz: Option<f64>,
    /// At the rate `fs`: the largest latency (samples, up to `max_latency_searched`) that is
    /// still compensable (`None`: not even without latency).
    pub max_latency: Option<usize>,
    /// The latency searched up to (`10 N`): a `max_latency` equal to it is a lower bound.
    pub max_latency_searched: usize,
    /// The rate the latency was searched at, Hz.
    pub fs: f64,
}

/// The limits of `design`'s sampled implementation with the velocity estimate `velocity`: the
/// smallest `N = h fs` in `1..=max_samples` at which it is compensable (searched upwards: the
/// first one), and at `fs` the largest compensable latency in `0..=10 N` (searched upwards until
/// the first failure).
pub fn sampled_limits(
    design: &Design,
    velocity: VelocityEstimate,
    fs: f64,
    max_samples: usize,
) -> SampledLimits {
    let ok = |fs: f64, latency: usize| {
        let spec = SampledSpec {
            fs,
            velocity,
            latency,
        };
        let p = evaluate_sampled(design, &spec);
        p.sampled_status.is(Verdict::Ok) && p.compensable
    };
    let min_samples = (1..=max_samples).find(|&n| ok(n as f64 / design.h, 0));
    let searched = 10 * (design.h * fs).round().max(1.0) as usize;
    let max_latency = if ok(fs, 0) {
        Some(
            (1..=searched)
                .take_while(|&l| ok(fs, l))
                .last()
                .unwrap_or(0),
        )
    } else {
        None
    };
    SampledLimits {
        min_samples,
        min_rate_hz: min_samples.map(|n| n as f64 / design.h),
        max_latency,
        max_latency_searched: searched,
        fs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aberth::FromRoots;

    /// The pair set aside, the others counted by their discs: one outside, none, or one on
    /// the circle (its disc crosses it: no count).
    #[test]
    fn roots_on_the_circle_leave_the_count_unknown() {
        let t = 1e-3;
        let pair = Complex64::from_polar(1.0, 0.0138);
        let base = vec![
            pair,
            pair.conj(),
            Complex64::new(0.5, 0.2),
            Complex64::new(0.5, -0.2),
            Complex64::new(-0.3, 0.0),
        ];
        for (extra, want) in [(1.1, Some(1)), (0.9, Some(0)), (1.0, None)] {
            let mut roots = base.clone();
            roots.push(Complex64::new(extra, 0.0));
            let p = FromRoots(roots);
            let o = others(&p, &circle_start(p.degree(), 1.0), pair, t).unwrap();
            assert_eq!(o.outside, want, "{extra}");
            let margin = f64::ln(extra) / t;
            assert!((o.margin - margin).abs() < 1e-9, "{extra}: {}", o.margin);
        }
        // a pair that is not a root of the polynomial is refused
        let p = FromRoots(base.clone());
        let wrong = Complex64::from_polar(1.0, 0.5);
        assert!(others(&p, &circle_start(p.degree(), 1.0), wrong, t).is_err());
    }
}
