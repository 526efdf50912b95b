//! Heat panels: a raster of cells under a colour map, with curves and labels over it.

use super::err;
use crate::figures::figure::{HeatPanel, Series};
use crate::figures::scale::tick;
use crate::figures::style::{self, FONT, GUIDE, LABEL, LEGEND, LINE, TICK};
use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

pub(super) fn draw_heat<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &HeatPanel,
) -> anyhow::Result<()>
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
