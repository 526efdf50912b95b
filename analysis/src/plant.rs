//! The mass-spring-damper (1) and its closed loop under the DR law (2).

use crate::check::{
    DAMPING, DELAY, GAIN, MASS, ParameterError, STIFFNESS, magnitude_within, within,
};
use serde::{Deserialize, Serialize};

/// A single-degree-of-freedom plant `m x'' + c x' + k x = u` (1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    /// Mass in kg, > 0.
    pub m: f64,
    /// Viscous damping in N s/m, >= 0.
    pub c: f64,
    /// Stiffness in N/m, > 0.
    pub k: f64,
}

impl Plant {
    /// A validated plant.
    ///
    /// ```
    /// use analysis::plant::Plant;
    /// let p = Plant::new(1.861, 2.495, 355.6).unwrap(); // Table I
    /// assert!((p.wn() - 13.823171).abs() < 1e-6);
    /// ```
    pub fn new(m: f64, c: f64, k: f64) -> Result<Self, ParameterError> {
        let p = Self { m, c, k };
        p.validate()?;
        Ok(p)
    }

    /// Checks `m`, `c`, `k` against their ranges ([`crate::check::MASS`], `DAMPING`,
    /// `STIFFNESS`): finite, `m, k >= 1e-9`, `c >= 0`, all `<= 1e9`.
    pub fn validate(&self) -> Result<(), ParameterError> {
        within("m", self.m, MASS)?;
        within("c", self.c, DAMPING)?;
        within("k", self.k, STIFFNESS)?;
        Ok(())
    }

    /// Natural frequency `wn = sqrt(k/m)` in rad/s.
    pub fn wn(&self) -> f64 {
        (self.k / self.m).sqrt()
    }

    /// Damping ratio `zeta = c / (2 m wn)`.
    pub fn zeta(&self) -> f64 {
        self.c / (2.0 * self.m * self.wn())
    }

    /// The virtual damping that gives the loop the damping ratio `zeta_bar`:
    /// `kd = 2 (zeta_bar - zeta) m wn`, N s/m (`docs/theory.md` section 4; negative below the
    /// plant's own damping).
    pub fn virtual_damping_for(&self, zeta_bar: f64) -> f64 {
        (zeta_bar - self.zeta()) * 2.0 * self.m * self.wn()
    }
}

/// The DR law `u(t) = -g1 x(t-h) - g2 x'(t-h) - kd x'(t)` (2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrLaw {
    /// Delayed position gain in N/m.
    pub g1: f64,
    /// Delayed velocity gain in N s/m.
    pub g2: f64,
    /// Undelayed virtual damping in N s/m, >= 0.
    pub kd: f64,
    /// Delay in s, > 0.
    pub h: f64,
}

impl DrLaw {
    /// Checks `|g1|, |g2| <= 1e12`, `0 <= kd <= 1e9`, `h` in `[1e-6, 1e3]` s.
    pub fn validate(&self) -> Result<(), ParameterError> {
        magnitude_within("g1", self.g1, GAIN)?;
        magnitude_within("g2", self.g2, GAIN)?;
        within("kd", self.kd, DAMPING)?;
        within("h", self.h, DELAY)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_one_plant() {
        let p = Plant::new(1.861, 2.495, 355.6).unwrap();
        assert!((p.wn() - 13.823_171_288_870_784).abs() < 1e-14);
        assert!((p.zeta() - 0.048_494).abs() < 5e-7);
    }

    #[test]
    fn rejects_bad_plants() {
        assert!(matches!(
            Plant::new(-1.0, 0.0, 1.0),
            Err(ParameterError::NotPositive { name: "m", .. })
        ));
        assert!(matches!(
            Plant::new(1.0, -0.1, 1.0),
            Err(ParameterError::Negative { name: "c", .. })
        ));
        assert!(matches!(
            Plant::new(1.0, 0.1, f64::NAN),
            Err(ParameterError::NotFinite { name: "k", .. })
        ));
        assert!(matches!(
            Plant::new(1.0, 0.1, 0.0),
            Err(ParameterError::NotPositive { name: "k", .. })
        ));
    }
}
