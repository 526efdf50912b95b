//! The files of an optimisation (`drtk optimise`, `drtk design --optimise`): the optimum's
//! JSON, the iteration history and the final spectrum as CSV.

use analysis::optimise::Optimum;
use std::path::Path;

/// The files of an optimum: its JSON (`json`), the iteration history and the spectrum.
pub fn write_optimum(dir: &Path, o: &Optimum, json: &str) -> anyhow::Result<()> {
    let mut w = crate::output::csv_writer();
    let mut header = vec![
        "start".to_string(),
        "iteration".into(),
        "phase".into(),
        "value".into(),
        "evaluations".into(),
        "radius".into(),
    ];
    header.extend(o.names.iter().cloned());
    w.write_record(&header)?;
    for it in &o.history {
        let phase = serde_json::to_value(it.phase)?;
        let mut row = vec![
            it.start.to_string(),
            it.iteration.to_string(),
            phase.as_str().unwrap_or("").to_string(),
            it.value.to_string(),
            it.evaluations.to_string(),
            it.radius.map(|r| r.to_string()).unwrap_or_default(),
        ];
        row.extend(it.parameters.iter().map(|v| v.to_string()));
        w.write_record(&row)?;
    }
    crate::output::finish_csv(&dir.join("history.csv"), w)?;
    let mut w = crate::output::csv_writer();
    w.write_record(["re", "im", "multiplicity", "radius", "active", "designed"])?;
    let active = |re: f64, im: f64| {
        o.active
            .iter()
            .any(|a| a.re.to_bits() == re.to_bits() && a.im.to_bits() == im.to_bits())
    };
    let roots = o
        .evaluation
        .designed
        .iter()
        .map(|r| (r, true))
        .chain(o.evaluation.roots.iter().map(|r| (r, false)));
    for (r, designed) in roots {
        w.write_record([
            r.re.to_string(),
            r.im.to_string(),
            r.multiplicity.to_string(),
            r.radius.map(|x| x.to_string()).unwrap_or_default(),
            active(r.re, r.im).to_string(),
            designed.to_string(),
        ])?;
    }
    crate::output::finish_csv(&dir.join("spectrum.csv"), w)?;
    crate::output::write_file(&dir.join("optimum.json"), json.as_bytes())
}
