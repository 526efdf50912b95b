//! The scalar characteristic function: a [`Quasipolynomial`] as the finder sees it (values,
//! certified steps and enclosures from its coefficients, bounds from `bound.rs`, the grid map
//! term by term).

use super::function::{Characteristic, THETA, below_rounding, certified_modulus};
use super::geometry::Nodes;
use super::{bound, grid};
use crate::interval::Ball;
use crate::interval::rounding::{down, mul_add_up, mul_up, up};
use crate::quasipoly::{Kind, Quasipolynomial};
use ndarray::Array2;
use num_complex::Complex64;

impl Characteristic for Quasipolynomial {
    fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        Quasipolynomial::eval_with_derivative(self, s)
    }

    fn term_scale(&self, s: Complex64) -> f64 {
        Quasipolynomial::term_scale(self, s)
    }

    fn max_delay(&self) -> f64 {
        Quasipolynomial::max_delay(self)
    }

    fn kind(&self) -> Kind {
        Quasipolynomial::kind(self)
    }

    /// The strip of the exact coefficients; with radii the strip is only bounded (theory
    /// 16.9), and its right end is [`strong_abscissa_bound`](Self::strong_abscissa_bound).
    fn neutral_strip(&self) -> Option<[f64; 2]> {
        if self.is_exact() {
            bound::neutral_strip(self)
        } else {
            None
        }
    }

    fn strong_abscissa_bound(&self) -> Option<f64> {
        if self.is_exact() {
            None
        } else {
            bound::neutral_strip(self).map(|[_, beta]| beta)
        }
    }

    fn exact_chains(&self) -> Option<Vec<f64>> {
        super::commensurate::Commensurate::of(self).map(|c| c.chain_abscissas())
    }

    fn modulus_bound(&self, sigma: f64) -> Option<f64> {
        bound::modulus_bound(self, sigma)
    }

    /// Taylor's theorem with the majorant `M2` of `|q''|` on a disk
    /// ([`Quasipolynomial::second_derivative_majorant`]): `|q(s + w) - q(s)| <= |w| |q'(s)| +
    /// |w|^2 M2 / 2`, which the step keeps below `THETA m`, `m` a lower bound of the exact
    /// `|q(s)|`; every quantity enclosed (`docs/theory.md` (15), 16.2).
    fn certified_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>) {
        let max_delay = self.max_delay().max(f64::MIN_POSITIVE);
        let (v, dv) = self.eval_enclosed(s);
        let (Some(m), dvn) = (certified_modulus(&v), dv.upper()) else {
            return (v.mid, None);
        };
        if !dvn.is_finite() {
            return (v.mid, None);
        }
        let linear = if dvn > 0.0 { THETA * m / dvn } else { max };
        // The majorant M2 grows like e^{tau_max radius}: solve for the step on a disk whose
        // radius is consistent with it (at most two shrinkings).
        let mut radius = linear.min(max).min(2.0 / max_delay);
        let mut delta = 0.0;
        for _ in 0..3 {
            let m2 = self.second_derivative_majorant(s, radius);
            // largest delta with delta |q'| + delta^2 M2 / 2 <= THETA m
            delta =
                below_rounding(2.0 * THETA * m / (dvn + (dvn * dvn + 2.0 * m2 * THETA * m).sqrt()))
                    .min(radius);
            if delta >= 0.5 * radius {
                break;
            }
            radius = 2.0 * delta;
        }
        (v.mid, Some(delta.min(max)))
    }

    /// Taylor's theorem to order `K = 8` (`docs/theory.md` 12.4):
    /// `|q(s + w) - q(s)| <= sum_{k=1}^{K-1} |a_k| |w|^k + M_K |w|^K` with `a_k = q^(k)(s) / k!`
    /// (enclosed) and `M_K` a majorant of `|q^(K)| / K!` on the disk, kept below `THETA m`.
    /// Near a cluster of `m <= 7` roots the low derivatives are small with `q`, and the step
    /// stays a fraction of the distance to the cluster where the second-order step collapses;
    /// the longer of the two steps is taken.
    fn fine_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>) {
        const K: usize = 8;
        let (v, standard) = self.certified_step(s, max);
        let Some(standard) = standard else {
            return (v, None);
        };
        let taylor = self.taylor_enclosed(s, K);
        let a: Vec<f64> = taylor.iter().map(Ball::upper).collect();
        let Some(m) = certified_modulus(&taylor[0]) else {
            return (v, Some(standard));
        };
        let m = down(THETA * m);
        let bound = |delta: f64, mk: f64| {
            let mut p = delta;
            let mut total = 0.0;
            for ak in &a[1..] {
                total = mul_add_up(*ak, p, total);
                p = mul_up(p, delta);
            }
            mul_add_up(mk, p, total)
        };
        // grow the step while the bound holds on a disk of that radius
        let mut delta = standard;
        let mut trial = standard;
        for _ in 0..40 {
            trial *= 1.5;
            if trial > max {
                break;
            }
            let mk = self.derivative_majorant(s, trial, K);
            let b = bound(trial, mk);
            if b.is_nan() || b > m {
                break;
            }
            delta = trial;
        }
        (v, Some(delta.min(max)))
    }

    fn map_grid(&self, nodes: &Nodes, parallel: bool) -> (Array2<f64>, Array2<f64>) {
        grid::map_terms(self, nodes, parallel)
    }

    /// Rouche's theorem on a disk of radius `rho = 2 |q(s)| / |q'(s)|` against the linear
    /// part: `|q(s + w) - q(s) - q'(s) w| <= M2 rho^2 / 2 < |q'(s)| rho - |q(s)|` on its
    /// boundary gives exactly one root inside; `|q(s)|` bounded above and `|q'(s)|` below by
    /// their enclosures (`docs/theory.md` 16.2), so the radius holds the exact root.
    fn enclosure(&self, s: Complex64) -> Option<f64> {
        let (v, dv) = self.eval_enclosed(s);
        let (vu, dl) = (v.upper(), dv.lower());
        if !(dl > 0.0 && vu.is_finite()) {
            return None;
        }
        let mut rho = up(2.0 * up(vu / dl)).max(f64::MIN_POSITIVE);
        for _ in 0..4 {
            let m2 = self.second_derivative_majorant(s, rho);
            let rest = mul_up(mul_up(m2, rho), rho) / 2.0;
            if rest < down(down(dl * rho) - vu) {
                return Some(rho);
            }
            rho *= 4.0;
        }
        None
    }
}
