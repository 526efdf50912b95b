//! Optimisation: the objective against iterations and the final spectrum.

use crate::figures::figure::{Figure, Marker, Panel, Series, XyPanel};
use crate::figures::{Table, style};
use std::collections::BTreeMap;
use std::path::Path;

/// The optimisation of `drtk optimise --out DIR`: the certified objective against the
/// accepted iterates of each start, and the optimum's spectrum (the active roots labelled,
/// the floor it is complete above as a guide).
pub fn optimisation(history: &Path, spectrum: &Path) -> anyhow::Result<Figure> {
    let h = Table::read(history)?;
    let (start, value) = (h.col("start")?, h.col("value")?);
    let mut runs: BTreeMap<i64, Vec<(f64, f64)>> = BTreeMap::new();
    for (s, v) in start.iter().zip(&value) {
        let run = runs.entry(*s as i64).or_default();
        run.push((run.len() as f64, *v));
    }
    let series = runs
        .into_iter()
        .map(|(s, points)| Series::line(format!("start {}", s + 1), points, (s as usize) % 7))
        .collect();
    let t = Table::read(spectrum)?;
    let (re, im, active) = (t.col("re")?, t.col("im")?, t.text("active")?);
    let designed = t.text("designed")?;
    let mut markers: Vec<Marker> = (0..re.len())
        .map(|i| Marker {
            label: if designed[i] == "true" {
                "designed".into()
            } else if active[i] == "true" {
                "active".into()
            } else {
                String::new()
            },
            at: (re[i], im[i]),
        })
        .collect();
    // the upper half was saved: the mirror images complete the picture
    markers.extend((0..re.len()).filter(|&i| im[i] != 0.0).map(|i| Marker {
        label: String::new(),
        at: (re[i], -im[i]),
    }));
    let dir = spectrum.parent().unwrap_or(Path::new("."));
    let floor = std::fs::read_to_string(dir.join("optimum.json"))
        .ok()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .and_then(|v| {
            v["evaluation"]["floor"]
                .as_f64()
                .or_else(|| v["search"]["evaluation"]["floor"].as_f64())
        });
    Ok(Figure {
        name: "optimisation".into(),
        size: (style::ONE_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
        panels: vec![
            Panel::Xy(XyPanel {
                x_label: "accepted iterate".into(),
                y_label: "objective (certified)".into(),
                series,
                ..XyPanel::default()
            }),
            Panel::Xy(XyPanel {
                x_label: "Re s".into(),
                y_label: "Im s".into(),
                view: Some(spectrum_view(&re, &im, floor)),
                markers,
                vlines: floor
                    .map(|f| (f, " complete above".to_string()))
                    .into_iter()
                    .collect(),
                ..XyPanel::default()
            }),
        ],
    })
}

/// A view holding the roots and the floor with a margin: at least a tenth of the largest
/// real part's size wide (roots as close as a double root's pair would otherwise collapse the
/// axis), at least `+-1` tall.
fn spectrum_view(re: &[f64], im: &[f64], floor: Option<f64>) -> ((f64, f64), (f64, f64)) {
    let lo = re
        .iter()
        .copied()
        .chain(floor)
        .fold(f64::INFINITY, f64::min);
    let hi = re.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (-1.0, 0.0)
    };
    let width = (hi - lo).max(0.1 * hi.abs().max(lo.abs()).max(1.0));
    let mid = 0.5 * (lo + hi);
    let tall = im.iter().fold(1.0f64, |a, b| a.max(b.abs())) * 1.1;
    ((mid - 0.55 * width, mid + 0.55 * width), (-tall, tall))
}
