//! `drtk identify`: m, c, k from step tests and a sine sweep (CSV files of t, u, x).

use crate::report::sig;
use analysis::identify::{
    FrfSettings, Identification, IdentifyError, IdentifySettings, InputHold, MAX_FRF_POINTS,
    Record, SweepIdentification, identify, measured, synthetic_held,
};
use analysis::plant::Plant;
use analysis::simulate::Signal;
use anyhow::{Context, anyhow, bail};
use clap::Args;
use std::path::{Path, PathBuf};

/// `drtk identify` flags.
#[derive(Debug, Clone, Args)]
pub struct IdentifyCommand {
    /// Step-test records (CSV): the static stiffness k from their steady states.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    step: Vec<PathBuf>,
    /// Sine-sweep records (CSV) of the plant: frequency response (H1 over the records, with
    /// their coherence when there are two or more), peak picking, the least-squares fit and the
    /// joint time-domain fit (one initial state per record, so records may start moving or
    /// end mid-sweep).
    #[arg(long, value_name = "FILE", num_args = 1..)]
    sweep: Vec<PathBuf>,
    /// Column names for time, force and displacement (default t=t,u=u,x=x).
    #[arg(long, value_name = "t=NAME,u=NAME,x=NAME")]
    columns: Option<String>,
    /// Band of the frequency response, Hz (default: the paper's sweep, 0.1,6).
    #[arg(long, value_name = "LO,HI", default_value = "0.1,6")]
    band: String,
    /// Frequencies of the response over the band.
    #[arg(long, default_value_t = 600)]
    points: usize,
    /// The settled part of each step record: its last fraction of the duration.
    #[arg(long, default_value_t = 0.3)]
    settle: f64,
    /// Fix k from the step tests in the least-squares fit (fit m and c only).
    #[arg(long)]
    fix_k: bool,
    /// How the force samples acted on the rig: zoh (held over each sample, what a DAC does),
    /// foh (linear between samples) or continuous (a continuous force, only sampled). With
    /// zoh or foh the sweep is also fitted in the time domain on the exact sampled plant,
    /// which is then the identified plant; continuous keeps the frequency-domain fit alone.
    #[arg(long, value_name = "zoh|foh|continuous", default_value = "zoh")]
    input_hold: InputHold,
    /// Write the fitted plant as a parameter file for `drtk design --config`.
    #[arg(long, value_name = "FILE")]
    write_plant: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also write DIR/frf.csv: the measured response and both models' at every frequency
    /// (columns omega, measured_re, measured_im, fit_re, fit_im, peak_re, peak_im, and
    /// coherence with several sweep records).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Instead: write synthetic experiments of Table I's plant into DIR (steps_1N.csv,
    /// steps_2N.csv, steps_3N.csv and sweep.csv; the paper's 0.772 N, 0.1-6 Hz, 90 s sweep at
    /// 1 kHz, then 30 s of rest), the force applied as --input-hold says (default zoh: held
    /// over each sample, as the rig's DAC does), with --noise and --quantum.
    #[arg(long, value_name = "DIR")]
    synthetic: Option<PathBuf>,
    /// Synthetic displacement noise, standard deviation in m.
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Synthetic encoder resolution in m (0: none).
    #[arg(long, default_value_t = 0.0)]
    quantum: f64,
}

struct Columns {
    t: String,
    u: String,
    x: String,
}

fn parse_columns(text: Option<&str>) -> anyhow::Result<Columns> {
    let mut c = Columns {
        t: "t".into(),
        u: "u".into(),
        x: "x".into(),
    };
    if let Some(text) = text {
        for item in text.split(',') {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| anyhow!("--columns: '{item}' is not key=NAME (t, u or x)"))?;
            let v = v.trim().to_string();
            match k.trim() {
                "t" => c.t = v,
                "u" => c.u = v,
                "x" => c.x = v,
                other => bail!("--columns: unknown key '{other}' (expected t, u or x)"),
            }
        }
    }
    Ok(c)
}

/// Reads a record: a CSV file with a header naming the columns; errors name file and line.
fn read_record(path: &Path, cols: &Columns) -> anyhow::Result<Record> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let header = r
        .headers()
        .with_context(|| format!("{}: no header line", path.display()))?
        .clone();
    let find = |name: &str| {
        header.iter().position(|h| h.trim() == name).ok_or_else(|| {
            anyhow!(
                "{}, line 1: no column '{name}' (columns: {}; choose with --columns)",
                path.display(),
                header.iter().collect::<Vec<_>>().join(", ")
            )
        })
    };
    let (it, iu, ix) = (find(&cols.t)?, find(&cols.u)?, find(&cols.x)?);
    let (mut t, mut u, mut x) = (Vec::new(), Vec::new(), Vec::new());
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{}, line {line}", path.display()))?;
        let get = |j: usize, name: &str| -> anyhow::Result<f64> {
            let s = rec.get(j).unwrap_or("").trim();
            s.parse::<f64>().map_err(|_| {
                anyhow!(
                    "{}, line {line}: {name} = '{s}' is not a number",
                    path.display()
                )
            })
        };
        t.push(get(it, &cols.t)?);
        u.push(get(iu, &cols.u)?);
        x.push(get(ix, &cols.x)?);
    }
    Record::new(t, u, x).map_err(|e| match e {
        IdentifyError::NotFinite { index, .. } | IdentifyError::NotMonotone { index, .. } => {
            anyhow!("{}, line {}: {e}", path.display(), index + 2)
        }
        other => anyhow!("{}: {other}", path.display()),
    })
}

fn write_record(path: &Path, r: &Record) -> anyhow::Result<()> {
    let mut w = crate::output::csv_writer();
    w.write_record(["t", "u", "x"])?;
    for i in 0..r.t.len() {
        w.write_record([r.t[i].to_string(), r.u[i].to_string(), r.x[i].to_string()])?;
    }
    crate::output::finish_csv(path, w)
}

fn write_synthetic(dir: &Path, cmd: &IdentifyCommand) -> anyhow::Result<()> {
    use analysis::check::{Range, within};
    within("noise", cmd.noise, Range { lo: 0.0, hi: 1.0 })?;
    within("quantum", cmd.quantum, Range { lo: 0.0, hi: 1.0 })?;
    if cmd.quantum > 0.0 {
        // a resolution below 1e-12 m overflows x / q
        within("quantum", cmd.quantum, Range { lo: 1e-12, hi: 1.0 })?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let plant = Plant::new(1.861, 2.495, 355.6)?;
    for (i, f) in [1.0, 2.0, 3.0].into_iter().enumerate() {
        let r = synthetic_held(
            &plant,
            Signal::Constant { value: f },
            1e-3,
            30.0,
            cmd.input_hold,
        )?;
        let r = measured(&r, cmd.noise, cmd.quantum, i as u64);
        write_record(&dir.join(format!("steps_{f}N.csv")), &r)?;
    }
    let chirp = Signal::Chirp {
        amplitude: 0.772,
        f0_hz: 0.1,
        f1_hz: 6.0,
        duration: 90.0,
        ramp: 2.0,
    };
    let r = measured(
        &synthetic_held(&plant, chirp, 1e-3, 120.0, cmd.input_hold)?,
        cmd.noise,
        cmd.quantum,
        100,
    );
    write_record(&dir.join("sweep.csv"), &r)?;
    println!(
        "wrote steps_1N.csv, steps_2N.csv, steps_3N.csv and sweep.csv (Table I plant, force applied with a {:?} hold, noise {} m, quantum {} m) into {}",
        cmd.input_hold,
        cmd.noise,
        cmd.quantum,
        dir.display()
    );
    Ok(())
}

/// Runs `drtk identify`.
pub fn run(cmd: &IdentifyCommand) -> anyhow::Result<()> {
    if let Some(dir) = &cmd.synthetic {
        return write_synthetic(dir, cmd);
    }
    if cmd.step.is_empty() && cmd.sweep.is_empty() {
        bail!("give --step FILES (static stiffness) and/or --sweep FILE (frequency response)");
    }
    let cols = parse_columns(cmd.columns.as_deref())?;
    let band: Vec<f64> = cmd
        .band
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("--band '{}': expected LO,HI in Hz", cmd.band))?;
    let [lo, hi] = band.as_slice() else {
        bail!("--band '{}': expected LO,HI in Hz", cmd.band);
    };
    if cmd.fix_k && cmd.step.is_empty() {
        bail!("--fix-k needs --step records for k");
    }
    if !cmd.sweep.is_empty() && !(3..=MAX_FRF_POINTS).contains(&cmd.points) {
        bail!(
            "--points = {}: must be in [3, {MAX_FRF_POINTS}] (each frequency transforms every sample)",
            cmd.points
        );
    }
    let read = |paths: &[PathBuf]| -> anyhow::Result<Vec<Record>> {
        paths.iter().map(|p| read_record(p, &cols)).collect()
    };
    let (steps, sweeps) = (read(&cmd.step)?, read(&cmd.sweep)?);
    let id = identify(
        &steps,
        &sweeps,
        &IdentifySettings {
            frf: FrfSettings {
                band_hz: [*lo, *hi],
                points: cmd.points,
            },
            settle: cmd.settle,
            fix_k: cmd.fix_k,
            hold: cmd.input_hold,
        },
    )?;
    let stiffness = id.stiffness.as_ref();
    let plant = id.sweep.as_ref().map(|s| s.plant);
    if let (Some(dir), Some(s)) = (&cmd.out, &id.sweep) {
        write_frf(dir, &s.frf, &s.fit.plant, &s.peak_picking.plant)?;
    }
    if !cmd.json {
        if let Some(s) = stiffness {
            print_stiffness(s);
        }
        if let Some(s) = &id.sweep {
            print_sweep(cmd, s, stiffness.is_some(), sweeps.len());
        }
    }
    if let Some(path) = &cmd.write_plant {
        let Some(p) = plant else {
            bail!("--write-plant needs --sweep (m and c come from the frequency response)");
        };
        let text = format!(
            "# identified by drtk identify from {}\n[plant]\nm = {:?}   # kg\nc = {:?}   # N s/m\nk = {:?}   # N/m\n",
            cmd.sweep
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            p.m,
            p.c,
            p.k
        );
        crate::output::write_file(path, text.as_bytes())?;
        if !cmd.json {
            println!("\nplant written to {}", path.display());
        }
    }
    if cmd.json {
        println!("{}", serde_json::to_string_pretty(&json_report(cmd, &id)?)?);
    }
    Ok(())
}

/// The JSON of `drtk identify --json`: the stiffness, both frequency-domain plants with their
/// validation, the coherence, the time-domain fit, the identified plant and its step
/// validation.
fn json_report(
    cmd: &IdentifyCommand,
    id: &Identification,
) -> anyhow::Result<serde_json::Map<String, serde_json::Value>> {
    use serde_json::{Value, json, to_value};
    let mut out = serde_json::Map::new();
    if let Some(s) = &id.stiffness {
        out.insert("stiffness".into(), to_value(s)?);
    }
    if let Some(s) = &id.sweep {
        out.insert("peak_picking".into(), to_value(s.peak_picking)?);
        out.insert("fit".into(), to_value(&s.fit)?);
        out.insert(
            "validation_fit_percent".into(),
            json!({ "fit": s.fit_validation, "peak_picking": s.peak_validation }),
        );
        if let Some([min, mean]) = s.coherence {
            out.insert("coherence".into(), json!({ "min": min, "mean": mean }));
        }
        if let Some((td, worst)) = &s.time_domain {
            out.insert("time_domain".into(), to_value(td)?);
            out.insert("validation_time_domain_percent".into(), json!(worst));
        }
        out.insert("plant".into(), to_value(Some(s.plant))?);
        if !s.step_validation.is_empty() {
            let steps = cmd
                .step
                .iter()
                .zip(&s.step_validation)
                .map(|(path, v)| json!({ "file": path.display().to_string(), "fit_percent": v }))
                .collect();
            out.insert("step_validation".into(), Value::Array(steps));
        }
    }
    Ok(out)
}

/// The text report of the sweep records' identification.
fn print_sweep(cmd: &IdentifyCommand, s: &SweepIdentification, k_from_steps: bool, records: usize) {
    let (pk, f) = (&s.peak_picking, &s.fit);
    println!(
        "\nPeak picking (k from {}): peak {} rad/s, half-power {}..{} rad/s",
        if k_from_steps { "the steps" } else { "the fit" },
        sig(pk.omega_peak, 6),
        sig(pk.half_power[0], 6),
        sig(pk.half_power[1], 6)
    );
    println!(
        "  wn = {} rad/s, zeta = {}: m = {} kg, c = {} N s/m; validation fit {} %",
        sig(pk.wn, 6),
        sig(pk.zeta, 4),
        sig(pk.plant.m, 5),
        sig(pk.plant.c, 4),
        sig(s.peak_validation, 4)
    );
    let se = |i: usize| f.std_errors[i].map_or("fixed or at bound".into(), |s| sig(s, 2));
    println!(
        "\nLeast-squares fit of 1/H = k - m w^2 + i c w (m, c, k >= 0, clarabel {}):",
        f.solver_status
    );
    println!(
        "  m = {} kg (se {}), c = {} N s/m (se {}), k = {} N/m (se {})",
        sig(f.plant.m, 6),
        se(0),
        sig(f.plant.c, 5),
        se(1),
        sig(f.plant.k, 6),
        se(2)
    );
    println!(
        "  relative residual rms {}; validation fit {} %",
        sig(f.residual_rms, 3),
        sig(s.fit_validation, 4)
    );
    if let Some((td, td_v)) = &s.time_domain {
        println!(
            "\nTime-domain fit on the exact sampled plant ({:?} hold, {} iterations, {:?}):",
            td.hold, td.iterations, td.status
        );
        println!(
            "  m = {} kg (se {}), c = {} N s/m (se {}), k = {} N/m (se {})",
            sig(td.plant.m, 7),
            sig(td.std_errors[0], 2),
            sig(td.plant.c, 6),
            sig(td.std_errors[1], 2),
            sig(td.plant.k, 7),
            sig(td.std_errors[2], 2)
        );
        println!(
            "  residual rms {} m; validation fit {} %{}; this is the identified plant",
            sig(td.residual_rms, 3),
            sig(*td_v, 4),
            if td.records.len() > 1 {
                " (the worst record)"
            } else {
                ""
            }
        );
        if td.records.len() > 1 {
            for (path, r) in cmd.sweep.iter().zip(&td.records) {
                println!(
                    "    {}: from x0 = {} m, v0 = {} m/s; residual rms {} m, max {} m; fit {} %",
                    path.display(),
                    sig(r.initial_state[0], 4),
                    sig(r.initial_state[1], 4),
                    sig(r.residual_rms, 3),
                    sig(r.residual_max, 3),
                    sig(r.fit_percent, 6)
                );
            }
        }
    }
    if let Some([min, mean]) = s.coherence {
        println!(
            "\nCoherence of the {records} sweep records over the band: mean {}, lowest {}",
            sig(mean, 6),
            sig(min, 4)
        );
    }
}

fn write_frf(
    dir: &Path,
    frf: &[analysis::identify::FrfPoint],
    fit: &Plant,
    peak: &Plant,
) -> anyhow::Result<()> {
    let path = dir.join("frf.csv");
    let mut w = crate::output::csv_writer();
    let with_coherence = frf.iter().all(|p| p.coherence.is_some());
    let mut header = vec![
        "omega",
        "measured_re",
        "measured_im",
        "fit_re",
        "fit_im",
        "peak_re",
        "peak_im",
    ];
    if with_coherence {
        header.push("coherence");
    }
    w.write_record(&header)?;
    // H = 1 / (k - m w^2 + i c w), as (re, im)
    let model = |p: &Plant, w: f64| {
        let (a, b) = (p.k - p.m * w * w, p.c * w);
        let d = a * a + b * b;
        (a / d, -b / d)
    };
    for pt in frf {
        let (a, b) = (model(fit, pt.omega), model(peak, pt.omega));
        let mut row = vec![pt.omega, pt.h.re, pt.h.im, a.0, a.1, b.0, b.1];
        row.extend(pt.coherence.filter(|_| with_coherence));
        w.write_record(row.iter().map(|x| x.to_string()))?;
    }
    crate::output::finish_csv(&path, w)
}

fn print_stiffness(s: &analysis::identify::Stiffness) {
    println!(
        "Static stiffness from {} step tests: k = {} N/m{}",
        s.levels.len(),
        sig(s.k, 6),
        s.std_error
            .map_or(String::new(), |e| format!(" (se {})", sig(e, 2)))
    );
    for l in &s.levels {
        println!(
            "  F = {} N: x = {} m (spread {} m)",
            sig(l.force, 4),
            sig(l.displacement, 6),
            sig(l.spread, 2)
        );
    }
}
