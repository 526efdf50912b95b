//! Figs. 4 to 7: experiment 1 (the DR's sustained oscillation, ideal and sampled) and
//! experiment 2 (the primary alone, with the passive absorber and with the DR).

use super::zip;
use crate::figures::figure::{Figure, Panel, Series, XyPanel};
use crate::figures::{Table, style};
use std::path::{Path, PathBuf};

/// Experiment 1 (Figs. 4 and 5): one figure per design, `experiment1_wd<wd>`, position and
/// control force of the SDOF DR, ideal and, where `experiment1_wd<wd>_sampled.csv` lies beside
/// it, as implemented (dashed), the switch-on marked.
pub fn experiment1(
    files: &[(String, PathBuf)],
    switch_on: Option<f64>,
) -> anyhow::Result<Vec<Figure>> {
    let vlines: Vec<(f64, String)> = switch_on
        .map(|s| (s, " DR on".to_string()))
        .into_iter()
        .collect();
    let mut figures = Vec::new();
    for (label, path) in files {
        let mut x = Vec::new();
        let mut u = Vec::new();
        let t = Table::read(path)?;
        let time = t.col("t")?;
        let pos: Vec<f64> = t.col("x")?.iter().map(|v| 1e3 * v).collect();
        let ideal = format!("ideal, ωd = {label} rad/s");
        x.push(Series::line(ideal.clone(), zip(&time, &pos), 0));
        u.push(Series::line(ideal, zip(&time, &t.col("u")?), 0));
        // the sampled-data run over it, dashed
        let sampled = path.with_file_name(format!("experiment1_wd{label}_sampled.csv"));
        if sampled.exists() {
            let t = Table::read(&sampled)?;
            let time = t.col("t")?;
            let pos: Vec<f64> = t.col("x")?.iter().map(|v| 1e3 * v).collect();
            let name = "sampled at 1 kHz (ZOH, filter)".to_string();
            let mut a = Series::line(name.clone(), zip(&time, &pos), 1);
            a.dashed = true;
            let mut b = Series::line(name, zip(&time, &t.col("u")?), 1);
            b.dashed = true;
            x.push(a);
            u.push(b);
        }
        figures.push(Figure {
            name: format!("experiment1_wd{label}"),
            size: (style::TWO_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
            panels: vec![
                Panel::Xy(XyPanel {
                    x_label: "t (s)".into(),
                    y_label: "x (mm)".into(),
                    series: x,
                    vlines: vlines.clone(),
                    ..XyPanel::default()
                }),
                Panel::Xy(XyPanel {
                    x_label: "t (s)".into(),
                    y_label: "u (N)".into(),
                    series: u,
                    vlines: vlines.clone(),
                    ..XyPanel::default()
                }),
            ],
        });
    }
    Ok(figures)
}

/// Experiment 2 (Figs. 6 and 7): the primary's and the absorber's displacement, passive
/// against DR, with the switch-on marked.
pub fn experiment2(
    w: &str,
    alone: Option<&Path>,
    passive: &Path,
    dr: &Path,
    switch_on: Option<f64>,
) -> anyhow::Result<Figure> {
    let mm = |v: Vec<f64>| v.into_iter().map(|x| 1e3 * x).collect::<Vec<_>>();
    let p = Table::read(passive)?;
    let d = Table::read(dr)?;
    let mut primary = Vec::new();
    if let Some(a) = alone {
        let a = Table::read(a)?;
        primary.push(Series {
            label: "primary alone".into(),
            points: zip(&a.col("t")?, &mm(a.col("x")?)),
            color: None,
            dashed: false,
            fill: false,
        });
    }
    primary.push(Series::line(
        "passive absorber",
        zip(&p.col("t")?, &mm(p.col("xp")?)),
        0,
    ));
    primary.push(Series::line(
        "DR absorber",
        zip(&d.col("t")?, &mm(d.col("xp")?)),
        1,
    ));
    let absorber = vec![
        Series::line("passive absorber", zip(&p.col("t")?, &mm(p.col("xa")?)), 0),
        Series::line("DR absorber", zip(&d.col("t")?, &mm(d.col("xa")?)), 1),
    ];
    let vlines: Vec<(f64, String)> = switch_on
        .map(|s| (s, " DR on".to_string()))
        .into_iter()
        .collect();
    Ok(Figure {
        name: format!("experiment2_w{w}"),
        size: (style::TWO_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
        panels: vec![
            Panel::Xy(XyPanel {
                x_label: "t (s)".into(),
                y_label: "primary xₚ (mm)".into(),
                series: primary,
                vlines: vlines.clone(),
                ..XyPanel::default()
            }),
            Panel::Xy(XyPanel {
                x_label: "t (s)".into(),
                y_label: "absorber xₐ (mm)".into(),
                series: absorber,
                vlines,
                ..XyPanel::default()
            }),
        ],
    })
}
