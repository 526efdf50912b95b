//! `drtk design`: the tuning algorithm for one plant, one delay and one or more frequencies.

use crate::config::LawArg;
use crate::inputs::DesignArgs;
use crate::report::{Table, sig};
use analysis::design::Design;
use analysis::laws::{LawDesign, LawDesignStatus, LawSpec, design_law};
use analysis::optimise::{
    DesignBox, DesignOptimum, DesignPoint, OptimiseSettings, OptimumStatus, design_box,
    free_choices, optimise_design,
};
use analysis::roots::RootSettings;
use anyhow::{Context, anyhow};
use clap::Args;
use std::path::PathBuf;

/// `drtk design` flags.
#[derive(Debug, Clone, Args)]
pub struct DesignCommand {
    #[command(flatten)]
    design: DesignArgs,
    #[command(flatten)]
    structure: crate::structure_study::StructureArgs,
    /// Print JSON: one object per design, one per line.
    #[arg(long)]
    json: bool,
    /// Also write the closed-loop quasipolynomial (5) to FILE (.json or .toml), for `drtk roots`.
    #[arg(long, value_name = "FILE")]
    qp_out: Option<PathBuf>,
    /// Maximise the decay margin over these choices (comma-separated, of h and kd) within
    /// Theorem 1's bounds, the gains following from the tuning at each point
    /// (docs/theory.md 18.3); the design of the other flags is printed beside the optimum.
    #[arg(long, value_name = "h,kd", value_delimiter = ',')]
    optimise: Vec<String>,
    /// The range of h searched by --optimise, s (default: 1 ms to the largest bound (8)).
    #[arg(long, value_name = "LO:HI", requires = "optimise")]
    h_range: Option<String>,
    /// The range of kd searched by --optimise, N s/m (default: the minimal kd to the kd at
    /// which the two bounds (8) meet).
    #[arg(long, value_name = "LO:HI", requires = "optimise")]
    kd_range: Option<String>,
    /// Starts of --optimise: the design of the other flags, then random points (default 4).
    #[arg(long, requires = "optimise")]
    starts: Option<usize>,
}

/// Runs `drtk design`; returns whether the result is certified (always, for the scalar
/// design: its admissibility is reported in the output).
pub fn run(cmd: &DesignCommand) -> anyhow::Result<bool> {
    if !cmd.optimise.is_empty()
        && (cmd.structure.structure.is_some()
            || cmd.structure.law.is_some()
            || cmd.qp_out.is_some())
    {
        return Err(anyhow!(
            "--optimise designs the paper's position-velocity DR on one mass: --structure, --law and --qp-out do not apply (drtk optimise takes any file)"
        ));
    }
    if cmd.optimise.is_empty() && cmd.structure.structure.is_none() {
        let s = &cmd.structure;
        if let Some(flag) = [("--out", s.out.is_some()), ("--seed", s.seed.is_some())]
            .iter()
            .find_map(|(f, given)| given.then_some(f))
        {
            return Err(anyhow!("{flag} belongs to --structure or --optimise"));
        }
    }
    if let Some(path) = &cmd.structure.structure {
        let a = &cmd.design;
        let scalar_only = [("--m", a.m), ("--c", a.c), ("--k", a.k), ("--wd", a.wd)];
        if let Some((flag, _)) = scalar_only.iter().find(|(_, v)| v.is_some()) {
            return Err(anyhow!(
                "{flag} belongs to the single-mass design: with --structure, the structure file holds the mechanics and --w the frequency"
            ));
        }
        if a.config.is_some() || a.outside_theorem || cmd.qp_out.is_some() {
            return Err(anyhow!(
                "--config, --outside-theorem and --qp-out belong to the single-mass design, not to --structure"
            ));
        }
        return crate::structure_study::run(path, &cmd.structure, a.h, a.kd, cmd.json);
    }
    let config = cmd.design.config_or(crate::config::Config::default)?;
    let file_law = config.design.as_ref().and_then(|d| d.law);
    match cmd.structure.law.or(file_law) {
        Some(law @ (LawArg::Acceleration | LawArg::Distributed)) => {
            return run_law(cmd, &config, law);
        }
        Some(LawArg::Position) => {
            return Err(anyhow!(
                "--law position designs on a structure: give --structure FILE"
            ));
        }
        _ => {}
    }
    if let Some(flag) = [
        ("--branches", cmd.structure.branches.is_some()),
        ("--window", cmd.structure.window.is_some()),
    ]
    .iter()
    .find_map(|(f, given)| given.then_some(f))
    {
        return Err(anyhow!(
            "{flag} belongs to the acceleration and distributed laws (--law acceleration or distributed)"
        ));
    }
    if !cmd.optimise.is_empty() {
        return run_optimise(cmd, &config);
    }
    let designs = cmd.design.designs_in(&config)?;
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
    Ok(true)
}

/// `drtk design --optimise h,kd`: the largest decay margin at each frequency, the paper's
/// design beside it; true when every search converged.
fn run_optimise(cmd: &DesignCommand, config: &crate::config::Config) -> anyhow::Result<bool> {
    let free = free_choices(&cmd.optimise).map_err(|e| anyhow!("--optimise {e}"))?;
    let (plant, inputs) = cmd.design.resolve_in(config)?;
    plant.validate()?;
    let mut bounds = design_box(&plant);
    if let Some(t) = &cmd.h_range {
        bounds.h = crate::inputs::parse_range("--h-range", t)?;
    }
    if let Some(t) = &cmd.kd_range {
        bounds.kd = crate::inputs::parse_range("--kd-range", t)?;
    }
    let settings = OptimiseSettings {
        starts: cmd.starts.unwrap_or(OptimiseSettings::default().starts),
        seed: cmd
            .structure
            .seed
            .unwrap_or(OptimiseSettings::default().seed),
        ..OptimiseSettings::default()
    };
    let mut all = true;
    for input in &inputs {
        // the nominal design as the other flags give it (its kd resolved like the design's)
        let nominal = analysis::design::design(
            &plant,
            &analysis::design::DesignInput {
                allow_outside_theorem: true,
                ..*input
            },
        )
        .with_context(|| format!("design for wd = {}", input.wd))?;
        let r = optimise_design(
            &plant,
            input.wd,
            [nominal.h, nominal.kd],
            free,
            &bounds,
            &settings,
            -1e5,
        )
        .with_context(|| format!("--optimise at wd = {}", input.wd))?;
        all &= r.search.status == OptimumStatus::Converged;
        if let Some(dir) = &cmd.structure.out {
            let dir = dir.join(format!("wd_{}", input.wd));
            let json = serde_json::to_string_pretty(&r)?;
            crate::optimum::write_optimum(&dir, &r.search, &json)?;
        }
        if cmd.json {
            println!("{}", serde_json::to_string(&r)?);
        } else {
            print!("{}", render_optimum(&r, &bounds, free));
        }
    }
    Ok(all)
}

/// The optimum beside the nominal design.
fn render_optimum(r: &DesignOptimum, bounds: &DesignBox, free: [bool; 2]) -> String {
    let mut t = Table::new(&[
        "",
        "h (s)",
        "kd (N s/m)",
        "g1 (N/m)",
        "g2 (N s/m)",
        "decay margin (1/s)",
    ])
    .right(&[1, 2, 3, 4, 5]);
    let row = |t: &mut Table, name: &str, p: &DesignPoint| {
        t.row(vec![
            name.into(),
            sig(p.h, 10),
            sig(p.kd, 10),
            sig(p.g1, 10),
            sig(p.g2, 10),
            sig(p.decay_margin, 10),
        ]);
    };
    if let Some(n) = &r.nominal {
        row(&mut t, "given", n);
    }
    row(&mut t, "optimum", &r.optimum);
    let names: Vec<&str> = ["h", "kd"]
        .iter()
        .zip(free)
        .filter(|(_, f)| *f)
        .map(|(n, _)| *n)
        .collect();
    let at_bound: Vec<&str> = names
        .iter()
        .zip(&r.search.at_bound)
        .filter(|(_, b)| **b)
        .map(|(n, _)| *n)
        .collect();
    let mut s = format!(
        "largest decay margin at wd = {} rad/s over {} in h [{}, {}] s, kd [{}, {}] N s/m, Theorem 1 holding ({}; every iterate a certified spectrum)\n{}",
        r.wd,
        names.join(", "),
        sig(bounds.h[0], 6),
        sig(bounds.h[1], 6),
        sig(bounds.kd[0], 6),
        sig(bounds.kd[1], 6),
        r.search.status.name(),
        t.render()
    );
    if !at_bound.is_empty() {
        s.push_str(&format!(
            "on the bound of its range: {} (the box, not the margin, stops it there)\n",
            at_bound.join(", ")
        ));
    }
    s.push('\n');
    s
}

/// `drtk design --law acceleration|distributed`: every frequency's design (docs/theory.md
/// section 14); true when every one is a verified resonator.
fn run_law(
    cmd: &DesignCommand,
    config: &crate::config::Config,
    law: LawArg,
) -> anyhow::Result<bool> {
    let a = &cmd.design;
    let spec = a.law_spec(config, law, cmd.structure.window)?;
    let file = config.design.clone().unwrap_or_default();
    let plant = a.plant_in(config)?;
    let branches = cmd
        .structure
        .branches
        .or(file.branches)
        .unwrap_or(analysis::absorption::DEFAULT_BRANCHES);
    let designs = a
        .frequencies_in(config)?
        .into_iter()
        .map(|wd| {
            design_law(&plant, spec, wd, branches, &RootSettings::default())
                .with_context(|| format!("{} law for wd = {wd}", law.name()))
        })
        .collect::<anyhow::Result<Vec<LawDesign>>>()?;
    for d in &designs {
        if cmd.json {
            println!("{}", serde_json::to_string(d)?);
        } else {
            print!("{}", render_law(d));
        }
    }
    if let Some(path) = &cmd.qp_out {
        let [d] = designs.as_slice() else {
            return Err(anyhow!(
                "--qp-out writes one quasipolynomial: give a single --wd"
            ));
        };
        crate::io::write_quasipolynomial(path, &d.law.characteristic(&plant)?)?;
    }
    Ok(designs
        .iter()
        .all(|d| d.status == LawDesignStatus::Verified))
}

/// A law design as readable tables: the chosen law, then every branch.
pub fn render_law(d: &LawDesign) -> String {
    let mut t = Table::new(&["quantity", "value", "unit", "meaning"]).right(&[1]);
    let mut row = |q: &str, v: f64, unit: &str, meaning: &str| {
        t.row(vec![q.into(), sig(v, 10), unit.into(), meaning.into()]);
    };
    let p = d.plant;
    row("m", p.m, "kg", "mass");
    row("c", p.c, "N s/m", "damping");
    row("k", p.k, "N/m", "stiffness");
    row("wd", d.wd, "rad/s", "designed frequency");
    if let LawSpec::Distributed { window } = d.law.spec {
        row("T", window, "s", "averaging window");
    }
    row("g", d.law.g, "kg", "gain, (41)");
    row("tau", d.law.tau, "s", "delay of the chosen branch, (41)");
    if let Some(c) = d.chain_abscissa {
        row("chain", c, "1/s", "neutral chain ln(|g|/m)/tau, (42)");
    }
    if let Some(w) = d.min_frequency {
        row("w_min", w, "rad/s", "strongly stable above, (43)");
    }
    let law = d.law.spec.name();
    let mut out = format!(
        "DR with the {law} law for wd = {} rad/s (docs/theory.md section 14)\n\n{}",
        d.wd,
        t.render()
    );
    let mut b = Table::new(&[
        "branch",
        "tau (s)",
        "Re of the pair",
        "decay margin (1/s)",
        "roots",
        "verdict",
    ])
    .right(&[0, 1, 2, 3]);
    for br in &d.branches {
        b.row(vec![
            br.l.to_string(),
            sig(br.law.tau, 8),
            br.pair.map_or("-".into(), |r| sig(r.re, 3)),
            match (br.decay_margin, &br.status) {
                (Some(m), _) => sig(m, 6),
                (None, Some(_)) => format!("> {}", sig(-br.sigma, 4)),
                (None, None) => "-".into(),
            },
            br.status
                .as_ref()
                .map_or("not computed".into(), |s| s.name().to_string()),
            br.verdict.name().into(),
        ]);
    }
    out.push('\n');
    out.push_str(&b.render());
    let why = match d.status {
        LawDesignStatus::Verified => format!(
            "branch {} chosen: the smallest delay that is a certified resonator",
            d.chosen
        ),
        LawDesignStatus::NotStronglyStable => format!(
            "|g| >= m: the neutral chain is not left of the axis{}; not a delayed resonator",
            d.min_frequency.map_or(String::new(), |w| format!(
                " (wd is below w_min = {})",
                sig(w, 8)
            ))
        ),
        LawDesignStatus::NoStableBranch => {
            "no branch is a resonator: every one has another root on or right of the axis".into()
        }
        LawDesignStatus::NotCertified => {
            "no branch is a certified resonator, and some roots could not be certified".into()
        }
    };
    out.push_str(&format!("\nstatus: {} ({why})\n\n", d.status.name()));
    out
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
        "DR design for wd = {} rad/s (docs/theory.md section 4)\n\n{}",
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
