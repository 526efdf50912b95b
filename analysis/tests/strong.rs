//! Strong stability verdicts against closed forms and TDS-CONTROL's example 2.6 (40-digit
//! reference, data/reference/neutral.json).

mod common;

use analysis::quasipoly::Quasipolynomial;
use analysis::roots::{MatrixSystem, RootSettings, Verdict, strong_stability};
use common::num;

fn qp(delays: Vec<f64>, coefs: Vec<Vec<f64>>) -> Quasipolynomial {
    Quasipolynomial::new(delays, coefs).unwrap()
}

/// Example 2.6 at tau2 = 2: `C_D = 0.16160045806 >= 0`, `gamma(0) = 3/4 + 1/2`, the exact
/// delays' chains on `Re s = -ln(2)/2` and the spectral abscissa -0.1701180462: stable only
/// for the exact delays.
#[test]
fn example_2_6_is_stable_only_for_exact_delays() {
    let reference = common::reference_json("neutral.json");
    let q = qp(
        vec![0.0, 1.0, 2.0],
        vec![vec![-0.25, 1.0], vec![1.0 / 3.0, -0.75], vec![0.0, 0.5]],
    );
    let s = strong_stability(&q, -100.0, &RootSettings::default()).unwrap();
    assert_eq!(s.verdict, Verdict::StableOnlyForExactDelays);
    assert!(s.strong_exact);
    let c_d = num(&reference["strong_abscissa"]);
    assert!((s.strong_abscissa.unwrap() - c_d).abs() <= 1e-10);
    assert!((s.spectral_abscissa.unwrap() - num(&reference["spectral_abscissa"])).abs() <= 1e-10);
    let gamma0 = q.difference_operator().unwrap().gamma(0.0);
    assert!((gamma0 - num(&reference["gamma_0"])).abs() <= 1e-15);
    // gamma(C_D) = 1: the definition of the strong abscissa
    let g = q.difference_operator().unwrap().gamma(c_d);
    assert!((g - 1.0).abs() <= 1e-12, "{g}");
}

/// `s + 1 + c s e^{-s}`: the one chain on `Re s = ln|c|`; strongly stable for `c = 0.5`,
/// unstable for `c = 2` (the chain right of the axis, though no root is found right of the
/// floor), stable for a retarded decay and unstable for michiels3.json.
#[test]
fn verdicts_follow_the_chains_and_the_roots() {
    for (c, verdict) in [(0.5, Verdict::StronglyStable), (2.0, Verdict::Unstable)] {
        let q = qp(vec![0.0, 1.0], vec![vec![1.0, 1.0], vec![0.0, c]]);
        let s = strong_stability(&q, -100.0, &RootSettings::default()).unwrap();
        assert_eq!(s.verdict, verdict, "c = {c}");
        assert!((s.strong_abscissa.unwrap() - f64::ln(c)).abs() <= 1e-9);
    }
    let retarded = qp(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]);
    let s = strong_stability(&retarded, -100.0, &RootSettings::default()).unwrap();
    assert_eq!(s.verdict, Verdict::Stable);
    assert_eq!(s.strong_abscissa, None);

    let read = |name: &str| -> MatrixSystem {
        let path = common::repo_path(&format!("data/systems/{name}"));
        let text = std::fs::read_to_string(path).unwrap();
        MatrixSystem::from_spec(&serde_json::from_str(&text).unwrap()).unwrap()
    };
    let s = strong_stability(&read("michiels3.json"), -100.0, &RootSettings::default()).unwrap();
    assert_eq!(s.verdict, Verdict::Unstable);
    // one neutral delay 0.7 with eigenvalues of modulus 0.3 and 0.5: C_D = ln(0.5) / 0.7
    let s = strong_stability(&read("neutral2.json"), -100.0, &RootSettings::default()).unwrap();
    assert_eq!(s.verdict, Verdict::StronglyStable);
    assert!(s.strong_exact);
    assert!((s.strong_abscissa.unwrap() - 0.5f64.ln() / 0.7).abs() <= 1e-12);
}

/// A neutral oscillator whose chains (`Re s = ln(0.50929) / 0.67057 = -1.00621`) lie just left
/// of the first floor -1 of the rightmost search: the floor moves right of them by the margin
/// the chains' own floor keeps, instead of a contour among the chain's roots that could not be
/// certified. Strongly stable, spectral abscissa -0.5046613191323569 (mpmath, 40 digits, on
/// `s^2 (1 + eta e^{-g s}) + c s + k`).
#[test]
fn a_first_floor_beside_the_chains_moves_right_of_them() {
    let (c, k, eta, g) = (
        0.985411533680937,
        2.942276595228338,
        0.5092907690033291,
        0.6705699932911426,
    );
    let text = format!(
        r#"{{"A": [[[0, 1], [{}, {}]]], "hA": [0], "H": [[[0, 0], [0, {eta}]]], "hH": [{g}]}}"#,
        -k, -c
    );
    let m = MatrixSystem::from_spec(&serde_json::from_str(&text).unwrap()).unwrap();
    let s = strong_stability(&m, -100.0, &RootSettings::default()).unwrap();
    assert_eq!(s.verdict, Verdict::StronglyStable, "{s:?}");
    let sa = s.spectral_abscissa.unwrap();
    assert!((sa + 0.504_661_319_132_356_9).abs() <= 1e-10, "{sa}");
}

/// A one-state system written as matrices is its quasipolynomial: TDS-CONTROL's example 2.6 as
/// `1 x 1` matrices gets the exact `C_D`, the chains and the verdict of the scalar form (it had
/// only the bound, and said undetermined).
#[test]
fn a_one_state_matrix_system_is_its_quasipolynomial() {
    let text = r#"{"A": [[[0.25]], [[-0.3333333333333333]]], "hA": [0, 1],
                   "H": [[[-0.75]], [[0.5]]], "hH": [1, 2]}"#;
    let m = MatrixSystem::from_spec(&serde_json::from_str(text).unwrap()).unwrap();
    assert_eq!(m.facts().method, "scalar-expansion");
    let reference = common::reference_json("neutral.json");
    let s = strong_stability(&m, -100.0, &RootSettings::default()).unwrap();
    assert_eq!(s.verdict, Verdict::StableOnlyForExactDelays, "{s:?}");
    assert!(s.strong_exact);
    let c_d = num(&reference["strong_abscissa"]);
    assert!((s.strong_abscissa.unwrap() - c_d).abs() <= 1e-10);
    let sa = num(&reference["spectral_abscissa"]);
    assert!((s.spectral_abscissa.unwrap() - sa).abs() <= 1e-10);
}
