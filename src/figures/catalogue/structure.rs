//! Structures: the DR's frequency and time responses on a multi-DOF structure.

use super::zip;
use crate::figures::figure::{Figure, Panel, Series, XyPanel};
use crate::figures::{Table, style};
use anyhow::{Context, anyhow};
use std::path::Path;

/// The band `[min, max]` of `x` over `buckets` equal pieces of `t`, as one closed polygon (the
/// upper edge forward, the lower back).
fn envelope(t: &[f64], x: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let per = t.len().div_ceil(buckets).max(1);
    let pieces: Vec<(f64, f64, f64)> = t
        .chunks(per)
        .zip(x.chunks(per))
        .map(|(tc, xc)| {
            let lo = xc.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = xc.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (0.5 * (tc[0] + tc[tc.len() - 1]), lo, hi)
        })
        .collect();
    let mut out: Vec<(f64, f64)> = pieces.iter().map(|&(t, _, hi)| (t, hi)).collect();
    out.extend(pieces.iter().rev().map(|&(t, lo, _)| (t, lo)));
    out
}

/// The figures of a structure study (`drtk design --structure --out DIR`): the frequency
/// responses of the target and the DR's host (or the sensed coordinate), passive against DR,
/// and their time responses with the switch-on marked.
pub fn structure_figures(dir: &Path) -> anyhow::Result<Vec<Figure>> {
    let json = dir.join("structure.json");
    let (fr, tr) = (
        dir.join("structure_response.csv"),
        dir.join("structure_time.csv"),
    );
    if !json.exists() || !fr.exists() || !tr.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(&json)
        .with_context(|| format!("cannot read {}", json.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", json.display()))?;
    let index = |key: &str| v[key].as_u64().map(|x| x as usize);
    let target = index("target").ok_or_else(|| anyhow!("{}: no target", json.display()))?;
    let w = v["w"].as_f64().unwrap_or(f64::NAN);
    let f = Table::read(&fr)?;
    let n = (0..)
        .take_while(|i| f.has(&[&format!("passive_q{i}")]))
        .count();
    // the host of a chain's DR; else the last coordinate (a matrices file's DR is its own)
    let host = index("host").unwrap_or(n.saturating_sub(1));
    let freq = f.col("w")?;
    let db = |v: Vec<f64>| -> Vec<f64> {
        v.into_iter()
            .map(|x| 20.0 * x.max(1e-300).log10())
            .collect()
    };
    let panel = |i: usize, what: &str| -> anyhow::Result<Panel> {
        let passive = Series::line(
            "passive",
            zip(&freq, &db(f.col(&format!("passive_q{i}"))?)),
            0,
        );
        let dr = Series::line("with DR", zip(&freq, &db(f.col(&format!("dr_q{i}"))?)), 1);
        Ok(Panel::Xy(XyPanel {
            x_label: "ω (rad/s)".into(),
            y_label: format!("{what} q{i} (dB re 1 m)"),
            series: vec![passive, dr],
            vlines: vec![(w, format!(" ω = {w}"))],
            // the DR's notch at the target is exactly zero: the passive curve sets the range
            range_from: vec![0],
            ..XyPanel::default()
        }))
    };
    let response = Figure {
        name: "structure_response".into(),
        size: (style::ONE_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
        panels: vec![panel(target, "target")?, panel(host, "host")?],
    };
    let t = Table::read(&tr)?;
    let time = t.col("t")?;
    let t_on = v["time_response"]["t_on"].as_f64();
    let mm = |v: Vec<f64>| v.into_iter().map(|x| 1e3 * x).collect::<Vec<_>>();
    let vlines: Vec<(f64, String)> = t_on
        .map(|s| (s, " DR on".to_string()))
        .into_iter()
        .collect();
    // hundreds of periods are a band, not a line: drawn as a line their turns spike past the
    // amplitude (miter joins); the band between each bucket's extremes is what the eye reads
    let periods = time.last().copied().unwrap_or(0.0) * w / (2.0 * std::f64::consts::PI);
    let trace = |x: Vec<f64>| -> Series {
        if periods > 40.0 && time.len() > 2000 {
            // buckets of two periods each: every bucket holds both extremes
            let buckets = ((periods / 2.0) as usize).clamp(20, 800);
            let mut s = Series::line("", envelope(&time, &x, buckets), 1);
            s.fill = true;
            s
        } else {
            Series::line("", zip(&time, &x), 1)
        }
    };
    let time_panel = |i: usize, what: &str| -> anyhow::Result<Panel> {
        Ok(Panel::Xy(XyPanel {
            x_label: "t (s)".into(),
            y_label: format!("{what} q{i} (mm)"),
            series: vec![trace(mm(t.col(&format!("q{i}"))?))],
            vlines: vlines.clone(),
            ..XyPanel::default()
        }))
    };
    let time = Figure {
        name: "structure_time".into(),
        size: (style::TWO_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
        panels: vec![time_panel(target, "target")?, time_panel(host, "host")?],
    };
    Ok(vec![response, time])
}
