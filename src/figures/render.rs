//! A small figure model (stacked panels of lines, bars or heat maps) drawn with plotters to
//! SVG and PNG in the style of [`super::style`].

use super::style::{self, FONT, GUIDE, LABEL, LEGEND, LINE, TICK};
use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry (empty: none).
    pub label: String,
    /// Points in data units.
    pub points: Vec<(f64, f64)>,
    /// Colour index into [`style::COLORS`] (`None`: grey guide).
    pub color: Option<usize>,
    /// Dashed line.
    pub dashed: bool,
    /// Fill the polygon the points enclose (light).
    pub fill: bool,
}

impl Series {
    /// A solid line of colour `color`.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self {
            label: label.into(),
            points,
            color: Some(color),
            dashed: false,
            fill: false,
        }
    }
}

/// A labelled point.
#[derive(Debug, Clone)]
pub struct Marker {
    /// Its label, drawn beside it.
    pub label: String,
    /// Position.
    pub at: (f64, f64),
}

/// A line chart.
#[derive(Debug, Clone, Default)]
pub struct XyPanel {
    /// x axis label with unit.
    pub x_label: String,
    /// y axis label with unit.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Marked points.
    pub markers: Vec<Marker>,
    /// Vertical guides with a label (e.g. a switch-on time).
    pub vlines: Vec<(f64, String)>,
    /// Horizontal guides with a label.
    pub hlines: Vec<(f64, String)>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// The series whose points (with the markers) set the axes' ranges; others are clipped
    /// (empty: every series).
    pub range_from: Vec<usize>,
}

/// A bar chart over categories.
#[derive(Debug, Clone, Default)]
pub struct BarPanel {
    /// Category axis label.
    pub x_label: String,
    /// Value axis label.
    pub y_label: String,
    /// Categories and values.
    pub bars: Vec<(String, f64)>,
}

/// A histogram.
#[derive(Debug, Clone, Default)]
pub struct HistPanel {
    /// x axis label.
    pub x_label: String,
    /// The sample.
    pub values: Vec<f64>,
    /// Bins.
    pub bins: usize,
    /// A vertical guide (e.g. 0 growth).
    pub vline: Option<(f64, String)>,
}

/// A heat map on a regular grid with curves over it.
#[derive(Debug, Clone, Default)]
pub struct HeatPanel {
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Colour-bar label.
    pub z_label: String,
    /// Cells `(x, y, z)` on a regular grid (`z = NaN`: no value, drawn white; `z = -inf`:
    /// below the range computed, drawn grey).
    pub cells: Vec<(f64, f64, f64)>,
    /// Legend text for the grey cells.
    pub censored_label: String,
    /// Curves over the map.
    pub curves: Vec<Series>,
}

/// One panel.
#[derive(Debug, Clone)]
pub enum Panel {
    /// Lines.
    Xy(XyPanel),
    /// Bars.
    Bars(BarPanel),
    /// Histogram.
    Hist(HistPanel),
    /// Heat map.
    Heat(HeatPanel),
}

/// A figure: panels stacked vertically.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem.
    pub name: String,
    /// Size in pixels.
    pub size: (u32, u32),
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics.
    Png,
}

impl Format {
    /// The file extension.
    pub fn ext(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// A tick label: at most 4 significant digits, no trailing zeros, powers of ten written as
/// `×10ⁿ` outside `[1e-3, 1e5)`.
pub fn tick(v: &f64) -> String {
    let v = *v;
    // a tick at zero computed as a rounding residue
    let v = if v.abs() < 1e-12 { 0.0 } else { v };
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let mag = v.abs().log10().floor() as i32;
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (-3..5).contains(&mag) {
        let decimals = (3 - mag).max(0) as usize;
        let s = trim(format!("{v:.decimals$}"));
        if s == "-0" {
            "0".into()
        } else {
            s.replace('-', "−")
        }
    } else {
        const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
        let m = trim(format!("{:.3}", v / 10f64.powi(mag)));
        let e: String = mag
            .abs()
            .to_string()
            .chars()
            .map(|c| SUP[c.to_digit(10).unwrap_or(0) as usize])
            .collect();
        let sign = if mag < 0 { "⁻" } else { "" };
        format!("{m}×10{sign}{e}").replace('-', "−")
    }
}

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// At most `max` points that keep the curve's envelope: per bucket its first, minimum and
/// maximum points (so oscillations are not aliased away).
pub fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    // a broken line (NaN separators) is kept whole: buckets would join its pieces
    if points.len() <= max || max < 4 || points.iter().any(|p| !p.1.is_finite()) {
        return points.to_vec();
    }
    let buckets = max / 3;
    let size = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(max + 1);
    for chunk in points.chunks(size) {
        let lo = chunk
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("non-empty");
        let hi = chunk
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("non-empty");
        let mut three = [chunk[0], *lo, *hi];
        three.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.extend(three);
    }
    out.push(*points.last().expect("non-empty"));
    out.dedup_by(|a, b| a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits());
    out
}

/// Clips a polyline to the rectangle `[x0, x1] x [y0, y1]` (Liang-Barsky per segment): the
/// pieces inside, so no point outside is drawn on the border.
pub fn clip(
    points: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        // a non-finite point breaks the line
        if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if current.is_empty() {
            current.push(pa);
        }
        current.push(pb);
        if !inside(b) {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    if points.len() == 1 && inside(points[0]) {
        pieces.push(points.to_vec());
    }
    // a segment that only touches a corner leaves a piece of no length
    pieces.retain(|p| p.len() == 1 || p.iter().any(|q| q != &p[0]));
    pieces
}

/// A range covering `values` with 4 % padding (a unit range around a single value).
fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    Some((lo - pad, hi + pad))
}

/// Writes `fig` in each format into `dir`; returns the files written.
pub fn render(fig: &Figure, dir: &Path, formats: &[Format]) -> anyhow::Result<Vec<PathBuf>> {
    style::init();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    for &f in formats {
        let path = dir.join(format!("{}.{}", fig.name, f.ext()));
        match f {
            Format::Svg => {
                let root = SVGBackend::new(&path, fig.size).into_drawing_area();
                draw(&root, fig)?;
                root.present().map_err(err)?;
            }
            Format::Png => {
                let root = BitMapBackend::new(&path, fig.size).into_drawing_area();
                draw(&root, fig)?;
                root.present().map_err(err)?;
            }
        }
        written.push(path);
    }
    Ok(written)
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((fig.panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        match panel {
            Panel::Xy(p) => draw_xy(area, p)?,
            Panel::Bars(p) => draw_bars(area, p)?,
            Panel::Hist(p) => draw_hist(area, p)?,
            Panel::Heat(p) => draw_heat(area, p)?,
        }
    }
    Ok(())
}

fn mesh_style<'a, DB: DrawingBackend + 'a, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    x_label: &str,
    y_label: &str,
) -> anyhow::Result<()>
where
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    DB::ErrorType: 'static,
{
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(7)
        .y_labels(6)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)
}

/// The legend, in the upper right (panels leave headroom for it).
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .label_font((FONT, LEGEND))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)
}

fn shape(s: &Series) -> ShapeStyle {
    let c = s.color.map_or(GUIDE, style::color);
    c.stroke_width(LINE)
}

fn draw_xy<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &XyPanel) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let ranged: Vec<&Series> = p
        .series
        .iter()
        .enumerate()
        .filter(|(i, _)| p.range_from.is_empty() || p.range_from.contains(i))
        .map(|(_, s)| s)
        .collect();
    let xs = ranged
        .iter()
        .flat_map(|s| s.points.iter().map(|q| q.0))
        .chain(p.markers.iter().map(|m| m.at.0))
        .chain(p.vlines.iter().map(|v| v.0));
    let ys = ranged
        .iter()
        .flat_map(|s| s.points.iter().map(|q| q.1))
        .chain(p.markers.iter().map(|m| m.at.1))
        .chain(p.hlines.iter().map(|h| h.0));
    let (x0, x1) = if p.log_x {
        let (lo, hi) = xs
            .filter(|v| *v > 0.0)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            return Err(anyhow!("nothing to draw on a logarithmic axis"));
        }
        (lo / 1.1, hi * 1.1)
    } else {
        range(xs).ok_or_else(|| anyhow!("no finite data to draw"))?
    };
    let (y0, mut y1) = range(ys).ok_or_else(|| anyhow!("no finite data to draw"))?;
    // headroom above the data for the legend, so that it hides none of it: the legend's
    // height (about 19 px a row) as a fraction f of the plot's, then y1 += range f / (1 - f)
    let entries = p.series.iter().filter(|s| !s.label.is_empty()).count();
    if entries > 0 {
        let plot = (area.dim_in_pixel().1 as f64 - 76.0).max(60.0);
        let f = ((20.0 + 19.0 * entries as f64) / plot).min(0.6);
        y1 += (y1 - y0) * f / (1.0 - f);
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .margin_right(24)
        .x_label_area_size(52)
        .y_label_area_size(84);
    if p.log_x {
        let mut chart = builder
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(err)?;
        mesh_style(&mut chart, &p.x_label, &p.y_label)?;
        xy_contents(&mut chart, p, (y0, y1))
    } else {
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        mesh_style(&mut chart, &p.x_label, &p.y_label)?;
        xy_contents(&mut chart, p, (y0, y1))
    }
}

fn xy_contents<'a, DB: DrawingBackend + 'a, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    p: &XyPanel,
    (y0, y1): (f64, f64),
) -> anyhow::Result<()>
where
    X: Ranged<ValueType = f64>,
    DB::ErrorType: 'static,
{
    let xr = chart.x_range();
    for s in &p.series {
        let pts = decimate(&s.points, 4000);
        let st = shape(s);
        if s.fill {
            let c = s.color.map_or(GUIDE, style::color);
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts.clone(),
                    c.mix(0.15).filled(),
                )))
                .map_err(err)?;
        }
        for (k, piece) in clip(&pts, (xr.start, xr.end), (y0, y1))
            .into_iter()
            .enumerate()
        {
            let anno = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(piece, 8, 5, st))
                    .map_err(err)?
            } else {
                chart.draw_series(LineSeries::new(piece, st)).map_err(err)?
            };
            if k == 0 && !s.label.is_empty() {
                // the legend entry goes with the first visible piece, dashed like its line
                let a = anno.label(s.label.clone());
                if s.dashed {
                    a.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (8, 0)], st)
                            + PathElement::new(vec![(13, 0), (22, 0)], st)
                    });
                } else {
                    a.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], st));
                }
            }
        }
    }
    for (x, label) in &p.vlines {
        let st = GUIDE.stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(vec![(*x, y0), (*x, y1)], 6, 4, st))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*x, y1),
                (FONT, LEGEND).into_font().color(&GUIDE),
            )))
            .map_err(err)?;
    }
    for (y, label) in &p.hlines {
        let (xa, xb) = {
            let r = chart.x_range();
            (r.start, r.end)
        };
        let st = GUIDE.stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(vec![(xa, *y), (xb, *y)], 6, 4, st))
            .map_err(err)?;
        if !label.is_empty() {
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (xa, *y),
                    (FONT, LEGEND).into_font().color(&GUIDE),
                )))
                .map_err(err)?;
        }
    }
    for (i, m) in p.markers.iter().enumerate() {
        // labels stacked below their points, so that close markers stay readable
        let label = m.label.clone();
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(m.at)
                    + Circle::new((0, 0), 5, BLACK.filled())
                    + Text::new(label, (10, -26 - 18 * i as i32), (FONT, LEGEND).into_font()),
            ))
            .map_err(err)?;
    }
    if p.series.iter().any(|s| !s.label.is_empty()) {
        legend(chart)?;
    }
    Ok(())
}

fn draw_bars<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &BarPanel) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let n = p.bars.len();
    let (y0, y1) = range(p.bars.iter().map(|b| b.1).chain([0.0]))
        .ok_or_else(|| anyhow!("no finite bar values"))?;
    let labels: Vec<String> = p.bars.iter().map(|b| b.0.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(24)
        .x_label_area_size(52)
        .y_label_area_size(84)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), y0..y1)
        .map_err(err)?;
    let fmt = |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-9 && i >= 0.0 && (i as usize) < labels.len() {
            labels[i as usize].clone()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .disable_x_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_labels(n + 1)
        .x_label_formatter(&fmt)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)?;
    chart
        .draw_series(p.bars.iter().enumerate().map(|(i, (_, v))| {
            let c = style::color(if *v >= 0.0 { 1 } else { 0 });
            Rectangle::new([(i as f64 - 0.35, 0.0), (i as f64 + 0.35, *v)], c.filled())
        }))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            vec![(-0.5, 0.0), (n as f64 - 0.5, 0.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
    Ok(())
}

fn draw_hist<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &HistPanel) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let v: Vec<f64> = p.values.iter().copied().filter(|x| x.is_finite()).collect();
    let (lo, hi) = range(v.iter().copied()).ok_or_else(|| anyhow!("no finite values"))?;
    let bins = p.bins.max(1);
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for x in &v {
        let i = (((x - lo) / width) as usize).min(bins - 1);
        counts[i] += 1;
    }
    let total = v.len().max(1) as f64;
    let density: Vec<f64> = counts.iter().map(|&c| c as f64 / (total * width)).collect();
    // headroom for the legend of the guide line
    let top =
        density.iter().fold(0.0f64, |a, &b| a.max(b)) * if p.vline.is_some() { 1.35 } else { 1.08 };
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(24)
        .x_label_area_size(52)
        .y_label_area_size(84)
        .build_cartesian_2d(lo..hi, 0.0..top.max(f64::MIN_POSITIVE))
        .map_err(err)?;
    mesh_style(&mut chart, &p.x_label, "probability density")?;
    chart
        .draw_series(density.iter().enumerate().map(|(i, &d)| {
            let a = lo + i as f64 * width;
            Rectangle::new(
                [(a, 0.0), (a + width, d)],
                style::color(0).mix(0.75).filled(),
            )
        }))
        .map_err(err)?;
    if let Some((x, label)) = &p.vline {
        chart
            .draw_series(LineSeries::new(
                vec![(*x, 0.0), (*x, top)],
                style::color(1).stroke_width(LINE),
            ))
            .map_err(err)?
            .label(label.clone())
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 22, y)],
                    style::color(1).stroke_width(LINE),
                )
            });
        legend(&mut chart)?;
    }
    Ok(())
}

/// A sequential colour map (viridis-like, 5 stops), `t` in `[0, 1]`.
fn colormap(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn steps(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1e-300));
    v
}

fn draw_heat<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &HeatPanel) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let xs = steps(p.cells.iter().map(|c| c.0).collect());
    let ys = steps(p.cells.iter().map(|c| c.1).collect());
    if xs.len() < 2 || ys.len() < 2 {
        return Err(anyhow!("a heat map needs at least 2 x 2 cells"));
    }
    let half = |v: &[f64], i: usize| -> (f64, f64) {
        let lo = if i == 0 {
            v[0] - 0.5 * (v[1] - v[0])
        } else {
            0.5 * (v[i - 1] + v[i])
        };
        let n = v.len();
        let hi = if i == n - 1 {
            v[n - 1] + 0.5 * (v[n - 1] - v[n - 2])
        } else {
            0.5 * (v[i] + v[i + 1])
        };
        (lo, hi)
    };
    // the colour range: 2nd to 98th percentile, so a few extreme cells do not flatten the map
    let mut zs: Vec<f64> = p
        .cells
        .iter()
        .map(|c| c.2)
        .filter(|z| z.is_finite())
        .collect();
    if zs.is_empty() {
        return Err(anyhow!("no finite values for the heat map"));
    }
    zs.sort_by(f64::total_cmp);
    let q = |f: f64| zs[((f * (zs.len() - 1) as f64).round() as usize).min(zs.len() - 1)];
    let (zlo, zhi) = (q(0.02), q(0.98));
    let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 150);
    let (x0, x1) = (half(&xs, 0).0, half(&xs, xs.len() - 1).1);
    let (y0, y1) = (half(&ys, 0).0, half(&ys, ys.len() - 1).1);
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(52)
        .y_label_area_size(84)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .disable_mesh()
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)?;
    let span = (zhi - zlo).max(f64::MIN_POSITIVE);
    let index = |v: &[f64], x: f64| v.partition_point(|&a| a < x - 1e-12 * x.abs().max(1e-300));
    chart
        .draw_series(p.cells.iter().filter(|c| !c.2.is_nan()).map(|&(x, y, z)| {
            let (xa, xb) = half(&xs, index(&xs, x).min(xs.len() - 1));
            let (ya, yb) = half(&ys, index(&ys, y).min(ys.len() - 1));
            let c = if z.is_finite() {
                colormap((z - zlo) / span)
            } else {
                RGBColor(190, 190, 190)
            };
            Rectangle::new([(xa, ya), (xb, yb)], c.filled())
        }))
        .map_err(err)?;
    if p.cells.iter().any(|c| c.2 == f64::NEG_INFINITY) && !p.censored_label.is_empty() {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(err)?
            .label(p.censored_label.clone())
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 6), (x + 22, y + 6)],
                    RGBColor(190, 190, 190).filled(),
                )
            });
    }
    for s in &p.curves {
        let st = BLACK.stroke_width(LINE + 1);
        let anno = chart
            .draw_series(LineSeries::new(s.points.clone(), st))
            .map_err(err)?;
        if !s.label.is_empty() {
            anno.label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], st));
        }
    }
    if p.curves.iter().any(|s| !s.label.is_empty()) {
        legend(&mut chart)?;
    }
    // the colour bar
    let mut cb = ChartBuilder::on(&bar)
        .margin(12)
        .margin_left(4)
        .x_label_area_size(52)
        .y_label_area_size(104)
        .build_cartesian_2d(0.0..1.0, zlo..zhi.max(zlo + span))
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(p.z_label.as_str())
        .y_label_formatter(&tick)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, TICK))
        .draw()
        .map_err(err)?;
    let n = 64;
    cb.draw_series((0..n).map(|i| {
        let a = zlo + span * i as f64 / n as f64;
        let b = zlo + span * (i + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, a), (0.35, b)],
            colormap((i as f64 + 0.5) / n as f64).filled(),
        )
    }))
    .map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_cuts_lines_at_the_frame_and_drops_what_is_outside() {
        // in, out through the right edge, back in through the top, NaN break, in
        let pts = [
            (0.5, 0.5),
            (1.5, 0.5),
            (0.5, 1.5),
            (0.5, 0.5),
            (f64::NAN, f64::NAN),
            (0.2, 0.2),
            (0.3, 0.3),
        ];
        let pieces = clip(&pts, (0.0, 1.0), (0.0, 1.0));
        assert_eq!(pieces.len(), 3, "{pieces:?}");
        assert_eq!(pieces[0], vec![(0.5, 0.5), (1.0, 0.5)]);
        // the second piece enters at the top edge and ends at the last point inside
        assert!((pieces[1][0].1 - 1.0).abs() < 1e-15 && pieces[1].last() == Some(&(0.5, 0.5)));
        assert_eq!(pieces[2], vec![(0.2, 0.2), (0.3, 0.3)]);
        for p in pieces.iter().flatten() {
            assert!((0.0..=1.0).contains(&p.0) && (0.0..=1.0).contains(&p.1));
        }
        // a segment wholly outside leaves nothing
        assert!(clip(&[(2.0, 2.0), (3.0, 3.0)], (0.0, 1.0), (0.0, 1.0)).is_empty());
    }

    #[test]
    fn ticks_are_short_and_round() {
        assert_eq!(tick(&0.5), "0.5");
        assert_eq!(tick(&160.0), "160");
        assert_eq!(tick(&-0.02), "−0.02");
        assert_eq!(tick(&-5.551e-17), "0");
        assert_eq!(tick(&500000.0), "5×10⁵");
        assert_eq!(tick(&2.5e-6), "2.5×10⁻⁶");
    }
}
