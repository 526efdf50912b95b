//! Draws a [`Figure`] with plotters to SVG and PNG in the style of [`super::style`].

use super::figure::{BarPanel, Figure, Format, HeatPanel, HistPanel, Panel, Series, XyPanel};
use super::scale::{clip, decimate, range, tick};
use super::style::{self, FONT, GUIDE, LABEL, LEGEND, LINE, TICK};
use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Writes `fig` in each format into `dir`, and its data as `<name>.data.csv`; returns the
/// files written.
pub fn render(fig: &Figure, dir: &Path, formats: &[Format]) -> anyhow::Result<Vec<PathBuf>> {
    style::init();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    for &f in formats {
        let path = dir.join(format!("{}.{}", fig.name, f.ext()));
        // drawn into a temporary file and renamed when complete: a figure that cannot be drawn
        // leaves no file behind
        let tmp = path.with_extension(format!("tmp.{}.{}", std::process::id(), f.ext()));
        let drawn = match f {
            Format::Svg => {
                let mut svg = String::new();
                {
                    let root = SVGBackend::with_string(&mut svg, fig.size).into_drawing_area();
                    draw(&root, fig).and_then(|()| root.present().map_err(err))?;
                }
                crate::output::write_file(&path, svg.as_bytes())
            }
            Format::Png => {
                let result = {
                    let root = BitMapBackend::new(&tmp, fig.size).into_drawing_area();
                    draw(&root, fig).and_then(|()| root.present().map_err(err))
                };
                // the bytes go through the one writer, which never replaces a special file
                result.and_then(|()| {
                    let bytes = std::fs::read(&tmp)
                        .with_context(|| format!("cannot write {}", path.display()))?;
                    std::fs::remove_file(&tmp).ok();
                    crate::output::write_file(&path, &bytes)
                })
            }
        };
        if let Err(e) = drawn {
            std::fs::remove_file(&tmp).ok();
            return Err(e);
        }
        written.push(path);
    }
    // the figure's data beside it, to re-plot it elsewhere
    let data = dir.join(super::data::file_name(fig));
    crate::output::write_file(&data, &super::data::to_csv(fig)?)?;
    written.push(data);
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

/// The legend at `position` (the emptiest corner, [`legend_corner`]; the upper right when the
/// panel left headroom for it).
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .label_font((FONT, LEGEND))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .position(position)
        .draw()
        .map_err(err)
}

/// The legend box's size in pixels: about 8.4 px per character of the longest label at the
/// legend's font size, 60 px of sample line, padding and gap, 20 px a row and 36 px of
/// padding and gap.
fn legend_size(labels: &[&str]) -> (f64, f64) {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    // with the gap plotters leaves between the box and the plot's corner
    (
        60.0 + 8.4 * chars as f64 * LEGEND as f64 / 15.0,
        36.0 + 20.0 * labels.len() as f64,
    )
}

/// The corner of the plot whose legend-sized box covers the fewest points of the curves
/// (segments sampled at 1/200 of the plot), preferring upper right, upper left, lower
/// right, lower left on ties; `None` if every corner covers data. Points are given in plot
/// fractions `(u, v)`, `v` upwards.
fn legend_corner(curves: &[Vec<(f64, f64)>], box_frac: (f64, f64)) -> Option<SeriesLabelPosition> {
    let (fw, fh) = box_frac;
    let corners = [
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - fw, 1.0),
            (1.0 - fh, 1.0),
        ),
        (SeriesLabelPosition::UpperLeft, (0.0, fw), (1.0 - fh, 1.0)),
        (SeriesLabelPosition::LowerRight, (1.0 - fw, 1.0), (0.0, fh)),
        (SeriesLabelPosition::LowerLeft, (0.0, fw), (0.0, fh)),
    ];
    if fw >= 0.95 || fh >= 0.95 {
        return None;
    }
    let mut hits = [0usize; 4];
    let mut hit = |u: f64, v: f64| {
        for (i, (_, (u0, u1), (v0, v1))) in corners.iter().enumerate() {
            if u >= *u0 && u <= *u1 && v >= *v0 && v <= *v1 {
                hits[i] += 1;
            }
        }
    };
    for c in curves {
        if let [(u, v)] = c.as_slice() {
            hit(*u, *v);
        }
        for w in c.windows(2) {
            let (a, b) = (w[0], w[1]);
            let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 200.0)
                .ceil()
                .clamp(1.0, 400.0) as usize;
            for k in 0..=steps {
                let f = k as f64 / steps as f64;
                hit(a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            }
        }
    }
    (0..4).find(|&i| hits[i] == 0).map(|i| corners[i].0.clone())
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
        range(xs).ok_or_else(|| anyhow!("no finite data to draw, or values beyond +-1e150"))?
    };
    let (y0, mut y1) =
        range(ys).ok_or_else(|| anyhow!("no finite data to draw, or values beyond +-1e150"))?;
    let (x0, x1, y0) = match p.view {
        Some(((a, b), (c, d))) => {
            y1 = d;
            (a, b, c)
        }
        None => (x0, x1, y0),
    };
    // the legend in the emptiest corner; if every corner covers data, headroom above the data
    // for it (its height as a fraction f of the plot's, then y1 += range f / (1 - f))
    let labels: Vec<&str> = p
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| s.label.as_str())
        .collect();
    let (w_px, h_px) = area.dim_in_pixel();
    let plot = (
        (w_px as f64 - 120.0).max(60.0),
        (h_px as f64 - 76.0).max(60.0),
    );
    let mut position = SeriesLabelPosition::UpperRight;
    if !labels.is_empty() {
        let (lw, lh) = legend_size(&labels);
        let fx = |x: f64| {
            if p.log_x {
                (x.ln() - x0.ln()) / (x1.ln() - x0.ln())
            } else {
                (x - x0) / (x1 - x0)
            }
        };
        let curves: Vec<Vec<(f64, f64)>> = p
            .series
            .iter()
            .map(|s| {
                decimate(&s.points, 2000)
                    .iter()
                    .map(|&(x, y)| (fx(x), (y - y0) / (y1 - y0)))
                    .collect()
            })
            .chain(
                p.markers
                    .iter()
                    .map(|m| vec![(fx(m.at.0), (m.at.1 - y0) / (y1 - y0))]),
            )
            // the guides' labels at the top of the plot are obstacles too
            .chain(p.vlines.iter().map(|(x, label)| {
                let u = fx(*x);
                let du = 8.4 * label.chars().count() as f64 / plot.0;
                vec![(u, 0.97), (u + du, 0.97)]
            }))
            .collect();
        match legend_corner(&curves, (lw / plot.0, lh / plot.1)) {
            Some(corner) => position = corner,
            None => {
                let f = ((20.0 + 19.0 * labels.len() as f64) / plot.1).min(0.6);
                y1 += (y1 - y0) * f / (1.0 - f);
            }
        }
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .margin_right(24)
        .x_label_area_size(52)
        .y_label_area_size(84);
    if p.log_x {
        let (bold, light) = crate::figures::scale::log_ticks(x0, x1);
        let mut chart = builder
            .build_cartesian_2d(
                (x0..x1)
                    .log_scale()
                    .with_key_points(bold)
                    .with_light_points(light),
                y0..y1,
            )
            .map_err(err)?;
        mesh_style(&mut chart, &p.x_label, &p.y_label)?;
        xy_contents(&mut chart, p, (y0, y1), position)
    } else {
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        mesh_style(&mut chart, &p.x_label, &p.y_label)?;
        xy_contents(&mut chart, p, (y0, y1), position)
    }
}

fn xy_contents<'a, DB: DrawingBackend + 'a, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    p: &XyPanel,
    (y0, y1): (f64, f64),
    position: SeriesLabelPosition,
) -> anyhow::Result<()>
where
    X: Ranged<ValueType = f64>,
    DB::ErrorType: 'static,
{
    let xr = chart.x_range();
    // guides first, so that the data's lines lie above them
    guides(chart, p, (y0, y1))?;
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
    // labels below and right of their points (away from the boundary a design sits on from
    // inside), each moved down until its box clears the ones placed before it
    let mut boxes: Vec<(i32, i32, i32, i32)> = Vec::new();
    for m in &p.markers {
        let (px, py) = chart.backend_coord(&m.at);
        let mut dy = 8;
        if !m.label.is_empty() {
            let w = (8.4 * m.label.chars().count() as f64) as i32;
            let overlaps = |y: i32, boxes: &[(i32, i32, i32, i32)]| {
                boxes.iter().any(|&(x0, y0, x1, y1)| {
                    px + 10 < x1 && px + 10 + w > x0 && y < y1 && y + 18 > y0
                })
            };
            // above the point where below would leave the plot (a root on the real axis)
            let bottom = chart.backend_coord(&(m.at.0, y0)).1;
            let step = if py + dy + 18 > bottom {
                dy = -26;
                -18
            } else {
                18
            };
            while overlaps(py + dy, &boxes) {
                dy += step;
            }
            boxes.push((px + 10, py + dy, px + 10 + w, py + dy + 18));
        }
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(m.at)
                    + Circle::new((0, 0), 5, BLACK.filled())
                    + Text::new(m.label.clone(), (10, dy), (FONT, LEGEND).into_font()),
            ))
            .map_err(err)?;
    }
    for ((x, y), text) in &p.notes {
        chart
            .draw_series(std::iter::once(Text::new(
                text.clone(),
                (*x, *y),
                (FONT, LEGEND).into_font(),
            )))
            .map_err(err)?;
    }
    if p.series.iter().any(|s| !s.label.is_empty()) {
        legend(chart, position)?;
    }
    Ok(())
}

/// The panel's vertical and horizontal guides with their labels.
fn guides<'a, DB: DrawingBackend + 'a, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    p: &XyPanel,
    (y0, y1): (f64, f64),
) -> anyhow::Result<()>
where
    X: Ranged<ValueType = f64>,
    DB::ErrorType: 'static,
{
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
    Ok(())
}

fn draw_bars<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &BarPanel) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let n = p.bars.len();
    let (y0, y1) = range(p.bars.iter().map(|b| b.1).chain([0.0]))
        .ok_or_else(|| anyhow!("no finite bar values, or values beyond +-1e150"))?;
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
    let (lo, hi) = range(v.iter().copied())
        .ok_or_else(|| anyhow!("no finite values, or values beyond +-1e150"))?;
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
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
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
    // the legend in a strip above the map, which its cells fill: outside the data
    let censored = p.cells.iter().any(|c| c.2 == f64::NEG_INFINITY) && !p.censored_label.is_empty();
    // a curve that runs wholly outside the map (w_hat above the frequencies mapped) has no
    // entry
    let (mx0, mx1) = (half(&xs, 0).0, half(&xs, xs.len() - 1).1);
    let (my0, my1) = (half(&ys, 0).0, half(&ys, ys.len() - 1).1);
    let ink = |s: &Series| {
        if p.coloured_curves {
            s.color.map_or(GUIDE, style::color)
        } else {
            BLACK
        }
    };
    let curve_labels: Vec<(&str, RGBColor)> = p
        .curves
        .iter()
        .filter(|s| {
            !s.label.is_empty()
                && s.points
                    .iter()
                    .any(|&(x, y)| x >= mx0 && x <= mx1 && y >= my0 && y <= my1)
        })
        .map(|s| (s.label.as_str(), ink(s)))
        .collect();
    let rows = curve_labels.len() + usize::from(censored);
    let (strip, area) = area.split_vertically(if rows > 0 { 12 + 22 * rows as i32 } else { 0 });
    let mut row = 0;
    let entry_y = |row: usize| 14 + 22 * row as i32;
    if censored {
        let y = entry_y(row);
        strip
            .draw(&Rectangle::new(
                [(96, y - 7), (118, y + 7)],
                RGBColor(190, 190, 190).filled(),
            ))
            .map_err(err)?;
        strip
            .draw(&Text::new(
                p.censored_label.clone(),
                (126, y - 9),
                (FONT, LEGEND).into_font(),
            ))
            .map_err(err)?;
        row += 1;
    }
    for (label, colour) in &curve_labels {
        let y = entry_y(row);
        strip
            .draw(&PathElement::new(
                vec![(96, y), (118, y)],
                colour.stroke_width(LINE + 1),
            ))
            .map_err(err)?;
        strip
            .draw(&Text::new(
                label.to_string(),
                (126, y - 9),
                (FONT, LEGEND).into_font(),
            ))
            .map_err(err)?;
        row += 1;
    }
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
    for s in &p.curves {
        chart
            .draw_series(LineSeries::new(
                s.points.clone(),
                ink(s).stroke_width(LINE + 1),
            ))
            .map_err(err)?;
    }
    for (at, text) in &p.notes {
        // white on the dark end of the colour map, black on the light end
        let under = p
            .cells
            .iter()
            .min_by(|a, b| {
                let d = |c: &(f64, f64, f64)| (c.0 - at.0).hypot(c.1 - at.1);
                d(a).total_cmp(&d(b))
            })
            .map_or(f64::NAN, |c| c.2);
        let shade = if under.is_finite() {
            colormap((under - zlo) / span)
        } else {
            WHITE
        };
        let light = 0.299 * shade.0 as f64 + 0.587 * shade.1 as f64 + 0.114 * shade.2 as f64;
        let ink = if light < 128.0 { WHITE } else { BLACK };
        let centred = TextStyle::from((FONT, LABEL).into_font())
            .color(&ink)
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(text.clone(), *at, centred)))
            .map_err(err)?;
    }
    // the colour bar
    // the bar beside the plot, its ticks and label on its far side (not between bar and plot)
    let mut cb = ChartBuilder::on(&bar)
        .margin(12)
        .margin_left(8)
        .x_label_area_size(52)
        .right_y_label_area_size(104)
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
            [(0.0, a), (1.0, b)],
            colormap((i as f64 + 0.5) / n as f64).filled(),
        )
    }))
    .map_err(err)?;
    Ok(())
}
