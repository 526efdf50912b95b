//! Line and scatter panels: curves, markers, guides, the legend in the emptiest corner.

use super::{err, legend, mesh_style};
use crate::figures::figure::{Series, XyPanel};
use crate::figures::scale::{clip, decimate, range};
use crate::figures::style::{self, FONT, GUIDE, LEGEND, LINE};
use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::prelude::*;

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

pub(super) fn draw_xy<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &XyPanel,
) -> anyhow::Result<()>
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
