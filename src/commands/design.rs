//! `drtk design`: the tuning algorithm for one plant, one delay and one or more frequencies.

use crate::config::Config;
use crate::report::{Table, sig};
use analysis::design::{Design, DesignInput, VirtualDamping, design};
use analysis::plant::Plant;
use anyhow::{Context, anyhow};
use clap::Args;
use std::path::PathBuf;

/// Flags shared by every command that designs a DR (`design`, and later `roots --design`,
/// `sensitivity`).
#[derive(Debug, Clone, Args)]
pub struct DesignArgs {
    /// Mass m in kg (Table I: 1.861).
    #[arg(long, allow_negative_numbers = true)]
    pub m: Option<f64>,
    /// Damping c in N s/m (Table I: 2.495).
    #[arg(long, allow_negative_numbers = true)]
    pub c: Option<f64>,
    /// Stiffness k in N/m (Table I: 355.6).
    #[arg(long, allow_negative_numbers = true)]
    pub k: Option<f64>,
    /// Delay h in s; Theorem 1 needs bound (8) (paper: 0.012).
    #[arg(long, allow_negative_numbers = true)]
    pub h: Option<f64>,
    /// Desired frequency wd in rad/s, in (0, w_hat) (paper: 13.823 and 16.537).
    #[arg(long, allow_negative_numbers = true)]
    pub wd: Option<f64>,
    /// Virtual damping kd in N s/m (default: the minimal (1 - 2 zeta) m wn).
    #[arg(long, allow_negative_numbers = true)]
    pub kd: Option<f64>,
    /// Design even where Theorem 1 does not apply (d < 1 or h outside (8)).
    #[arg(long)]
    pub outside_theorem: bool,
    /// Parameter file (TOML, e.g. data/paper.toml); flags override its values.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

impl DesignArgs {
    /// The plant and the design inputs (one per frequency), flags over config.
    pub fn resolve(&self) -> anyhow::Result<(Plant, Vec<DesignInput>)> {
        let config = match &self.config {
            Some(path) => Config::load(path)?,
            None => Config::default(),
        };
        let plant_cfg = config.plant;
        let design_cfg = config.design.unwrap_or_default();
        let pick = |flag: Option<f64>, file: Option<f64>, what: &str| {
            flag.or(file).ok_or_else(|| anyhow!("missing {what}"))
        };
        let plant = Plant {
            m: pick(
                self.m,
                plant_cfg.map(|p| p.m),
                "--m (or [plant] m in --config)",
            )?,
            c: pick(
                self.c,
                plant_cfg.map(|p| p.c),
                "--c (or [plant] c in --config)",
            )?,
            k: pick(
                self.k,
                plant_cfg.map(|p| p.k),
                "--k (or [plant] k in --config)",
            )?,
        };
        let h = pick(self.h, design_cfg.h, "--h (or [design] h in --config)")?;
        let wds = match (self.wd, &design_cfg.wd) {
            (Some(wd), _) => vec![wd],
            (None, Some(list)) => list.values(),
            (None, None) => return Err(anyhow!("missing --wd (or [design] wd in --config)")),
        };
        let virtual_damping = match (self.kd, design_cfg.virtual_damping) {
            (Some(kd), _) => VirtualDamping::Given(kd),
            (None, Some(k)) => k.into(),
            (None, None) => VirtualDamping::Minimal,
        };
        let inputs = wds
            .into_iter()
            .map(|wd| DesignInput {
                h,
                wd,
                virtual_damping,
                allow_outside_theorem: self.outside_theorem,
            })
            .collect();
        Ok((plant, inputs))
    }

    /// Every design the flags ask for.
    pub fn designs(&self) -> anyhow::Result<Vec<Design>> {
        let (plant, inputs) = self.resolve()?;
        inputs
            .iter()
            .map(|input| {
                design(&plant, input).with_context(|| format!("design for wd = {}", input.wd))
            })
            .collect()
    }
}

/// `drtk design` flags.
#[derive(Debug, Clone, Args)]
pub struct DesignCommand {
    #[command(flatten)]
    design: DesignArgs,
    /// Print JSON: one object per design, one per line.
    #[arg(long)]
    json: bool,
    /// Also write the closed-loop quasipolynomial (5) to FILE (.json or .toml), for `drtk roots`.
    #[arg(long, value_name = "FILE")]
    qp_out: Option<PathBuf>,
}

/// Runs `drtk design`.
pub fn run(cmd: &DesignCommand) -> anyhow::Result<()> {
    let designs = cmd.design.designs()?;
    for d in &designs {
        if cmd.json {
            println!("{}", serde_json::to_string(d)?);
        } else {
            print!("{}", render(d));
        }
    }
    if let Some(path) = &cmd.qp_out {
        let [d] = designs.as_slice() else {
            return Err(anyhow!(
                "--qp-out writes one quasipolynomial: give a single --wd"
            ));
        };
        crate::io::write_quasipolynomial(path, &d.quasipolynomial())?;
    }
    Ok(())
}

/// A design as a readable table.
pub fn render(d: &Design) -> String {
    let mut t = Table::new(&["quantity", "value", "unit", "meaning"]).right(&[1]);
    let mut row = |q: &str, v: f64, unit: &str, meaning: &str| {
        t.row(vec![q.into(), sig(v, 10), unit.into(), meaning.into()]);
    };
    let p = d.plant;
    row("m", p.m, "kg", "mass");
    row("c", p.c, "N s/m", "damping");
    row("k", p.k, "N/m", "stiffness");
    row("wn", d.wn, "rad/s", "natural frequency sqrt(k/m)");
    row("zeta", d.zeta, "", "damping ratio c / (2 m wn)");
    row("kd", d.kd, "N s/m", "virtual damping");
    row("zeta_bar", d.zeta_bar, "", "closed-loop damping ratio");
    row("a", d.a, "rad/s", "a = wn in (5)");
    row("d", d.d, "", "d = 2 zeta_bar in (5)");
    row("h", d.h, "s", "delay");
    row("h bound 1", d.h_bounds[0], "s", "(8): 3 pi / (2 a d)");
    row(
        "h bound 2",
        d.h_bounds[1],
        "s",
        "(8): d / ((sqrt(2)+1)^2 a)",
    );
    row("w_hat", d.w_hat, "rad/s", "end of the boundary curve, (7)");
    row("wd", d.wd, "rad/s", "designed frequency, in (0, w_hat)");
    row("b1", d.b1, "1/s^2", "b1(wd), (9)");
    row("b2", d.b2, "1/s", "b2(wd), (9)");
    row("g1", d.g1, "N/m", "delayed position gain m b1");
    row("g2", d.g2, "N s/m", "delayed velocity gain m b2");
    let mut out = format!(
        "DR design for wd = {} rad/s (SPEC.md section 4)\n\n{}",
        d.wd,
        t.render()
    );
    let mut c = Table::new(&[
        "Theorem 1 condition (6)",
        "value",
        "bound",
        "margin",
        "holds",
    ])
    .right(&[1, 2, 3]);
    for cond in &d.admissibility.conditions {
        c.row(vec![
            cond.condition.clone(),
            sig(cond.value, 8),
            sig(cond.bound, 8),
            sig(cond.margin, 4),
            if cond.holds { "yes" } else { "NO" }.into(),
        ]);
    }
    out.push('\n');
    out.push_str(&c.render());
    out.push_str(if d.theorem_applies {
        "\nTheorem 1 applies: +-i wd is a simple pair on the imaginary axis and every other root is in the open left half-plane.\n\n"
    } else {
        "\nTheorem 1 does NOT apply: +-i wd is on the imaginary axis, but stability of the other roots is not guaranteed.\n\n"
    });
    out
}
