//! The paper's identification step (Sec. IV-A, `docs/theory.md` 11.3) on synthetic records of
//! Table I's plant made as the rig makes them: step tests and the sine sweep at the controller's
//! rate, the force held over each sample by the DAC, the position counted by the encoder with
//! noise. Identified by the paper's method (static k, peak picking) and by the time-domain fit
//! on the exact sampled plant; the design made from each identified plant beside Table I's,
//! and what its gains do on the true plant.

use crate::config::Config;
use crate::report::sig;
use analysis::design::Design;
use analysis::identify::{
    FrfSettings, IdentifySettings, InputHold, identify, measured, synthetic_held,
};
use analysis::plant::Plant;
use analysis::roots::RootSettings;
use analysis::simulate::Signal;
use serde::Serialize;

/// The identification step's results (`design.json`'s `identification`).
#[derive(Debug, Serialize)]
pub(super) struct PaperIdentification {
    /// Measurement noise (standard deviation) and encoder resolution of the synthetic records, m.
    pub noise: f64,
    /// The encoder's resolution, m.
    pub quantum: f64,
    /// The paper's method: k from the steps, m and c by peak picking.
    pub peak_picking: Plant,
    /// The time-domain fit on the exact sampled plant (zero-order hold).
    pub time_domain: Plant,
    /// Its standard errors of m, c, k.
    pub time_domain_std_errors: [f64; 3],
    /// Per design frequency: the design from each identified plant, and the growth rate of the
    /// designed root when those gains run on Table I's plant.
    pub designs: Vec<IdentifiedDesign>,
}

/// One design frequency, designed on the identified plants.
#[derive(Debug, Serialize)]
pub(super) struct IdentifiedDesign {
    /// The design frequency, rad/s.
    pub wd: f64,
    /// Table I's design.
    pub table: [f64; 3],
    /// `g1, g2, kd` designed on the peak-picked plant.
    pub peak_picking: [f64; 3],
    /// `g1, g2, kd` designed on the time-domain plant.
    pub time_domain: [f64; 3],
    /// Re of the root near `i wd` on Table I's plant with the peak-picked design's law, 1/s.
    pub peak_picking_growth: Option<f64>,
    /// The same with the time-domain design's law, 1/s.
    pub time_domain_growth: Option<f64>,
}

/// Runs the step: text lines for `drtk paper` and the results.
pub(super) fn paper_identification(
    config: &Config,
    designs: &[Design],
) -> anyhow::Result<(Vec<String>, PaperIdentification)> {
    let e = config
        .experiment
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("the identification step needs [experiment]"))?;
    let plant = designs[0].plant;
    let period = e.sampling_period;
    let (noise, quantum) = (1e-5, e.encoder_resolution);
    let hold = InputHold::Zoh;
    let steps: Vec<_> = [1.0, 2.0, 3.0]
        .into_iter()
        .enumerate()
        .map(|(i, f)| {
            let r = synthetic_held(&plant, Signal::Constant { value: f }, period, 30.0, hold)?;
            Ok(measured(&r, noise, quantum, i as u64))
        })
        .collect::<anyhow::Result<_>>()?;
    let id = &e.identification;
    let chirp = Signal::Chirp {
        amplitude: id.sweep_amplitude,
        f0_hz: id.sweep_start_hz,
        f1_hz: id.sweep_stop_hz,
        duration: id.sweep_duration,
        ramp: 2.0,
    };
    let sweep = measured(
        &synthetic_held(&plant, chirp, period, id.sweep_duration + 30.0, hold)?,
        noise,
        quantum,
        100,
    );
    // the paper's method and the time-domain fit, as `drtk identify` runs them
    let found = identify(
        &steps,
        std::slice::from_ref(&sweep),
        &IdentifySettings {
            frf: FrfSettings {
                band_hz: [id.sweep_start_hz, id.sweep_stop_hz],
                points: 600,
            },
            settle: 0.3,
            fix_k: false,
            hold,
        },
    )?;
    let found = found
        .sweep
        .ok_or_else(|| anyhow::anyhow!("the identification step gave no sweep result"))?;
    let pk = found.peak_picking;
    let td = found
        .time_domain
        .ok_or_else(|| anyhow::anyhow!("the identification step gave no time-domain fit"))?
        .0;
    let rel = |a: f64, b: f64| format!("{:+.1e}", (a - b) / b);
    let mut lines = vec![format!(
        "synthetic records of Table I (steps of 1, 2, 3 N; the {} N {}-{} Hz sweep), {} Hz, force held by the DAC, {:e} m encoder, {:e} m noise:",
        id.sweep_amplitude,
        id.sweep_start_hz,
        id.sweep_stop_hz,
        1.0 / period,
        quantum,
        noise
    )];
    for (name, p) in [
        ("peak picking (the paper's)", pk.plant),
        ("time-domain fit", td.plant),
    ] {
        lines.push(format!(
            "  {name}: m = {} kg ({}), c = {} N s/m ({}), k = {} N/m ({})",
            sig(p.m, 6),
            rel(p.m, plant.m),
            sig(p.c, 5),
            rel(p.c, plant.c),
            sig(p.k, 6),
            rel(p.k, plant.k)
        ));
    }
    let mut out = Vec::new();
    for d in designs {
        let redesign = |p: &Plant| -> anyhow::Result<Design> {
            let mut c = config.clone();
            c.plant = Some(*p);
            if let Some(dc) = c.design.as_mut() {
                dc.wd = Some(crate::config::OneOrMany::One(d.wd));
            }
            let mut all = crate::inputs::DesignArgs::default().designs_in(&c)?;
            Ok(all.remove(0))
        };
        let (dp, dt) = (redesign(&pk.plant)?, redesign(&td.plant)?);
        let settings = RootSettings::default();
        let growth = |x: &Design| -> anyhow::Result<Option<f64>> {
            Ok(analysis::sensitivity::root_near(&plant, &x.law(), d.wd, &settings)?.map(|s| s.re))
        };
        let (gp, gt) = (growth(&dp)?, growth(&dt)?);
        let show = |g: Option<f64>| g.map_or("not found".to_string(), |g| sig(g, 2));
        lines.push(format!(
            "  wd = {}: Table I's g1, g2 = {}, {}; from peak picking {}, {} (on Table I's plant the root moves to Re s = {} per s); from the time-domain fit {}, {} (Re s = {} per s)",
            d.wd,
            sig(d.g1, 7),
            sig(d.g2, 7),
            sig(dp.g1, 7),
            sig(dp.g2, 7),
            show(gp),
            sig(dt.g1, 7),
            sig(dt.g2, 7),
            show(gt)
        ));
        out.push(IdentifiedDesign {
            wd: d.wd,
            table: [d.g1, d.g2, d.kd],
            peak_picking: [dp.g1, dp.g2, dp.kd],
            time_domain: [dt.g1, dt.g2, dt.kd],
            peak_picking_growth: gp,
            time_domain_growth: gt,
        });
    }
    Ok((
        lines,
        PaperIdentification {
            noise,
            quantum,
            peak_picking: pk.plant,
            time_domain: td.plant,
            time_domain_std_errors: td.std_errors,
            designs: out,
        },
    ))
}
