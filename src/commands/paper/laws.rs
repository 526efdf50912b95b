//! `drtk paper`, beyond the paper: the three DR laws on the paper's plant at both `wd`
//! (docs/theory.md section 14), side by side.

use crate::config::Config;
use crate::report::{Table, sig};
use analysis::design::Design;
use analysis::laws::{
    LawDesign, LawDesignStatus, LawSampling, LawSpec, design_law, sampled_law_pair,
};
use analysis::roots::{DecayMargin, RootSettings};
use analysis::sampled::{SampledLoop, VelocityEstimate, sampled_pair};

/// The averaging window of the distributed law in the table when the parameter file names
/// none, s.
pub const DEFAULT_WINDOW: f64 = 0.05;

/// The laws' designs (acceleration, then distributed, per `wd`) and the printed table;
/// returns the designs and whether each is a verified resonator or reported as not strongly
/// stable (a law that cannot be a DR at some `wd` is an answer, not a failure).
pub fn laws_table(
    config: &Config,
    designs: &[Design],
    margins: &[DecayMargin],
) -> anyhow::Result<(Vec<LawDesign>, bool)> {
    let file = config.design.clone().unwrap_or_default();
    let window = file.window.unwrap_or(DEFAULT_WINDOW);
    let settings = RootSettings::default();
    let mut t = Table::new(&[
        "wd",
        "law",
        "gains",
        "delay (s)",
        "decay margin (1/s)",
        "strongly stable",
        "sampled growth (1/s)",
        "status",
    ])
    .right(&[0, 3, 4, 6]);
    let mut out = Vec::new();
    let mut ok = true;
    for (d, m) in designs.iter().zip(margins) {
        // the paper's law, as implemented at the platform's rate with its velocity filter
        let sampled = match &config.experiment {
            Some(e) => {
                let lp = SampledLoop::for_design(
                    d,
                    e.sampling_period,
                    VelocityEstimate::Filtered {
                        cutoff_hz: e.velocity_cutoff_hz,
                    },
                )?;
                sig(sampled_pair(d, &lp)?.growth_rate, 3)
            }
            None => "-".into(),
        };
        t.row(vec![
            sig(d.wd, 6),
            "position-velocity".into(),
            format!("g1 {} N/m, g2 {} N s/m", sig(d.g1, 6), sig(d.g2, 6)),
            sig(d.h, 6),
            m.margin.map_or("-".into(), |x| sig(-x, 6)),
            "yes (retarded)".into(),
            sampled,
            if d.theorem_applies {
                "Theorem 1"
            } else {
                "outside Theorem 1"
            }
            .into(),
        ]);
        for spec in [LawSpec::Acceleration, LawSpec::Distributed { window }] {
            let l = design_law(&d.plant, spec, d.wd, 5, &settings)?;
            ok &= matches!(
                l.status,
                LawDesignStatus::Verified | LawDesignStatus::NotStronglyStable
            );
            let b = l.design();
            // at the platform's rate: the accelerometer, or the paper's velocity filter
            let sampled = match &config.experiment {
                Some(e) => {
                    let s = LawSampling {
                        period: e.sampling_period,
                        velocity: VelocityEstimate::Filtered {
                            cutoff_hz: e.velocity_cutoff_hz,
                        },
                        latency: 0,
                    };
                    sig(sampled_law_pair(&d.plant, &l.law, d.wd, &s)?.growth_rate, 3)
                }
                None => "-".into(),
            };
            t.row(vec![
                sig(d.wd, 6),
                match spec {
                    LawSpec::Distributed { window } => format!("distributed, T = {window} s"),
                    LawSpec::Acceleration => "acceleration".into(),
                },
                format!("g {} kg", sig(l.law.g, 6)),
                sig(l.law.tau, 6),
                match (b.decay_margin, &b.status) {
                    (Some(x), _) => sig(x, 6),
                    (None, Some(_)) => format!("> {}", sig(-b.sigma, 4)),
                    (None, None) => "-".into(),
                },
                match spec {
                    LawSpec::Acceleration => format!(
                        "{} (|g|/m = {})",
                        if l.strongly_stable { "yes" } else { "NO" },
                        sig(l.law.g.abs() / d.plant.m, 3)
                    ),
                    LawSpec::Distributed { .. } => "yes (retarded)".into(),
                },
                sampled,
                l.status.name().into(),
            ]);
            out.push(l);
        }
    }
    println!(
        "\nBeyond the paper: the three DR laws on the same plant (docs/theory.md section 14; the acceleration law is strongly stable above w_min = {} rad/s)\n",
        out.first()
            .and_then(|l| l.min_frequency)
            .map_or("-".into(), |w| sig(w, 6))
    );
    print!("{}", t.render());
    Ok((out, ok))
}
