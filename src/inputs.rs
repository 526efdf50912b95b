//! Inputs: command-line flags over a parameter file, parsed and validated once into a plant
//! and design inputs. Every command that designs a DR goes through [`DesignArgs`], so the
//! design a command reports is the design it analyses or simulates.

use crate::config::{Config, LawArg};
use analysis::design::{Design, DesignInput, VirtualDamping, design};
use analysis::plant::Plant;
use anyhow::{Context, anyhow};
use clap::Args;
use std::path::PathBuf;

/// `flag`, else `file`, else the error "missing WHAT".
fn pick(flag: Option<f64>, file: Option<f64>, what: &str) -> anyhow::Result<f64> {
    flag.or(file).ok_or_else(|| anyhow!("missing {what}"))
}

/// Flags shared by every command that designs a DR (`design`, and later `roots --design`,
/// `sensitivity`).
#[derive(Debug, Clone, Default, Args)]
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
    /// The parameter file the flags name, or `fallback` without `--config`.
    pub fn config_or(&self, fallback: impl FnOnce() -> Config) -> anyhow::Result<Config> {
        match &self.config {
            Some(path) => Config::load(path),
            None => Ok(fallback()),
        }
    }

    /// The plant, delay and virtual damping, flags over `config`: everything of a design but
    /// its frequency (what the boundary of Gamma depends on).
    pub fn loop_in(&self, config: &Config) -> anyhow::Result<(Plant, f64, VirtualDamping)> {
        let plant = self.plant_in(config)?;
        let design_cfg = config.design.clone().unwrap_or_default();
        let h = pick(self.h, design_cfg.h, "--h (or [design] h in --config)")?;
        let virtual_damping = match (self.kd, design_cfg.virtual_damping) {
            (Some(kd), _) => VirtualDamping::Given(kd),
            (None, Some(k)) => k.into(),
            (None, None) => VirtualDamping::Minimal,
        };
        Ok((plant, h, virtual_damping))
    }

    /// The plant, flags over `config` (validated by the analysis that takes it).
    pub fn plant_in(&self, config: &Config) -> anyhow::Result<Plant> {
        let plant_cfg = config.plant;
        Ok(Plant {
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
        })
    }

    /// The acceleration or distributed law the flags ask for (`law`, the window from
    /// `window` or `[design] window`), refusing the flags of the paper's law (`--h`, `--kd`,
    /// `--outside-theorem`: these laws' delay comes from the tuning).
    pub fn law_spec(
        &self,
        config: &Config,
        law: LawArg,
        window: Option<f64>,
    ) -> anyhow::Result<analysis::laws::LawSpec> {
        use analysis::laws::LawSpec;
        if self.h.is_some() || self.kd.is_some() || self.outside_theorem {
            return Err(anyhow!(
                "--h, --kd and --outside-theorem belong to the position-velocity law: the {} law's delay comes from the tuning",
                law.name()
            ));
        }
        let file = config.design.as_ref().and_then(|d| d.window);
        match law {
            LawArg::Distributed => Ok(LawSpec::Distributed {
                window: window.or(file).ok_or_else(|| {
                    anyhow!("missing --window (or [design] window in --config): the distributed law's averaging window, s")
                })?,
            }),
            LawArg::Acceleration if window.is_none() => Ok(LawSpec::Acceleration),
            LawArg::Acceleration => Err(anyhow!("--window belongs to the distributed law")),
            other => Err(anyhow!(
                "--law {}: not the acceleration or distributed law",
                other.name()
            )),
        }
    }

    /// The design frequencies: `--wd`, or `[design] wd` (one or a list).
    pub fn frequencies_in(&self, config: &Config) -> anyhow::Result<Vec<f64>> {
        let wds = match (self.wd, config.design.as_ref().and_then(|d| d.wd.as_ref())) {
            (Some(wd), _) => vec![wd],
            (None, Some(list)) => list.values(),
            (None, None) => return Err(anyhow!("missing --wd (or [design] wd in --config)")),
        };
        if wds.is_empty() {
            return Err(anyhow!(
                "[design] wd is an empty list: give at least one frequency"
            ));
        }
        Ok(wds)
    }

    /// The plant and the design inputs (one per frequency), flags over `config`.
    pub fn resolve_in(&self, config: &Config) -> anyhow::Result<(Plant, Vec<DesignInput>)> {
        let (plant, h, virtual_damping) = self.loop_in(config)?;
        let wds = self.frequencies_in(config)?;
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

    /// Every design the flags ask for (parameter file: `--config`, or none).
    pub fn designs(&self) -> anyhow::Result<Vec<Design>> {
        self.designs_in(&self.config_or(Config::default)?)
    }

    /// Every design the flags ask for, flags over `config`.
    pub fn designs_in(&self, config: &Config) -> anyhow::Result<Vec<Design>> {
        let (plant, inputs) = self.resolve_in(config)?;
        inputs
            .iter()
            .map(|input| {
                design(&plant, input).with_context(|| format!("design for wd = {}", input.wd))
            })
            .collect()
    }
}

/// `LO:HI` of `flag`.
pub fn parse_range(flag: &str, text: &str) -> anyhow::Result<[f64; 2]> {
    let usage = || format!("{flag} '{text}': expected LO:HI");
    let (lo, hi) = text.split_once(':').with_context(usage)?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(usage)
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if lo >= hi {
        return Err(anyhow!(
            "{flag} '{text}': the range is empty (LO must be below HI)"
        ));
    }
    Ok([lo, hi])
}
