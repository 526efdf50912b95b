//! Histogram panels with their density curves.

use super::{err, legend, mesh_style};
use crate::figures::figure::HistPanel;
use crate::figures::scale::range;
use crate::figures::style::{self, LINE};
use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(super) fn draw_hist<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &HistPanel,
) -> anyhow::Result<()>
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
