//! CSV tables of library results that more than one command writes: a scenario's run
//! (`drtk simulate`, `drtk paper`) and a traced boundary (`drtk boundary`, `drtk paper`).

use analysis::boundary::Boundary;
use analysis::simulate::ExperimentRun;
use serde::Serialize;
use std::path::Path;

/// Writes a run as CSV (atomically); its rows are finite ([`ExperimentRun::measured`], the
/// one constructor, refuses a run with any other value).
pub fn write_run(path: &Path, run: &ExperimentRun) -> anyhow::Result<()> {
    let mut w = crate::output::csv_writer();
    w.write_record(&run.columns)?;
    for r in &run.rows {
        w.write_record(r.iter().map(|v| v.to_string()))?;
    }
    crate::output::finish_csv(path, w)
}

/// A CSV row of a traced boundary.
#[derive(Debug, Serialize)]
struct CsvRow {
    branch: usize,
    w: f64,
    b1: f64,
    b2: f64,
    rhp_side: i8,
}

/// Writes the curve of Gamma (branch 0, closed by the segment on b1 = -a^2 from its last
/// vertex back to its first) and the further branches.
pub fn write_boundary(path: &Path, b: &Boundary) -> anyhow::Result<()> {
    let mut w = crate::output::csv_writer();
    for br in std::iter::once(&b.curve).chain(&b.branches) {
        for v in &br.vertices {
            w.serialize(CsvRow {
                branch: br.index,
                w: v.w,
                b1: v.b1,
                b2: v.b2,
                rhp_side: v.rhp_side,
            })?;
        }
    }
    crate::output::finish_csv(path, w)
}
