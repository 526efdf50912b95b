//! `drtk paper`, beyond the paper: the worst-case receptances of experiment 2 (the absorber on
//! Table II's primary) at each design, with the DR on and off (docs/theory.md 17.5).

use crate::config::Config;
use crate::report::{RECEPTANCE_COLUMNS, Table, receptance_cells, sig};
use analysis::design::Design;
use analysis::hinf::{HinfSettings, HinfStatus, Receptance, receptance_curves, receptances};
use analysis::model::ClosedLoop;
use anyhow::anyhow;
use serde::Serialize;
use std::path::Path;

/// The receptances of one design's absorber loop.
#[derive(Debug, Serialize)]
pub struct DesignReceptances {
    /// The design's frequency, rad/s.
    pub wd: f64,
    /// Primary, then absorber.
    pub receptances: Vec<Receptance>,
}

/// The receptances at every design and the printed table; returns them and whether every
/// norm is proved (verified, or certified unstable).
pub fn receptance_table(
    config: &Config,
    designs: &[Design],
    dir: &Path,
) -> anyhow::Result<(Vec<DesignReceptances>, bool)> {
    let primary = config
        .primary
        .ok_or_else(|| anyhow!("missing [primary] (Table II)"))?;
    // the proved evaluation error of these lightly damped loops is near 1e-9 of the peak:
    // certify to 1e-8 (the norms' stated accuracy, docs/theory.md 17.5)
    let settings = HinfSettings {
        rtol: 1e-8,
        ..HinfSettings::default()
    };
    let mut header = vec!["wd"];
    header.extend(RECEPTANCE_COLUMNS);
    let mut t = Table::new(&header).right(&[0, 2, 3, 4, 5]);
    let mut out = Vec::new();
    let mut ok = true;
    for d in designs {
        let cl = d.on_primary(primary)?;
        let r = receptances(&cl, &settings)?;
        write_curves(
            &dir.join(format!("receptance_wd{}.csv", d.wd)),
            &cl,
            d.wd,
            &r,
        )?;
        for e in &r {
            let mut row = vec![sig(d.wd, 6)];
            row.extend(receptance_cells(e));
            t.row(row);
            ok &= [e.law_on.status, e.law_off.status]
                .iter()
                .all(|s| matches!(s, HinfStatus::Verified | HinfStatus::Unstable));
        }
        out.push(DesignReceptances {
            wd: d.wd,
            receptances: r,
        });
    }
    println!(
        "\nBeyond the paper: worst-case receptances of experiment 2 (force on the primary; H-infinity norms, docs/theory.md 17.5)\n"
    );
    print!("{}", t.render());
    Ok((out, ok))
}

/// The receptance curves of one design for its figure: `w` (rad/s) on `[0, 3 wd]` in 2,000
/// steps with every certified peak's frequency added (so each curve's highest sample is its
/// peak), and `|X/F|` (m/N) of each mass with the DR on and off.
fn write_curves(path: &Path, cl: &ClosedLoop, wd: f64, peaks: &[Receptance]) -> anyhow::Result<()> {
    let mut w: Vec<f64> = (0..=2000).map(|k| 3.0 * wd * k as f64 / 2000.0).collect();
    w.extend(
        peaks
            .iter()
            .flat_map(|r| [r.law_on.frequency, r.law_off.frequency])
            .flatten(),
    );
    w.sort_by(f64::total_cmp);
    w.dedup_by(|a, b| a.to_bits() == b.to_bits());
    let curves = receptance_curves(cl, &w)?;
    let mut out = crate::output::csv_writer();
    let mut header = vec!["w".to_string()];
    for c in &curves {
        header.push(format!("{}_on", c.mass));
        header.push(format!("{}_off", c.mass));
    }
    out.write_record(&header)?;
    for (i, wi) in w.iter().enumerate() {
        let mut row = vec![wi.to_string()];
        for c in &curves {
            row.push(c.law_on[i].to_string());
            row.push(c.law_off[i].to_string());
        }
        out.write_record(&row)?;
    }
    crate::output::finish_csv(path, out)
}
