//! Bar panels.

use super::err;
use crate::figures::figure::BarPanel;
use crate::figures::scale::{range, tick};
use crate::figures::style::{self, FONT, LABEL, TICK};
use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(super) fn draw_bars<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &BarPanel,
) -> anyhow::Result<()>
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
