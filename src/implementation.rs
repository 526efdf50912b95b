//! The `--sampled` value of `drtk map` and `drtk sensitivity`: how the controller implements a
//! design (`docs/theory.md` section 9), parsed once for both.
//!
//! `fs=HZ[,fc=HZ|none|exact][,velocity=filter|difference|exact][,latency=N]`, each key taking a
//! list separated by `/` (every combination): `fc=none` is the plain backward difference,
//! `fc=exact` the exact velocity, `fc=HZ` the filter at that cut-off (with `velocity=filter` the
//! filter at `fc`, default 100 Hz).

use analysis::sampled::{SampledSpec, VelocityEstimate};
use analysis::sensitivity::implementation::ImplementationGrid;
use anyhow::{anyhow, bail};

/// The one implementation `grid` names; an error if it lists several.
pub fn single(grid: &ImplementationGrid, text: &str) -> anyhow::Result<SampledSpec> {
    match grid.specs().as_slice() {
        [one] => Ok(*one),
        many => bail!(
            "--sampled '{text}': names {} implementations, give one value per key",
            many.len()
        ),
    }
}

/// Parses a `--sampled` value (module docs). Without `fc` or `velocity` the estimate is
/// `default`: the paper's 100 Hz filter for `drtk map`, the plain difference for `drtk
/// sensitivity` (their documented defaults).
pub fn parse(text: &str, default: VelocityEstimate) -> anyhow::Result<ImplementationGrid> {
    let bad = |why: String| anyhow!("--sampled '{text}': {why}");
    let (mut fs, mut fc, mut kinds, mut latency) = (Vec::new(), None, None, vec![0usize]);
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (key, values) = part
            .split_once('=')
            .ok_or_else(|| bad(format!("'{part}' is not key=value")))?;
        let (key, values) = (key.trim(), values.split('/').map(str::trim));
        let number = |v: &str| -> anyhow::Result<f64> {
            let x: f64 = v
                .parse()
                .map_err(|_| bad(format!("{key} = '{v}' is not a number")))?;
            if x.is_finite() && x > 0.0 {
                Ok(x)
            } else {
                Err(bad(format!("{key} = {v}: must be finite and > 0")))
            }
        };
        match key {
            "fs" => {
                fs = values
                    .map(|v| {
                        let x = number(v)?;
                        if (1.0..=1e7).contains(&x) {
                            Ok(x)
                        } else {
                            Err(bad(format!("fs = {v}: must be 1 to 1e7 Hz")))
                        }
                    })
                    .collect::<anyhow::Result<_>>()?
            }
            "fc" => {
                fc = Some(
                    values
                        .map(|v| match v {
                            "none" => Ok(VelocityEstimate::Difference),
                            "exact" => Ok(VelocityEstimate::Exact),
                            _ => {
                                number(v).map(|cutoff_hz| VelocityEstimate::Filtered { cutoff_hz })
                            }
                        })
                        .collect::<anyhow::Result<Vec<_>>>()?,
                )
            }
            "velocity" => {
                kinds = Some(
                    values
                        .map(|v| match v {
                            "filter" | "difference" | "exact" => Ok(v.to_string()),
                            other => Err(bad(format!(
                                "velocity = '{other}': filter, difference or exact"
                            ))),
                        })
                        .collect::<anyhow::Result<Vec<_>>>()?,
                )
            }
            "latency" => {
                latency = values
                    .map(|v| {
                        v.parse()
                            .ok()
                            .filter(|&l: &usize| l <= 1000)
                            .ok_or_else(|| {
                                bad(format!("latency = '{v}': a whole number 0 to 1000"))
                            })
                    })
                    .collect::<anyhow::Result<_>>()?
            }
            other => {
                return Err(bad(format!(
                    "unknown key '{other}' (fs, fc, velocity, latency)"
                )));
            }
        }
    }
    if fs.is_empty() {
        return Err(bad("give the sampling rate, e.g. fs=1000".into()));
    }
    let velocity = match (kinds, fc) {
        (None, None) => vec![default],
        (None, Some(fc)) => fc,
        (Some(kinds), fc) => {
            // velocity=filter takes its cut-off from fc (numbers only), default 100 Hz
            let cutoffs: Vec<f64> = match &fc {
                None => vec![100.0],
                Some(list) => list
                    .iter()
                    .map(|v| match v {
                        VelocityEstimate::Filtered { cutoff_hz } => Ok(*cutoff_hz),
                        _ => Err(bad(
                            "with velocity=, fc takes cut-off frequencies only".into()
                        )),
                    })
                    .collect::<anyhow::Result<_>>()?,
            };
            let mut out = Vec::new();
            for k in &kinds {
                match k.as_str() {
                    "filter" => out.extend(
                        cutoffs
                            .iter()
                            .map(|&cutoff_hz| VelocityEstimate::Filtered { cutoff_hz }),
                    ),
                    "difference" => out.push(VelocityEstimate::Difference),
                    _ => out.push(VelocityEstimate::Exact),
                }
            }
            out
        }
    };
    Ok(ImplementationGrid {
        sample_rates_hz: fs,
        velocity,
        latencies: latency,
        compensate: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILTER: VelocityEstimate = VelocityEstimate::Filtered { cutoff_hz: 100.0 };

    #[test]
    fn both_spellings_name_the_same_implementations() {
        let a = parse("fs=1000,fc=100,latency=1", VelocityEstimate::Difference).unwrap();
        let b = parse(
            "fs=1000,velocity=filter,latency=1",
            VelocityEstimate::Difference,
        )
        .unwrap();
        assert_eq!(a, b);
        assert_eq!(
            single(&a, "x").unwrap(),
            SampledSpec {
                fs: 1000.0,
                velocity: FILTER,
                latency: 1
            }
        );
        let c = parse("fs=500/1000,fc=none/exact/50", FILTER).unwrap();
        assert_eq!(c.specs().len(), 6);
        assert!(single(&c, "x").is_err());
        assert_eq!(
            parse("fs=1000,velocity=difference", FILTER)
                .unwrap()
                .velocity,
            vec![VelocityEstimate::Difference]
        );
        assert_eq!(parse("fs=1000", FILTER).unwrap().velocity, vec![FILTER]);
    }

    #[test]
    fn bad_values_name_the_key() {
        for (text, needle) in [
            ("fc=100", "give the sampling rate"),
            ("fs=0.5", "fs = 0.5"),
            ("fs=1000,q=3", "unknown key 'q'"),
            ("fs=1000,fc=abc", "fc = 'abc'"),
            ("fs=1000,latency=-1", "latency = '-1'"),
            ("fs=1000,velocity=fast", "velocity = 'fast'"),
            (
                "fs=1000,velocity=filter,fc=none",
                "cut-off frequencies only",
            ),
            ("fs", "not key=value"),
        ] {
            let e = parse(text, FILTER).unwrap_err().to_string();
            assert!(
                e.contains(needle) && e.starts_with("--sampled"),
                "{text}: {e}"
            );
        }
    }
}
