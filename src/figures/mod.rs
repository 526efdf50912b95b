//! Figures from saved results: every figure is built from files the other commands and sweeps
//! write (CSV, JSON), never from a new computation.
//!
//! | figure                     | from                                                    |
//! |----------------------------|---------------------------------------------------------|
//! | `gamma`                    | `gamma.csv` (`drtk boundary --csv`, `drtk paper`), `design.json` for the designs |
//! | `experiment1`              | `experiment1_wd<wd>.csv` (`drtk paper`, `drtk simulate`) |
//! | `experiment2_w<w>`         | `experiment2_w<w>_{primary_alone,passive,dr}.csv`        |
//! | `sensitivity`              | `sensitivity.csv` (`drtk sensitivity --out`)             |
//! | `monte_carlo`              | `monte_carlo.csv`                                        |
//! | `sampled`                  | `sampled.csv`                                            |
//! | `admissible_<stem>`        | an admissible map: `drtk map` CSV or a sweep's `results.csv` |
//! | `frf`                      | `frf.csv` (`drtk identify --out`)                        |
//! | `root_map`                 | `zero_levels.csv` and `roots.json` (`drtk roots --out`)   |

pub mod data;
pub mod figure;
pub mod render;
pub mod scale;
pub mod style;
mod table;

pub use table::Table;

use analysis::record::Verdict;
use anyhow::{Context, anyhow, bail};
use figure::{BarPanel, Figure, HeatPanel, HistPanel, Marker, Panel, Series, XyPanel};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn zip(a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .collect()
}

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

/// Sensitivity bars: growth rate and frequency shift per +1 % of each parameter.
pub fn sensitivity(csv: &Path) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let names = t.text("parameter")?;
    let g = t.col("d_re_per_percent")?;
    let f = t.col("d_im_per_percent")?;
    let bars = |v: &[f64]| names.iter().cloned().zip(v.iter().copied()).collect();
    Ok(Figure {
        name: "sensitivity".into(),
        size: (style::ONE_COLUMN.0, 2 * style::PANEL_HEIGHT + 40),
        panels: vec![
            Panel::Bars(BarPanel {
                x_label: "parameter in error (+1 %)".into(),
                y_label: "growth rate (1/s)".into(),
                bars: bars(&g),
            }),
            Panel::Bars(BarPanel {
                x_label: "parameter in error (+1 %)".into(),
                y_label: "frequency shift (rad/s)".into(),
                bars: bars(&f),
            }),
        ],
    })
}

/// Monte Carlo histograms: growth rate, and residual amplitude where present.
pub fn monte_carlo(csv: &Path) -> anyhow::Result<Figure> {
    let t = Table::read(csv)?;
    let mut panels = vec![Panel::Hist(HistPanel {
        x_label: "growth rate Re s* (1/s)".into(),
        values: t.col("growth_rate")?,
        bins: 40,
        vline: Some((0.0, "sustained (Re s* = 0)".into())),
    })];
    if t.has(&["residual_amplitude"]) {
        let a: Vec<f64> = t
            .col("residual_amplitude")?
            .iter()
            .map(|v| 1e3 * v)
            .collect();
        if a.iter().any(|v| v.is_finite()) {
            panels.push(Panel::Hist(HistPanel {
                x_label: "primary residual amplitude (mm)".into(),
                values: a,
                bins: 40,
                vline: None,
            }));
        }
    }
    let n = panels.len() as u32;
    Ok(Figure {
        name: "monte_carlo".into(),
        size: (style::ONE_COLUMN.0, n * style::PANEL_HEIGHT + 40),
        panels,
    })
}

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

/// Admissible-space heat maps of the decay margin over (h, wd) at the zeta_bar nearest 0.5 and
/// over (zeta_bar, wd) at the median h, with the Theorem-1 end frequency w_hat drawn over them.
pub fn admissible(csv: &Path, stem: &str) -> anyhow::Result<Vec<Figure>> {
    let t = Table::read(csv)?;
    let (h, z, wd) = (t.col("h")?, t.col("zeta_bar")?, t.col("wd")?);
    let dm = t.col("decay_margin")?;
    let rhp = t.col("rhp_count")?;
    let w_hat = t.col("w_hat")?;
    let floor = t.col("floor")?;
    // the root finder's status, `status` in drtk map's CSV and in a sweep's records alike
    let status = t.statuses("status")?;
    // unstable or undesignable points have no decay margin to show (white); a point with no
    // other root above its certified floor has a margin below it (grey)
    let z_of = |i: usize| {
        if rhp[i] > 0.0 || status[i].is(Verdict::Invalid) {
            f64::NAN
        } else if dm[i].is_finite() {
            dm[i]
        } else if floor[i].is_finite() {
            f64::NEG_INFINITY
        } else {
            f64::NAN
        }
    };
    let nearest = |v: &[f64], target: f64| {
        v.iter()
            .copied()
            .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
            .unwrap_or(f64::NAN)
    };
    let distinct = |idx: &[usize], v: &[f64]| {
        let mut u: Vec<f64> = idx.iter().map(|&i| v[i]).collect();
        u.sort_by(f64::total_cmp);
        u.dedup_by(|a, b| a.to_bits() == b.to_bits());
        u
    };
    // one slice: the points `pick`, plotted over (x(i), wd) with w_hat against x drawn over it
    let slice =
        |pick: &[usize], x: &dyn Fn(usize) -> f64, name: String, x_label: String, curve: &str| {
            if distinct(pick, &wd).len() < 2 || {
                let xs: Vec<f64> = pick.iter().map(|&i| x(i)).collect();
                distinct(&(0..xs.len()).collect::<Vec<_>>(), &xs).len() < 2
            } {
                return None;
            }
            let cells = pick.iter().map(|&i| (x(i), wd[i], z_of(i))).collect();
            let mut line: Vec<(f64, f64)> = pick
                .iter()
                .filter(|&&i| w_hat[i].is_finite())
                .map(|&i| (x(i), w_hat[i]))
                .collect();
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            line.dedup_by(|a, b| a.0.to_bits() == b.0.to_bits());
            let wd_max = distinct(pick, &wd).last().copied().unwrap_or(f64::INFINITY);
            line.retain(|p| p.1 <= wd_max);
            Some(Figure {
                name,
                size: style::ONE_COLUMN,
                panels: vec![Panel::Heat(HeatPanel {
                    x_label,
                    y_label: "ωd (rad/s)".into(),
                    z_label: "decay margin (1/s)".into(),
                    cells,
                    censored_label: "margin below the search floor".into(),
                    curves: vec![Series::line(curve, line, 0)],
                    notes: Vec::new(),
                    coloured_curves: false,
                })],
            })
        };
    let z0 = nearest(&z, 0.5);
    let at_z0: Vec<usize> = (0..h.len())
        .filter(|&i| z[i].to_bits() == z0.to_bits())
        .collect();
    let hs = distinct(&(0..h.len()).collect::<Vec<_>>(), &h);
    let h0 = hs[hs.len() / 2];
    let at_h0: Vec<usize> = (0..h.len())
        .filter(|&i| h[i].to_bits() == h0.to_bits())
        .collect();
    let figs: Vec<Figure> = [
        slice(
            &at_z0,
            &|i| h[i] * 1e3,
            format!("admissible_{stem}_h_wd"),
            format!("delay h (ms), ζ̄ = {}", scale::tick(&z0)),
            "ω̂(h), Theorem 1",
        ),
        slice(
            &at_h0,
            &|i| z[i],
            format!("admissible_{stem}_zeta_wd"),
            format!("ζ̄, h = {} ms", scale::tick(&(h0 * 1e3))),
            "ω̂(ζ̄), Theorem 1",
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut figs = figs;
    // the same (h, wd) slice as the sampled controller implements it (drtk map --sampled)
    if t.has(&["sampled_growth_rate", "compensable", "sampled_status"])
        && distinct(&at_z0, &h).len() >= 2
        && distinct(&at_z0, &wd).len() >= 2
    {
        let growth = t.col("sampled_growth_rate")?;
        let compensable = t.text("compensable")?;
        let sampled_status = t.statuses("sampled_status")?;
        let cells = at_z0
            .iter()
            .map(|&i| {
                let z = if !sampled_status[i].is(Verdict::Ok) {
                    f64::NAN
                } else if compensable[i] != "true" {
                    f64::NEG_INFINITY
                } else {
                    growth[i]
                };
                (h[i] * 1e3, wd[i], z)
            })
            .collect();
        figs.push(Figure {
            name: format!("admissible_{stem}_h_wd_sampled"),
            size: style::ONE_COLUMN,
            panels: vec![Panel::Heat(HeatPanel {
                x_label: format!("delay h (ms), ζ̄ = {}", scale::tick(&z0)),
                y_label: "ωd (rad/s)".into(),
                z_label: "sampled pair's growth, nominal gains (1/s)".into(),
                cells,
                censored_label: "not compensable".into(),
                curves: Vec::new(),
                notes: Vec::new(),
                coloured_curves: false,
            })],
        });
    }
    if figs.is_empty() {
        bail!(
            "{}: an admissible map needs at least two values of h or zeta_bar and of wd",
            csv.display()
        );
    }
    Ok(figs)
}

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

/// A root map as QPmR draws it: the zero-level curves of Re q and Im q, the roots (the
/// designed pair highlighted) and the decay margin.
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

/// The paper's figures from a directory `drtk paper` wrote (gamma, experiments 1 and 2).
pub fn paper_figures(dir: &Path) -> anyhow::Result<Vec<Figure>> {
    let design = dir.join("design.json");
    let design = design.exists().then_some(design);
    let settings: Option<serde_json::Value> = design
        .as_ref()
        .and_then(|p| std::fs::read_to_string(p).ok())
        .and_then(|t| serde_json::from_str(&t).ok());
    let switch = |key: &str| {
        settings
            .as_ref()
            .and_then(|v| v["experiment"][key]["switch_on"].as_f64())
    };
    let mut figs = Vec::new();
    if dir.join("gamma.csv").exists() {
        figs.push(gamma(&dir.join("gamma.csv"), design.as_deref())?);
    }
    let mut exp1 = Vec::new();
    let mut exp2 = Vec::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in &entries {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if let Some(wd) = name
            .strip_prefix("experiment1_wd")
            .and_then(|s| s.strip_suffix(".csv"))
            .filter(|s| s.parse::<f64>().is_ok())
        {
            exp1.push((wd.to_string(), p.clone()));
        }
        if let Some(w) = name
            .strip_prefix("experiment2_w")
            .and_then(|s| s.strip_suffix("_dr.csv"))
            .filter(|s| s.parse::<f64>().is_ok())
        {
            exp2.push(w.to_string());
        }
    }
    if !exp1.is_empty() {
        figs.extend(experiment1(&exp1, switch("sdof"))?);
    }
    for w in exp2 {
        let f = |kind: &str| dir.join(format!("experiment2_w{w}_{kind}.csv"));
        let alone = f("primary_alone");
        figs.push(experiment2(
            &w,
            alone.exists().then_some(alone.as_path()),
            &f("passive"),
            &f("dr"),
            switch("absorber"),
        )?);
    }
    Ok(figs)
}

/// Every figure that the files under `from` allow, each with the directory (relative to
/// `from`) it belongs in.
pub fn discover(from: &Path) -> anyhow::Result<Vec<(PathBuf, Figure)>> {
    let mut dirs = vec![from.to_path_buf()];
    let mut out = Vec::new();
    while let Some(dir) = dirs.pop() {
        let rel = dir
            .strip_prefix(from)
            .unwrap_or(Path::new(""))
            .to_path_buf();
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .with_context(|| format!("cannot read {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        for p in &entries {
            if p.is_dir() {
                // chunks of unmerged sweeps and the bench's scratch are not results
                let skip = p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                    matches!(n, "chunks" | "shards" | "slurm" | "bench-venv" | "figures")
                });
                if !skip {
                    dirs.push(p.clone());
                }
            }
        }
        for f in paper_figures(&dir)?
            .into_iter()
            .chain(structure_figures(&dir)?)
        {
            out.push((rel.clone(), f));
        }
        for p in entries
            .iter()
            // a figure's own data (`<name>.data.csv`) is not a result
            .filter(|p| {
                p.extension().is_some_and(|x| x == "csv")
                    && !p.to_string_lossy().ends_with(".data.csv")
            })
        {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let stem = p.file_stem().and_then(|n| n.to_str()).unwrap_or("map");
            match name {
                "sensitivity.csv" => out.push((rel.clone(), sensitivity(p)?)),
                "monte_carlo.csv" => out.push((rel.clone(), monte_carlo(p)?)),
                "sampled.csv" => out.push((rel.clone(), sampled(p)?)),
                "frf.csv" => out.push((rel.clone(), frf(p)?)),
                "chart_cells.csv" => out.push((rel.clone(), stability_chart(&dir)?)),
                "history.csv" if dir.join("spectrum.csv").is_file() => {
                    out.push((rel.clone(), optimisation(p, &dir.join("spectrum.csv"))?))
                }
                "zero_levels.csv" => {
                    out.push((rel.clone(), root_map(p, &p.with_file_name("roots.json"))?))
                }
                _ => {
                    // an admissible map (drtk map, or a merged admissible sweep) by its columns
                    let header = csv::Reader::from_path(p)
                        .ok()
                        .and_then(|mut r| r.headers().ok().cloned());
                    let is_map = header.is_some_and(|h| {
                        ["h", "zeta_bar", "wd", "decay_margin", "rhp_count", "w_hat"]
                            .iter()
                            .all(|c| h.iter().any(|n| n == *c))
                    });
                    if is_map {
                        for f in admissible(p, stem)? {
                            out.push((rel.clone(), f));
                        }
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| (&a.0, &a.1.name).cmp(&(&b.0, &b.1.name)));
    Ok(out)
}
