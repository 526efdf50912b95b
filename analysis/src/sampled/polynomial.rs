//! The sampled loop's characteristic polynomial in `z` (`docs/theory.md` 9.4), from closed
//! forms instead of the loop matrix: of degree `N + latency + 3` (filtered or difference
//! velocity) or `N + latency + 2` (exact velocity) where the loop matrix has dimension
//! `2 N + latency + 2`. With `Phi = [[a, b], [c, d]]` and `Gamma` the plant's zero-order-hold
//! discretisation, `D(z) = z^2 - (a + d) z + (a d - b c)`, `Nx(z) = Gamma0 (z - d) + b Gamma1`,
//! `Nv(z) = c Gamma0 + Gamma1 (z - a)`, and the filter `vf = (1 - alpha) (z - 1) / (T (z - alpha)) x`:
//!
//! ```text
//! filtered / difference: p(z) = D (z - alpha) z^(N+L) + Nx (g1 (z - alpha) + (1 - alpha) (kd z^N + g2) (z - 1) / T)
//! exact velocity:        p(z) = D z^(N+L) + g1 Nx + (kd z^N + g2) Nv
//! ```
//!
//! Its roots are the loop matrix's nonzero eigenvalues. Newton on `p` in factored form
//! ([`Factored`]) near `e^{i wd T}` gives the designed pair to the accuracy of the closed forms
//! rather than of a large eigenvalue problem, and the compensation ([`compensate_z`]) uses it.
//! (The expanded coefficients, [`characteristic_z`], lose that accuracy near `z = 1` as `T`
//! shrinks; every root with an enclosure comes from the factored form instead, by
//! [`crate::aberth`], 9.6.)

use super::controller::{SampledLoop, VelocityEstimate};
use crate::design::Design;
use crate::interval::Ball;
use crate::linalg::discretize;
use crate::model::Tds;
use crate::simulate::SimulateError;
use num_complex::Complex64;

/// `a + b` of two ascending coefficient lists.
fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len().max(b.len())];
    for (i, x) in a.iter().enumerate() {
        out[i] += x;
    }
    for (i, x) in b.iter().enumerate() {
        out[i] += x;
    }
    out
}

/// `a b` of two ascending coefficient lists.
fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// `z^k a`.
fn shift(a: &[f64], k: usize) -> Vec<f64> {
    let mut out = vec![0.0; k];
    out.extend_from_slice(a);
    out
}

fn scale(a: &[f64], s: f64) -> Vec<f64> {
    a.iter().map(|x| x * s).collect()
}

/// The ascending coefficients of the sampled loop's characteristic polynomial `p(z)` (module
/// docs), for `design`'s gains.
pub fn characteristic_z(design: &Design, lp: &SampledLoop) -> Result<Vec<f64>, SimulateError> {
    lp.validate()?;
    let Tds { a0, b, .. } = Tds::plant(&design.plant);
    let (phi, gamma) = discretize(&a0, &b, lp.period);
    let (pa, pb, pc, pd) = (phi[[0, 0]], phi[[0, 1]], phi[[1, 0]], phi[[1, 1]]);
    let (g0, g1v) = (gamma[0], gamma[1]);
    let den = [pa * pd - pb * pc, -(pa + pd), 1.0];
    let nx = [pb * g1v - g0 * pd, g0];
    let nv = [pc * g0 - g1v * pa, g1v];
    let n = lp.delay_samples;
    let l = lp.latency;
    let t = lp.period;
    let (g1, g2, kd) = (design.g1, design.g2, design.kd);
    // kd z^N + g2
    let mut damping = vec![0.0; n + 1];
    damping[0] += g2;
    damping[n] += kd;
    let p = match lp.velocity {
        VelocityEstimate::Exact => add(
            &add(&shift(&den, n + l), &scale(&nx, g1)),
            &mul(&damping, &nv),
        ),
        VelocityEstimate::Filtered { .. } | VelocityEstimate::Difference => {
            let alpha = lp.alpha();
            let z_alpha = [-alpha, 1.0];
            let z_one = [-1.0, 1.0];
            let control = add(
                &scale(&z_alpha, g1),
                &scale(&mul(&damping, &z_one), (1.0 - alpha) / t),
            );
            add(&shift(&mul(&den, &z_alpha), n + l), &mul(&nx, &control))
        }
    };
    Ok(p)
}

/// [`Factored::parts`]: the values at one point.
struct Parts {
    p: Complex64,
    dp: Complex64,
    dp_dg1: Complex64,
    dp_dg2: Complex64,
}

/// `p(z)` evaluated in its factored form, which keeps the accuracy that the expanded
/// coefficients lose near `z = 1` (the plant's poles `e^{lambda T}` and the filter's `alpha`
/// crowd there as `T` shrinks; the expanded `D (z - alpha)` has coefficients of size 1 whose sum
/// is of size `(w T)^2`): `p = A(z) z^m + Nx(z) C(z)` (+ the velocity branch for exact
/// velocity), with `D(z) = (z - e^{lambda1 T}) (z - e^{lambda2 T})` from the continuous poles.
#[derive(Debug, Clone, Copy)]
pub struct Factored {
    poles: [Complex64; 2],
    /// `Phi[0][1]`, `Phi[1][0]`, `Phi[0][0]`, `Phi[1][1]`.
    phi: [f64; 4],
    gamma: [f64; 2],
    alpha: f64,
    exact_velocity: bool,
    n: usize,
    m: usize,
    period: f64,
    g1: f64,
    g2: f64,
    kd: f64,
}

impl Factored {
    /// The factored characteristic function of `design` implemented as `lp`.
    pub fn new(design: &Design, lp: &SampledLoop) -> Result<Self, SimulateError> {
        lp.validate()?;
        let Tds { a0, b, .. } = Tds::plant(&design.plant);
        let (phi, gamma) = discretize(&a0, &b, lp.period);
        let p = design.plant;
        // roots of m s^2 + c s + k
        let disc = Complex64::new(p.c * p.c - 4.0 * p.m * p.k, 0.0).sqrt();
        let l1 = (-p.c + disc) / (2.0 * p.m);
        let l2 = (-p.c - disc) / (2.0 * p.m);
        let (exact_velocity, alpha) = (lp.velocity == VelocityEstimate::Exact, lp.alpha());
        Ok(Self {
            poles: [(l1 * lp.period).exp(), (l2 * lp.period).exp()],
            phi: [phi[[0, 1]], phi[[1, 0]], phi[[0, 0]], phi[[1, 1]]],
            gamma: [gamma[0], gamma[1]],
            alpha,
            exact_velocity,
            n: lp.delay_samples,
            m: lp.delay_samples + lp.latency,
            period: lp.period,
            g1: design.g1,
            g2: design.g2,
            kd: design.kd,
        })
    }

    /// The same with other gains.
    pub fn with_gains(mut self, g1: f64, g2: f64) -> Self {
        self.g1 = g1;
        self.g2 = g2;
        self
    }

    /// `p(z)`, `p'(z)`, and the derivatives of `p(z)` in `g1` and `g2`.
    pub fn eval(&self, z: Complex64) -> (Complex64, Complex64, Complex64, Complex64) {
        let parts = self.parts(z);
        (parts.p, parts.dp, parts.dp_dg1, parts.dp_dg2)
    }

    /// `p(z)` enclosed: the factored form of [`parts`](Self::parts) on discs ([`Ball`]), so
    /// the exact value of the polynomial these coefficients define lies within the radius.
    pub fn enclosed(&self, z: Complex64) -> Ball {
        let [b, c, a, d] = self.phi;
        let [g0, g1v] = self.gamma;
        let zb = Ball::point(z);
        let den = (zb - Ball::point(self.poles[0])) * (zb - Ball::point(self.poles[1]));
        let nx = zb.add_real(-d).scale(g0) + Ball::real(b) * Ball::real(g1v);
        let zn = zb.powu(self.n as u32);
        let zm = zn * zb.powu((self.m - self.n) as u32);
        let damping = zn.scale(self.kd).add_real(self.g2);
        if self.exact_velocity {
            let nv = Ball::real(c) * Ball::real(g0) + zb.add_real(-a).scale(g1v);
            den * zm + nx.scale(self.g1) + damping * nv
        } else {
            let za = zb.add_real(-self.alpha);
            let k = Ball::real(1.0).add_real(-self.alpha).divide_by(self.period);
            let zo = zb.add_real(-1.0);
            let control = za.scale(self.g1) + damping * zo * k;
            den * za * zm + nx * control
        }
    }

    /// Everything [`Factored::eval`] returns.
    /// The powers come from one `z^(N-1)` (and `z^L` with latency).
    fn parts(&self, z: Complex64) -> Parts {
        let zero = Complex64::new(0.0, 0.0);
        let [b, c, a, d] = self.phi;
        let [g0, g1v] = self.gamma;
        let (u, w) = (z - self.poles[0], z - self.poles[1]);
        let den = u * w;
        let dden = u + w;
        let nx = (z - d) * g0 + b * g1v;
        let dnx = Complex64::new(g0, 0.0);
        // z^(N-1), z^N, z^L, z^(m-1) = z^(N-1) z^L, z^m (N >= 1)
        let (zn1, zn) = if self.n == 0 {
            (zero, Complex64::new(1.0, 0.0))
        } else {
            let zn1 = z.powu(self.n as u32 - 1);
            (zn1, zn1 * z)
        };
        let zl = z.powu((self.m - self.n) as u32);
        let zm = zn * zl;
        let dzm = if self.m == 0 {
            zero
        } else if self.n == 0 {
            z.powu(self.m as u32 - 1) * self.m as f64
        } else {
            zn1 * zl * self.m as f64
        };
        let dzn = zn1 * self.n as f64;
        let damping = zn * self.kd + self.g2;
        let ddamping = dzn * self.kd;
        if self.exact_velocity {
            let nv = Complex64::new(c * g0, 0.0) + (z - a) * g1v;
            let dnv = Complex64::new(g1v, 0.0);
            let p = den * zm + nx * self.g1 + damping * nv;
            let dp = dden * zm + den * dzm + dnx * self.g1 + ddamping * nv + damping * dnv;
            Parts {
                p,
                dp,
                dp_dg1: nx,
                dp_dg2: nv,
            }
        } else {
            let za = z - self.alpha;
            let k = (1.0 - self.alpha) / self.period;
            let zo = z - 1.0;
            let control = za * self.g1 + damping * zo * k;
            let dcontrol = Complex64::new(self.g1, 0.0) + (ddamping * zo + damping) * k;
            let a_part = den * za;
            let da_part = dden * za + den;
            let p = a_part * zm + nx * control;
            let dp = da_part * zm + a_part * dzm + dnx * control + nx * dcontrol;
            Parts {
                p,
                dp,
                dp_dg1: nx * za,
                dp_dg2: nx * zo * k,
            }
        }
    }

    /// The root Newton's method reaches from `z0` (the stopping rule of [`newton_z`]).
    pub fn root_near(&self, z0: Complex64) -> Option<Complex64> {
        newton_with(
            |z| {
                let (v, d, _, _) = self.eval(z);
                (v, d)
            },
            z0,
        )
    }
}

impl crate::aberth::MonicPolynomial for Factored {
    /// `N + L + 3` (filter or difference), `N + L + 2` (exact velocity); `p` is monic.
    fn degree(&self) -> usize {
        self.m + if self.exact_velocity { 2 } else { 3 }
    }

    /// `p(z)`, `p'(z)` and a bound on the rounding of `p(z)`: the factored form evaluated on
    /// discs ([`Factored::enclosed`], `docs/theory.md` 16.1).
    fn eval(&self, z: Complex64) -> (Complex64, Complex64) {
        let parts = self.parts(z);
        (parts.p, parts.dp)
    }

    fn eval_bounded(&self, z: Complex64) -> (Complex64, Complex64, f64) {
        let p = self.enclosed(z);
        (p.mid, self.parts(z).dp, p.rad)
    }
}

/// `p(z)` and `p'(z)` by Horner's rule.
fn horner(p: &[f64], z: Complex64) -> (Complex64, Complex64) {
    let mut v = Complex64::new(0.0, 0.0);
    let mut d = Complex64::new(0.0, 0.0);
    for &c in p.iter().rev() {
        d = d * z + v;
        v = v * z + c;
    }
    (v, d)
}

/// The root of `p` Newton's method reaches from `z0` (at most 100 steps): stops at a step
/// below `4 eps |z|`, or when steps below `1e-8 |z|` stop shrinking (the rounding floor of
/// `p`); `None` if it does not converge.
pub fn newton_z(p: &[f64], z0: Complex64) -> Option<Complex64> {
    newton_with(|z| horner(p, z), z0)
}

/// Newton's method on a function given as `z -> (f(z), f'(z))`, with the stopping rule of
/// [`newton_z`].
fn newton_with(
    f: impl Fn(Complex64) -> (Complex64, Complex64),
    z0: Complex64,
) -> Option<Complex64> {
    let mut z = z0;
    let mut previous = f64::INFINITY;
    for _ in 0..100 {
        let (v, d) = f(z);
        if v == Complex64::new(0.0, 0.0) {
            return Some(z);
        }
        if d == Complex64::new(0.0, 0.0) || !d.is_finite() {
            return None;
        }
        let dz = v / d;
        let step = dz.norm();
        if step >= previous && step <= 1e-8 * z.norm() {
            return Some(z);
        }
        z -= dz;
        if step <= 4.0 * f64::EPSILON * z.norm() {
            return Some(z);
        }
        previous = step;
    }
    None
}

/// Gains compensated on the characteristic polynomial: Newton's method on `(g1, g2)` for the
/// root of `p` near `e^{i wd T}` to be exactly `e^{i wd T}`, with the exact Jacobian (`p` is
/// linear in the gains: `dz/dg = -(dp/dg)(z) / p'(z)`), `p` in its factored form
/// ([`Factored`]); stops when the residual `|ln|z|| + |arg z - wd T|` is below 1e-16 or no
/// longer halves (at most 30 steps). Returns `(g1, g2, z, iterations)`; `None` if Newton on
/// `p` fails.
pub fn compensate_z(design: &Design, lp: &SampledLoop) -> Option<(f64, f64, Complex64, usize)> {
    let target = Complex64::from_polar(1.0, design.wd * lp.period);
    let base = Factored::new(design, lp).ok()?;
    let z = base.root_near(target)?;
    compensate_from(&base, z, design, lp.period)
}

/// [`compensate_z`] from the factored polynomial `base` of `design`'s loop and its root `z`
/// near `e^{i wd T}`, already found (the sampled map has both at hand).
pub(crate) fn compensate_from(
    base: &Factored,
    mut z: Complex64,
    design: &Design,
    t: f64,
) -> Option<(f64, f64, Complex64, usize)> {
    let (mut g1, mut g2) = (design.g1, design.g2);
    let size = |z: Complex64| z.norm().ln().abs() + (z.arg() - design.wd * t).abs();
    let mut iterations = 0;
    for _ in 0..30 {
        iterations += 1;
        if size(z) <= 1e-16 {
            break;
        }
        let f = base.with_gains(g1, g2);
        let (_, dp, e1, e2) = f.eval(z);
        // residual r = (ln|z|, arg z - wd T); d ln z = dz / z
        let (j1, j2) = (-e1 / dp / z, -e2 / dp / z);
        let r = (z.norm().ln(), z.arg() - design.wd * t);
        let det = j1.re * j2.im - j2.re * j1.im;
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let d1 = (j2.im * r.0 - j2.re * r.1) / det;
        let d2 = (-j1.im * r.0 + j1.re * r.1) / det;
        let (n1, n2) = (g1 - d1, g2 - d2);
        let zn = base.with_gains(n1, n2).root_near(z)?;
        if size(zn) >= size(z) {
            break;
        }
        let stalled = size(zn) > 0.5 * size(z);
        (g1, g2, z) = (n1, n2, zn);
        if stalled {
            break;
        }
    }
    Some((g1, g2, z, iterations))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{DesignInput, design};
    use crate::plant::Plant;
    use crate::sampled::sampled_pair;

    /// Newton's method on `det(z I - M)` from `z`: `dz = 1 / tr((z I - M)^{-1})`.
    fn refine_eigenvalue(m: &ndarray::Array2<f64>, z0: Complex64) -> Complex64 {
        use faer::linalg::solvers::DenseSolveCore;
        let n = m.nrows();
        let mut z = z0;
        for _ in 0..8 {
            let a = faer::Mat::<Complex64>::from_fn(n, n, |i, j| {
                let d = if i == j { z } else { Complex64::new(0.0, 0.0) };
                d - m[[i, j]]
            });
            let inv = a.partial_piv_lu().inverse();
            let trace: Complex64 = (0..n).map(|i| inv[(i, i)]).sum();
            let dz = 1.0 / trace;
            z -= dz;
            if dz.norm() <= 4.0 * f64::EPSILON {
                break;
            }
        }
        z
    }

    fn paper() -> Design {
        let p = Plant::new(1.861, 2.495, 355.6).unwrap();
        design(&p, &DesignInput::new(0.012, 13.823)).unwrap()
    }

    #[test]
    fn the_polynomial_has_the_loop_matrix_eigenvalues() {
        let d = paper();
        for velocity in [
            VelocityEstimate::Filtered { cutoff_hz: 100.0 },
            VelocityEstimate::Difference,
            VelocityEstimate::Exact,
        ] {
            for latency in [0, 1] {
                let mut lp = SampledLoop::for_design(&d, 1e-3, velocity).unwrap();
                lp.latency = latency;
                let p = characteristic_z(&d, &lp).unwrap();
                let pair = sampled_pair(&d, &lp).unwrap();
                let z = newton_z(&p, Complex64::from_polar(1.0, d.wd * 1e-3)).unwrap();
                assert!(
                    (z - pair.z).norm() < 1e-10,
                    "{velocity:?} {latency}: {z} vs {}",
                    pair.z
                );
                // the factored form against the eigenvalue refined on det(z I - M)
                let f = Factored::new(&d, &lp).unwrap();
                let zf = f
                    .root_near(Complex64::from_polar(1.0, d.wd * 1e-3))
                    .unwrap();
                let refined =
                    refine_eigenvalue(&crate::sampled::transition_matrix(&d, &lp), pair.z);
                assert!(
                    (zf - refined).norm() < 1e-14,
                    "{velocity:?} {latency}: {zf} vs {refined}"
                );
            }
        }
    }

    #[test]
    fn compensation_on_the_polynomial_reaches_1e_10_per_second_at_any_rate() {
        let d = paper();
        for fs in [500.0, 1000.0, 8000.0, 16000.0, 20000.0] {
            for velocity in [
                VelocityEstimate::Filtered { cutoff_hz: 100.0 },
                VelocityEstimate::Difference,
                VelocityEstimate::Exact,
            ] {
                for latency in [0, 1] {
                    let mut lp = SampledLoop::for_design(&d, 1.0 / fs, velocity).unwrap();
                    lp.latency = latency;
                    let (g1, g2, z, _) = compensate_z(&d, &lp).unwrap();
                    let growth = z.norm().ln() * fs;
                    assert!(
                        growth.abs() < 1e-10,
                        "{fs} Hz {velocity:?} {latency}: {growth:e}"
                    );
                    // an independent check: the loop matrix's eigenvalue with those gains (faer),
                    // refined by Newton on det(z I - M) (f'/f = tr (z I - M)^-1) to rounding
                    let dd = Design {
                        g1,
                        g2,
                        ..d.clone()
                    };
                    let pair = sampled_pair(&dd, &lp).unwrap();
                    let m = crate::sampled::transition_matrix(&dd, &lp);
                    let refined = refine_eigenvalue(&m, pair.z);
                    let growth_m = refined.norm().ln() * fs;
                    // (|z| from a 2 N + 2 dimensional eigenproblem carries ~1e-14 of rounding,
                    // which fs turns into a growth rate)
                    assert!(
                        growth_m.abs() < 1e-10 + 1e-14 * fs,
                        "{fs} Hz {velocity:?} {latency}: eigenvalue {growth_m:e} (unrefined {:e})",
                        pair.growth_rate
                    );
                }
            }
        }
    }
}
