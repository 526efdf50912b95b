//! Which roots a caller asks for, and the one dispatch that answers: the roots in a region,
//! every root right of a line, the rightmost roots, or a design's decay margin. The command
//! line, the Python package and the sweeps ask through [`search`], so the same question gives
//! the same report everywhere.

use super::RootError;
use super::function::Characteristic;
use super::matrix::MatrixFacts;
use super::problem::{Region, RootSettings};
use super::report::RootReport;
use super::rightmost::{DecayMargin, decay_margin, region_above, rightmost};
use super::summary::RootsSummary;

/// The question.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// Every root in the region.
    Region(Region),
    /// Every root with `Re s >= sigma`, in a region proved to hold them all
    /// ([`region_above`]).
    Above(f64),
    /// The rightmost roots: the line lowered from the right until a root is found, down to
    /// `sigma_min` ([`rightmost`]).
    Rightmost {
        /// The lowest line searched, 1/s.
        sigma_min: f64,
    },
    /// The decay margin around the designed pair `+-i wd`: the line lowered until a root
    /// other than `i wd` is found ([`decay_margin`]).
    DecayMargin {
        /// The designed frequency, rad/s.
        wd: f64,
        /// The lowest line searched, 1/s.
        sigma_min: f64,
    },
}

impl Search {
    /// The default lowest line: `-1000 / tau_max` (`tau_max` at least 1e-3 s), a thousand
    /// time constants of the longest delay.
    pub fn default_floor<F: Characteristic + ?Sized>(q: &F) -> f64 {
        -1000.0 / q.max_delay().max(1e-3)
    }
}

/// The answer: the report of the last computation (its status certifies the rest) and what
/// the question adds to it.
#[derive(Debug, Clone)]
pub struct Searched {
    /// The computation behind the answer.
    pub report: RootReport,
    /// Every root with `Re s >= complete_above` is in the report (all but a region search).
    pub complete_above: Option<f64>,
    /// The largest real part (rightmost search).
    pub spectral_abscissa: Option<f64>,
    /// The decay margin and the designed root (decay-margin search).
    pub margin: Option<DecayMargin>,
}

impl Searched {
    /// The summary `drtk roots --json` prints (and the Python package returns), for a matrix
    /// system with its facts.
    pub fn summary(
        &self,
        matrix: Option<MatrixFacts>,
        input_sha256: Option<String>,
    ) -> RootsSummary<'_> {
        RootsSummary {
            complete_above: self.complete_above,
            spectral_abscissa: self.spectral_abscissa,
            decay_margin: self.margin.as_ref().and_then(|m| m.margin),
            designed_root: self.margin.as_ref().and_then(|m| m.designed),
            input_sha256,
            ..RootsSummary::new(&self.report, matrix)
        }
    }
}

/// Answers `search` for `q` with `settings` (each mode's tolerance and status are those of the
/// routine it calls).
pub fn search<F: Characteristic + ?Sized>(
    q: &F,
    search: &Search,
    settings: &RootSettings,
) -> Result<Searched, RootError> {
    let plain = |report, complete_above| Searched {
        report,
        complete_above,
        spectral_abscissa: None,
        margin: None,
    };
    Ok(match *search {
        Search::Region(region) => plain(super::find_roots(q, &region, settings)?, None),
        Search::Above(sigma) => plain(
            super::find_roots(q, &region_above(q, sigma)?, settings)?,
            Some(sigma),
        ),
        Search::Rightmost { sigma_min } => {
            let r = rightmost(q, sigma_min, settings)?;
            Searched {
                complete_above: Some(r.sigma),
                spectral_abscissa: r.abscissa,
                report: r.report,
                margin: None,
            }
        }
        Search::DecayMargin { wd, sigma_min } => {
            let dm = decay_margin(q, wd, sigma_min, settings)?;
            Searched {
                complete_above: Some(dm.rightmost.sigma),
                spectral_abscissa: None,
                report: dm.rightmost.report.clone(),
                margin: Some(dm),
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quasipoly::Quasipolynomial;

    /// `x' = -x(t - 1)`: `q(s) = s + e^{-s}`, whose rightmost roots are `W_0(-1)` and its
    /// conjugate (Lambert W: `-0.318131505204764 +- 1.337235701430689 i`).
    fn q() -> Quasipolynomial {
        Quasipolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap()
    }

    #[test]
    fn every_mode_finds_the_lambert_pair() {
        let q = q();
        let settings = RootSettings::default();
        let w0 = (-0.318131505204764, 1.337235701430689);
        let floor = Search::default_floor(&q);
        assert_eq!(floor.to_bits(), (-1000.0f64).to_bits());
        let right = search(&q, &Search::Rightmost { sigma_min: floor }, &settings).unwrap();
        assert!((right.spectral_abscissa.unwrap() - w0.0).abs() < 1e-12);
        let above = search(&q, &Search::Above(-0.5), &settings).unwrap();
        assert_eq!(above.complete_above, Some(-0.5));
        let region = Region::new(-1.0, 1.0, 0.0, 2.0).unwrap();
        let inside = search(&q, &Search::Region(region), &settings).unwrap();
        assert_eq!(inside.complete_above, None);
        for s in [&right, &above, &inside] {
            assert_eq!(s.report.status, super::super::Status::Verified);
            let top = s.report.roots.iter().find(|r| r.im > 0.0).unwrap();
            assert!((top.re - w0.0).abs() < 1e-12 && (top.im - w0.1).abs() < 1e-12);
        }
        let summary = right.summary(None, None);
        assert_eq!(summary.spectral_abscissa, right.spectral_abscissa);
        assert!(matches!(
            search(
                &q,
                &Search::Rightmost {
                    sigma_min: f64::NAN
                },
                &settings
            ),
            Err(RootError::Parameter(_))
        ));
    }
}
