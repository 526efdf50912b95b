//! A matrix system's characteristic function by the path that fits it: a mechanical file
//! through its undamped modes where that applies (module `second_order`, `docs/theory.md`
//! 12.7), otherwise the first-order determinant (module `determinant`).

use super::{Determinant, SecondOrder};
use crate::model::{MAX_STATES, SystemError, SystemSpec};

/// The characteristic function of a system file.
#[derive(Debug, Clone)]
pub enum MatrixSystem {
    /// A second-order structure in modal form.
    Modal(Box<SecondOrder>),
    /// The determinant of the first-order characteristic matrix.
    Determinant(Box<Determinant>),
}

/// What a root report says about the matrix path that ran (`drtk roots --json`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatrixFacts {
    /// `second-order-modal`, `determinant-modal` or `determinant-lu`.
    pub method: &'static str,
    /// The first-order state dimension.
    pub dimension: usize,
    /// Neutral systems: the bound on the difference operator's strong spectral abscissa.
    pub strong_abscissa_bound: Option<f64>,
}

impl MatrixSystem {
    /// The modal form of a mechanical file where it applies (symmetric `M`, `K`, proportional
    /// damping, retarded feedback on at most [`super::MAX_SUPPORT`] degrees of freedom), else the
    /// first-order determinant; a mechanical file beyond [`MAX_STATES`] states that the modal
    /// form cannot take is refused with the reason.
    pub fn from_spec(spec: &SystemSpec) -> Result<Self, SystemError> {
        if spec.is_mechanical() {
            let sys = spec.to_second_order()?;
            match SecondOrder::new(&sys) {
                Ok(m) => return Ok(Self::Modal(Box::new(m))),
                Err(why) if 2 * sys.dofs() > MAX_STATES => {
                    return Err(SystemError::NotModal {
                        states: 2 * sys.dofs(),
                        limit: MAX_STATES,
                        why: why.to_string(),
                    });
                }
                Err(_) => {}
            }
        }
        Ok(Self::Determinant(Box::new(Determinant::new(
            &spec.to_tds()?,
        ))))
    }

    /// The path and the dimension.
    pub fn facts(&self) -> MatrixFacts {
        match self {
            Self::Modal(m) => MatrixFacts {
                method: "second-order-modal",
                dimension: 2 * m.dofs(),
                strong_abscissa_bound: None,
            },
            Self::Determinant(d) => d.facts(),
        }
    }
}
