//! Every figure's data as CSV beside it (`<name>.data.csv`), to re-plot it elsewhere
//! (pgfplots, matplotlib): one long table, one row per drawn point.
//!
//! Columns: `panel` (0 at the top), `kind` (`line`, `marker`, `note`, `vline`, `hline`,
//! `bar`, `sample`, `cell`, `censored`), `series` (the index of the curve within its panel), `label`, and
//! `x, y, z` (`z` only for heat-map cells). Lines are written at full resolution, not as
//! decimated for drawing; every number is finite (an absent coordinate is an empty field).

use super::figure::{Figure, Panel};

/// The file name of `fig`'s data.
pub fn file_name(fig: &Figure) -> String {
    format!("{}.data.csv", fig.name)
}

/// The CSV text of `fig`'s data.
pub fn to_csv(fig: &Figure) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["panel", "kind", "series", "label", "x", "y", "z"])?;
    // only finite numbers: an absent coordinate (a guide's other axis) is an empty field
    let num = |v: Option<f64>| {
        v.filter(|v| v.is_finite())
            .map_or(String::new(), |v| v.to_string())
    };
    for (panel, p) in fig.panels.iter().enumerate() {
        let mut row = |kind: &str,
                       series: usize,
                       label: &str,
                       x: Option<f64>,
                       y: Option<f64>,
                       z: Option<f64>| {
            w.write_record([
                panel.to_string(),
                kind.to_string(),
                series.to_string(),
                label.to_string(),
                num(x),
                num(y),
                num(z),
            ])
        };
        match p {
            Panel::Xy(p) => {
                for (i, s) in p.series.iter().enumerate() {
                    for &(x, y) in &s.points {
                        row("line", i, &s.label, Some(x), Some(y), None)?;
                    }
                }
                for (i, m) in p.markers.iter().enumerate() {
                    row("marker", i, &m.label, Some(m.at.0), Some(m.at.1), None)?;
                }
                for (i, ((x, y), text)) in p.notes.iter().enumerate() {
                    row("note", i, text.trim(), Some(*x), Some(*y), None)?;
                }
                for (i, (x, label)) in p.vlines.iter().enumerate() {
                    row("vline", i, label.trim(), Some(*x), None, None)?;
                }
                for (i, (y, label)) in p.hlines.iter().enumerate() {
                    row("hline", i, label.trim(), None, Some(*y), None)?;
                }
            }
            Panel::Bars(p) => {
                for (i, (label, v)) in p.bars.iter().enumerate() {
                    row("bar", i, label, Some(i as f64), Some(*v), None)?;
                }
            }
            Panel::Hist(p) => {
                for &v in &p.values {
                    row("sample", 0, &p.x_label, Some(v), None, None)?;
                }
                if let Some((x, label)) = &p.vline {
                    row("vline", 0, label.trim(), Some(*x), None, None)?;
                }
            }
            Panel::Heat(p) => {
                // cells without a value are not written; censored ones (below the range
                // computed, grey) are `censored` rows without z
                for &(x, y, z) in &p.cells {
                    if z.is_finite() {
                        row("cell", 0, &p.z_label, Some(x), Some(y), Some(z))?;
                    } else if z == f64::NEG_INFINITY {
                        row("censored", 0, &p.censored_label, Some(x), Some(y), None)?;
                    }
                }
                for (i, s) in p.curves.iter().enumerate() {
                    for &(x, y) in &s.points {
                        row("line", i, &s.label, Some(x), Some(y), None)?;
                    }
                }
            }
        }
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}
