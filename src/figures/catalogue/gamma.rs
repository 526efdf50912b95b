//! Fig. 1: the stability boundary Gamma in the `(b1, b2)` plane with the designs on it.

use crate::figures::figure::{Figure, Marker, Panel, Series, XyPanel};
use crate::figures::{Table, style};
use anyhow::Context;
use std::collections::BTreeMap;
use std::path::Path;

/// Fig. 1: the stability region Gamma with the designs.
pub fn gamma(csv: &Path, design_json: Option<&Path>) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let (branch, b1, b2) = (t.col("branch")?, t.col("b1")?, t.col("b2")?);
    let mut by: BTreeMap<i64, Vec<(f64, f64)>> = BTreeMap::new();
    for i in 0..branch.len() {
        by.entry(branch[i] as i64).or_default().push((b1[i], b2[i]));
    }
    let mut series = Vec::new();
    let mut notes = Vec::new();
    if let Some(curve) = by.get(&0) {
        let mut closed = curve.clone();
        if let Some(&first) = curve.first() {
            closed.push(first); // the segment on b1 = -a^2
        }
        series.push(Series {
            label: "∂Γ: crossing it moves 2 roots (±iω), 1 on b₁ = −a²".into(),
            points: closed,
            color: Some(0),
            dashed: false,
            fill: true,
        });
        // the numbers of roots the curves move, written on them
        if let (Some(&(lx, ly0)), Some(&(_, ly1))) = (curve.first(), curve.last()) {
            notes.push(((lx, 0.5 * (ly0 + ly1)), " 1 root (s = 0)".to_string()));
        }
        if let Some(&(tx, ty)) = curve.get(curve.len() / 3) {
            notes.push(((tx, ty), " 2 roots (±iω)".to_string()));
        }
    }
    for (k, pts) in by.iter().filter(|(k, _)| **k > 0) {
        series.push(Series {
            label: if *k == 1 {
                "further D-subdivision curves: 2 roots each".into()
            } else {
                String::new()
            },
            points: pts.clone(),
            color: None,
            dashed: true,
            fill: false,
        });
    }
    let mut markers = Vec::new();
    if let Some(path) = design_json {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: malformed JSON", path.display()))?;
        for d in v["designs"].as_array().into_iter().flatten() {
            if let (Some(b1), Some(b2), Some(wd)) =
                (d["b1"].as_f64(), d["b2"].as_f64(), d["wd"].as_f64())
            {
                markers.push(Marker {
                    label: format!("ωd = {wd} rad/s"),
                    at: (b1, b2),
                });
            }
        }
    }
    let overview = XyPanel {
        x_label: "b₁ = g₁/m (1/s²)".into(),
        y_label: "b₂ = g₂/m (1/s)".into(),
        series: series.clone(),
        // unlabelled here: the designs are a few pixels apart; the lower panel names them
        markers: markers
            .iter()
            .map(|m| Marker {
                label: String::new(),
                ..m.clone()
            })
            .collect(),
        notes,
        // the region and the designs set the view; the further curves run off it
        range_from: vec![0],
        ..XyPanel::default()
    };
    let mut panels = vec![Panel::Xy(overview)];
    // the designs' neighbourhood, where the paper's Fig. 1 is read: a second panel around them
    // with the region's aspect (the full view shows them a few pixels apart)
    if !markers.is_empty() {
        let (full_x, full_y) = by.get(&0).map_or((1.0, 1.0), |c| {
            let (xa, xb) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.0), b.max(p.0))
                });
            let (ya, yb) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.1))
                });
            ((xb - xa).max(1e-12), (yb - ya).max(1e-12))
        });
        let (mx0, mx1) = markers
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
                (a.min(m.at.0), b.max(m.at.0))
            });
        let (my0, my1) = markers
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
                (a.min(m.at.1), b.max(m.at.1))
            });
        let dx = (mx1 - mx0).max(0.02 * full_x);
        let (x0, x1) = (mx0 - 2.5 * dx, mx1 + 2.5 * dx);
        let half_y = (0.5 * (x1 - x0) * full_y / full_x).max(my1 - my0);
        let ym = 0.5 * (my0 + my1);
        panels.push(Panel::Xy(XyPanel {
            x_label: "b₁ = g₁/m (1/s²), around the designs".into(),
            y_label: "b₂ = g₂/m (1/s)".into(),
            series: series
                .iter()
                .map(|s| Series {
                    label: String::new(),
                    ..s.clone()
                })
                .collect(),
            markers,
            view: Some(((x0, x1), (ym - half_y, ym + half_y))),
            ..XyPanel::default()
        }));
    }
    Ok(Figure {
        name: "gamma".into(),
        size: (
            style::ONE_COLUMN.0,
            style::ONE_COLUMN.1 * panels.len() as u32 - 40 * (panels.len() as u32 - 1),
        ),
        panels,
    })
}
