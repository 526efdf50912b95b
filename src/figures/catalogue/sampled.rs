//! The sampled implementation: the designed pair's growth rate and frequency against the rate.

use crate::figures::figure::{Figure, Panel, Series, XyPanel};
use crate::figures::{Table, style};
use std::collections::BTreeMap;
use std::path::Path;

/// Sampled-data growth rate against the sampling rate, one curve per velocity estimate and
/// latency.
pub fn sampled(csv: &Path) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let (fs, g) = (t.col("fs_hz")?, t.col("growth_rate")?);
    let (v, fc, lat) = (t.text("velocity")?, t.col("cutoff_hz")?, t.col("latency")?);
    let mut groups: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for i in 0..fs.len() {
        let key = match v[i].as_str() {
            "filtered" => format!("filter {} Hz", fc[i]),
            other => other.to_string(),
        };
        let key = if lat[i] > 0.0 {
            format!("{key}, latency {}", lat[i])
        } else {
            key
        };
        if g[i].is_finite() {
            groups.entry(key).or_default().push((fs[i], g[i]));
        }
    }
    let series = groups
        .into_iter()
        .enumerate()
        .map(|(i, (k, mut p))| {
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::line(k, p, i)
        })
        .collect();
    Ok(Figure {
        name: "sampled".into(),
        size: style::ONE_COLUMN,
        panels: vec![Panel::Xy(XyPanel {
            x_label: "sampling rate fₛ (Hz)".into(),
            y_label: "growth rate (1/s)".into(),
            series,
            hlines: vec![(0.0, String::new())],
            log_x: true,
            ..XyPanel::default()
        })],
    })
}
