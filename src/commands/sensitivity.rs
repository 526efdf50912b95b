//! `drtk sensitivity`: how the designed root moves with parameter errors (first order).

use crate::commands::design::DesignArgs;
use crate::report::{Table, sig};
use analysis::sensitivity::root_sensitivities;
use anyhow::bail;
use clap::Args;

/// `drtk sensitivity` flags.
#[derive(Debug, Clone, Args)]
pub struct SensitivityCommand {
    #[command(flatten)]
    design: DesignArgs,
    /// Print JSON: the design's wd and one object per parameter.
    #[arg(long)]
    json: bool,
}

/// Runs `drtk sensitivity`.
pub fn run(cmd: &SensitivityCommand) -> anyhow::Result<()> {
    let designs = cmd.design.designs()?;
    let [d] = designs.as_slice() else {
        bail!("drtk sensitivity takes a single design: give one --wd");
    };
    let rows = root_sensitivities(d);
    if cmd.json {
        println!(
            "{}",
            serde_json::json!({ "wd": d.wd, "sensitivities": rows })
        );
        return Ok(());
    }
    println!(
        "First-order motion of the designed root s* = i {} (gains fixed, one parameter in error)\n",
        d.wd
    );
    let mut t = Table::new(&[
        "parameter",
        "value",
        "d Re s*/dp",
        "d Im s*/dp",
        "growth per +1 % (1/s)",
        "frequency shift per +1 % (rad/s)",
    ])
    .right(&[1, 2, 3, 4, 5]);
    for r in &rows {
        t.row(vec![
            r.parameter.clone(),
            sig(r.value, 8),
            sig(r.d_re, 5),
            sig(r.d_im, 5),
            sig(r.d_re_per_percent, 4),
            sig(r.d_im_per_percent, 4),
        ]);
    }
    print!("{}", t.render());
    Ok(())
}
