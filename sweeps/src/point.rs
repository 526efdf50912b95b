//! One sweep point: the values of the parameters a spec sets, keyed by [`Parameter`], and what
//! every design-based analysis derives from them (the plant, the design input, the design).

use analysis::design::{Design, DesignInput, VirtualDamping, design};
use analysis::parameter::Parameter;
use analysis::plant::Plant;

/// The parameters a sweep point can set (fixed or as an axis), in the order of the point's
/// slots.
pub const POINT_PARAMETERS: [Parameter; 7] = [
    Parameter::M,
    Parameter::C,
    Parameter::K,
    Parameter::H,
    Parameter::Wd,
    Parameter::ZetaBar,
    Parameter::Kd,
];

/// The slot of a parameter a point can set, by its name (`None` for any other name).
pub fn slot(name: &str) -> Option<usize> {
    POINT_PARAMETERS.iter().position(|p| p.name() == name)
}

/// The names of [`POINT_PARAMETERS`], for messages.
pub fn point_parameter_names() -> String {
    POINT_PARAMETERS.map(Parameter::name).join(", ")
}

/// A point's parameter values, `None` where the spec does not set one.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Point([Option<f64>; 7]);

impl Point {
    /// A point setting the given parameters (those outside [`POINT_PARAMETERS`] are ignored).
    pub fn from_values(values: &[(Parameter, f64)]) -> Self {
        let mut p = Self::default();
        for &(q, v) in values {
            if let Some(i) = POINT_PARAMETERS.iter().position(|&r| r == q) {
                p.0[i] = Some(v);
            }
        }
        p
    }

    /// Sets slot `i` ([`slot`]).
    pub fn set_slot(&mut self, i: usize, value: f64) {
        self.0[i] = Some(value);
    }

    /// The value in slot `i`.
    pub fn slot_value(&self, i: usize) -> Option<f64> {
        self.0[i]
    }

    /// The value of `p`, when the point sets it.
    pub fn get(&self, p: Parameter) -> Option<f64> {
        POINT_PARAMETERS
            .iter()
            .position(|&q| q == p)
            .and_then(|i| self.0[i])
    }

    /// The value of `p`, or the point's failure naming it.
    pub fn need(&self, p: Parameter) -> Result<f64, String> {
        self.get(p).ok_or_else(|| format!("{p} is not set"))
    }

    /// The set parameters with their values, in slot order.
    pub fn values(&self) -> Vec<(&'static str, f64)> {
        POINT_PARAMETERS
            .iter()
            .zip(self.0)
            .filter_map(|(p, v)| v.map(|v| (p.name(), v)))
            .collect()
    }

    /// The plant `(m, c, k)`.
    pub fn plant(&self) -> Result<Plant, String> {
        Plant::new(
            self.need(Parameter::M)?,
            self.need(Parameter::C)?,
            self.need(Parameter::K)?,
        )
        .map_err(|e| e.to_string())
    }

    /// The design input at `(h, wd)`: `kd` given, or from `zeta_bar`, or the minimal one.
    pub fn design_input(&self, plant: &Plant) -> Result<DesignInput, String> {
        let mut input = DesignInput::new(self.need(Parameter::H)?, self.need(Parameter::Wd)?);
        if let Some(kd) = self.get(Parameter::Kd) {
            input.virtual_damping = VirtualDamping::Given(kd);
        } else if let Some(zb) = self.get(Parameter::ZetaBar) {
            input.virtual_damping = VirtualDamping::Given(plant.virtual_damping_for(zb));
        }
        Ok(input)
    }

    /// The paper's design at this point ([`Point::design_input`]).
    pub fn design(&self) -> Result<Design, String> {
        let plant = self.plant()?;
        design(&plant, &self.design_input(&plant)?).map_err(|e| e.to_string())
    }
}
