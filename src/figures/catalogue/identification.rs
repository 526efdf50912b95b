//! Identification: the measured frequency response against the fitted and peak-picked models.

use super::zip;
use crate::figures::figure::{Figure, Panel, Series, XyPanel};
use crate::figures::{Table, style};
use std::path::Path;

/// Fig. 3: measured against fitted frequency response (magnitude and phase).
pub fn frf(csv: &Path) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let w = t.col("omega")?;
    let f: Vec<f64> = w.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    let mag = |re: &[f64], im: &[f64]| -> Vec<f64> {
        re.iter().zip(im).map(|(a, b)| 1e3 * a.hypot(*b)).collect()
    };
    let phase = |re: &[f64], im: &[f64]| -> Vec<f64> {
        re.iter()
            .zip(im)
            .map(|(a, b)| b.atan2(*a).to_degrees())
            .collect()
    };
    let (mr, mi) = (t.col("measured_re")?, t.col("measured_im")?);
    let (fr, fi) = (t.col("fit_re")?, t.col("fit_im")?);
    let mut top = vec![
        Series::line("measured", zip(&f, &mag(&mr, &mi)), 0),
        Series::line("least-squares fit", zip(&f, &mag(&fr, &fi)), 1),
    ];
    let mut bottom = vec![
        Series::line("measured", zip(&f, &phase(&mr, &mi)), 0),
        Series::line("least-squares fit", zip(&f, &phase(&fr, &fi)), 1),
    ];
    if t.has(&["peak_re", "peak_im"]) {
        let (pr, pi) = (t.col("peak_re")?, t.col("peak_im")?);
        let mut s = Series::line("peak picking", zip(&f, &mag(&pr, &pi)), 2);
        s.dashed = true;
        top.push(s);
        let mut s = Series::line("peak picking", zip(&f, &phase(&pr, &pi)), 2);
        s.dashed = true;
        bottom.push(s);
    }
    Ok(Figure {
        name: "frf".into(),
        size: (style::ONE_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
        panels: vec![
            Panel::Xy(XyPanel {
                x_label: "f (Hz)".into(),
                y_label: "|X/U| (mm/N)".into(),
                series: top,
                ..XyPanel::default()
            }),
            Panel::Xy(XyPanel {
                x_label: "f (Hz)".into(),
                y_label: "phase (°)".into(),
                series: bottom,
                ..XyPanel::default()
            }),
        ],
    })
}
