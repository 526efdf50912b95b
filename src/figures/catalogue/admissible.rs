//! Admissible maps: decay margin, right-half-plane count and verdicts over the `(h, zeta_bar,
//! wd)` grid, one figure per slice.

use crate::figures::figure::{Figure, HeatPanel, Panel, Series};
use crate::figures::{Table, scale, style};
use analysis::record::Verdict;
use anyhow::bail;
use std::path::Path;

/// Admissible-space heat maps of the decay margin over (h, wd) at the zeta_bar nearest 0.5 and
/// over (zeta_bar, wd) at the median h, with the Theorem-1 end frequency w_hat drawn over them.
pub fn admissible(csv: &Path, stem: &str) -> anyhow::Result<Vec<Figure>> {
    let t = Table::read(csv)?;
    let (h, z, wd) = (t.col("h")?, t.col("zeta_bar")?, t.col("wd")?);
    let dm = t.col("decay_margin")?;
    let rhp = t.col("rhp_count")?;
    let w_hat = t.col("w_hat")?;
    let floor = t.col("floor")?;
    // the root finder's status, `status` in drtk map's CSV and in a sweep's records alike
    let status = t.statuses("status")?;
    // unstable or undesignable points have no decay margin to show (white); a point with no
    // other root above its certified floor has a margin below it (grey)
    let z_of = |i: usize| {
        if rhp[i] > 0.0 || status[i].is(Verdict::Invalid) {
            f64::NAN
        } else if dm[i].is_finite() {
            dm[i]
        } else if floor[i].is_finite() {
            f64::NEG_INFINITY
        } else {
            f64::NAN
        }
    };
    let nearest = |v: &[f64], target: f64| {
        v.iter()
            .copied()
            .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
            .unwrap_or(f64::NAN)
    };
    let distinct = |idx: &[usize], v: &[f64]| {
        let mut u: Vec<f64> = idx.iter().map(|&i| v[i]).collect();
        u.sort_by(f64::total_cmp);
        u.dedup_by(|a, b| a.to_bits() == b.to_bits());
        u
    };
    // one slice: the points `pick`, plotted over (x(i), wd) with w_hat against x drawn over it
    let slice =
        |pick: &[usize], x: &dyn Fn(usize) -> f64, name: String, x_label: String, curve: &str| {
            if distinct(pick, &wd).len() < 2 || {
                let xs: Vec<f64> = pick.iter().map(|&i| x(i)).collect();
                distinct(&(0..xs.len()).collect::<Vec<_>>(), &xs).len() < 2
            } {
                return None;
            }
            let cells = pick.iter().map(|&i| (x(i), wd[i], z_of(i))).collect();
            let mut line: Vec<(f64, f64)> = pick
                .iter()
                .filter(|&&i| w_hat[i].is_finite())
                .map(|&i| (x(i), w_hat[i]))
                .collect();
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            line.dedup_by(|a, b| a.0.to_bits() == b.0.to_bits());
            let wd_max = distinct(pick, &wd).last().copied().unwrap_or(f64::INFINITY);
            line.retain(|p| p.1 <= wd_max);
            Some(Figure {
                name,
                size: style::ONE_COLUMN,
                panels: vec![Panel::Heat(HeatPanel {
                    x_label,
                    y_label: "ωd (rad/s)".into(),
                    z_label: "decay margin (1/s)".into(),
                    cells,
                    censored_label: "margin below the search floor".into(),
                    curves: vec![Series::line(curve, line, 0)],
                    notes: Vec::new(),
                    coloured_curves: false,
                })],
            })
        };
    let z0 = nearest(&z, 0.5);
    let at_z0: Vec<usize> = (0..h.len())
        .filter(|&i| z[i].to_bits() == z0.to_bits())
        .collect();
    let hs = distinct(&(0..h.len()).collect::<Vec<_>>(), &h);
    let h0 = hs[hs.len() / 2];
    let at_h0: Vec<usize> = (0..h.len())
        .filter(|&i| h[i].to_bits() == h0.to_bits())
        .collect();
    let figs: Vec<Figure> = [
        slice(
            &at_z0,
            &|i| h[i] * 1e3,
            format!("admissible_{stem}_h_wd"),
            format!("delay h (ms), ζ̄ = {}", scale::tick(&z0)),
            "ω̂(h), Theorem 1",
        ),
        slice(
            &at_h0,
            &|i| z[i],
            format!("admissible_{stem}_zeta_wd"),
            format!("ζ̄, h = {} ms", scale::tick(&(h0 * 1e3))),
            "ω̂(ζ̄), Theorem 1",
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut figs = figs;
    // the same (h, wd) slice as the sampled controller implements it (drtk map --sampled)
    if t.has(&["sampled_growth_rate", "compensable", "sampled_status"])
        && distinct(&at_z0, &h).len() >= 2
        && distinct(&at_z0, &wd).len() >= 2
    {
        let growth = t.col("sampled_growth_rate")?;
        let compensable = t.text("compensable")?;
        let sampled_status = t.statuses("sampled_status")?;
        let cells = at_z0
            .iter()
            .map(|&i| {
                let z = if !sampled_status[i].is(Verdict::Ok) {
                    f64::NAN
                } else if compensable[i] != "true" {
                    f64::NEG_INFINITY
                } else {
                    growth[i]
                };
                (h[i] * 1e3, wd[i], z)
            })
            .collect();
        figs.push(Figure {
            name: format!("admissible_{stem}_h_wd_sampled"),
            size: style::ONE_COLUMN,
            panels: vec![Panel::Heat(HeatPanel {
                x_label: format!("delay h (ms), ζ̄ = {}", scale::tick(&z0)),
                y_label: "ωd (rad/s)".into(),
                z_label: "sampled pair's growth, nominal gains (1/s)".into(),
                cells,
                censored_label: "not compensable".into(),
                curves: Vec::new(),
                notes: Vec::new(),
                coloured_curves: false,
            })],
        });
    }
    if figs.is_empty() {
        bail!(
            "{}: an admissible map needs at least two values of h or zeta_bar and of wd",
            csv.display()
        );
    }
    Ok(figs)
}
