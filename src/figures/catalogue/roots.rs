//! Root maps: the zero-level curves of `Re q` and `Im q` with the certified roots.

use crate::figures::figure::{Figure, Marker, Panel, Series, XyPanel};
use crate::figures::{Table, scale, style};
use anyhow::{Context, anyhow};
use std::path::Path;

/// A root map as QPmR draws it: the zero-level curves of Re q and Im q, the roots (the
/// designed pair highlighted) and the decay margin.
pub fn root_map(levels: &Path, roots: &Path) -> anyhow::Result<Figure> {
    let t = Table::read(levels)?;
    let kind = t.text("level")?;
    let (a, b, c, d) = (t.col("re0")?, t.col("im0")?, t.col("re1")?, t.col("im1")?);
    let text = std::fs::read_to_string(roots)
        .with_context(|| format!("cannot read {}", roots.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: malformed JSON", roots.display()))?;
    let list = v["roots"]
        .as_array()
        .ok_or_else(|| anyhow!("{}: no 'roots' array", roots.display()))?;
    let mut series = Vec::new();
    for (label, level, color) in [("Re q = 0", "re", 0), ("Im q = 0", "im", 1)] {
        // the segments of one level as one series, broken by NaN points
        let mut points = Vec::new();
        for i in (0..kind.len()).filter(|&i| kind[i] == level) {
            points.extend([(a[i], b[i]), (c[i], d[i]), (f64::NAN, f64::NAN)]);
        }
        series.push(Series::line(label, points, color));
    }
    let designed = v["designed_root"]["im"].as_f64();
    let r = &v["region"];
    let region = [
        r["re_min"].as_f64(),
        r["re_max"].as_f64(),
        r["im_min"].as_f64(),
        r["im_max"].as_f64(),
    ];
    let inside = |re: f64, im: f64| match region {
        [Some(x0), Some(x1), Some(y0), Some(y1)] => re >= x0 && re <= x1 && im >= y0 && im <= y1,
        _ => true,
    };
    let mut markers = Vec::new();
    for r in list {
        let (Some(re), Some(im)) = (r["re"].as_f64(), r["im"].as_f64()) else {
            continue;
        };
        if !inside(re, im) {
            continue; // conjugates of the roots found in the upper half
        }
        let is_designed = designed.is_some_and(|w| (w - im).abs() <= 1e-9 * w.abs().max(1.0));
        markers.push(Marker {
            label: if is_designed {
                format!("designed root i{}", scale::tick(&im))
            } else {
                String::new()
            },
            at: (re, im),
        });
    }
    let vlines = v["decay_margin"]
        .as_f64()
        .map(|m| (m, format!(" decay margin {}", scale::tick(&m))))
        .into_iter()
        .collect();
    let mut panel = XyPanel {
        x_label: "Re s (1/s)".into(),
        y_label: "Im s (rad/s)".into(),
        series,
        markers,
        vlines,
        ..XyPanel::default()
    };
    if let [Some(x0), Some(x1), Some(y0), Some(y1)] = region {
        // the region's frame sets the view
        panel.series.push(Series {
            label: String::new(),
            points: vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
            color: None,
            dashed: true,
            fill: false,
        });
        panel.range_from = vec![panel.series.len() - 1];
    }
    Ok(Figure {
        name: "root_map".into(),
        size: style::ONE_COLUMN,
        panels: vec![Panel::Xy(panel)],
    })
}
