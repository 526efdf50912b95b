//! The `chart` analysis: a stability chart in two of a file's parameters at each point (the
//! chart command), summarised as its curves, regions and stable fraction.

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Outcome, count, number};
use crate::family::{Binding, QpFamily, TdsFamily, Template, parse_axis};
use crate::point::Point;
use analysis::chart::{Axis, ChartSettings, chart};
use analysis::quasipoly::Layout;
use analysis::roots::RootSettings;
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChartSweepSettings {
    qp: Option<String>,
    tds: Option<String>,
    #[serde(default)]
    qpmr_layout: bool,
    x: String,
    y: String,
    w_max: Option<f64>,
    #[serde(default = "chart_lines")]
    lines: usize,
    #[serde(default = "chart_raster")]
    raster: usize,
    #[serde(default = "chart_refinements")]
    refinements: usize,
    #[serde(default = "super::sequential")]
    roots: RootSettings,
}

fn chart_lines() -> usize {
    ChartSettings::default().lines
}

fn chart_raster() -> usize {
    ChartSettings::default().raster
}

fn chart_refinements() -> usize {
    ChartSettings::default().refinements
}

/// See [`crate::spec::AnalysisKind::Chart`]: the file and axes, checked when the spec is read.
#[derive(Debug, Clone)]
pub struct ChartSweep {
    /// The file's name (for messages).
    path: String,
    /// Its text, with placeholders.
    text: String,
    /// Whether it is JSON (else TOML).
    json: bool,
    /// Whether it is a quasipolynomial file (else a matrix system).
    qp: bool,
    /// The quasipolynomial's row layout.
    layout: Layout,
    /// The axes' parameters.
    bindings: [Binding; 2],
    /// The axes.
    x: Axis,
    /// The second axis.
    y: Axis,
    /// The chart's settings.
    settings: ChartSettings,
}

impl ChartSweep {
    /// From the spec's settings and its first point's parameters (which the file's
    /// placeholders must cover, with the axes).
    pub fn new(table: &toml::Table, first: Vec<(String, f64)>) -> Result<Self, AnalysisError> {
        let s: ChartSweepSettings = settings(table)?;
        let bad = AnalysisError::Settings;
        let (path, qp) = match (s.qp, s.tds) {
            (Some(p), None) => (p, true),
            (None, Some(p)) => (p, false),
            _ => return Err(bad("give one file: qp = \"FILE\" or tds = \"FILE\"".into())),
        };
        if s.qpmr_layout && !qp {
            return Err(bad("qpmr_layout belongs to a qp file".into()));
        }
        let (bx, x) = parse_axis("x", &s.x).map_err(bad)?;
        let (by, y) = parse_axis("y", &s.y).map_err(bad)?;
        if bx == by {
            return Err(bad(format!("x and y name the same parameter '{}'", x.name)));
        }
        for (b, a) in [(&bx, &x), (&by, &y)] {
            match b {
                Binding::ScaleAll => {
                    return Err(bad(
                        "a chart's axes are placeholders or delays by index".into()
                    ));
                }
                Binding::Placeholder(n) if first.iter().any(|(f, _)| f == n) => {
                    return Err(AnalysisError::Conflict(format!(
                        "{} is both a chart axis and a sweep parameter: give it one role",
                        a.name
                    )));
                }
                _ => {}
            }
        }
        let settings = ChartSettings {
            w_max: s.w_max,
            lines: s.lines,
            raster: s.raster,
            refinements: s.refinements,
            roots: s.roots,
        };
        settings.validate().map_err(|e| bad(e.to_string()))?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| bad(format!("{} = {path}: {e}", if qp { "qp" } else { "tds" })))?;
        let json = path.ends_with(".json");
        let layout = if s.qpmr_layout {
            Layout::Qpmr
        } else {
            Layout::Ascending
        };
        let chart = Self {
            path,
            text,
            json,
            qp,
            layout,
            bindings: [bx, by],
            x,
            y,
            settings,
        };
        // every placeholder of the file is an axis or a sweep parameter, and the file gives
        // a system at the first point and the box's centre
        let centre = [
            0.5 * (chart.x.lo + chart.x.hi),
            0.5 * (chart.y.lo + chart.y.hi),
        ];
        chart
            .template(first)
            .and_then(|t| t.check(&centre))
            .map_err(bad)?;
        Ok(chart)
    }

    /// The file with the point's values fixed and the axes free.
    fn template(&self, fixed: Vec<(String, f64)>) -> Result<Template, String> {
        Template::from_text(
            &self.path,
            &self.text,
            self.json,
            self.qp,
            self.layout,
            self.bindings.to_vec(),
            fixed,
        )
    }
}

impl PointAnalysis for ChartSweep {
    fn columns(&self) -> Vec<String> {
        [
            "curves",
            "regions",
            "stable_regions",
            "stable_fraction",
            "max_rhp_count",
            "w_max",
        ]
        .map(String::from)
        .to_vec()
    }

    /// The chart at the point, its set parameters fixed in the file.
    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let template = self.template(super::named(p))?;
        let c = if self.qp {
            chart(&QpFamily(&template), &self.x, &self.y, &self.settings)
        } else {
            chart(&TdsFamily(&template), &self.x, &self.y, &self.settings)
        }
        .map_err(|e| e.to_string())?;
        let stable = c.regions.iter().filter(|r| r.rhp_count == 0);
        let cells: usize = c.regions.iter().map(|r| r.cells).sum();
        let stable_cells: usize = stable.clone().map(|r| r.cells).sum();
        let values = vec![
            count(c.curves.len()),
            count(c.regions.len()),
            count(stable.count()),
            number(if cells > 0 {
                stable_cells as f64 / cells as f64
            } else {
                0.0
            }),
            count(c.regions.iter().map(|r| r.rhp_count).max().unwrap_or(0)),
            number(c.w_max),
        ];
        Ok(Outcome {
            values,
            status: c.status.name().into(),
        })
    }
}
