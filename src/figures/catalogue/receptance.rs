//! The worst-case receptances of experiment 2 (`drtk paper`): each mass's `|X/F|` with the DR on
//! and off, in dB, the certified peaks marked (docs/theory.md 17.5).

use super::zip;
use crate::figures::figure::{Figure, Marker, Panel, Series, XyPanel};
use crate::figures::{Table, style};
use std::path::Path;

/// `20 log10 |X/F|` (dB re 1 m/N).
fn decibels(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| 20.0 * v.log10()).collect()
}

/// The highest point of a curve (its certified peak: the grid holds the peak's frequency).
fn peak(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    points
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.total_cmp(&a.0)))
}

/// One panel per mass (`primary`, `absorber`): DR on (solid) and off (dashed), each peak marked
/// with its frequency; `wd` marked where the DR zeroes the primary's response.
pub fn receptance(csv: &Path, wd: &str) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let w = t.col("w")?;
    let mut panels = Vec::new();
    for mass in ["primary", "absorber"] {
        let (on, off) = (format!("{mass}_on"), format!("{mass}_off"));
        if !t.has(&[on.as_str(), off.as_str()]) {
            continue;
        }
        let on = zip(&w, &decibels(&t.col(&on)?));
        let off = zip(&w, &decibels(&t.col(&off)?));
        let markers = [(&on, "on"), (&off, "off")]
            .iter()
            .filter_map(|(c, label)| {
                peak(c).map(|at| Marker {
                    label: format!("{label}: {:.2} rad/s", at.0),
                    at,
                })
            })
            .collect();
        let mut passive = Series::line("DR off", off, 1);
        passive.dashed = true;
        panels.push(Panel::Xy(XyPanel {
            x_label: "ω (rad/s)".into(),
            y_label: format!("{mass} |X/F| (dB re 1 m/N)"),
            series: vec![Series::line("DR on", on, 0), passive],
            markers,
            vlines: wd
                .parse::<f64>()
                .ok()
                .map(|v| (v, format!("ωd = {wd}")))
                .into_iter()
                .collect(),
            ..XyPanel::default()
        }));
    }
    anyhow::ensure!(
        !panels.is_empty(),
        "{}: no receptance columns",
        csv.display()
    );
    Ok(Figure {
        name: format!("receptance_wd{wd}"),
        size: (
            style::ONE_COLUMN.0,
            panels.len() as u32 * style::PANEL_HEIGHT + 40,
        ),
        panels,
    })
}
