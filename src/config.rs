//! The parameter file read by `drtk design --config` and `drtk paper` (`data/paper.toml`).

use analysis::design::VirtualDamping;
use analysis::plant::Plant;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `data/paper.toml`, built in so that `drtk paper` works from any directory.
pub const PAPER_TOML: &str = include_str!("../data/paper.toml");

/// A parameter file. Every section is optional, so a plant file written by another command
/// (just `[plant]`) is a valid config too; command-line flags override its values.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The plant to design for (Table I).
    pub plant: Option<Plant>,
    /// The primary structure of the absorber experiment (Table II).
    pub primary: Option<Plant>,
    /// Design choices.
    pub design: Option<DesignConfig>,
    /// Settings of the experimental platform.
    pub experiment: Option<Experiment>,
}

/// The `[design]` section.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignConfig {
    /// Delay in s.
    pub h: Option<f64>,
    /// One design frequency or several, rad/s.
    pub wd: Option<OneOrMany>,
    /// `"minimal"` or kd in N s/m.
    pub virtual_damping: Option<KdConfig>,
    /// The law: `position-velocity` (the paper's, default), `acceleration` or `distributed`
    /// (docs/theory.md section 14).
    pub law: Option<LawArg>,
    /// The distributed law's averaging window, s.
    pub window: Option<f64>,
    /// Delay branches certified for the acceleration and distributed laws (default 5).
    pub branches: Option<usize>,
}

/// A number or a list of numbers.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// One value.
    One(f64),
    /// Several values.
    Many(Vec<f64>),
}

impl OneOrMany {
    /// The values as a list.
    pub fn values(&self) -> Vec<f64> {
        match self {
            OneOrMany::One(v) => vec![*v],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}

/// `virtual_damping = "minimal"` or a number.
#[derive(Debug, Clone, Copy)]
pub enum KdConfig {
    /// `"minimal"`.
    Named(KdName),
    /// kd in N s/m.
    Value(f64),
}

/// The named virtual-damping choices.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KdName {
    /// `kd = max(0, (1 - 2 zeta) m wn)`.
    Minimal,
}

impl<'de> Deserialize<'de> for KdConfig {
    /// `"minimal"` or a number; anything else is one message naming the key and both forms
    /// (serde's own for an untagged enum names the Rust type instead).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Text(String),
            Number(f64),
        }
        let expected = "expected \"minimal\" or a number (kd in N s/m)";
        match Raw::deserialize(d)
            .map_err(|_| D::Error::custom(format!("virtual_damping: {expected}")))?
        {
            Raw::Text(t) if t == "minimal" => Ok(KdConfig::Named(KdName::Minimal)),
            Raw::Text(t) => Err(D::Error::custom(format!(
                "virtual_damping = \"{t}\": {expected}"
            ))),
            Raw::Number(v) => Ok(KdConfig::Value(v)),
        }
    }
}

impl From<KdConfig> for VirtualDamping {
    fn from(k: KdConfig) -> Self {
        match k {
            KdConfig::Named(KdName::Minimal) => VirtualDamping::Minimal,
            KdConfig::Value(kd) => VirtualDamping::Given(kd),
        }
    }
}

/// The `[experiment]` section (`docs/theory.md` section 5).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Controller sampling period, s.
    pub sampling_period: f64,
    /// The delay in samples.
    pub delay_samples: u32,
    /// Encoder resolution, pulses per revolution.
    pub encoder_counts_per_rev: u32,
    /// The encoder's resolution at the cart, m (the encoder study of `drtk paper`,
    /// `docs/theory.md` 9.7); default `1e-5`.
    #[serde(default = "default_encoder_resolution")]
    pub encoder_resolution: f64,
    /// Platform bandwidth `[lo, hi]`, rad/s.
    pub bandwidth: [f64; 2],
    /// How velocity is estimated (informative).
    pub velocity_filter: String,
    /// Cut-off of the velocity filter, Hz.
    pub velocity_cutoff_hz: f64,
    /// Experiment 1.
    pub sdof: SdofExperiment,
    /// Experiment 2.
    pub absorber: AbsorberExperiment,
    /// The identification sine sweep.
    pub identification: Identification,
}

fn default_encoder_resolution() -> f64 {
    1e-5
}

/// Experiment 1: step force, then the DR law.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SdofExperiment {
    /// Open-loop step force, N.
    pub step_force: f64,
    /// Switch-on time of the DR law, s.
    pub switch_on: f64,
    /// End of the experiment, s.
    pub duration: f64,
}

/// Experiment 2: harmonic force on the primary, DR absorber switched on later.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbsorberExperiment {
    /// Amplitude of `F(t) = F0 sin(w t)`, N.
    pub force_amplitude: f64,
    /// Switch-on time of the DR law, s.
    pub switch_on: f64,
    /// End of the experiment, s.
    pub duration: f64,
}

/// The sine sweep of the identification.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Identification {
    /// Start frequency, Hz.
    pub sweep_start_hz: f64,
    /// End frequency, Hz.
    pub sweep_stop_hz: f64,
    /// Force amplitude, N.
    pub sweep_amplitude: f64,
    /// Duration, s.
    pub sweep_duration: f64,
}

impl Config {
    /// Parses TOML text; `origin` names the source in errors.
    pub fn parse(text: &str, origin: &str) -> anyhow::Result<Self> {
        parse_toml(origin, text)
    }

    /// Reads a TOML parameter file.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read config file {}", path.display()))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The paper's parameters (the built-in copy of `data/paper.toml`).
    pub fn paper() -> Self {
        Self::parse(PAPER_TOML, "data/paper.toml").expect("the built-in data/paper.toml is valid")
    }
}

/// Parses TOML text into `T` with one-line errors, the cause first: "ORIGIN line N: reason"
/// ([`sweeps::family::parse_toml`]).
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    origin: impl std::fmt::Display,
    text: &str,
) -> anyhow::Result<T> {
    sweeps::family::parse_toml(origin, text).map_err(anyhow::Error::msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_file_has_both_tables_and_designs() {
        let c = Config::paper();
        let p = c.plant.unwrap();
        assert!((p.m - 1.861).abs() < 1e-15 && (p.k - 355.6).abs() < 1e-13);
        assert!((c.primary.unwrap().k - 763.8).abs() < 1e-13);
        assert_eq!(c.design.unwrap().wd.unwrap().values(), vec![13.823, 16.537]);
        assert_eq!(c.experiment.unwrap().delay_samples, 12);
    }

    #[test]
    fn plant_only_file_is_a_config() {
        let c = Config::parse("[plant]\nm = 1.0\nc = 0.1\nk = 4.0\n", "t").unwrap();
        assert!(c.design.is_none());
        assert!(Config::parse("[plant]\nm = 1.0\nc = 0.1\nk = 4.0\nq = 1\n", "t").is_err());
    }
}

/// The law flag and `[design] law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawArg {
    /// `u = g y(t - tau)` (structures).
    Position,
    /// `u = -(g1 y(t - h) + g2 y'(t - h)) - kd y'(t)`, the paper's.
    PositionVelocity,
    /// `u = g x''(t - tau)`.
    Acceleration,
    /// `u = (g / T) (x'(t - tau) - x'(t - tau - T))`.
    Distributed,
}

impl LawArg {
    /// The name as written in flags and files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Position => "position",
            Self::PositionVelocity => "position-velocity",
            Self::Acceleration => "acceleration",
            Self::Distributed => "distributed",
        }
    }
}
