//! The structure study: a DR on a multi-DOF structure, collocated or not (`docs/theory.md`
//! section 13), with its robustness, time and frequency responses, files and report; run by
//! `drtk design --structure FILE` and by `drtk paper` (not a command of its own, so that no
//! command imports another).

use crate::config::LawArg;
use crate::report::{RECEPTANCE_COLUMNS, Table, receptance_cells, sig};
use analysis::absorption::{
    DesignSpec, DesignStatus, LawChoice, LawKind, MdofStructure, ParameterEffect, ResidualSpread,
    StructureDesign, TimeResponse, TimeSetup, design_structure, frequency_response,
    residual_monte_carlo, residual_sensitivity, time_response,
};
use analysis::hinf::{HinfSettings, Receptance, structure_receptances};
use analysis::roots::RootSettings;
use anyhow::{Context, anyhow, bail};
use clap::Args;
use std::path::{Path, PathBuf};

/// The flags of `drtk design` that belong to a structure design.
#[derive(Debug, Clone, Default, Args)]
pub struct StructureArgs {
    /// Structure file (TOML or JSON; docs/theory.md section 13.1, e.g.
    /// data/structures/three_carts.toml): design the DR on it.
    #[arg(long, value_name = "FILE")]
    pub structure: Option<PathBuf>,
    /// Frequency to absorb, rad/s (overrides [design] w).
    #[arg(long, allow_negative_numbers = true, requires = "structure")]
    pub w: Option<f64>,
    /// Coordinate to hold still (0-based; overrides [structure] target).
    #[arg(long, requires = "structure")]
    pub target: Option<usize>,
    /// Law: position (u = g y(t - tau), structures), position-velocity (the paper's, with --h,
    /// --kd), acceleration (u = g x''(t - tau)) or distributed (with --window; these two on a
    /// single mass, docs/theory.md section 14).
    #[arg(long, value_enum)]
    pub law: Option<LawArg>,
    /// Delay branches: per sign of the gain for the position law (default 5), and of the
    /// acceleration and distributed laws (default 5); at most 100.
    #[arg(long)]
    pub branches: Option<usize>,
    /// The distributed law's averaging window T, s (overrides [design] window).
    #[arg(long, allow_negative_numbers = true)]
    pub window: Option<f64>,
    /// Write the frequency response (passive and with the DR, every coordinate) to FILE (CSV).
    #[arg(long, value_name = "FILE", requires = "structure")]
    pub response: Option<PathBuf>,
    /// Band of the frequency response: lo,hi in rad/s (default 0.02 w to 3 w).
    #[arg(long, value_name = "LO,HI", requires = "response")]
    pub band: Option<String>,
    /// Write the time response (disturbance from t = 0, DR on at --t-on) to FILE (CSV).
    #[arg(long, value_name = "FILE", requires = "structure")]
    pub time_response: Option<PathBuf>,
    /// Switch-on time of the DR in the time response, s (default 5).
    #[arg(long, allow_negative_numbers = true)]
    pub t_on: Option<f64>,
    /// End of the time response, s (default: t_on + 25 / decay margin, at most t_on + 400).
    #[arg(long, allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Write the whole study to DIR: structure.json (the design), structure_response.csv and
    /// structure_time.csv (drawn by drtk figures). With --optimise: DIR/wd_<wd>/optimum.json,
    /// history.csv and spectrum.csv for each frequency.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Relative error for the robustness study, percent: +errors on each entry of M, C, K and
    /// each law parameter in turn, and uniform in [-errors, errors] on all at once (default 1).
    #[arg(long, allow_negative_numbers = true, requires = "structure")]
    pub errors: Option<f64>,
    /// Monte Carlo samples of the robustness study (default 1000, at most 1e6).
    #[arg(long, requires = "structure")]
    pub samples: Option<usize>,
    /// Seed of the Monte Carlo samples, or of --optimise's random starts (default 1).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// How far the target moves when the structure or the law is off.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Robustness {
    /// Each parameter in turn.
    pub sensitivity: Vec<ParameterEffect>,
    /// All at once, random.
    pub monte_carlo: ResidualSpread,
}

fn robustness(
    st: &MdofStructure,
    d: &StructureDesign,
    args: &StructureArgs,
) -> anyhow::Result<Robustness> {
    let percent = args.errors.unwrap_or(1.0);
    if !(percent.is_finite() && percent > 0.0 && percent <= 50.0) {
        bail!("--errors {percent}: must be finite, 0 < errors <= 50 percent");
    }
    let samples = args.samples.unwrap_or(1000);
    if !(1..=1_000_000).contains(&samples) {
        bail!("--samples {samples}: must be 1 to 1000000");
    }
    Ok(Robustness {
        sensitivity: residual_sensitivity(st, d.design(), d.w, percent),
        monte_carlo: residual_monte_carlo(
            st,
            d.design(),
            d.w,
            percent,
            samples,
            args.seed.unwrap_or(1),
        ),
    })
}

/// Everything `drtk design --structure` computes.
#[derive(serde::Serialize)]
struct Output<'a> {
    #[serde(flatten)]
    design: &'a StructureDesign,
    #[serde(skip_serializing_if = "Option::is_none")]
    time_response: Option<TimeSummary>,
    robustness: &'a Robustness,
    /// The worst-case receptances of the target and the host, DR on and off.
    receptances: &'a [Receptance],
}

/// What the time response shows.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TimeSummary {
    /// Switch-on time, s.
    pub t_on: f64,
    /// End, s.
    pub t_end: f64,
    /// Step, s.
    pub dt: f64,
    /// The target's amplitude over the last three periods, m.
    pub target_amplitude: f64,
    /// The target's passive steady amplitude, m.
    pub passive_target_amplitude: f64,
    /// Their ratio.
    pub ratio: f64,
}

/// The structure, the design it asks for and the design, from the file and flags.
pub fn design_from(
    path: &Path,
    args: &StructureArgs,
    h: Option<f64>,
    kd: Option<f64>,
) -> anyhow::Result<(MdofStructure, StructureDesign)> {
    let (st, spec) = crate::io::read_structure(path)?;
    design_with(st, &spec, path, args, h, kd)
}

/// The design a structure and its `[design]` table ask for, flags over the table.
pub fn design_with(
    mut st: MdofStructure,
    spec: &DesignSpec,
    path: &Path,
    args: &StructureArgs,
    h: Option<f64>,
    kd: Option<f64>,
) -> anyhow::Result<(MdofStructure, StructureDesign)> {
    if let Some(t) = args.target {
        if t >= st.coordinates() {
            bail!(
                "--target {t}: the structure has coordinates 0 to {}",
                st.coordinates() - 1
            );
        }
        st.target = t;
    }
    let law = law_choice(&st, spec, args, h, kd)?;
    let w = args
        .w
        .or(spec.w)
        .ok_or_else(|| anyhow!("missing --w (or [design] w in {})", path.display()))?;
    let design = design_structure(
        &st,
        w,
        law,
        spec.amplitude.unwrap_or(1.0),
        &RootSettings::default(),
    )?;
    Ok((st, design))
}

fn law_choice(
    st: &MdofStructure,
    spec: &DesignSpec,
    args: &StructureArgs,
    h: Option<f64>,
    kd: Option<f64>,
) -> anyhow::Result<LawChoice> {
    let law = match args.law {
        None => None,
        Some(LawArg::Position) => Some(LawKind::Position),
        Some(LawArg::PositionVelocity) => Some(LawKind::PositionVelocity),
        Some(LawArg::Distributed) => Some(LawKind::Distributed),
        Some(LawArg::Acceleration) => Some(LawKind::Acceleration),
    };
    let kind = law.unwrap_or(spec.law);
    if args.window.is_some() && kind != LawKind::Distributed {
        bail!("--window belongs to --law distributed");
    }
    if kind != LawKind::PositionVelocity && (h.is_some() || kd.is_some()) {
        bail!("--h and --kd belong to --law position-velocity");
    }
    let mut spec = *spec;
    if let Some(w) = args.window {
        spec.window = Some(w);
    }
    Ok(spec.law_choice(st, law, h, kd, args.branches)?)
}

fn parse_band(text: &str) -> anyhow::Result<(f64, f64)> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("--band '{text}': expected two numbers lo,hi"))?;
    match v[..] {
        [lo, hi] if lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi && hi <= 1e6 => {
            Ok((lo, hi))
        }
        _ => bail!("--band '{text}': expected 0 <= lo < hi <= 1e6 rad/s"),
    }
}

/// The default band of the frequency response.
fn default_band(w: f64) -> (f64, f64) {
    (0.02 * w, 3.0 * w)
}

/// The time response with the defaults of the flags.
pub fn simulate_design(
    st: &MdofStructure,
    d: &StructureDesign,
    t_on: Option<f64>,
    t_end: Option<f64>,
) -> anyhow::Result<TimeResponse> {
    let t_on = t_on.unwrap_or(5.0);
    let settle = d
        .decay_margin
        .filter(|m| *m > 0.0)
        .map_or(100.0, |m| 25.0 / m);
    let t_end = t_end.unwrap_or(t_on + settle.clamp(10.0, 400.0));
    let setup = TimeSetup {
        amplitude: d.amplitude,
        w: d.w,
        t_on,
        t_end,
        max_dt: 1e-4,
    };
    Ok(time_response(st, d.design(), &setup)?)
}

/// Writes the study of a design to `dir`: `structure.json` (the design and the time summary),
/// `structure_response.csv` (default band) and `structure_time.csv`; returns the time summary.
pub fn write_study(
    dir: &Path,
    st: &MdofStructure,
    d: &StructureDesign,
    args: &StructureArgs,
) -> anyhow::Result<TimeSummary> {
    let (t_on, t_end) = (args.t_on, args.t_end);
    let robust = robustness(st, d, args)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let summary = time_summary(st, d, t_on, t_end, &dir.join("structure_time.csv"))?;
    write_frequency_response(
        &dir.join("structure_response.csv"),
        &frequency_response(st, d, default_band(d.w), 2001),
    )?;
    let peaks = receptances(st, d)?;
    let out = Output {
        design: d,
        time_response: Some(summary.clone()),
        robustness: &robust,
        receptances: &peaks,
    };
    crate::output::write_file(
        &dir.join("structure.json"),
        (serde_json::to_string_pretty(&out)? + "\n").as_bytes(),
    )?;
    Ok(summary)
}

/// Simulates, writes the time response to `path` and summarises it.
fn time_summary(
    st: &MdofStructure,
    d: &StructureDesign,
    t_on: Option<f64>,
    t_end: Option<f64>,
    path: &Path,
) -> anyhow::Result<TimeSummary> {
    let r = simulate_design(st, d, t_on, t_end)?;
    write_time_response(path, st, &r)?;
    let t = &r.trajectory.t;
    Ok(TimeSummary {
        t_on: t_on.unwrap_or(5.0),
        t_end: *t.last().unwrap_or(&0.0),
        dt: r.trajectory.dt,
        target_amplitude: r.target_amplitude,
        passive_target_amplitude: r.passive_target_amplitude,
        ratio: r.ratio,
    })
}

/// Runs `drtk design --structure`; returns whether the design is certified stable.
pub fn run(
    path: &Path,
    args: &StructureArgs,
    h: Option<f64>,
    kd: Option<f64>,
    json: bool,
) -> anyhow::Result<bool> {
    let (st, d) = design_from(path, args, h, kd)?;
    let robust = robustness(&st, &d, args)?;
    let peaks = receptances(&st, &d)?;
    let mut summary = None;
    if let Some(dir) = &args.out {
        summary = Some(write_study(dir, &st, &d, args)?);
    }
    if let Some(out) = &args.time_response {
        summary = Some(time_summary(&st, &d, args.t_on, args.t_end, out)?);
    }
    if let Some(out) = &args.response {
        let band = match &args.band {
            Some(text) => parse_band(text)?,
            None => default_band(d.w),
        };
        write_frequency_response(out, &frequency_response(&st, &d, band, 2001))?;
    }
    if json {
        let out = Output {
            design: &d,
            time_response: summary,
            robustness: &robust,
            receptances: &peaks,
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        print!("{}", render(&st, &d, summary.as_ref()));
        print!("{}", render_robustness(&robust));
        print!("{}", render_receptances(&peaks));
    }
    Ok(d.status == DesignStatus::Verified)
}

fn write_frequency_response(path: &Path, rows: &[(f64, Vec<f64>, Vec<f64>)]) -> anyhow::Result<()> {
    let mut w = crate::output::csv_writer();
    let n = rows.first().map_or(0, |r| r.1.len());
    let mut header = vec!["w".to_string()];
    header.extend((0..n).map(|i| format!("passive_q{i}")));
    header.extend((0..n).map(|i| format!("dr_q{i}")));
    w.write_record(&header)?;
    for (f, p, d) in rows {
        let mut rec = vec![f.to_string()];
        rec.extend(p.iter().chain(d).map(|x| x.to_string()));
        w.write_record(&rec)?;
    }
    crate::output::finish_csv(path, w).with_context(|| format!("writing {}", path.display()))
}

fn write_time_response(path: &Path, st: &MdofStructure, r: &TimeResponse) -> anyhow::Result<()> {
    let n = st.coordinates();
    let mut w = crate::output::csv_writer();
    let mut header = vec!["t".to_string()];
    header.extend((0..n).map(|i| format!("q{i}")));
    w.write_record(&header)?;
    for (t, y) in r.trajectory.t.iter().zip(&r.trajectory.y) {
        let mut rec = vec![t.to_string()];
        rec.extend(y[..n].iter().map(|x| x.to_string()));
        w.write_record(&rec)?;
    }
    crate::output::finish_csv(path, w).with_context(|| format!("writing {}", path.display()))
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| sig(v, digits))
}

/// The robustness study as text: the eight parameters that move the target most, and the
/// Monte Carlo spread.
fn render_robustness(r: &Robustness) -> String {
    let mut effects = r.sensitivity.clone();
    effects.sort_by(|a, b| b.target_ratio.total_cmp(&a.target_ratio));
    let mut t = Table::new(&["parameter +err", "target / passive"]).right(&[1]);
    for e in effects.iter().take(8) {
        t.row(vec![e.parameter.clone(), sig(e.target_ratio, 4)]);
    }
    let mc = &r.monte_carlo;
    let spread = mc
        .target_ratio
        .as_ref()
        .map_or("no sample without a pole at i w".into(), |q| {
            format!(
                "median {}, 95 % {}, max {}",
                sig(q.p50, 3),
                sig(q.p95, 3),
                sig(q.max, 3)
            )
        });
    format!(
        "how far the target moves at w with {} % errors, the gains and delay kept (largest first)\n{}\nall parameters at once, uniform in [-{p}, {p}] %, {} samples: target / passive {spread}\n\n",
        mc.percent,
        t.render(),
        mc.samples,
        p = mc.percent
    )
}

/// The worst-case receptances of a design (the disturbance force to the target and the host),
/// certified to 1e-8 as the paper's are (docs/theory.md 17.5).
fn receptances(st: &MdofStructure, d: &StructureDesign) -> anyhow::Result<Vec<Receptance>> {
    let settings = HinfSettings {
        rtol: 1e-8,
        ..HinfSettings::default()
    };
    Ok(structure_receptances(st, d, &settings)?)
}

/// The receptances as a table: each peak, where it is, DR on and off.
fn render_receptances(peaks: &[Receptance]) -> String {
    let mut t = Table::new(&RECEPTANCE_COLUMNS).right(&[1, 2, 3, 4]);
    for r in peaks {
        t.row(receptance_cells(r));
    }
    format!(
        "worst-case receptances from the disturbance (H-infinity norms, docs/theory.md 17.5)\n{}\n",
        t.render()
    )
}

/// A structure design as readable tables.
pub fn render(st: &MdofStructure, d: &StructureDesign, time: Option<&TimeSummary>) -> String {
    let b = d.design();
    let mut out = format!(
        "DR on a {}-coordinate structure, target q{} at w = {} rad/s (docs/theory.md section 13)\n\
         required loop gain G(i w) = {} {} {} i\n\n",
        st.coordinates(),
        d.target,
        d.w,
        sig(d.required_feedback[0], 10),
        if d.required_feedback[1] < 0.0 {
            "-"
        } else {
            "+"
        },
        sig(d.required_feedback[1].abs(), 10),
    );
    let mut t = Table::new(&["quantity", "value", "unit"]).right(&[1]);
    let mut row = |q: &str, v: Option<f64>, unit: &str| {
        if let Some(v) = v {
            t.row(vec![q.into(), sig(v, 12), unit.into()]);
        }
    };
    // the distributed law's gain multiplies an averaged acceleration: N per m/s^2
    row(
        "g",
        d.g,
        match d.law {
            LawKind::Distributed | LawKind::Acceleration => "kg",
            _ => "N/m",
        },
    );
    row("window", d.window, "s");
    row("tau", d.tau, "s");
    row("g1", d.g1, "N/m");
    row("g2", d.g2, "N s/m");
    row("kd", d.kd, "N s/m");
    row("h", d.h, "s");
    row("spectral abscissa", d.spectral_abscissa, "1/s");
    row("decay margin", d.decay_margin, "1/s");
    out.push_str(&t.render());
    out.push_str(&format!(
        "\nstatus: {}\n\n",
        match d.status {
            DesignStatus::Verified => format!(
                "verified: branch {} (tau = {} s) is the smallest delay with a certified stable loop",
                d.chosen,
                sig(b.tau, 8)
            ),
            DesignStatus::NoStableBranch => format!(
                "NO STABLE BRANCH among the {} computed (every loop certified, none with a positive delay stable{}); shown: the smallest delay",
                d.branches.len(),
                // a stable tau = 0 branch is undelayed feedback, not a resonator: say so
                if d.branches.iter().any(|b| b.stable && b.tau == 0.0) {
                    "; the tau = 0 branch is stable, but it is undelayed feedback"
                } else {
                    ""
                }
            ),
            DesignStatus::NotCertified => "NOT CERTIFIED: no branch is certified stable and some root computation was not verified".into(),
            DesignStatus::Unreachable => format!(
                "UNREACHABLE: the actuator cannot still coordinate {} at {} rad/s (its residual {} m is {} of its passive amplitude)",
                d.target,
                sig(d.w, 8),
                sig(d.residual_amplitudes[d.target], 4),
                sig(
                    d.residual_amplitudes[d.target] / d.passive_amplitudes[d.target].max(f64::MIN_POSITIVE),
                    4
                )
            ),
        }
    ));
    let mut bt = Table::new(&[
        "branch",
        "g",
        "tau (s)",
        "stable",
        "abscissa (1/s)",
        "status",
    ])
    .right(&[1, 2, 4]);
    for (i, br) in d.branches.iter().enumerate() {
        bt.row(vec![
            format!("{i}{}", if i == d.chosen { " *" } else { "" }),
            opt(br.g.or(br.g1), 10),
            sig(br.tau, 10),
            if br.stable { "yes" } else { "no" }.into(),
            opt(br.spectral_abscissa, 6),
            br.status.to_string(),
        ]);
    }
    out.push_str(&bt.render());
    let mut at =
        Table::new(&["coordinate", "passive (m)", "with DR (m)", "ratio"]).right(&[1, 2, 3]);
    for (i, (p, r)) in d
        .passive_amplitudes
        .iter()
        .zip(&d.residual_amplitudes)
        .enumerate()
    {
        at.row(vec![
            format!("q{i}{}", if i == d.target { " (target)" } else { "" }),
            sig(*p, 6),
            sig(*r, 6),
            if *p > 0.0 { sig(r / p, 4) } else { "-".into() },
        ]);
    }
    out.push_str(&format!(
        "\nsteady amplitudes at w for a {} N disturbance\n{}",
        d.amplitude,
        at.render()
    ));
    out.push_str("\nrightmost roots of the chosen loop (upper half-plane)\n");
    for r in d.rightmost.iter().take(8) {
        out.push_str(&format!(
            "  {} {} {} i\n",
            sig(r.re, 12),
            if r.im < 0.0 { "-" } else { "+" },
            sig(r.im.abs(), 12)
        ));
    }
    if let Some(ts) = time {
        out.push_str(&format!(
            "\ntime response: DR on at {} s, end {} s (dt {} s): target amplitude {} m over the last three periods, {} of the passive {} m\n",
            ts.t_on,
            sig(ts.t_end, 6),
            sig(ts.dt, 4),
            sig(ts.target_amplitude, 4),
            sig(ts.ratio, 3),
            sig(ts.passive_target_amplitude, 4)
        ));
    }
    out.push('\n');
    out
}
