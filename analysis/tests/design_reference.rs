//! The paper's design numbers against independent references: the 30-digit values of
//! data/reference/design_reference.json (mpmath), the 30-digit DR cases of roots.json and the
//! exact gains of simulation.json (`drtk paper` end to end is in the root package's
//! tests/paper.rs).

mod common;

use analysis::design::{Design, DesignInput, design};
use analysis::{Complex64, plant::Plant};
use common::*;

fn paper_designs() -> [Design; 2] {
    [13.823, 16.537].map(|wd| design(&table_one(), &DesignInput::new(0.012, wd)).unwrap())
}

fn assert_rel(name: &str, got: f64, want: f64, tol: f64) {
    let rel = (got - want).abs() / want.abs().max(f64::MIN_POSITIVE);
    assert!(
        rel <= tol,
        "{name}: got {got:.17e}, want {want:.17e}, relative error {rel:.1e} > {tol:.0e}"
    );
}

#[test]
fn every_design_number_matches_the_30_digit_reference() {
    let reference = reference_json("design_reference.json");
    let v = &reference["values"];
    let [d1, d2] = paper_designs();
    let primary = Plant::new(2.793, 4.325, 763.8).unwrap();
    let checks: Vec<(&str, f64)> = vec![
        ("wn", d1.wn),
        ("zeta", d1.zeta),
        ("kd", d1.kd),
        ("a", d1.a),
        ("d", d1.d),
        ("h_bound_1", d1.h_bounds[0]),
        ("h_bound_2", d1.h_bounds[1]),
        ("w_hat", d1.w_hat),
        ("b2_0", d1.boundary_b2_ends[0]),
        ("b2_w_hat", d1.boundary_b2_ends[1]),
        ("wd1_b1", d1.b1),
        ("wd1_b2", d1.b2),
        ("wd1_g1", d1.g1),
        ("wd1_g2", d1.g2),
        ("wd2_b1", d2.b1),
        ("wd2_b2", d2.b2),
        ("wd2_g1", d2.g1),
        ("wd2_g2", d2.g2),
        ("wp", primary.wn()),
        ("zeta_p", primary.zeta()),
    ];
    for (name, got) in checks {
        // 1e-9 is the bound; the float64 computation reaches about 1e-14.
        assert_rel(name, got, num(&v[name]), 1e-12);
    }
}

#[test]
fn w_hat_bracket_certifies_machine_precision() {
    let [d1, _] = paper_designs();
    let end = d1.family().end_frequency().unwrap();
    let want = num(&roots_case("DR_what")["roots"][1][1]);
    assert!(end.bracket[0] <= end.w_hat && end.w_hat <= end.bracket[1]);
    assert!(end.bracket[1] - end.bracket[0] <= 8.0 * f64::EPSILON * want);
    assert_rel("w_hat", end.w_hat, want, 4.0 * f64::EPSILON);
}

#[test]
fn gains_match_the_simulation_reference_exactly() {
    let sim = reference_json("simulation.json");
    let r = &sim["experiment_1_sdof"]["wd_13.823"];
    let [d1, _] = paper_designs();
    assert_rel("g1", d1.g1, num(&r["g1"]), 1e-14);
    assert_rel("g2", d1.g2, num(&r["g2"]), 1e-14);
    assert_rel("kd", d1.kd, num(&r["kd"]), 1e-14);
}

#[test]
fn dr_quasipolynomials_match_roots_json_and_vanish_at_its_roots() {
    let [d1, d2] = paper_designs();
    for (case, d) in [("DR_wd13.823", &d1), ("DR_wd16.537", &d2)] {
        let c = roots_case(case);
        let q = d.quasipolynomial();
        for (term, row) in q
            .terms()
            .iter()
            .zip(c["coefs_ascending"].as_array().unwrap())
        {
            for (k, want) in row.as_array().unwrap().iter().enumerate() {
                let got = term.coefs.get(k).copied().unwrap_or(0.0);
                let want = num(want);
                assert!(
                    (got - want).abs() <= 1e-14 * want.abs().max(1.0),
                    "{case}: s^{k} coefficient {got} vs {want}"
                );
            }
        }
        for root in c["roots"].as_array().unwrap() {
            let s = Complex64::new(num(&root[0]), num(&root[1]));
            let rel = q.eval(s).norm() / q.term_scale(s);
            assert!(rel < 1e-13, "{case}: |q({s})| / term size = {rel:e}");
        }
    }
}

#[test]
fn paper_rounded_gains_are_not_the_design() {
    // docs/theory.md section 4: the paper's rounded gains (58.70, -25.37) differ from the design in the 4th digit,
    // which moves the designed pair off the axis. The design must not round.
    let [d1, _] = paper_designs();
    assert!((d1.g1 - 58.70).abs() > 5e-3);
    let q = d1.quasipolynomial();
    let s = Complex64::new(0.0, 13.823);
    assert!(q.eval(s).norm() <= 1e-14 * q.term_scale(s));
}
