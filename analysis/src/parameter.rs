//! The names of the quantities a study can vary or perturb, as a type.
//!
//! Parsed once at the boundary (`"g2".parse::<Parameter>()`), displayed and serialised as the
//! same name, so no module matches strings.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A named quantity of a plant, a DR law or a design input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    /// Mass `m`, kg.
    M,
    /// Damping `c`, N s/m.
    C,
    /// Stiffness `k`, N/m.
    K,
    /// Delay `h`, s.
    H,
    /// Delayed position gain `g1`, N/m.
    G1,
    /// Delayed velocity gain `g2`, N s/m.
    G2,
    /// Virtual damping `kd`, N s/m.
    Kd,
    /// Design frequency `wd`, rad/s.
    Wd,
    /// Closed-loop damping ratio `zeta_bar`.
    ZetaBar,
}

/// A name that is not a [`Parameter`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown parameter '{name}': expected one of m, c, k, h, g1, g2, kd, wd, zeta_bar")]
pub struct UnknownParameter {
    /// The name given.
    pub name: String,
}

impl Parameter {
    /// Every parameter, in declaration order.
    pub const ALL: [Parameter; 9] = [
        Parameter::M,
        Parameter::C,
        Parameter::K,
        Parameter::H,
        Parameter::G1,
        Parameter::G2,
        Parameter::Kd,
        Parameter::Wd,
        Parameter::ZetaBar,
    ];

    /// The parameters of a closed loop `(plant, law)`, the order of every sensitivity result.
    pub const LOOP: [Parameter; 7] = [
        Parameter::M,
        Parameter::C,
        Parameter::K,
        Parameter::H,
        Parameter::G1,
        Parameter::G2,
        Parameter::Kd,
    ];

    /// The name as users write it.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::M => "m",
            Parameter::C => "c",
            Parameter::K => "k",
            Parameter::H => "h",
            Parameter::G1 => "g1",
            Parameter::G2 => "g2",
            Parameter::Kd => "kd",
            Parameter::Wd => "wd",
            Parameter::ZetaBar => "zeta_bar",
        }
    }

    /// The position in [`Parameter::LOOP`], for the loop's own parameters.
    pub fn loop_index(self) -> Option<usize> {
        Parameter::LOOP.iter().position(|&p| p == self)
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Parameter {
    type Err = UnknownParameter;

    /// ```
    /// use analysis::parameter::Parameter;
    /// assert_eq!("g2".parse::<Parameter>().unwrap(), Parameter::G2);
    /// assert!("q".parse::<Parameter>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Parameter::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| UnknownParameter { name: s.into() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_parse_display_and_serde() {
        for p in Parameter::ALL {
            assert_eq!(p.to_string().parse::<Parameter>().unwrap(), p);
            let json = serde_json::to_string(&p).unwrap();
            assert_eq!(json, format!("\"{p}\""));
        }
        assert_eq!(Parameter::Kd.loop_index(), Some(6));
        assert_eq!(Parameter::Wd.loop_index(), None);
    }
}
