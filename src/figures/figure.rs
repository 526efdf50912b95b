//! A small figure model: stacked panels of lines, bars, histograms or heat maps, as data. The
//! builders in `mod.rs` make them from saved results; `render.rs` draws them.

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
    /// An explicit view `((x0, x1), (y0, y1))` instead of the ranges of the data (a zoom).
    pub view: Option<((f64, f64), (f64, f64))>,
    /// Text placed at data coordinates (left end of the text at the point).
    pub notes: Vec<((f64, f64), String)>,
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
    /// Text centred at points of the map (data units), as a region's count.
    pub notes: Vec<((f64, f64), String)>,
    /// Curves in their series' colours (grey for `None`), else all black.
    pub coloured_curves: bool,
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

/// A figure size asked for on the command line (`--size`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FigureSize {
    /// Each figure's own size.
    #[default]
    Own,
    /// One journal column, [`super::style::ONE_COLUMN`]'s width.
    OneColumn,
    /// Two columns, [`super::style::TWO_COLUMN`]'s width.
    TwoColumn,
    /// Width and height in pixels.
    Pixels(u32, u32),
}

impl std::str::FromStr for FigureSize {
    type Err = String;
    /// `one-column`, `two-column`, or `WxH` in pixels (each 200 to 8000).
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "one-column" => Ok(Self::OneColumn),
            "two-column" => Ok(Self::TwoColumn),
            other => {
                let bad = || {
                    format!(
                        "--size '{other}': expected one-column, two-column or WxH in pixels (each 200 to 8000)"
                    )
                };
                let (w, h) = other.split_once('x').ok_or_else(bad)?;
                let (w, h): (u32, u32) =
                    (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
                if !(200..=8000).contains(&w) || !(200..=8000).contains(&h) {
                    return Err(bad());
                }
                Ok(Self::Pixels(w, h))
            }
        }
    }
}

impl Figure {
    /// The figure at `size`: a column width keeps the figure's aspect with each panel between
    /// 240 and 460 pixels high (the layout's label areas are fixed in pixels, so a narrow
    /// figure does not shrink its text).
    pub fn resized(&self, size: FigureSize) -> Figure {
        let n = self.panels.len().max(1) as f64;
        let (w0, h0) = (self.size.0 as f64, self.size.1 as f64);
        let to_width = |w: u32| {
            let h = (h0 * w as f64 / w0).clamp(240.0 * n, 460.0 * n);
            (w, h.round() as u32)
        };
        let size = match size {
            FigureSize::Own => self.size,
            FigureSize::OneColumn => to_width(super::style::ONE_COLUMN.0),
            FigureSize::TwoColumn => to_width(super::style::TWO_COLUMN.0),
            FigureSize::Pixels(w, h) => (w, h),
        };
        Figure {
            size,
            ..self.clone()
        }
    }
}
