//! Invariants of the tuning algorithm and of quasipolynomial evaluation, over random admissible
//! plants and designs and random quasipolynomials.

use analysis::Complex64;
use analysis::design::{DesignInput, design};
use analysis::plant::Plant;
use analysis::quasipoly::{Layout, QuasipolySpec, Quasipolynomial};
use proptest::prelude::*;
use std::f64::consts::PI;

/// A random lightly or well damped plant.
fn plant() -> impl Strategy<Value = Plant> {
    (0.1f64..20.0, 0.0f64..0.95, 1.0f64..1.0e4).prop_map(|(m, zeta, k)| {
        let wn = (k / m).sqrt();
        Plant::new(m, 2.0 * zeta * m * wn, k).unwrap()
    })
}

/// A plant with an admissible delay (a fraction of bound (8)) and a fraction of (0, w_hat).
fn admissible() -> impl Strategy<Value = (Plant, f64, f64)> {
    (plant(), 0.01f64..0.99, 0.01f64..0.99)
}

fn design_for(p: &Plant, h_frac: f64, w_frac: f64) -> analysis::design::Design {
    // d = max(1, 2 zeta) with minimal virtual damping
    let d = (2.0 * p.zeta()).max(1.0);
    let a = p.wn();
    let h_max = (3.0 * PI / (2.0 * a * d)).min(d / ((2f64.sqrt() + 1.0).powi(2) * a));
    let h = h_frac * h_max;
    let w_hat = design(p, &DesignInput::new(h, 1e-9)).unwrap().w_hat;
    design(p, &DesignInput::new(h, w_frac * w_hat)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn designed_pair_is_a_root((p, hf, wf) in admissible()) {
        let d = design_for(&p, hf, wf);
        prop_assert!(d.theorem_applies);
        let q = d.quasipolynomial();
        let s = Complex64::new(0.0, d.wd);
        let rel = q.eval(s).norm() / q.term_scale(s);
        prop_assert!(rel <= 1e-12, "|q(i wd)| / term size = {rel:e}");
        // the plant's own closed loop (4) with the gains agrees
        let f = d.closed_loop().characteristic().unwrap();
        prop_assert!(f.eval(s).norm() <= 1e-12 * f.term_scale(s));
    }

    #[test]
    fn w_hat_is_the_first_return_to_b1_equals_minus_a_squared((p, hf, _wf) in admissible()) {
        let d = design_for(&p, hf, 0.5);
        let fam = d.family();
        prop_assert!(d.w_hat > 0.0 && d.w_hat < PI / d.h);
        let a2 = d.a * d.a;
        let scale = a2 + d.w_hat * d.w_hat + d.a * d.d * d.w_hat;
        let end = fam.point(d.w_hat);
        prop_assert!((end.b1 + a2).abs() <= 1e-12 * scale, "b1(w_hat) + a^2 = {:e}", end.b1 + a2);
        // before w_hat the curve stays on the side b1 > -a^2
        for i in 1..400 {
            let w = d.w_hat * f64::from(i) / 400.0;
            prop_assert!(fam.point(w).b1 + a2 > 0.0, "b1({w}) <= -a^2 before w_hat = {}", d.w_hat);
        }
    }
}

/// A random quasipolynomial: up to 4 terms, degree up to 4, delays up to 3.
fn quasipolynomial() -> impl Strategy<Value = QuasipolySpec> {
    prop::collection::vec(
        (0.0f64..3.0, prop::collection::vec(-5.0f64..5.0, 1..=5)),
        1..=4,
    )
    .prop_map(|terms| {
        let (delays, mut coefs): (Vec<f64>, Vec<Vec<f64>>) = terms.into_iter().unzip();
        // a delay-free principal term of the highest degree, so the spec is never zero
        let n = coefs.iter().map(Vec::len).max().unwrap();
        let mut principal = vec![0.5; n + 1];
        principal[n] = 1.0;
        coefs.push(principal);
        let mut delays = delays;
        delays.push(0.0);
        QuasipolySpec { delays, coefs }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn analytic_derivative_matches_finite_differences(
        spec in quasipolynomial(), re in -3.0f64..3.0, im in -10.0f64..10.0,
    ) {
        let q = spec.to_quasipolynomial(Layout::Ascending).unwrap();
        let s = Complex64::new(re, im);
        let (_, dq) = q.eval_with_derivative(s);
        // fourth-order central difference along the real axis (q is analytic), step 1e-3:
        // truncation error ~ step^4 |q^(5)| / 30, well under the tolerance for these sizes
        let h = 1e-3;
        let at = |x: f64| q.eval(s + Complex64::new(x, 0.0));
        let fd = (at(-2.0 * h) - at(2.0 * h) + 8.0 * (at(h) - at(-h))) / (12.0 * h);
        // truncation ~ h^4 |q^(5)| / 30 and rounding ~ eps |q| / h, both bounded by the term
        // size times (1 + tau + degree)^5
        let scale = q.term_scale(s) * (1.0 + q.max_delay() + 4.0).powi(5);
        prop_assert!((dq - fd).norm() <= 1e-10 * scale, "q' = {dq}, finite difference {fd}");
    }

    #[test]
    fn qpmr_layout_equals_ascending(spec in quasipolynomial()) {
        let width = spec.coefs.iter().map(Vec::len).max().unwrap();
        let qpmr = QuasipolySpec {
            delays: spec.delays.clone(),
            // MATLAB rows: descending powers, zero-padded on the left to a common width
            coefs: spec.coefs.iter().map(|row| {
                let mut r = vec![0.0; width - row.len()];
                r.extend(row.iter().rev());
                r
            }).collect(),
        };
        prop_assert_eq!(
            qpmr.to_quasipolynomial(Layout::Qpmr).unwrap(),
            spec.to_quasipolynomial(Layout::Ascending).unwrap()
        );
    }

    #[test]
    fn merging_duplicate_delays_preserves_the_values(
        spec in quasipolynomial(), re in -2.0f64..2.0, im in -5.0f64..5.0,
    ) {
        // splitting every row into two halves at the same delay changes nothing
        let q = spec.to_quasipolynomial(Layout::Ascending).unwrap();
        let halves: Vec<Vec<f64>> = spec.coefs.iter().map(|r| r.iter().map(|c| c / 2.0).collect()).collect();
        let split = Quasipolynomial::new(
            spec.delays.iter().chain(&spec.delays).copied().collect(),
            halves.iter().chain(&halves).cloned().collect(),
        ).unwrap();
        let s = Complex64::new(re, im);
        prop_assert!((q.eval(s) - split.eval(s)).norm() <= 1e-13 * q.term_scale(s));
        prop_assert_eq!(q.delays(), split.delays());
    }
}
