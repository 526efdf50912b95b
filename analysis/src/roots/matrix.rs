//! A matrix system's characteristic function by the path that fits it: a mechanical file
//! through its undamped modes where that applies (module `second_order`, `docs/theory.md`
//! 12.7), otherwise the first-order determinant (module `determinant`).

use super::{Characteristic, Determinant, Nodes, RootMeasures, SecondOrder};
use crate::model::{Descriptor, DescriptorError, Expansion, MAX_STATES, SystemError, SystemSpec};
use crate::quasipoly::Kind;
use ndarray::Array2;
use num_complex::Complex64;

/// The characteristic function of a system file.
#[derive(Debug, Clone)]
pub enum MatrixSystem {
    /// A second-order structure in modal form.
    Modal(Box<SecondOrder>),
    /// The determinant of the first-order characteristic matrix.
    Determinant(Box<Determinant>),
    /// A descriptor system's determinant, expanded into a quasipolynomial (`docs/theory.md`
    /// 12.9).
    Descriptor(Box<Expanded>),
}

/// A descriptor system's expanded characteristic function and its size.
#[derive(Debug, Clone)]
pub struct Expanded {
    /// The expansion.
    pub expansion: Expansion,
    /// The system's dimension.
    pub states: usize,
    /// `descriptor-expansion`, or `scalar-expansion` for a one-state system written as
    /// matrices (its determinant is the quasipolynomial itself).
    pub method: &'static str,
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
        if let Some(d) = spec.to_descriptor()? {
            return Self::from_descriptor(&d);
        }
        if !spec.is_mechanical() {
            let tds = spec.to_tds()?;
            if tds.dimension() == 1 {
                // one state: the quasipolynomial itself, so that the scalar analyses apply (the
                // exact strip and chains of a neutral term, theory 16.8)
                // (more distinct delays than the expansion takes: the determinant below)
                let d = Descriptor {
                    e: Array2::eye(1),
                    terms: tds,
                };
                if let Ok(Self::Descriptor(mut x)) = Self::from_descriptor(&d) {
                    x.method = "scalar-expansion";
                    return Ok(Self::Descriptor(x));
                }
            }
        }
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
                Err(_) => {
                    let d = Determinant::new(&spec.to_tds()?).with_second_order(&sys);
                    return Ok(Self::Determinant(Box::new(d)));
                }
            }
        }
        Ok(Self::Determinant(Box::new(Determinant::new(
            &spec.to_tds()?,
        ))))
    }

    /// A descriptor system's determinant, expanded (`docs/theory.md` 12.9).
    pub fn from_descriptor(d: &Descriptor) -> Result<Self, SystemError> {
        let expansion = d.characteristic().map_err(|e| match e {
            DescriptorError::System(e) => e,
            DescriptorError::Determinant(e) => SystemError::Determinant(e.to_string()),
        })?;
        Ok(Self::Descriptor(Box::new(Expanded {
            expansion,
            states: d.terms.dimension(),
            method: "descriptor-expansion",
        })))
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
            Self::Descriptor(d) => MatrixFacts {
                method: d.method,
                dimension: d.states,
                strong_abscissa_bound: d.expansion.quasipolynomial.strong_abscissa_bound(),
            },
        }
    }
}

/// Both paths behind one function: every method goes to the path that was built.
macro_rules! on_path {
    ($self:ident, $q:ident => $e:expr) => {
        match $self {
            MatrixSystem::Modal($q) => $e,
            MatrixSystem::Determinant($q) => $e,
            MatrixSystem::Descriptor(d) => {
                let $q = &d.expansion.quasipolynomial;
                $e
            }
        }
    };
}

impl Characteristic for MatrixSystem {
    fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        on_path!(self, q => q.eval_with_derivative(s))
    }

    fn value(&self, s: Complex64) -> Complex64 {
        on_path!(self, q => q.value(s))
    }

    fn newton_step(&self, s: Complex64) -> Option<Complex64> {
        on_path!(self, q => q.newton_step(s))
    }

    fn term_scale(&self, s: Complex64) -> f64 {
        on_path!(self, q => q.term_scale(s))
    }

    fn root_measures(&self, s: Complex64) -> RootMeasures {
        on_path!(self, q => q.root_measures(s))
    }

    fn max_delay(&self) -> f64 {
        on_path!(self, q => q.max_delay())
    }

    fn grid_delay(&self) -> f64 {
        on_path!(self, q => q.grid_delay())
    }

    fn kind(&self) -> Kind {
        on_path!(self, q => q.kind())
    }

    fn neutral_strip(&self) -> Option<[f64; 2]> {
        on_path!(self, q => q.neutral_strip())
    }

    fn exact_chains(&self) -> Option<Vec<f64>> {
        on_path!(self, q => q.exact_chains())
    }

    fn strong_abscissa_bound(&self) -> Option<f64> {
        on_path!(self, q => q.strong_abscissa_bound())
    }

    fn modulus_bound(&self, sigma: f64) -> Option<f64> {
        on_path!(self, q => q.modulus_bound(sigma))
    }

    fn certified_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>) {
        on_path!(self, q => q.certified_step(s, max))
    }

    fn candidates(&self) -> &[Complex64] {
        on_path!(self, q => q.candidates())
    }

    fn candidates_in(&self, re: [f64; 2], im: [f64; 2]) -> Vec<Complex64> {
        on_path!(self, q => q.candidates_in(re, im))
    }

    fn fine_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>) {
        on_path!(self, q => q.fine_step(s, max))
    }

    fn winding_offset(&self, re: [f64; 2], im: [f64; 2]) -> i64 {
        on_path!(self, q => q.winding_offset(re, im))
    }

    fn map_grid(&self, nodes: &Nodes, parallel: bool) -> (Array2<f64>, Array2<f64>) {
        on_path!(self, q => q.map_grid(nodes, parallel))
    }

    fn enclosure(&self, s: Complex64) -> Option<f64> {
        on_path!(self, q => q.enclosure(s))
    }

    fn proof_gap(&self) -> Option<String> {
        match self {
            Self::Descriptor(d) => d.expansion.inexact_delay.map(|tau| {
                format!(
                    "the expansion's delay {tau:?} (a sum of the file's delays) is rounded in floating point: the roots are those of the rounded quasipolynomial, not proved for the system"
                )
            }),
            _ => None,
        }
    }
}
