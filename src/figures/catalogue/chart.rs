//! Stability charts: the cells of a two-parameter chart coloured by their root count.

use crate::figures::figure::{Figure, HeatPanel, Panel, Series};
use crate::figures::{Table, style};
use anyhow::Context;
use std::path::Path;

/// The stability chart of `drtk chart --out DIR`: the raster shaded by the certified number
/// of right-half-plane roots, the crossing curves over it and each region's count written in
/// it (regions of at least 0.1 % of the raster: smaller ones have no room for a label).
pub fn stability_chart(dir: &Path) -> anyhow::Result<Figure> {
    let cells = Table::read(&dir.join("chart_cells.csv"))?;
    let (x, y, count) = (cells.col("x")?, cells.col("y")?, cells.col("rhp_count")?);
    let curves = Table::read(&dir.join("curves.csv"))?;
    let (cx, cy) = (curves.col("x")?, curves.col("y")?);
    // whole numbers: the curve's index and the direction's sign
    let whole = |name: &str| -> anyhow::Result<Vec<i64>> {
        Ok(curves.col(name)?.iter().map(|&v| v as i64).collect())
    };
    let id = whole("curve")?;
    let regions = Table::read(&dir.join("regions.csv"))?;
    let (rx, ry, rn, size) = (
        regions.col("x")?,
        regions.col("y")?,
        regions.col("rhp_count")?,
        regions.col("cells")?,
    );
    let path = dir.join("chart.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: malformed JSON", path.display()))?;
    let name = |axis: &str| v[axis]["name"].as_str().unwrap_or(axis).to_string();
    // each curve in runs of one direction (the sign of Re ds/dx): vermillion where growing x
    // pushes the root into the right half-plane, black where it pulls it out, grey where x
    // alone does not move it across; the first run of each colour has the legend's entry
    let direction = whole("direction")?;
    let colour = |d: i64| match d.signum() {
        1 => Some(1),
        -1 => Some(6),
        _ => None,
    };
    let mut series: Vec<Series> = Vec::new();
    for i in 0..id.len() {
        let new_run = i == 0 || id[i] != id[i - 1] || direction[i] != direction[i - 1];
        if new_run {
            let mut s = Series::line(String::new(), Vec::new(), 0);
            s.color = colour(direction[i]);
            // a run continues from the previous point of its curve
            if i > 0 && id[i] == id[i - 1] {
                s.points.push((cx[i - 1], cy[i - 1]));
            }
            series.push(s);
        }
        if let Some(s) = series.last_mut() {
            s.points.push((cx[i], cy[i]));
        }
    }
    let xn = name("x");
    for (c, label) in [
        (Some(1), format!("a root enters Re s > 0 as {xn} grows")),
        (Some(6), format!("a root leaves Re s > 0 as {xn} grows")),
    ] {
        if let Some(s) = series.iter_mut().find(|s| s.color == c) {
            s.label = label;
        }
    }
    let total: f64 = x.len() as f64;
    let notes = (0..rx.len())
        .filter(|&k| size[k] >= 0.001 * total)
        .map(|k| ((rx[k], ry[k]), format!("{}", rn[k])))
        .collect();
    let status = v["status"].as_str().unwrap_or("");
    Ok(Figure {
        name: "stability_chart".into(),
        size: style::ONE_COLUMN,
        panels: vec![Panel::Heat(HeatPanel {
            x_label: name("x"),
            y_label: name("y"),
            z_label: format!("roots in Re s > 0 ({status})"),
            cells: (0..x.len()).map(|i| (x[i], y[i], count[i])).collect(),
            censored_label: String::new(),
            curves: series,
            notes,
            coloured_curves: true,
        })],
    })
}
