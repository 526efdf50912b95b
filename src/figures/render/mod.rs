//! Draws a [`Figure`] with plotters to SVG and PNG in the style of [`super::style`], one file
//! per plot kind (`xy`, `bars`, `hist`, `heat`) beside the frame, axes and legend they share.

mod bars;
mod heat;
mod hist;
mod xy;

use super::figure::{Figure, Format, Panel};
use super::scale::tick;
use super::style::{self, FONT, LABEL, LEGEND, TICK};
use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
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
            Panel::Xy(p) => xy::draw_xy(area, p)?,
            Panel::Bars(p) => bars::draw_bars(area, p)?,
            Panel::Hist(p) => hist::draw_hist(area, p)?,
            Panel::Heat(p) => heat::draw_heat(area, p)?,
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

/// The legend at `position` (the emptiest corner, `xy::legend_corner`; the upper right when the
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
