//! Robustness: the designed root's first-order sensitivity per parameter and the Monte Carlo
//! spread of its growth rate.

use crate::figures::figure::{BarPanel, Figure, HistPanel, Panel};
use crate::figures::{Table, style};
use std::path::Path;

/// Sensitivity bars: growth rate and frequency shift per +1 % of each parameter.
pub fn sensitivity(csv: &Path) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let names = t.text("parameter")?;
    let g = t.col("d_re_per_percent")?;
    let f = t.col("d_im_per_percent")?;
    let bars = |v: &[f64]| names.iter().cloned().zip(v.iter().copied()).collect();
    Ok(Figure {
        name: "sensitivity".into(),
        size: (style::ONE_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
        panels: vec![
            Panel::Bars(BarPanel {
                x_label: "parameter in error (+1 %)".into(),
                y_label: "growth rate (1/s)".into(),
                bars: bars(&g),
            }),
            Panel::Bars(BarPanel {
                x_label: "parameter in error (+1 %)".into(),
                y_label: "frequency shift (rad/s)".into(),
                bars: bars(&f),
            }),
        ],
    })
}

/// Monte Carlo histograms: growth rate, and residual amplitude where present.
pub fn monte_carlo(csv: &Path) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let mut panels = vec![Panel::Hist(HistPanel {
        x_label: "growth rate Re s* (1/s)".into(),
        values: t.col("growth_rate")?,
        bins: 40,
        vline: Some((0.0, "sustained (Re s* = 0)".into())),
    })];
    if t.has(&["residual_amplitude"]) {
        let a: Vec<f64> = t
            .col("residual_amplitude")?
            .iter()
            .map(|v| 1e3 * v)
            .collect();
        if a.iter().any(|v| v.is_finite()) {
            panels.push(Panel::Hist(HistPanel {
                x_label: "primary residual amplitude (mm)".into(),
                values: a,
                bins: 40,
                vline: None,
            }));
        }
    }
    let n = panels.len() as u32;
    Ok(Figure {
        name: "monte_carlo".into(),
        size: (style::ONE_COLUMN.0, n * style::PANEL_HEIGHT + 40),
        panels,
    })
}
